"""The serial adapter: a real (or virtual) LD19 on a tty, read with pyserial into scans.

This is the only ld19 module that opens hardware. It reads bytes, stamps each read with the host clock, and hands
them to a sans-I/O :class:`~ld19.Stream`, which returns complete revolutions. The port is opened exclusively (a
second ld19 reader of the same port is refused instead of getting half the bytes). Failures are reported as
:class:`LidarError` subclasses that say what is wrong and what to try.

Wiring an LD19: 230400 baud 8N1 (``ld19.MODELS``), the sensor's TX to the adapter's RX and the grounds joined; the
motor speed is set by the PWM pin (leave it floating for the internal 10 Hz control). On Linux the user needs the
port's group (``sudo usermod -aG dialout $USER``, then log in again).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from types import TracebackType
from typing import TYPE_CHECKING, Any

from ..errors import (
    LD19TypeError,
    LD19ValueError,
    LidarDisconnectedError,
    LidarError,
    NoDataError,
    NoPacketsError,
    PortBusyError,
    PortNotFoundError,
    PortPermissionError,
)
from ..protocol import MODELS, Model, get_model
from ..validation import integer, real
from .port import open_serial, port_errors, send_frame, write_frame

if TYPE_CHECKING:
    from ..scan import Scan
    from ..scan_config import ScanConfig
    from ..stream import Stream

__all__ = [
    "BackgroundLidar",
    "Lidar",
    "LidarDisconnectedError",
    "LidarError",
    "NoDataError",
    "NoPacketsError",
    "PortBusyError",
    "PortNotFoundError",
    "PortPermissionError",
    "open",
    "open_serial",
    "send_frame",
]


@dataclass(frozen=True, slots=True)
class LinkStats:
    """Counters of a :class:`Lidar`: reads, reconnects, scans produced, and (background) scans dropped."""

    reads: int
    reconnects: int
    scans: int
    dropped_scans: int


def _port_path(port: object) -> str:
    """``port`` if it can name a device: a non-empty ``str`` without NUL bytes (``LD19TypeError``/``ValueError``)."""
    if not isinstance(port, str):
        raise LD19TypeError(f"port must be a str, the device path (e.g. /dev/ttyUSB0), got {type(port).__name__}")
    if not port or "\x00" in port:
        raise LD19ValueError(f"port={port!r} is not a device path: expected e.g. /dev/ttyUSB0 (no NUL byte, not empty)")
    return port


class Lidar:
    """An LD19-family lidar on a serial port, read in the caller's thread.

    ``port``: the device path (``/dev/ttyUSB0``, a pty path from ``ld19 emulate``...); ``model``: a name from
    ``ld19.MODELS``; ``baudrate`` defaults to the model's. ``no_data_timeout`` (s): how long silence is tolerated
    before :class:`NoDataError`; ``sync_bytes``: how many bytes may arrive without one valid packet before
    :class:`NoPacketsError`. ``reconnect``: when the port disappears, retry opening it for up to
    ``reconnect_timeout`` seconds (the revolution in progress is then discarded). ``read_timeout`` (s): the
    longest one read waits. ``config`` (a :class:`ld19.ScanConfig`; default ``ScanConfig()``) configures the
    scans: mounting (rad, robot frame), masks, range limits (m), filters. ``clock`` gives the host time that stamps
    each read (seconds; default ``time.monotonic``).

    Iterating yields complete revolutions (:class:`ld19.Scan`) as they arrive; :attr:`stream` is the
    :class:`ld19.Stream` behind it, with its counters (``lidar.stream.stats``).
    """

    def __init__(
        self,
        port: str,
        model: str | Model = "LD19",
        *,
        baudrate: int | None = None,
        no_data_timeout: float = 2.0,
        sync_bytes: int = 4096,
        reconnect: bool = True,
        reconnect_timeout: float = 10.0,
        read_timeout: float = 0.05,
        clock: Callable[[], float] = time.monotonic,
        config: ScanConfig | None = None,
    ) -> None:
        from ..scan_config import ScanConfig
        from ..validation import options_config

        self.port = _port_path(port)
        self.model = get_model(model)
        baud = baudrate if baudrate is not None else self.model.baud
        if baud is None:
            raise LD19ValueError(f"the {self.model.name} has no published baud rate: pass baudrate=...")
        self.baudrate: int = integer("baudrate", baud, 1, 1 << 24, "bits per second")
        self.no_data_timeout = real("no_data_timeout", no_data_timeout, 0, 86400, "seconds", lo_open=True)
        self.sync_bytes = integer("sync_bytes", sync_bytes, 47, 1 << 30, "bytes")
        self.reconnect = reconnect
        self.reconnect_timeout = real("reconnect_timeout", reconnect_timeout, 0, 86400, "seconds")
        self.read_timeout = real("read_timeout", read_timeout, 0, 60, "seconds", lo_open=True)
        self._clock = clock
        self.config: ScanConfig = options_config(ScanConfig, config, {}, "config")
        self.stream: Stream = self._new_stream()
        self._serial: Any = None
        self._reads = 0
        self._reconnects = 0
        self._scans = 0
        self._last_byte_time = 0.0
        self._bytes_since_packet = 0
        self.open()

    def _new_stream(self) -> Stream:
        from ..stream import Stream

        return Stream(self.model, self.config)

    # -- connection ------------------------------------------------------------------------------------------
    def open(self) -> None:
        """Open the port (done by the constructor; call again after :meth:`close` to reuse the object)."""
        if self._serial is None:
            self._serial = open_serial(self.port, self.baudrate, self.read_timeout)
            self._last_byte_time = self._clock()

    def close(self) -> None:
        """Close the port. Safe to call twice."""
        if self._serial is not None:
            try:
                self._serial.close()
            finally:
                self._serial = None

    @property
    def closed(self) -> bool:
        return self._serial is None

    def __enter__(self) -> Lidar:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def _reopen(self, cause: BaseException) -> None:
        for pause in self._reconnect_pauses(cause):
            time.sleep(pause)

    def _reconnect_pauses(self, cause: BaseException) -> Iterator[float]:
        """Close the port lost to ``cause`` and reopen it: yields the pause (s) to wait before each retry, ends
        once it is open again, raises :class:`LidarDisconnectedError` when reconnect is off or time is up. (A
        generator, so the blocking reader sleeps and ``ld19.aio`` awaits the same retries.)"""
        self.close()
        if not self.reconnect:
            raise LidarDisconnectedError(f"{self.port} went away ({cause}) and reconnect is off") from None
        deadline = self._clock() + self.reconnect_timeout
        while True:
            try:
                self.open()
                break
            except (PortNotFoundError, LidarError):
                if self._clock() >= deadline:
                    raise LidarDisconnectedError(
                        f"{self.port} went away ({cause}) and did not come back within {self.reconnect_timeout} s"
                    ) from None
                yield 0.05
        self._reconnects += 1
        # Bytes from before the break do not continue the same revolution: start clean.
        self.stream = self._new_stream()

    # -- reading ---------------------------------------------------------------------------------------------
    def read_scans(self) -> list[Scan]:
        """Read what the port has (waiting at most ``read_timeout``) and return the scans it completes."""
        if self._serial is None:
            raise LidarError(f"{self.port} is closed: call open() first")
        try:
            data = self._read_waiting()
        except port_errors() as exc:
            self._reopen(exc)
            return []
        return self._take(data)

    def _read_waiting(self) -> bytes:
        """The bytes waiting in the port (or the next one, within the port's timeout); pyserial's errors pass."""
        waiting = self._serial.in_waiting
        data: bytes = self._serial.read(waiting if waiting > 0 else 1)
        if data and self._serial.in_waiting:
            data += self._serial.read(self._serial.in_waiting)
        return data

    def _take(self, data: bytes) -> list[Scan]:
        """Count one read of ``data``, stamp it with the host clock and return the scans it completes; raise
        :class:`NoDataError` after ``no_data_timeout`` of silence, :class:`NoPacketsError` after ``sync_bytes``
        of bytes that form no packet."""
        now = self._clock()
        self._reads += 1
        if not data:
            self._check_silence(now)
            return []
        self._last_byte_time = now
        packets_before = self.stream.packets
        scans = self.stream.feed(data, host_time=now)
        if self.stream.packets > packets_before:
            self._bytes_since_packet = 0
        else:
            self._bytes_since_packet += len(data)
            if self._bytes_since_packet > self.sync_bytes:
                self._bytes_since_packet, bad = 0, self._bytes_since_packet  # once per sync_bytes of junk
                hint = ", ".join(f"{m.name} {m.baud}" for m in MODELS.values() if m.baud)
                raise NoPacketsError(
                    f"{bad} bytes arrived from {self.port} at {self.baudrate} baud but none "
                    f"formed a valid {self.model.name} packet: wrong baud rate or model? The {self.model.name} "
                    f"sends at {self.model.baud} baud ({hint})"
                )
        self._scans += len(scans)
        return scans

    def _check_silence(self, now: float) -> float:
        """Raise :class:`NoDataError` if no byte came for ``no_data_timeout`` by ``now`` (host time, s); else
        return how long (s) until that would be so."""
        left = self._last_byte_time + self.no_data_timeout - now
        if left < 0:
            self._last_byte_time = now  # once per no_data_timeout of silence, not on every read after it
            raise NoDataError(
                f"no bytes from {self.port} in {self.no_data_timeout:g} s: is the lidar powered, and its TX "
                "wired to the adapter's RX (and grounds joined)?"
            )
        return left

    def __iter__(self) -> Iterator[Scan]:
        """Scans as they complete, forever (until an error or :meth:`close`)."""
        while self._serial is not None:
            yield from self.read_scans()

    def latest(self) -> Scan | None:
        """Non-blocking: consume every byte waiting and return the newest scan it completes, or ``None``."""
        if self._serial is None:
            raise LidarError(f"{self.port} is closed: call open() first")
        newest: Scan | None = None
        while True:
            scans = self.read_scans()
            if scans:
                newest = scans[-1]
            if self._serial is None or not self._serial.in_waiting:
                return newest

    @property
    def stats(self) -> LinkStats:
        return LinkStats(self._reads, self._reconnects, self._scans, 0)

    def send(self, frame: bytes | bytearray) -> None:
        """Write a command frame (from ``ld19.commands``) to the sensor, waiting until it has left the port."""
        if self._serial is None:
            raise LidarError(f"{self.port} is closed: call open() first")
        write_frame(self._serial, self.port, frame)


class BackgroundLidar:
    """A :class:`Lidar` read by a background thread, so a slow consumer never lags behind the sensor.

    At most ``keep`` scans wait (default 1: the newest); older ones are dropped and counted in
    ``stats.dropped_scans``. An error in the thread is raised in the consumer's next call. ``config`` (a
    :class:`ld19.ScanConfig`) and ``link_options`` (``baudrate``, the timeouts in s...) are those of :class:`Lidar`.
    """

    def __init__(
        self,
        port: str,
        model: str | Model = "LD19",
        *,
        keep: int = 1,
        config: ScanConfig | None = None,
        **link_options: Any,
    ) -> None:
        self._keep = integer("keep", keep, 1, 1 << 20, "scans kept waiting: at least one")
        self.lidar = Lidar(port, model, config=config, **link_options)
        self._queue: deque[Scan] = deque()
        self._dropped = 0
        self._error: BaseException | None = None
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"ld19-{port}", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                scans = self.lidar.read_scans()
                if scans:
                    with self._cond:
                        for scan in scans:
                            if len(self._queue) == self._keep:
                                self._queue.popleft()
                                self._dropped += 1
                            self._queue.append(scan)
                        self._cond.notify_all()
        except BaseException as exc:  # handed to the consumer
            with self._cond:
                self._error = exc
                self._cond.notify_all()

    def _raise_error(self) -> None:
        if self._error is not None:
            raise self._error

    def get(self, timeout: float | None = None) -> Scan | None:
        """The oldest waiting scan, waiting up to ``timeout`` seconds (``None``: forever) for one to arrive."""
        with self._cond:
            self._cond.wait_for(lambda: self._queue or self._error is not None, timeout)
            if self._queue:
                return self._queue.popleft()
            self._raise_error()
            return None

    def latest(self) -> Scan | None:
        """Non-blocking: the newest scan not yet taken (the rest are dropped and counted), or ``None``."""
        with self._cond:
            if not self._queue:
                self._raise_error()
                return None
            newest = self._queue.pop()
            self._dropped += len(self._queue)
            self._queue.clear()
            return newest

    def __iter__(self) -> Iterator[Scan]:
        while not self._stop.is_set():
            scan = self.get(timeout=0.5)
            if scan is not None:
                yield scan

    @property
    def stats(self) -> LinkStats:
        s = self.lidar.stats
        return LinkStats(s.reads, s.reconnects, s.scans, self._dropped)

    def close(self) -> None:
        """Stop the thread and close the port."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.lidar.close()

    def __enter__(self) -> BackgroundLidar:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


def open(
    port: str,
    model: str | Model = "LD19",
    *,
    background: bool = False,
    config: ScanConfig | None = None,
    **link_options: Any,
) -> Lidar | BackgroundLidar:
    """Open a lidar on ``port``: a :class:`Lidar` (read in your thread) or, with ``background=True``, a
    :class:`BackgroundLidar`. ``config`` is the :class:`ld19.ScanConfig` of its scans; the other keyword arguments
    are those of :class:`Lidar` (and ``keep`` for the background one).
    """
    if background:
        return BackgroundLidar(port, model, config=config, **link_options)
    return Lidar(port, model, config=config, **link_options)
