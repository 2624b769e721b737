"""Soak test: the virtual LD19 through a pty at many times real speed, read by :class:`ld19.Lidar`, with unplugs,
garbage bursts and silences injected; every byte accounted for, memory flat, every fault reported by name.

    python -m ld19.apps.soak                       # an hour of device time at 50x (about 75 s of wall time)
    python -m ld19.apps.soak --minutes 5 --speed 50

Only loopback: a pseudo-terminal on this machine. The fault schedule is fixed by ``seed``; each fault lasts long
enough to be noticed and is then lifted:

- ``unplug``: the port vanishes for ``unplug_s`` (wall s) and comes back; reported as a reconnect
  (``Lidar.stats.reconnects``). Before unplugging, the line is quiet until the reader has taken every byte the pty
  accepted, and it stays quiet until the reader has reopened the port (opening a port flushes its input), so
  the byte count stays exact (a real unplug loses what the UART held);
- ``garbage``: random bytes instead of packets, more than ``Lidar.sync_bytes``; reported as ``NoPacketsError``;
- ``silence``: nothing for longer than ``Lidar.no_data_timeout``; reported as ``NoDataError``.

The accounting: bytes the pty accepted = bytes the reader read = bytes fed to the streams (one per connection),
and in each stream ``bytes_fed = 47 packets + 4 health + 23 info + skipped + pending``. Bytes the pty could not
take (its buffer full) are counted by the pty (``bytes_lost``), never silently dropped. RSS is read from
``/proc/self/statm`` after a warm-up and at the end.
"""

from __future__ import annotations

import argparse
import os
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..errors import LD19TimeoutError
from ..io.pty import PtyLidar
from ..io.serial import Lidar, LidarError
from ..sim.sensor import VirtualLD19
from ..sim.world import room
from ..stream import Stream

__all__ = ["SoakReport", "main", "run_soak"]

FAULTS = ("unplug", "garbage", "silence")
#: the name under which each fault must be reported
REPORTED_AS = MappingProxyType({"unplug": "reconnect", "garbage": "NoPacketsError", "silence": "NoDataError"})
_DEADLINE = 60.0  # s (wall) for any one wait: generous, reached only when something is broken


def rss_mb() -> float:
    """This process's resident set size, MB (Linux ``/proc/self/statm``)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


@dataclass
class SoakReport:
    """Figures of one soak run (bytes, packets, faults by name, RSS in MB, times in s)."""

    device_s: float = 0.0
    wall_s: float = 0.0
    pty_bytes_written: int = 0
    pty_bytes_lost: int = 0
    bytes_read: int = 0
    bytes_fed: int = 0
    bytes_in_frames: int = 0  # 47 packets + 4 health + 23 info
    bytes_skipped: int = 0
    bytes_pending: int = 0
    packets: int = 0
    scans: int = 0
    injected: Counter[str] = field(default_factory=Counter)
    reported: Counter[str] = field(default_factory=Counter)
    missed: list[str] = field(default_factory=list)  # faults with no report of their name
    rss_start_mb: float = 0.0
    rss_end_mb: float = 0.0

    @property
    def accounted(self) -> bool:
        """Every byte the pty accepted was read and fed, and each stream's bytes add up."""
        return (
            self.pty_bytes_written == self.bytes_read == self.bytes_fed
            and self.bytes_fed == self.bytes_in_frames + self.bytes_skipped + self.bytes_pending
        )

    def lines(self) -> list[str]:
        """The report as text, one figure per line."""
        faults = ", ".join(f"{k} {self.injected[k]}" for k in FAULTS)
        reports = ", ".join(f"{REPORTED_AS[k]} {self.reported[REPORTED_AS[k]]}" for k in FAULTS)
        return [
            f"device time {self.device_s:.0f} s in {self.wall_s:.1f} s wall ({self.device_s / self.wall_s:.0f}x)",
            f"bytes: pty accepted {self.pty_bytes_written}, read {self.bytes_read}, fed {self.bytes_fed} "
            f"(frames {self.bytes_in_frames} + skipped {self.bytes_skipped} + pending {self.bytes_pending}); "
            f"pty could not take {self.pty_bytes_lost} (counted); accounted: {self.accounted}",
            f"packets {self.packets}, complete scans {self.scans}",
            f"faults injected: {faults}; reported: {reports}; missed: {len(self.missed)}",
            f"RSS start {self.rss_start_mb:.1f} MB, end {self.rss_end_mb:.1f} MB "
            f"({self.rss_end_mb - self.rss_start_mb:+.1f} MB)",
        ]


class _Reader:
    """Reads the pty with :class:`ld19.Lidar` in a thread: counts bytes, scans and reports by name."""

    def __init__(self, path: str) -> None:
        self.lidar = Lidar(path, no_data_timeout=0.4, sync_bytes=4096, reconnect_timeout=30.0)
        self.bytes_read = 0
        self.scans = 0
        self.reported: Counter[str] = Counter()
        self.finished: list[Stream] = []  # streams replaced at reconnects
        self.stop = threading.Event()
        self._stream = self.lidar.stream
        self.thread = threading.Thread(target=self._run, name="ld19-soak-reader", daemon=True)

    def _run(self) -> None:
        while not self.stop.is_set():
            try:
                self.scans += len(self.lidar.read_scans())
            except LidarError as exc:
                self.reported[type(exc).__name__] += 1  # the Lidar raises once per silence or burst
            if self.lidar.stream is not self._stream:
                self.finished.append(self._stream)
                self._stream = self.lidar.stream
            self.bytes_read = sum(s.stats.bytes_fed for s in (*self.finished, self._stream))
        self.reported["reconnect"] = self.lidar.stats.reconnects

    def streams(self) -> list[Stream]:
        return [*self.finished, self._stream]


def _wait(pred: object, what: str) -> None:
    end = time.monotonic() + _DEADLINE
    while not pred():  # type: ignore[operator]
        if time.monotonic() > end:
            raise LD19TimeoutError(f"soak: timed out waiting for {what}")
        time.sleep(0.005)


def _drain(pty: PtyLidar, reader: _Reader, what: str) -> None:
    """Wait (the line quiet) until the pty holds nothing back and the reader has taken every byte it accepted."""

    def drained() -> bool:
        with pty.lock:
            return pty.backlog_bytes == 0 and reader.bytes_read == pty.bytes_written

    _wait(drained, what)


def _inject(fault: str, pty: PtyLidar, reader: _Reader, unplug_s: float) -> None:
    """Inject one fault and lift it once the reader has reported it (or, for an unplug, once it is back)."""
    name = REPORTED_AS[fault]
    before = reader.reported[name] if fault != "unplug" else reader.lidar.stats.reconnects
    if fault == "unplug":
        pty.set_mode("silent")
        _drain(pty, reader, "the reader to drain the line")
        pty.disappear()
        time.sleep(unplug_s)  # the port stays away this long: the fault itself, not a wait for a result
        pty.reappear()
        # Quiet until the reader has the port open again: opening a port flushes what waits in it.
        _wait(lambda: reader.lidar.stats.reconnects > before, "the reconnect")
        pty.set_mode("stream")
        return
    pty.set_mode("garbage" if fault == "garbage" else "silent")
    _wait(lambda: reader.reported[name] > before, f"a {name}")
    pty.set_mode("stream")


def run_soak(
    minutes: float = 60.0, speed: float = 100.0, *, seed: int = 0, faults: int = 30, kinds: list[str] | None = None
) -> SoakReport:
    """Run the soak for ``minutes`` of device time at ``speed`` times real time with ``faults`` faults spread
    evenly (kinds in a random order from ``seed``, or exactly ``kinds``); return the figures (module docstring)."""
    if kinds is None:
        kinds = [FAULTS[k % 3] for k in np.random.default_rng(seed).permutation(faults)]
    faults = len(kinds)
    report = SoakReport()
    sensor = VirtualLD19(room("default"), keep_truth=False, seed=seed)
    started = time.monotonic()
    total_wall = minutes * 60.0 / speed
    pty = PtyLidar(sensor, speed=speed, tick_s=0.002, seed=seed)
    pty.set_mode("silent")  # until the reader has the port open (opening a port flushes what waits in it)
    with pty:
        reader = _Reader(pty.path)
        pty.set_mode("stream")
        reader.thread.start()
        try:
            for k, fault in enumerate([*kinds, None]):
                at = started + total_wall * (k + 1) / (faults + 1)
                while time.monotonic() < at:  # streaming between faults: the run's own pace
                    time.sleep(0.01)
                if k == 0:
                    report.rss_start_mb = rss_mb()
                if fault is not None:
                    _inject(fault, pty, reader, unplug_s=0.2)
                    report.injected[fault] += 1
            end = minutes * 60.0
            _wait(lambda: sensor.time >= end or time.monotonic() > started + 2 * total_wall + 30, "the last minute")
            pty.set_mode("silent")
            _drain(pty, reader, "the reader to take the last bytes")
        finally:
            reader.stop.set()
            reader.thread.join(_DEADLINE)
            reader.lidar.close()
        report.device_s = float(sensor.time)
        report.pty_bytes_written, report.pty_bytes_lost = pty.bytes_written, pty.bytes_lost
    _fill(report, reader, kinds)
    report.wall_s = time.monotonic() - started
    report.rss_end_mb = rss_mb()
    return report


def _fill(report: SoakReport, reader: _Reader, kinds: list[str]) -> None:
    for s in reader.streams():
        st = s.stats
        report.bytes_fed += st.bytes_fed
        report.bytes_in_frames += 47 * st.packets + 4 * st.health_frames + 23 * st.info_frames
        report.bytes_skipped += st.bytes_skipped
        report.bytes_pending += st.buffered
        report.packets += st.packets
    report.bytes_read = reader.bytes_read
    report.scans = reader.scans
    report.reported = reader.reported
    for fault in FAULTS:
        missing = report.injected[fault] - reader.reported[REPORTED_AS[fault]]
        report.missed += [fault] * max(missing, 0)


def main(argv: list[str] | None = None) -> int:
    """``python -m ld19.apps.soak``: run the soak and print its figures; exit 1 unless every byte was accounted
    for, every fault reported and RSS grew by less than ``--rss-limit`` MB."""
    p = argparse.ArgumentParser(prog="python -m ld19.apps.soak", description=__doc__.split("\n")[0])
    p.add_argument("--minutes", type=float, default=60.0, help="device time, minutes (default: 60)")
    p.add_argument("--speed", type=float, default=50.0, help="times real time (default: 50)")
    p.add_argument("--faults", type=int, default=30, help="faults to inject (default: 30)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--rss-limit", type=float, default=20.0, help="MB of RSS growth allowed (default: 20)")
    args = p.parse_args(argv)
    report = run_soak(args.minutes, args.speed, seed=args.seed, faults=args.faults)
    for line in report.lines():
        print(line)
    grew = report.rss_end_mb - report.rss_start_mb
    ok = report.accounted and not report.missed and grew < args.rss_limit
    print("soak: PASS" if ok else "soak: FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
