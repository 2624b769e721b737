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


Motion = tuple[float, float]  # (linear_x m/s, angular_z rad/s): a command
TrackTuple = tuple[float, float, float, float, float, float]  # x, y (m), vx, vy (m/s), nearest (m), seen (s)


def ego(x: float, y: float, command: Motion, dt: float) -> tuple[float, float]:
    """The point (``x``, ``y``) m in the frame the robot reaches after ``dt`` s at ``command`` (an arc)."""
    turn, ahead = command[1] * dt, command[0] * dt
    px, py = x - ahead * math.cos(turn / 2), y - ahead * math.sin(turn / 2)
    c, s = math.cos(turn), math.sin(turn)
    return c * px + s * py, -s * px + c * py


def track_step(
    c: Any, found: Any, last: TrackTuple | None, command: Motion, dt: float, now: float, params: Any
) -> tuple[TrackTuple | None, list[int]]:
    """The improved tracker's step as it stood with a ``Track`` object per measurement (before issue 25): the track
    ``last`` (of the previous call) predicted over ``dt`` s, then acquired, updated or coasted on the cloud ``c``
    and its runs ``found``; returns the new track and the target's positions in the cloud (empty if unseen)."""
    alpha, beta, top = 0.8, 0.2, 2.0
    age = params.latency

    def measure(t: TrackTuple | None, i: int) -> TrackTuple:
        k = found.cluster(c, i)
        kx, ky = ego(k.x, k.y, command, age)
        if t is None:
            return (kx, ky, 0.0, 0.0, k.nearest, now)
        kx, ky = kx + t[2] * age, ky + t[3] * age
        ix, iy = kx - t[0], ky - t[1]
        vx, vy = (t[2] + beta * ix / dt, t[3] + beta * iy / dt) if dt > 0 else (t[2], t[3])
        speed = math.hypot(vx, vy)
        if speed > top:
            vx, vy = vx * top / speed, vy * top / speed
        return (t[0] + alpha * ix, t[1] + alpha * iy, vx, vy, k.nearest, now)

    small = [i for i, w in enumerate(found.width) if w <= params.target_max_width]
    if last is None:
        near = [i for i in small if found.nearest[i] <= params.threshold]
        if not near:
            return None, []
        best = min(near, key=lambda i: found.nearest[i])
        return measure(None, best), found.members(c.x.size, best).tolist()
    x, y = ego(last[0] + last[2] * dt, last[1] + last[3] * dt, command, dt)
    co, si = math.cos(command[1] * dt), math.sin(command[1] * dt)
    offset = math.hypot(last[0], last[1]) - last[4]
    t = (x, y, co * last[2] + si * last[3], -si * last[2] + co * last[3], math.hypot(x, y) - offset, last[5])
    gated = []
    for j, i in enumerate(small):
        m = measure(None, i)
        gap = math.hypot(m[0] - t[0], m[1] - t[1])
        if gap <= params.track_gate:
            gated.append((gap, j, i))
    if gated:
        i = min(gated)[2]
        return measure(t, i), found.members(c.x.size, i).tolist()
    return (None if now - t[5] > params.track_timeout else t), []
