"""The virtual LD19 as a live scan source for the servers (``ld19 serve --virtual``, ``ld19 view --virtual``).

The adapters (:mod:`ld19.io.foxglove`, :mod:`ld19.io.view`) publish whatever scans they are given; building the
simulator is the application's part, done here. Like the sources of :mod:`ld19.io.sources` it yields
``(wall_time_s, scan)`` pairs in real time.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..io.sources import Watch
    from ..scan import Scan
    from ..scan_config import ScanConfig
    from ..sim import VirtualLD19
    from ..stream import Stream

__all__ = ["virtual_scans"]


def virtual_scans(
    room: str = "default",
    *,
    model: str = "LD19",
    scan_hz: float | None = None,
    seed: int = 0,
    until: float | None = None,
    step: float = 0.02,
    watch: Watch | None = None,
    config: ScanConfig | None = None,
) -> Iterator[tuple[float, Scan]]:
    """Complete scans of the virtual ``model`` standing in built-in ``room``, turning at ``scan_hz`` (Hz; default
    the model's own), its noise drawn from random seed ``seed``, produced in real time (a read every ``step`` s)
    until the ``time.monotonic`` deadline ``until`` (``None``: forever). The simulator is built (its compiled ray
    caster loaded) by this call, the scans come as the iterator is read. Stamped on the wall clock (s since the
    epoch) through the assembler's clock estimate; ``watch`` and ``config`` (a :class:`ld19.ScanConfig`) as for
    :func:`ld19.io.sources.log_scans`. Points are in the robot frame (REP-103)."""
    from ..sim import SensorConfig, VirtualLD19
    from ..sim import room as make_room
    from ..stream import Stream

    sensor = VirtualLD19(
        make_room(room), config=SensorConfig(model=model, scan_hz=scan_hz, seed=seed, keep_truth=False)
    )
    stream = Stream(sensor.model, config)
    if watch is not None:
        watch(stream)
    if sensor.config.caster == "numba":
        from ..sim.raycast import warm_up
        from .cli.safety import stops_held

        # now, not in the first read (which would bring the whole load's scans at once, stale), and with the stop
        # signals held: before the caller starts a server's threads, and a Ctrl-C meanwhile stops it just after
        with stops_held():
            warm_up()
    return _in_real_time(sensor, stream, until, step)


def _in_real_time(
    sensor: VirtualLD19, stream: Stream, until: float | None, step: float
) -> Iterator[tuple[float, Scan]]:
    """The scans of ``sensor`` through ``stream``, a read every ``step`` s until the ``time.monotonic`` deadline."""
    last = time.monotonic()
    while until is None or time.monotonic() < until:
        time.sleep(step)
        now = time.monotonic()
        data = sensor.advance(now - last)
        last = now
        for scan in stream.feed(data, host_time=time.time()):
            yield scan.stamp, scan
