"""An independent reference for scan assembly: naive, one point at a time, plain Python floats, no numpy.

It restates the rules of ``ld19._py.assemble`` from their description (README, ``_c/assemble.c``) in a different
shape: every point of the stream gets an absolute index, the indices where scans begin are collected first, and
scans are cut from the flat point list afterwards. It shares no code with ``ld19`` beyond the packet tuples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Packet = tuple[int, int, int, int, tuple[int, ...], tuple[int, ...]]  # speed, start, end, ts, distances, intensities


@dataclass
class OracleScan:
    native: list[float]
    time: list[float]
    angle: list[float]
    distance: list[int]
    complete: bool
    lost: int


def possible(p: Packet, max_speed: int, sps: int) -> bool:
    speed, start, end, ts = p[:4]
    span = (end - start) % 36000
    return (
        start < 36000 and end < 36000 and ts < 30000 and speed <= max_speed and span * sps <= 3300 * speed + 200 * sps
    )


def point_angle(start: int, end: int, i: int) -> tuple[float, float]:
    """(offset from the start in 0.01 deg, native degrees) of point i."""
    diff = float(end) - float(start)
    if diff < 0.0:
        diff += 36000.0
    off = diff * i / 11.0
    a = float(start) + off
    if a >= 36000.0:
        a -= 36000.0
    return off, a / 100.0


def robot_angle(native_deg: float, shift: float, mirrored: bool) -> float:
    th = shift + (1.0 if mirrored else -1.0) * (native_deg * (math.pi / 180.0))
    if th < 0.0:
        th += 2.0 * math.pi
    if th >= 2.0 * math.pi:
        th -= 2.0 * math.pi
    return th - math.pi


def oracle_scans(
    packets: list[Packet],
    *,
    max_speed: int = 9360,
    sps: int = 4500,
    limit: int = 1800,
    max_gap_ms: float = 50.0,
    max_gap_units: float = 9000.0,
    shift: float = math.pi,
    mirrored: bool = False,
    flush: bool = True,
) -> tuple[list[OracleScan], int]:
    """All scans (complete or not) of ``packets`` pushed in one go, and the number of packets rejected."""
    kept = [p for p in packets if possible(p, max_speed, sps)]
    rejected = len(packets) - len(kept)
    starts: dict[int, bool] = {}  # point index -> the scan starting there begins at a wrap
    lost_at: list[tuple[int, int]] = []  # (point index whose scan is charged, packets lost)
    times: list[float] = []
    natives: list[float] = []
    t = 0
    for k, (speed, start, end, ts, _, _) in enumerate(kept):
        if k == 0:
            starts[0] = False
            t = ts
        else:
            p_speed, p_start, p_end, p_ts = kept[k - 1][:4]
            step_ms = (ts - p_ts) % 30000
            back = step_ms > 15000
            t += 0 if back else step_ms
            gap = (start - p_end) % 36000
            reset = back or (0 if back else step_ms) > max_gap_ms or gap > max_gap_units
            if reset:
                starts[12 * k] = False
            elif start < p_end:
                starts[12 * k] = True
            p_diff = (p_end - p_start) % 36000
            step = p_diff / 11.0 if p_diff else p_speed * 100.0 / sps
            if not reset and step > 0:
                n_lost = math.floor((gap / step - 1.0) / 12.0 + 0.5)
                if n_lost > 0:
                    before = not reset and start < p_end and p_end + gap / 2.0 < 36000
                    lost_at.append((12 * k - 1 if before else 12 * k, n_lost))
        if end < start:  # the first point whose angle reaches 36000 starts a scan
            i = next(i for i in range(1, 12) if start * 11 + ((end - start) % 36000) * i >= 36000 * 11)
            starts[12 * k + i] = True
        for i in range(12):
            off, native = point_angle(start, end, i)
            natives.append(native)
            rate = 1.0 / (speed * 100.0) if speed > 0 else 0.0
            times.append(t / 1000.0 + off * rate + i * (0.0 if speed > 0 else 1.0 / sps))
    total = 12 * len(kept)
    edges = sorted(starts)
    cuts: list[tuple[int, bool]] = []  # (first point, began at a wrap), the runaway guard's cuts included
    for j, a in enumerate(edges):
        b = edges[j + 1] if j + 1 < len(edges) else total
        cuts.append((a, starts[a]))
        for c in range(a + limit, b, limit):
            cuts.append((c, False))
    scans = []
    for j, (a, wrap_start) in enumerate(cuts):
        last = j + 1 == len(cuts)
        if last and not flush:
            break
        b = total if last else cuts[j + 1][0]
        ends_at_wrap = not last and cuts[j + 1][1]
        dists = [d for p in kept for d in p[4]][a:b]
        scans.append(
            OracleScan(
                natives[a:b],
                times[a:b],
                [robot_angle(x, shift, mirrored) for x in natives[a:b]],
                dists,
                wrap_start and ends_at_wrap,
                sum(n for at, n in lost_at if a <= at < b),
            )
        )
    return scans, rejected
