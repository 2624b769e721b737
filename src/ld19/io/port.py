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


def open_serial(port: str, baudrate: int, timeout: float) -> Any:
    """Open ``port`` exclusively with pyserial (8N1, ``timeout`` s per read); failures become a clear
    :class:`LidarError`."""
    import serial

    try:
        return serial.Serial(port, baudrate=baudrate, timeout=timeout, exclusive=True)
    except serial.SerialException as exc:
        code = getattr(exc, "errno", None)
        if code in (errno.EAGAIN, errno.EWOULDBLOCK, errno.EBUSY):
            raise PortBusyError(
                f"{port} is already open by another reader (an ld19 process, ld19 record, a ROS node?): a second "
                "reader would get only part of the bytes. Stop the other one, or share its scans."
            ) from exc
        if code == errno.ENOENT:
            raise PortNotFoundError(
                f"serial port {port} does not exist (ports present: {_list_ports()}): is the lidar's USB adapter "
                "plugged in, and is the path right?"
            ) from exc
        if code in (errno.EACCES, errno.EPERM):
            raise PortPermissionError(
                f"permission denied opening {port}: add your user to the port's group "
                "(usually: sudo usermod -aG dialout $USER, then log in again) or run with access to the device"
            ) from exc
        raise LidarError(f"could not open {port}: {exc}") from exc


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
