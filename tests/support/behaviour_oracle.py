"""The behaviours' slow references, kept as oracles for the fast code that replaced them (issue 25).

Each is the code as it stood before, restated plainly: ``free_travel`` the dense headings x points computation,
``clusters`` one run at a time, ``nominal_increment`` with ``np.unique`` and ``np.median``, ``point_window`` by
boolean masks over every point. The fast code must give the same values, to the bit.
Units: rad, m, as in ``behaviours``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]


def free_travel(x: F64, y: F64, headings: F64, half_width: F64 | float) -> F64:
    """How far (m) a disc of radius ``half_width`` (m) can travel along each heading (rad) before touching a
    point (``x``, ``y`` in m): every heading against every point."""
    w = np.broadcast_to(np.asarray(half_width, dtype=np.float64), x.shape)
    if x.size == 0:
        return np.full(headings.shape, np.inf)
    cs, sn = np.cos(headings)[:, None], np.sin(headings)[:, None]
    s = x[None, :] * cs + y[None, :] * sn
    lat = -x[None, :] * sn + y[None, :] * cs
    depth2 = w[None, :] ** 2 - lat**2
    half = np.sqrt(np.maximum(depth2, 0.0))
    hit = (depth2 > 0.0) & (s > 0.0)
    out: F64 = np.where(hit, s - half, np.inf).min(axis=1)
    return out


def clusters(x: F64, y: F64, r: F64, gap: float) -> list[tuple[float, float, float, float, list[int]]]:
    """The runs of consecutive points (cyclic) cut where consecutive points are more than ``gap`` m apart, each as
    (mean x, mean y, nearest range, bounding-box diagonal, members), in m."""
    n = x.size
    if n == 0:
        return []
    step = np.hypot(np.roll(x, -1) - x, np.roll(y, -1) - y)
    cuts = np.flatnonzero(step > gap)
    if cuts.size == 0:
        runs = [np.arange(n)]
    else:
        order = np.roll(np.arange(n), -(int(cuts[0]) + 1))
        ends = np.flatnonzero(step[order] > gap) + 1
        runs = np.split(order, ends[:-1])
    return [
        (
            float(x[i].mean()),
            float(y[i].mean()),
            float(r[i].min()),
            math.hypot(float(np.ptp(x[i])), float(np.ptp(y[i]))),
            i.tolist(),
        )
        for i in runs
    ]


def nominal_increment(angle: F64) -> float:
    """The seed's bin width (rad) for points at the sorted, wrapped ``angle`` (rad)."""
    distinct = np.unique(angle)
    if distinct.size < 2:
        return 2.0 * math.pi
    gaps = np.diff(np.append(distinct, distinct[0] + 2.0 * math.pi))
    regular = gaps[gaps <= 1.5 * float(np.median(gaps))]
    return 2.0 * math.pi / max(1, round(2.0 * math.pi / float(np.mean(regular))))


def point_window(angle: F64, ranges: F64, half_angle: float, scan_angle: float) -> tuple[Any, ...]:
    """The seed's window of a point scan (angles wrapped, rad; ranges m): ``(left, right, sweep, bearing, inc)``."""
    order = np.argsort(angle, kind="stable")
    angle, ranges = angle[order], ranges[order]
    inc = nominal_increment(angle)
    n = min(int(half_angle / inc), int((scan_angle / 2.0) / inc + 0.5))
    k = angle / inc
    in_left = (k >= -0.5) & (k < n - 0.5)
    in_right = (k >= -n - 0.5) & (k < -0.5)
    swept = in_left | in_right
    bearing = angle[swept] + (n * inc - scan_angle / 2.0)
    return ranges[in_left], ranges[in_right][::-1], ranges[swept], bearing, inc


def laser_window(view: F64, increment: float, half_angle: float, scan_angle: float) -> tuple[Any, ...]:
    """The seed's window of a LaserScan from its whole seed view (``view``: ranges in m, ``increment`` its bin
    width in rad): ``(left, right, sweep, bearing)``, slicing the view as the seed slices its array."""
    half = int(half_angle / increment)
    a = int((scan_angle / 2.0) / increment + 0.5)
    left = view[:half][:a]
    right = view[::-1][:half][:a]
    sweep = np.concatenate((right[::-1], left))
    bearing = -scan_angle / 2.0 + increment * np.arange(sweep.size, dtype=np.float64)
    return left, right, sweep, bearing


def valid_figures(values: F64) -> tuple[int, float]:
    """How many readings are valid (positive and finite) and the least of them (m; inf when none)."""
    ok = values[(values > 0.0) & np.isfinite(values)]
    return ok.size, float(ok.min()) if ok.size else math.inf


def cloud(angle: F64, ranges: F64, range_min: float, range_max: float) -> tuple[F64, F64, F64, F64]:
    """The improved family's cloud of a scan's wrapped angles (rad) and ranges (m): the returns (finite, > 0,
    within the limits), sorted by angle, as ``(angle, range, x, y)``."""
    ok = np.isfinite(ranges) & (ranges > 0.0) & (ranges >= range_min) & (ranges <= range_max)
    order = np.argsort(angle[ok], kind="stable")
    a, r = angle[ok][order], ranges[ok][order]
    return a, r, r * np.cos(a), r * np.sin(a)


def confined(trail: tuple[tuple[float, float], ...], quick: int, full: int, confined: float, net: float) -> bool:
    """Improved avoid's progress monitor on a trail (x, y in m): its last ``quick`` samples no more than ``2 *
    confined`` m apart and their ends within ``net`` m, or ``full`` samples no more than that apart."""
    if len(trail) < quick:
        return False
    pts = np.array(trail)

    def width(p: F64) -> float:
        return float(np.max(np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))))

    last = pts[-quick:]
    if width(last) <= 2 * confined and float(np.hypot(*(last[-1] - last[0]))) <= net:
        return True
    return len(trail) >= full and width(pts) <= 2 * confined
