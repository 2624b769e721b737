"""Cutting the packet stream into revolutions: per-packet events and the point positions where scans begin.

Rules (all in the native frame, angles in 0.01 degree, on the packet sequence alone, so chunking cannot matter):

- **wrap**: a revolution ends where the angle passes 0: inside a packet (``end < start``: the first point whose
  ``start + diff * i / 11`` reaches 36000 begins the next scan) or between packets (``start < previous end``).
- **lost packets**: the gap ``g`` from the previous packet's last point to this packet's first point is compared
  with the point step ``s`` (the previous packet's own ``diff / 11``; ``speed / samples_per_second`` if it spanned
  nothing): ``round((g / s - 1) / 12)`` packets are missing. A gap straddling 0 is charged to the scan holding its
  midpoint.
- **reset**: the first packet, a device-time gap over ``max_gap_time``, the clock going backwards, or an angle jump
  over ``max_gap_angle`` (a step backwards is a jump of almost a full turn) ends the current scan and starts a
  fresh one; scans on either side of a reset are incomplete and gaps across it are not counted as lost packets.
- **runaway guard**: a scan never exceeds ``limit`` points (two turns at the slowest rated speed); a stalled motor
  yields a stream of incomplete scans instead of unbounded memory.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, NamedTuple

import numpy as np
import numpy.typing as npt

from .protocol import POINTS_PER_PACKET
from .timing import timestamp_steps

__all__ = ["ANGLE_UNITS", "Events", "LastPacket", "boundaries", "lost_targets", "packet_events"]

ANGLE_UNITS: Final = 36000  # 0.01 degree per turn
_N: Final = POINTS_PER_PACKET

IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


class LastPacket(NamedTuple):
    """The header of the packet before a run, with its unwrapped device time ``t_ms`` (ms)."""

    start: int
    end: int
    ts: int
    speed: int
    t_ms: int


@dataclass(frozen=True, slots=True)
class Events:
    """Per-packet results of :func:`packet_events` (arrays of one entry per packet)."""

    t_ms: IntArray  # unwrapped device time of the first point, ms
    reset: BoolArray  # a fresh scan starts at point 0 of this packet
    cross: BoolArray  # a new revolution starts at point 0 of this packet (angle passed 0 between packets)
    wrap_at: IntArray  # 1..11: a new revolution starts at this point of the packet; 0: none inside
    lost: IntArray  # packets missing right before this one
    lost_before: BoolArray  # those belong to the scan before this packet's boundary (gap midpoint before 0)

    def last(self, packets: np.ndarray) -> LastPacket:
        """The :class:`LastPacket` describing the final packet of ``packets`` (the run these events describe)."""
        p = packets[-1]
        return LastPacket(
            int(p["start_angle"]), int(p["end_angle"]), int(p["timestamp"]), int(p["speed"]), int(self.t_ms[-1])
        )

    def at(self, packets: np.ndarray, k: int) -> LastPacket:
        """The :class:`LastPacket` describing packet ``k`` of ``packets``."""
        p = packets[k]
        return LastPacket(
            int(p["start_angle"]), int(p["end_angle"]), int(p["timestamp"]), int(p["speed"]), int(self.t_ms[k])
        )


def packet_events(
    packets: np.ndarray, prev: LastPacket | None, samples_per_second: int, max_gap_ms: float, max_gap_units: float
) -> Events:
    """Classify each packet of a ``PACKET_DTYPE`` run given the packet before it (``None``: stream start)."""
    start = packets["start_angle"].astype(np.int64)
    end = packets["end_angle"].astype(np.int64)
    ts = packets["timestamp"].astype(np.int64)
    speed = packets["speed"].astype(np.int64)
    n = len(start)
    first = prev is None
    if prev is None:
        prev = LastPacket(int(start[0]), int(start[0]), int(ts[0]), int(speed[0]), int(ts[0]))
    p_end = np.empty(n, np.int64)
    p_end[0] = prev.end
    p_end[1:] = end[:-1]
    p_diff = np.empty(n, np.int64)
    p_diff[0] = (prev.end - prev.start) % ANGLE_UNITS
    p_speed = np.empty(n, np.int64)
    p_speed[0] = prev.speed
    p_speed[1:] = speed[:-1]
    diff = (end - start) % ANGLE_UNITS
    p_diff[1:] = diff[:-1]

    steps, backwards = timestamp_steps(ts, prev.ts)
    if first:
        steps[0] = 0
    t_ms = prev.t_ms + np.cumsum(steps)
    gap = (start - p_end) % ANGLE_UNITS
    reset = backwards | (steps > max_gap_ms) | (gap > max_gap_units)
    if first:
        reset[0] = True
    cross = (start < p_end) & ~reset
    wrap = end < start
    wrap_at = np.zeros(n, np.int64)
    if wrap.any():
        k = np.flatnonzero(wrap)
        need = (ANGLE_UNITS - start[k]) * (_N - 1)  # first i with diff * i >= need
        wrap_at[k] = -(-need // diff[k])

    step = np.where(p_diff > 0, p_diff / (_N - 1), p_speed * 100.0 / samples_per_second)
    with np.errstate(divide="ignore", invalid="ignore"):
        missing = np.where(step > 0, gap / step - 1.0, 0.0)
    lost = np.floor(missing / _N + 0.5).astype(np.int64)
    lost[(lost < 0) | reset] = 0
    lost_before = cross & (p_end + gap / 2.0 < ANGLE_UNITS)
    return Events(t_ms, reset, cross, wrap_at, lost, lost_before)


def boundaries(ev: Events, skip: int, limit: int, final: bool) -> tuple[IntArray, BoolArray]:
    """Point positions (in the run's flattened points) after ``skip`` where scans begin, and whether each is a wrap.

    A position that is not a wrap is a reset. ``limit`` caps the points per scan (splitting runaway scans with
    resets); ``final`` adds a reset at the end of the run (flush).
    """
    n_points = len(ev.t_ms) * _N
    rs = np.flatnonzero(ev.reset)
    cr = np.flatnonzero(ev.cross)
    wi = np.flatnonzero(ev.wrap_at)
    pos = np.concatenate((rs * _N, cr * _N, wi * _N + ev.wrap_at[wi]))
    kind = np.concatenate((np.zeros(len(rs), bool), np.ones(len(cr) + len(wi), bool)))
    order = np.argsort(pos, kind="stable")
    pos, kind = pos[order], kind[order]
    keep = pos > skip
    pos, kind = pos[keep], kind[keep]
    edges = np.concatenate(([skip], pos, [n_points]))
    if np.any(np.diff(edges) > limit):
        new_pos: list[int] = []
        new_kind: list[bool] = []
        for j in range(len(edges) - 1):
            cut = int(edges[j]) + limit
            while cut < edges[j + 1]:
                new_pos.append(cut)
                new_kind.append(False)
                cut += limit
            if j < len(pos):
                new_pos.append(int(pos[j]))
                new_kind.append(bool(kind[j]))
        pos, kind = np.array(new_pos, np.int64), np.array(new_kind, bool)
    if final and n_points > skip:
        pos = np.append(pos, n_points)
        kind = np.append(kind, False)
    return pos, kind


def lost_targets(ev: Events, skip: int) -> tuple[IntArray, IntArray]:
    """Point positions (>= ``skip``) that lost packets are charged to, with the number of packets lost there."""
    k = np.flatnonzero(ev.lost)
    target = k * _N - ev.lost_before[k]
    keep = target >= skip
    return target[keep], ev.lost[k][keep]
