"""The virtual LD19 behind a Linux pseudo-terminal, streamed at the real baud rate, for testing serial adapters.

>>> import serial
>>> from ld19.sim import VirtualLD19, room
>>> with PtyLidar(VirtualLD19(room("default"))) as dev:
...     port = serial.Serial(dev.path, 230400, timeout=1.0)
...     data = port.read(4096)
...     port.close()
>>> len(data) > 0
True

This is the I/O edge of the simulator: a background thread reads the monotonic clock, advances the sensor's device
time to match the wall time elapsed and writes its bytes to the pty master no faster than the line allows
(``baud / 10`` bytes per second: 8N1 is 10 bits per byte). Writes are non-blocking: when a reader is too slow and
the pty's buffer is full, bytes are lost, as with a real UART. The pty is in raw mode, so bytes pass unchanged.

``path`` is a symlink (stable across :meth:`PtyLidar.disappear` / :meth:`PtyLidar.reappear`, like a udev name) to
the current slave device ``slave_path`` (``/dev/pts/N``). As with a real port, bytes sent while no process has
the port open are discarded (a reader opening it later sees only new bytes). Fault modes, switchable at any time with
:meth:`PtyLidar.set_mode`:

- ``"stream"``: the sensor's bytes (the default);
- ``"garbage"``: random bytes at ``garbage_bytes_per_s`` instead (what a reader at the wrong baud rate sees);
- ``"silent"``: nothing arrives (the sensor keeps running, its bytes are discarded);
- :meth:`PtyLidar.disappear` closes the pty and removes the symlink (the port vanishes, open handles get errors);
  :meth:`PtyLidar.reappear` opens a new pty behind the same symlink.
"""

from __future__ import annotations

import contextlib
import os
import select
import shutil
import tempfile
import termios
import threading
import time
import tty
from collections.abc import Callable
from types import TracebackType
from typing import TYPE_CHECKING, Final, Literal

import numpy as np

from ..commands import SET_SCAN_HZ, START, STOP, decode_commands
from ..errors import LD19StateError, LD19ValueError, OutputExistsError

if TYPE_CHECKING:
    from ..sim.sensor import VirtualLD19

__all__ = ["Mode", "PtyLidar"]

#: The fault modes of :class:`PtyLidar` (see the module docstring).
Mode = Literal["stream", "garbage", "silent"]
_MODES: Final = ("stream", "garbage", "silent")
_BAUD_CONSTANTS: Final = {
    115200: termios.B115200,
    230400: termios.B230400,
    460800: getattr(termios, "B460800", termios.B230400),
    921600: getattr(termios, "B921600", termios.B230400),
}


class PtyLidar:
    """A pseudo-terminal that streams ``sensor``'s bytes at ``baud`` (default: the model's baud, else 230400).

    ``sensor`` may also be a function that builds it: :meth:`start` then opens the port first (:meth:`open`, whose
    path can be shown at once) and builds and warms up the sensor after; a reader that opens the port meanwhile
    waits for its first bytes. A sensor whose model takes commands (the LD14P) obeys the start, stop and
    set-rate frames of :mod:`ld19.commands` written to the port: stopped, it sends nothing (its clock runs on).

    ``link`` is the symlink path to create (default: a fresh temporary directory's ``ttyLD19``); ``tick_s`` the
    writer's period in s; ``max_backlog_s`` how many seconds of bytes may wait for the line before the oldest are
    dropped; ``garbage_bytes_per_s`` the rate of the ``"garbage"`` mode (default: the sensor's own byte rate) and
    ``seed`` its random generator's seed; ``speed`` runs the sensor's clock, the line and the garbage that many
    times faster than real time (soak tests). Use as a context manager, or call :meth:`start` and :meth:`stop`.
    Touch ``sensor`` from other threads only while holding :attr:`lock` (or use :meth:`set_pose`).
    """

    def __init__(
        self,
        sensor: VirtualLD19 | Callable[[], VirtualLD19],
        *,
        baud: int | None = None,
        link: str | os.PathLike[str] | None = None,
        tick_s: float = 0.005,
        max_backlog_s: float = 0.5,
        garbage_bytes_per_s: float | None = None,
        seed: int = 0,
        speed: float = 1.0,
    ) -> None:
        if not speed > 0:
            raise LD19ValueError(f"speed={speed!r} must be a positive factor of real time")
        self.speed = float(speed)
        self._build = sensor if callable(sensor) else None
        self.sensor: VirtualLD19 = None if callable(sensor) else sensor  # type: ignore[assignment]  # built by start
        self._baud = baud
        self.baud: int = baud or 230400
        self.tick_s = float(tick_s)
        self.max_backlog_s = float(max_backlog_s)
        self._garbage = garbage_bytes_per_s
        self.garbage_bytes_per_s = 0.0
        if self.sensor is not None:
            self._adopt()
        self._rng = np.random.default_rng(seed)
        self._tmpdir: str | None = None
        self._link = os.fspath(link) if link is not None else None
        self.lock = threading.RLock()  #: guards the sensor, the fds and the mode
        self._mode: Mode = "stream"
        self._master: int | None = None
        self._poll: select.poll | None = None
        self._slave_path: str | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.bytes_written = 0  #: bytes accepted by the pty
        self.bytes_lost = 0  #: bytes dropped: pty buffer full, backlog overflow, or the port was absent
        self.backlog_bytes = 0  #: bytes waiting for the line (read under :attr:`lock` with the counters)
        self.running = True  #: False after a stop command, until a start command
        self._commands = b""  # bytes written to the port, not yet a whole command frame
        self._linked = False  # the symlink at path is ours

    def _adopt(self) -> None:
        """Take the rates that follow from the sensor."""
        self.baud = self._baud if self._baud is not None else (self.sensor.model.baud or 230400)
        byte_rate = self.sensor.model.packets_per_second * 47
        self.garbage_bytes_per_s = float(byte_rate if self._garbage is None else self._garbage)

    # -- properties -----------------------------------------------------------------------------------------------
    @property
    def path(self) -> str:
        """The stable device path to open (a symlink to :attr:`slave_path`); valid after :meth:`start`."""
        if self._link is None:
            raise LD19StateError("the pty is not started: call start() (or use it as a context manager) first")
        return self._link

    @property
    def slave_path(self) -> str | None:
        """The current ``/dev/pts/N``, or ``None`` while the device has disappeared or is stopped."""
        return self._slave_path

    @property
    def present(self) -> bool:
        """Whether the port currently exists."""
        return self._master is not None

    @property
    def mode(self) -> Mode:
        """The current streaming mode (see the module docstring)."""
        return self._mode

    # -- control --------------------------------------------------------------------------------------------------
    def set_mode(self, mode: Mode) -> None:
        """Switch to ``"stream"``, ``"garbage"`` or ``"silent"``."""
        if mode not in _MODES:
            raise LD19ValueError(f"unknown mode {mode!r}: expected one of {', '.join(_MODES)}")
        with self.lock:
            self._mode = mode

    def set_pose(self, x: float, y: float, yaw: float) -> None:
        """Move the virtual sensor (m, m, rad; world frame), thread-safely."""
        with self.lock:
            self.sensor.set_pose(x, y, yaw)

    def open(self) -> str:
        """Open the pty and create the symlink, if not yet done (no bytes flow before :meth:`start`); its path."""
        if self._master is None:
            if self._link is None:
                self._tmpdir = tempfile.mkdtemp(prefix="ld19-sim-")
                self._link = os.path.join(self._tmpdir, "ttyLD19")
            self._open()
        return self.path

    def start(self) -> PtyLidar:
        """Open the port (:meth:`open`), build the sensor if given a function, and start streaming; ``self``."""
        if self._thread is not None:
            raise LD19StateError("this PtyLidar is already started: stop() it before starting it again")
        self.open()
        try:
            if self._build is not None:
                self.sensor, self._build = self._build(), None
                self._adopt()
            if self.sensor.config.caster == "numba":
                from ..sim.raycast import warm_up

                warm_up()  # compile (or load) the ray caster now, not in the paced thread
        except BaseException:
            self.stop()
            raise
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="ld19-sim-pty", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop streaming, close the pty and remove the symlink (and the temporary directory made for it)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        with self.lock:
            self._close()
        if self._tmpdir is not None:
            shutil.rmtree(self._tmpdir, ignore_errors=True)
            self._tmpdir = None
            self._link = None

    def disappear(self) -> None:
        """Unplug: close the pty (readers get an error or end of file) and remove the symlink."""
        with self.lock:
            self._close()

    def reappear(self) -> None:
        """Plug back in: open a new pty behind the same symlink (the ``/dev/pts/N`` may differ)."""
        with self.lock:
            if self._master is None:
                self._open()

    def __enter__(self) -> PtyLidar:
        return self.start()

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.stop()

    # -- internals ------------------------------------------------------------------------------------------------
    def _open(self) -> None:
        master, slave = os.openpty()
        tty.setraw(slave, termios.TCSANOW)
        attrs = termios.tcgetattr(slave)
        speed = _BAUD_CONSTANTS.get(self.baud, termios.B230400)
        attrs[4] = attrs[5] = speed
        termios.tcsetattr(slave, termios.TCSANOW, attrs)
        os.set_blocking(master, False)
        self._slave_path = os.ttyname(slave)
        os.close(slave)  # the settings stay; with no slave fd of ours, a hang-up on the master means "nobody reads"
        self._master = master
        self._poll = select.poll()
        self._poll.register(master, select.POLLHUP)
        link = self.path
        if os.path.islink(link):  # a stale link (ours, from a run that was killed): it points at no pty of ours
            os.unlink(link)
        elif os.path.lexists(link):
            os.close(master)
            self._master = self._slave_path = self._poll = None
            raise OutputExistsError(f"{link} exists and is not a symlink: pick another --link (it is never replaced)")
        os.symlink(self._slave_path, link)
        self._linked = True

    def _close(self) -> None:
        if self._link is not None and self._linked:  # only the link made here: never a file that was there
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self._link)
            self._linked = False
        if self._master is not None:
            with contextlib.suppress(OSError):
                os.close(self._master)
        self._master = self._slave_path = None
        self._poll = None

    def _run(self) -> None:
        line_rate = self.speed * self.baud / 10.0  # bytes per (wall) second on 8N1
        start = time.monotonic()
        with self.lock:
            device0 = self.sensor.time
        last = start
        budget = 0.0
        garbage = 0.0  # fractional garbage bytes carried between ticks
        backlog = bytearray()
        max_backlog = int(self.max_backlog_s * line_rate / self.speed)
        while not self._stop.wait(self.tick_s):
            now = time.monotonic()
            elapsed = now - last
            last = now
            with self.lock:
                data = self.sensor.advance(max(device0 + self.speed * (now - start) - self.sensor.time, 0.0))
                mode = self._mode
                master = self._master
                if mode == "garbage":
                    garbage += self.speed * elapsed * self.garbage_bytes_per_s
                    count = int(garbage)
                    garbage -= count
                    data = self._rng.integers(0, 256, count, dtype=np.uint8).tobytes()
                elif mode == "silent" or not self.running:
                    data = b""
                if master is not None:
                    self._obey(master)
                if master is None or self._nobody_reads():
                    self.bytes_lost += len(backlog) + len(data)
                    backlog.clear()
                    self.backlog_bytes = 0
                    budget = 0.0
                    continue
                backlog += data
                if len(backlog) > max_backlog:
                    self.bytes_lost += len(backlog) - max_backlog
                    del backlog[: len(backlog) - max_backlog]
                self.backlog_bytes = len(backlog)
                budget = min(budget + elapsed * line_rate, 2 * self.tick_s * line_rate + 64)
                n = min(len(backlog), int(budget))
                if n == 0:
                    continue
                try:
                    written = os.write(master, backlog[:n])
                except (BlockingIOError, OSError):
                    written = 0
                    self.bytes_lost += n  # the pty buffer is full: nobody reads, the bytes are lost
                else:
                    self.bytes_written += written
                    self.bytes_lost += n - written
                del backlog[:n]
                self.backlog_bytes = len(backlog)
                budget -= n

    def _obey(self, master: int) -> None:
        """Read what was written to the port; a sensor that takes commands obeys the whole frames in it."""
        try:
            written = os.read(master, 4096)
        except OSError:  # nothing written (BlockingIOError), or no reader (EIO)
            return
        if not self.sensor.model.takes_commands:
            return
        commands, self._commands = decode_commands(self._commands + written)
        for code, value in commands:
            if code == START:
                self.running = True
            elif code == STOP:
                self.running = False
            elif code == SET_SCAN_HZ:
                with contextlib.suppress(LD19ValueError):  # outside the model's range: ignored, as a sensor would
                    self.sensor.set_scan_hz(value / 360)

    def _nobody_reads(self) -> bool:
        """Whether no process has the slave open (the master reports a hang-up): a closed port discards bytes."""
        if self._poll is None:
            return True
        return any(ev & select.POLLHUP for _, ev in self._poll.poll(0))
