"""asyncio robot programs: ``async for scan in lidar`` over an LD19-family lidar on a serial port.

>>> import asyncio, time, ld19.aio
>>> from behaviours import avoid
>>> async def robot(port, seconds):
...     state, until = None, time.monotonic() + seconds
...     async with ld19.aio.open(port, "LD19") as lidar:
...         async for scan in lidar:                    # complete revolutions, robot frame, metres
...             twist, state = avoid(scan, state, now=time.monotonic())
...             if time.monotonic() > until:
...                 return twist
>>> from ld19.io.pty import PtyLidar                     # a virtual LD19 on a pseudo-terminal, for the example
>>> from ld19.sim import VirtualLD19, room
>>> with PtyLidar(VirtualLD19(room("default"))) as dev:
...     twist = asyncio.run(robot(dev.path, 0.5))
>>> twist.linear_x >= 0.0
True

The port is opened, read, checked and reconnected by the blocking reader's own rules (:class:`ld19.io.serial.Lidar`
is inside: exclusive open, the same :class:`~ld19.LidarError` subclasses, the same ``reconnect`` option, one
:class:`ld19.Stream`); only the waiting differs. On POSIX the event loop watches the port's file descriptor
(``loop.add_reader``): whenever bytes wait, the loop reads and feeds them, with no thread per sensor. Where the loop
cannot watch a file descriptor (the proactor loop of Windows), or with ``reader="thread"``, one thread per sensor
reads and hands its scans to the loop; the API is the same.

Reading goes on whether or not a task awaits a scan. At most ``keep`` scans wait (default 1: the newest); older
ones are dropped and counted in ``stats.dropped_scans``, so a slow consumer never makes memory grow. Cancelling a
task that awaits a scan takes nothing away: the bytes read stay in the stream, the scans in the queue, and the port
stays open. An error of the port (:class:`~ld19.NoDataError`, :class:`~ld19.LidarDisconnectedError`...) is
raised once, in the next call that asks for a scan, after the scans completed before it.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import threading
from collections import deque
from collections.abc import AsyncIterator
from types import TracebackType
from typing import TYPE_CHECKING, Any, Final, Literal, Protocol, get_args

from .errors import LD19StateError, LD19TimeoutError, LidarError, NoDataError
from .io.port import port_errors, read_ready
from .io.serial import Lidar, LinkStats
from .validation import choice, integer, real

if TYPE_CHECKING:
    from .protocol import Model
    from .scan import Scan
    from .scan_config import ScanConfig
    from .stream import Stream

__all__ = ["READERS", "AsyncLidar", "Reader", "open"]

#: How an :class:`AsyncLidar` waits for bytes: ``"auto"`` (the file descriptor where the loop can watch one, else a
#: thread), ``"fd"`` (the event loop's readiness of the port; an error where it is not available), ``"thread"``.
Reader = Literal["auto", "fd", "thread"]
#: The names of :data:`Reader`, for checking an argument.
READERS: Final[tuple[str, ...]] = get_args(Reader)


class _Reader(Protocol):
    @property
    def alive(self) -> bool: ...

    def poll(self) -> None: ...

    async def close(self) -> None: ...


class AsyncLidar:
    """An LD19-family lidar on a serial port, read by the running asyncio event loop.

    ``port``, ``model``, ``config`` (a :class:`ld19.ScanConfig`: mounting in rad, range limits in m, masks,
    filters) and ``link_options`` (``baudrate``, ``no_data_timeout`` and ``reconnect_timeout`` in s,
    ``reconnect``, ``sync_bytes``...) are those of :class:`ld19.io.serial.Lidar`; ``keep``: how many scans may wait
    (older ones are dropped and counted); ``reader``: one of :data:`READERS`. Made inside a coroutine (it joins the
    running loop); the port is open from the start. Use ``async with``, or call :meth:`aclose`.
    """

    def __init__(
        self,
        port: str,
        model: str | Model = "LD19",
        *,
        keep: int = 1,
        reader: Reader = "auto",
        config: ScanConfig | None = None,
        **link_options: Any,
    ) -> None:
        self._keep = integer("keep", keep, 1, 1 << 20, "scans kept waiting: at least one")
        mode = choice("reader", reader, READERS)
        self._loop = _running_loop()
        self.lidar = Lidar(port, model, config=config, **link_options)  #: the blocking reader's state: port, stream
        self._queue: deque[Scan] = deque()
        self._dropped = 0
        self._error: BaseException | None = None
        self._ready = asyncio.Event()
        self._closed = False
        try:
            self._reader: _Reader = self._start_reader(mode)
        except BaseException:
            self.lidar.close()
            raise

    def _start_reader(self, mode: str) -> _Reader:
        if mode != "thread" and os.name == "posix":
            try:
                return _FdReader(self)
            except NotImplementedError as exc:  # a loop that cannot watch file descriptors
                if mode == "fd":
                    raise LD19StateError(
                        f"this event loop cannot watch {self.lidar.port}: use reader='thread'"
                    ) from exc
        elif mode == "fd":
            raise LD19StateError(f"reader='fd' needs POSIX file descriptors: use reader='thread' on {os.name}")
        return _ThreadReader(self)

    # -- what the readers hand over (in the loop's thread) ---------------------------------------------------------
    def _deliver(self, scans: list[Scan]) -> None:
        for scan in scans:
            if len(self._queue) >= self._keep:
                self._queue.popleft()
                self._dropped += 1
            self._queue.append(scan)
        if scans:
            self._ready.set()

    def _fail(self, exc: BaseException) -> None:
        if self._error is None:  # the first error waits for the consumer; later ones until then say nothing new
            self._error = exc
        self._ready.set()

    def _raise_pending(self) -> None:
        if self._error is not None:
            exc, self._error = self._error, None
            raise exc
        if self.closed:
            raise LidarError(f"{self.lidar.port} is closed: open it again with ld19.aio.open()")

    # -- the consumer's side ---------------------------------------------------------------------------------------
    @property
    def closed(self) -> bool:
        """Whether no more scans will come: closed by :meth:`aclose`, or the port went away for good."""
        return self._closed or not self._reader.alive

    @property
    def stream(self) -> Stream:
        """The :class:`ld19.Stream` behind the reader, with its counters (``stream.stats``)."""
        return self.lidar.stream

    @property
    def stats(self) -> LinkStats:
        """Reads, reconnects, scans produced, and scans dropped (skipped by :meth:`latest` or a full queue)."""
        s = self.lidar.stats
        return LinkStats(s.reads, s.reconnects, s.scans, self._dropped)

    async def next_scan(self, timeout: float | None = None) -> Scan:
        """The oldest waiting scan, waiting for one up to ``timeout`` seconds (``None``: for ever); then
        :class:`~ld19.LD19TimeoutError`. Cancelling the wait takes no scan away."""
        limit = None if timeout is None else real("timeout", timeout, 0, 86400, "seconds")
        deadline = None if limit is None else self._loop.time() + limit
        while not self._queue:
            self._raise_pending()
            self._ready.clear()
            try:
                async with asyncio.timeout_at(deadline):
                    await self._ready.wait()
            except TimeoutError:
                raise LD19TimeoutError(f"no scan from {self.lidar.port} within {limit:g} s") from None
        return self._queue.popleft()

    def latest(self) -> Scan | None:
        """Non-blocking: take in the bytes waiting, then return the newest scan not yet taken (older ones are dropped
        and counted in ``stats.dropped_scans``), or ``None``."""
        self._reader.poll()
        if not self._queue:
            self._raise_pending()
            return None
        newest = self._queue.pop()
        self._dropped += len(self._queue)
        self._queue.clear()
        return newest

    async def __aiter__(self) -> AsyncIterator[Scan]:
        """Scans as they complete, until :meth:`aclose` or the port is gone for good (its error is raised here)."""
        while True:
            if self.closed and not self._queue and self._error is None:
                return
            try:
                scan = await self.next_scan()
            except LidarError:
                if self._closed:
                    return
                raise
            yield scan

    async def send(self, frame: bytes | bytearray) -> None:
        """Write a command frame (from ``ld19.commands``) to the sensor; returns once it has left the port."""
        await asyncio.to_thread(self.lidar.send, frame)

    async def aclose(self) -> None:
        """Stop reading and close the port (safe to call twice); a task waiting for a scan gets a :class:`LidarError`
        (an ``async for`` simply ends)."""
        if self._closed:
            return
        self._closed = True
        try:
            await self._reader.close()
        finally:
            self.lidar.close()
            self._ready.set()

    async def __aenter__(self) -> AsyncLidar:
        return self

    async def __aexit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        await self.aclose()


class _FdReader:
    """Reads in the loop's callbacks when the port's file descriptor is readable; reconnects in a task."""

    def __init__(self, owner: AsyncLidar) -> None:
        self._owner, self._loop, self._lidar = owner, owner._loop, owner.lidar
        self._fd: int | None = None
        self._task: asyncio.Task[None] | None = None
        self._watch()
        self._timer = self._loop.call_later(self._lidar.no_data_timeout, self._silence)

    @property
    def alive(self) -> bool:
        return self._fd is not None or (self._task is not None and not self._task.done())

    def _watch(self) -> None:
        fd = self._lidar._serial.fileno()
        os.set_blocking(fd, False)  # as pyserial leaves it; a read in the loop must never wait
        self._loop.add_reader(fd, self._readable)
        self._fd = fd

    def _unwatch(self) -> None:
        if self._fd is not None:
            self._loop.remove_reader(self._fd)
            self._fd = None

    def _readable(self) -> int:
        """Read and feed what waits; the number of bytes read."""
        if self._fd is None:
            return 0
        try:
            data = read_ready(self._fd)
        except port_errors() as exc:
            self._unwatch()
            self._task = self._loop.create_task(self._reconnect(exc))
            return 0
        try:
            self._owner._deliver(self._lidar._take(data))
        except LidarError as exc:
            self._owner._fail(exc)
        return len(data)

    async def _reconnect(self, cause: BaseException) -> None:
        try:
            for pause in self._lidar._reconnect_pauses(cause):
                await asyncio.sleep(pause)
        except LidarError as exc:
            self._owner._fail(exc)
            return
        self._watch()

    def _silence(self) -> None:
        left = self._lidar.no_data_timeout
        if self._fd is not None:
            try:
                left = self._lidar._check_silence(self._lidar._clock())
            except NoDataError as exc:
                self._owner._fail(exc)
        self._timer = self._loop.call_later(min(max(left, 1e-3), self._lidar.no_data_timeout), self._silence)

    def poll(self) -> None:
        while self._fd is not None and self._readable():
            pass

    async def close(self) -> None:
        self._timer.cancel()
        self._unwatch()
        if self._task is not None and not self._task.done():
            self._task.cancel()
            await asyncio.gather(self._task, return_exceptions=True)


class _ThreadReader:
    """One thread reads the port (with the blocking reader's timeouts) and hands scans and errors to the loop."""

    def __init__(self, owner: AsyncLidar) -> None:
        self._owner, self._loop, self._lidar = owner, owner._loop, owner.lidar
        self._stop = threading.Event()
        self.alive = True  # set False in the loop's thread, after the thread's last error has been handed over
        self._thread = threading.Thread(target=self._run, name=f"ld19-aio-{self._lidar.port}", daemon=True)
        self._thread.start()

    def _ended(self, exc: BaseException | None = None) -> None:
        self.alive = False  # with the error that ended the thread, so the consumer sees both at once
        if exc is not None:
            self._owner._fail(exc)
        self._owner._ready.set()

    def _run(self) -> None:
        try:
            self._read()
        finally:
            with contextlib.suppress(RuntimeError):  # the loop is closed: nobody is left to tell
                self._loop.call_soon_threadsafe(self._ended)

    def _read(self) -> None:
        hand = self._loop.call_soon_threadsafe
        try:
            while not self._stop.is_set():
                try:
                    data = self._lidar._read_waiting()
                except port_errors() as exc:
                    if not self._reconnect(exc):
                        return
                    continue
                try:
                    scans = self._lidar._take(data)
                except LidarError as exc:
                    hand(self._owner._fail, exc)
                    continue
                if scans:
                    hand(self._owner._deliver, scans)
        except RuntimeError:  # the loop closed under us: nobody is left to hand scans to
            self._stop.set()

    def _reconnect(self, cause: BaseException) -> bool:
        try:
            for pause in self._lidar._reconnect_pauses(cause):
                if self._stop.wait(pause):
                    return False
        except LidarError as exc:
            self._loop.call_soon_threadsafe(self._ended, exc)
            return False
        return True

    def poll(self) -> None:
        """Nothing to do: the thread takes the bytes in as they come."""

    async def close(self) -> None:
        self._stop.set()
        await asyncio.to_thread(self._thread.join)


def _running_loop() -> asyncio.AbstractEventLoop:
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        raise LD19StateError("ld19.aio.open() needs a running event loop: call it inside a coroutine") from None


def open(
    port: str,
    model: str | Model = "LD19",
    *,
    keep: int = 1,
    reader: Reader = "auto",
    config: ScanConfig | None = None,
    **link_options: Any,
) -> AsyncLidar:
    """Open a lidar on ``port`` for the running event loop: an :class:`AsyncLidar` (use ``async with``). ``config``
    is the :class:`ld19.ScanConfig` of its scans; ``keep`` how many scans may wait; ``reader`` one of
    :data:`READERS`; the other keyword arguments are those of :class:`ld19.io.serial.Lidar` (timeouts in s).
    """
    return AsyncLidar(port, model, keep=keep, reader=reader, config=config, **link_options)
