"""Opening a serial port exclusively, and writing one frame to it, with errors that say what to do.

The low-level half of the serial adapter (:mod:`ld19.io.serial` reads scans over it); pyserial is imported on use.
"""

from __future__ import annotations

import errno
import os
from typing import Any

from ..errors import LidarError, PortBusyError, PortNotFoundError, PortPermissionError

__all__ = ["open_serial", "port_errors", "read_ready", "send_frame", "write_frame"]


def _list_ports() -> str:
    try:
        from serial.tools import list_ports

        names = sorted(p.device for p in list_ports.comports())
    except Exception:  # pragma: no cover - listing is a courtesy in an error message
        names = []
    return ", ".join(names) if names else "none found"


def _errno(exc: BaseException) -> int | None:
    """The OS error number behind a pyserial error: its own, or that of the ``OSError``/``termios.error`` it wraps
    (pyserial raises "Could not configure port" with no number when the device is not a terminal)."""
    code = getattr(exc, "errno", None)
    if code is None and exc.__context__ is not None:
        args = getattr(exc.__context__, "args", ())
        code = getattr(exc.__context__, "errno", None) or (args[0] if args and isinstance(args[0], int) else None)
    return code


def _port_error(port: str, exc: BaseException) -> LidarError:
    """``exc`` (from opening ``port``) as the :class:`LidarError` that says, in the user's terms, what is wrong."""
    code = _errno(exc)
    if code in (errno.EAGAIN, errno.EWOULDBLOCK, errno.EBUSY):
        return PortBusyError(
            f"{port} is already open by another reader (an ld19 process, ld19 record, a ROS node?): a second "
            "reader would get only part of the bytes. Stop the other one, or share its scans."
        )
    if code in (errno.ENOENT, errno.ENODEV, errno.ENXIO):
        return PortNotFoundError(
            f"no such serial port: {port} does not exist (ports present: {_list_ports()}); is the lidar's USB "
            "adapter plugged in, and is the path right? See ls /dev/ttyUSB* /dev/ttyACM*"
        )
    if code in (errno.EACCES, errno.EPERM):
        return PortPermissionError(
            f"permission denied opening {port}: add your user to the port's group, usually dialout "
            "(sudo usermod -aG dialout $USER, then log in again), or run with access to the device"
        )
    if code in (errno.ENOTTY, errno.EISDIR, errno.EINVAL):
        kind = "a directory" if code == errno.EISDIR else "a file or device that is no terminal"
        return LidarError(
            f"{port} is not a serial port ({kind}): give the lidar's port, e.g. /dev/ttyUSB0, /dev/ttyACM0 "
            "or the pty path ld19 emulate prints"
        )
    return LidarError(f"could not open {port}: {exc}")


def open_serial(port: str, baudrate: int, timeout: float) -> Any:
    """Open ``port`` exclusively with pyserial (8N1, ``timeout`` s per read); failures become a
    :class:`LidarError` that says what is wrong (no such port, no permission, busy, not a serial port), raised
    without pyserial's error chained to it, so that it prints as one line."""
    import serial

    try:
        return serial.Serial(port, baudrate=baudrate, timeout=timeout, exclusive=True)
    except (serial.SerialException, OSError, ValueError) as exc:
        error = _port_error(port, exc)
    raise error from None


def port_errors() -> tuple[type[BaseException], ...]:
    """The exceptions by which pyserial reports a port that failed or went away while open (read, write)."""
    import serial

    return (serial.SerialException, OSError)


def read_ready(fd: int, limit: int = 1 << 16) -> bytes:
    """The bytes (at most ``limit``) waiting in the open port whose non-blocking descriptor ``fd`` an event loop
    reported readable: one system call, ``b""`` when nothing waits after all. A readable port that gives no byte
    has gone away: a ``serial.SerialException``, as pyserial reports it (one of :func:`port_errors`)."""
    import serial

    try:
        data = os.read(fd, limit)
    except BlockingIOError:
        return b""
    if not data:
        raise serial.SerialException("device reports readiness to read but returned no data (device disconnected?)")
    return data


def send_frame(port: str, frame: bytes | bytearray, baudrate: int, timeout: float = 1.0) -> None:
    """Open ``port`` at ``baudrate``, write ``frame`` (a command from ``ld19.commands``), wait until it has left
    the port (at most ``timeout`` s) and close it again. Failures are a :class:`LidarError` saying what went wrong.
    """
    serial_port = open_serial(port, baudrate, timeout)
    try:
        serial_port.write_timeout = timeout
        write_frame(serial_port, port, frame)
    finally:
        serial_port.close()


def write_frame(serial_port: Any, port: str, frame: bytes | bytearray) -> None:
    """Write ``frame`` to the open pyserial ``serial_port`` (named ``port`` in errors) and wait until it has left."""
    try:
        serial_port.write(bytes(frame))
        serial_port.flush()
    except port_errors() as exc:
        raise LidarError(f"could not send to {port}: {exc}") from exc
