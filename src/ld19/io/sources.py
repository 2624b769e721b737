"""Live sources of complete scans for the servers (``ld19 serve``, ``ld19 view``): a log replayed, a serial port.

(The virtual LD19's source is built by the application: :func:`ld19.apps.virtual.virtual_scans`.)

Each source is a generator of ``(wall_time_s, scan)`` pairs produced in real time until the ``time.monotonic``
deadline ``until`` (``None``: forever). ``watch``, when given, is called once with the :class:`ld19.Stream` the
source decodes with, before the first scan, so that a caller can read its ``stats`` (CRC failures, rejected and
lost packets) while scans flow; the serial source calls it again with the new stream it starts after a reconnect.
Nothing here needs an optional extra.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..scan import Scan
    from ..scan_config import ScanConfig
    from ..stream import Stream

__all__ = ["Watch", "log_scans", "serial_scans"]

#: ``watch(stream)``: told the stream a source decodes with (see the module docstring).
Watch = Callable[["Stream"], None]


def _expired(until: float | None) -> bool:
    return until is not None and time.monotonic() >= until


def log_scans(
    path: str | Path,
    *,
    model: str | None = None,
    speed: float = 1.0,
    until: float | None = None,
    watch: Watch | None = None,
    config: ScanConfig | None = None,
) -> Iterator[tuple[float, Scan]]:
    """Complete scans of a log (ld19 log or raw capture) replayed at ``speed`` times real time: each is yielded
    when its last point would have arrived, stamped on today's wall clock (the log's own times only space them).
    ``model`` (default: the one an ld19 log names, else LD19) decodes it; ``config`` shapes the scans."""
    from ..stream import Stream
    from ..validation import real
    from .logs import log_model, read_log

    real("speed", speed, 0, 1e6, "times real time", lo_open=True)
    stream = Stream(log_model(path, model), config)
    if watch is not None:
        watch(stream)
    wall0: float | None = None
    first = 0.0
    for chunk in read_log(path):
        for scan in stream.feed(chunk.data, host_time=chunk.host_time):
            if wall0 is None:
                wall0, first = time.time(), scan.stamp
            stamp = wall0 + (scan.stamp - first) / speed
            while (wait := stamp + scan.duration / speed - time.time()) > 0:
                if _expired(until):
                    return
                time.sleep(min(wait, 0.05))
            if _expired(until):
                return
            yield stamp, scan


def serial_scans(
    port: str,
    *,
    model: str = "LD19",
    baudrate: int | None = None,
    until: float | None = None,
    watch: Watch | None = None,
    config: ScanConfig | None = None,
) -> Iterator[tuple[float, Scan]]:
    """Complete scans of a real sensor on a serial port, stamped with the wall clock at each read; ``config`` (a
    :class:`ld19.ScanConfig`) shapes them."""
    from .serial import Lidar

    with Lidar(port, model, baudrate=baudrate, clock=time.time, config=config) as lidar:
        watched = None
        while not _expired(until):
            scans = lidar.read_scans()
            if watch is not None and lidar.stream is not watched:  # a reconnect starts a new stream
                watched = lidar.stream
                watch(watched)
            for scan in scans:
                yield scan.stamp, scan
