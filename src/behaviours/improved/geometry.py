"""Geometry shared by the improved behaviours: returns as points, swept corridors, clusters, command shaping.

Frame: the robot frame at the time of the scan, REP-103 (x forward, y left, angles CCW in rad, 0 = ahead); metres.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Iterable
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .. import kernels
from ..inputs import Sorted, sorted_points, usable_ranges
from ..twist import Twist
from .params import Params

__all__ = [
    "Bearings",
    "Cloud",
    "Cluster",
    "Motion",
    "Runs",
    "cloud",
    "clusters",
    "ego",
    "ego_all",
    "free_travel",
    "free_travel_ahead",
    "free_travel_ahead_of",
    "free_travel_along",
    "free_travel_around",
    "motion",
    "ramp",
    "runs",
    "shape",
    "step_time",
    "wrap_angle",
]

F64 = npt.NDArray[np.float64]


def wrap_angle(a: float) -> float:
    """``a`` (rad) wrapped to ``[-pi, pi)``."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Bearings(NamedTuple):
    """The cosines and sines of a LaserScan's bearings (rad), in increasing angle, for its ``key``
    (:attr:`behaviours.inputs.Sorted.key`: ``angle_min``, ``angle_increment`` in rad and the number of bins),
    which alone fixes them: kept in a behaviour's state, so that the next scan of the same geometry takes them
    instead of computing them again (read-only arrays; a scan of another geometry computes its own)."""

    key: tuple[float, float, int]
    cos: F64
    sin: F64


class Cloud(NamedTuple):
    """The scan's returns, in increasing angle: ``angle`` (rad), ``range`` (m), ``x``, ``y`` (m); ``scan_time`` is
    the scan's duration (s; its ``scan_time`` attribute, else 0), which bounds how skewed the points are.
    ``rows`` is ``range``, ``x`` and ``y`` as the rows of one ``(3, n)`` array (their storage: :func:`cloud` makes
    the three as its rows, so one reduction covers them), or None. ``bearings``: a LaserScan's
    :class:`Bearings` (for the next call), None for a point scan."""

    angle: F64
    range: F64
    x: F64
    y: F64
    scan_time: float
    rows: F64 | None = None
    bearings: Bearings | None = None


def cloud(scan: Any, bearings: Bearings | None = None) -> Cloud:
    """The usable returns of ``scan`` (either shape; finite, > 0, within its ``range_min``/``range_max``), as points
    in metres in the robot frame (REP-103: x forward, y left) with their bearings in radians and ranges in metres.

    ``bearings``: those of the last LaserScan (:attr:`Cloud.bearings`), taken if this scan's key is theirs (the
    same cosines and sines: the same angles), else computed; ``x`` and ``y`` are the same bits either way."""
    p = sorted_points(scan)  # sorted first, then the returns kept: the same order (the sort is stable)
    native = kernels.KERNELS
    t = float(getattr(scan, "scan_time", 0.0) or 0.0)
    t = t if math.isfinite(t) and t > 0 else 0.0
    if p.key is None:
        a, rows = _returns(p) if native is None else native.returns(p.angle, p.order, p.range, p.range_min, p.range_max)
        if native is not None and kernels.POLAR:  # libm's cos and sin, numpy's here (see behaviours.kernels)
            native.polar(a, rows)
        else:
            np.multiply(rows[0], np.cos(a), out=rows[1])
            np.multiply(rows[0], np.sin(a), out=rows[2])
        return Cloud(a, rows[0], rows[1], rows[2], t, rows)
    trig = bearings if bearings is not None and bearings.key == p.key else _bearings(p.key, p.angle)
    if native is None:
        a, rows = _returns(p, trig)
    else:
        a, rows = native.returns(p.angle, p.order, p.range, p.range_min, p.range_max, trig.cos, trig.sin)
    return Cloud(a, rows[0], rows[1], rows[2], t, rows, trig)


def _bearings(key: tuple[float, float, int], angle: F64) -> Bearings:
    """The :class:`Bearings` of ``angle`` (rad, a LaserScan's sorted angles, of ``key``), read-only."""
    cos, sin = np.cos(angle), np.sin(angle)
    cos.flags.writeable = False
    sin.flags.writeable = False
    return Bearings(key, cos, sin)


def _returns(p: Sorted, trig: Bearings | None = None) -> tuple[F64, F64]:
    """The usable returns of the sorted points ``p``: their angles (rad, increasing) and a ``(3, n)`` array whose
    first row holds their ranges (m) in that order, the other two left for ``x`` and ``y``, or, given ``trig``
    (the cosines and sines of ``p``'s angles), holding ``range * cos`` and ``range * sin`` (m). The numpy twin of
    ``behaviours._kernels.returns``."""
    r = p.range if p.order is None else p.range[p.order]
    ok = usable_ranges(r, p.range_min, p.range_max)
    a = p.angle[ok]
    rows = np.empty((3, a.size))
    np.compress(ok, r, out=rows[0])
    if trig is not None:
        np.multiply(rows[0], trig.cos[ok], out=rows[1])
        np.multiply(rows[0], trig.sin[ok], out=rows[2])
    return a, rows


def free_travel(c: Cloud, headings: F64, half_width: F64 | float, mask: npt.NDArray[np.bool_] | None = None) -> F64:
    """How far (m) a disc of radius ``half_width`` (m, one per point or one for all) centred on the origin can
    travel straight along each heading (rad) before touching a point: ``s - sqrt(w^2 - l^2)`` minimised over the
    points at lateral offset ``|l| < w`` and ``s > 0`` (``s`` being the point's distance along the heading: a point
    at ``s <= 0`` only gets further away); ``inf`` when nothing is in the way, <= 0 when a point within ``w`` would
    get nearer. ``mask`` keeps only some points."""
    x, y = (c.x, c.y) if mask is None else (c.x[mask], c.y[mask])
    w = np.broadcast_to(np.asarray(half_width, dtype=np.float64), c.x.shape)
    w = w if mask is None else w[mask]
    if x.size == 0:
        return np.full(headings.shape, np.inf)
    cs, sn = np.cos(headings)[:, None], np.sin(headings)[:, None]
    s = x[None, :] * cs + y[None, :] * sn
    lat = -x[None, :] * sn + y[None, :] * cs
    depth2 = w[None, :] ** 2 - lat**2
    half = np.sqrt(np.maximum(depth2, 0.0))
    hit = (depth2 > 0.0) & (s > 0.0)  # a point at s <= 0 only gets further away
    out: F64 = np.where(hit, s - half, np.inf).min(axis=1)
    return out


def free_travel_around(c: Cloud, headings: F64, *half_widths: float, table: tuple[F64, F64] | None = None) -> list[F64]:
    """:func:`free_travel` for ``headings`` (rad) that divide the whole circle evenly from -pi (``-pi + k * 2 pi /
    len(headings)``, as :data:`behaviours.improved.avoid.HEADINGS`), for each of ``half_widths`` (m, one for every
    point): the same values, one array per width, in time linear in the number of points.

    A point at range ``r`` can only stop a heading within ``asin(w / r)`` of its bearing (within pi/2 of it once
    ``r <= w``): further to one side and it passes beside the disc, behind and it only gets further away. So each
    point is paired with the headings within that angle of its bearing for the widest ``w`` (plus
    :data:`_MARGIN`), every pair is computed as :func:`free_travel` computes it (``x cos h + y sin h`` along,
    ``-x sin h + y cos h`` across), and the minimum per heading is taken over the pairs:
    the same minimum over the same values. ``table``: ``np.cos(headings)`` and ``np.sin(headings)``, if the caller
    keeps them (constant headings).
    """
    m, n = headings.size, c.x.size
    if n == 0 or m == 0:
        return [np.full(headings.shape, np.inf) for _ in half_widths]
    cs, sn = (np.cos(headings), np.sin(headings)) if table is None else table
    native = kernels.KERNELS
    done = None if native is None else native.around(c.x, c.y, c.angle, c.range, cs, sn, half_widths, _MARGIN)
    if done is not None:
        return list(done)
    spacing = 2.0 * math.pi / m
    where = (c.angle + math.pi) / spacing  # the point's bearing, in headings from the first
    reach = np.arcsin(np.minimum(max(half_widths) / c.range, 1.0)) / spacing + _MARGIN
    lo = np.ceil(where - reach).astype(np.intp)
    count = np.minimum(np.floor(where + reach).astype(np.intp) - lo + 1, m)
    # Pair k of a point is heading lo + k, stored at lo + k + m in three turns of headings (-m/4 <= lo < 5m/4).
    table = np.concatenate((cs, cs, cs)), np.concatenate((sn, sn, sn))
    best = np.full((len(half_widths), 3 * m), np.inf)
    for a in range(0, n, _CHUNK):  # a chunk's pairs stay in the cache between the operations on them
        part = slice(a, a + _CHUNK)
        _pairs(c.x[part], c.y[part], lo[part] + m, count[part], table, half_widths, best)
    return list(best.reshape(len(half_widths), 3, m).min(axis=1))


_CHUNK = 2048
"""Points whose pairs :func:`free_travel_around` computes at a time (about 10,000 pairs, a few hundred kB)."""


def _pairs(
    x: F64,
    y: F64,
    first: npt.NDArray[np.intp],
    count: npt.NDArray[np.intp],
    table: tuple[F64, F64],
    half_widths: tuple[float, ...],
    best: F64,
) -> None:
    """Lower ``best`` (m; a row per width, over the headings of ``table``: their cosines, sines) to the free travel
    of each pair of a point ``x``, ``y`` (m) and one of its headings ``first .. first + count - 1``."""
    starts = count.cumsum()
    h = np.arange(int(starts[-1])) + (first - (starts - count)).repeat(count)
    x, y = x.repeat(count), y.repeat(count)
    cs, sn = table[0][h], table[1][h]
    s = x * cs + y * sn
    lat2 = (y * cs - x * sn) ** 2  # -x sin h + y cos h, the same sum
    along = np.where(s > 0.0, s, np.inf)  # a point behind only gets further away: it never stops the disc
    for row, w in zip(best, half_widths, strict=True):
        depth2 = w * w - lat2
        # s - sqrt(depth2) where the disc touches the point, else s - (-inf) = inf: nearly every pair touches, so
        # inf for the others beats compressing them out
        half = np.sqrt(depth2, out=np.full(depth2.shape, -np.inf), where=depth2 > 0.0)
        np.minimum.at(row, h, np.subtract(along, half, out=half))


def free_travel_ahead(c: Cloud, half_width: F64 | float, mask: npt.NDArray[np.bool_] | None = None) -> float:
    """:func:`free_travel` straight ahead (heading 0), with one ``half_width`` (m) for all points or one per point,
    of the points ``mask`` keeps (all by default): the same value (m; along is ``x``, across is ``y`` exactly at
    heading 0, where ``x cos h + y sin h`` is ``x`` and ``-x sin h + y cos h`` is ``y`` but for the sign of a
    zero), without the headings' axis. One width for all the points: :func:`free_travel_ahead_of`'s first value,
    the same computation."""
    native = kernels.KERNELS
    if native is not None and mask is None and isinstance(half_width, float):
        both: tuple[float, float] | None = native.ahead_of(c.x, c.y, half_width, _NO_POINT)
        if both is not None:
            return both[0]
    x, y = (c.x, c.y) if mask is None else (c.x[mask], c.y[mask])
    w = np.asarray(half_width, dtype=np.float64)
    if mask is not None and w.ndim:
        w = w[mask]
    return _least(x, w * w - y * y)


_NO_POINT = np.empty(0, dtype=np.intp)
_NO_POINT.flags.writeable = False  # a constant: no position left out


def free_travel_ahead_of(c: Cloud, half_width: float, without: npt.NDArray[np.intp]) -> tuple[float, float]:
    """:func:`free_travel_ahead` of a disc of ``half_width`` (m) among all the points and among all but those at
    positions ``without``: both values (m), from one computation of every point's."""
    native = kernels.KERNELS
    both: tuple[float, float] | None = None if native is None else native.ahead_of(c.x, c.y, half_width, without)
    if both is not None:
        return both
    depth2 = half_width * half_width - c.y * c.y
    hit = depth2 > 0.0
    hit &= c.x > 0.0
    travel = np.where(hit, c.x - np.sqrt(np.maximum(depth2, 0.0)), np.inf)
    every = float(travel.min()) if travel.size else math.inf
    travel[without] = np.inf
    return every, float(travel.min()) if travel.size else math.inf


def _least(s: F64, depth2: F64) -> float:
    """The least ``s - sqrt(depth2)`` (m) where ``depth2 > 0`` and ``s > 0`` (the free travel's hits), inf if none."""
    hit = depth2 > 0.0
    hit &= s > 0.0
    if not hit.any():
        return math.inf
    return float((s[hit] - np.sqrt(depth2[hit])).min())


def free_travel_along(
    c: Cloud, cos_h: float, sin_h: float, half_width: F64 | float, mask: npt.NDArray[np.bool_] | None = None
) -> float:
    """:func:`free_travel` along the one heading whose cosine and sine are ``cos_h``, ``sin_h`` (as ``np.cos`` and
    ``np.sin`` give them), for a disc of ``half_width`` (m, one or one per point) among the points ``mask`` keeps:
    the same value (m), computed over the points alone."""
    x, y = (c.x, c.y) if mask is None else (c.x[mask], c.y[mask])
    w = np.asarray(half_width, dtype=np.float64)
    if mask is not None and w.ndim:
        w = w[mask]
    return _least(x * cos_h + y * sin_h, w * w - (-x * sin_h + y * cos_h) ** 2)


_MARGIN = 1e-3
"""headings (a fraction of the spacing) added to each side of a point's reach: far beyond the rounding of bearings
computed from ``x``, ``y`` (about 1e-8 rad at worst, for a point at range ``half_width``)."""


class Cluster(NamedTuple):
    """A run of consecutive returns: ``x``, ``y`` (m) their mean, ``nearest`` (m) their smallest range, ``width``
    (m) the diagonal of their bounding box, ``members`` their positions in the :class:`Cloud`."""

    x: float
    y: float
    nearest: float
    width: float
    members: npt.NDArray[np.intp]


def clusters(c: Cloud, gap: float) -> list[Cluster]:
    """The cloud cut wherever consecutive points (in angle, around the whole circle, so an object straddling the
    bearing pi stays whole) are more than ``gap`` m apart: every run of :func:`runs` as a :class:`Cluster`."""
    found = runs(c, gap)
    return [found.cluster(c, i) for i in range(len(found.first))]


class Runs(NamedTuple):
    """The runs of a :class:`Cloud` cut at a gap (:func:`runs`), as per-run lists in :func:`clusters`' order:
    ``first`` (the cloud position of its first point; a run may wrap past the last point to the first) and
    ``size`` (points); ``nearest`` (m, the least range), ``width`` (m, the bounding box's diagonal) and the box
    ``x0``, ``x1``, ``y0``, ``y1`` (m). A run's means and members are computed only for the runs asked for
    (:meth:`cluster`)."""

    first: list[int]
    size: list[int]
    nearest: list[float]
    width: list[float]
    x0: list[float]
    x1: list[float]
    y0: list[float]
    y1: list[float]

    def members(self, n: int, i: int) -> npt.NDArray[np.intp]:
        """Run ``i``'s positions in a cloud of ``n`` points, in order."""
        a, b = self.first[i], self.first[i] + self.size[i]
        if b <= n:
            return np.arange(a, b)
        return np.concatenate((np.arange(a, n), np.arange(b - n)))

    def mean(self, c: Cloud, i: int) -> tuple[float, float]:
        """Run ``i``'s mean ``x``, ``y`` (m) in cloud ``c``, as ``mean`` sums them, one run at a time (a run that
        does not wrap, in one reduction over the cloud's rows: each row's is the pairwise sum of its slice, as
        alone)."""
        a, b, n = self.first[i], self.first[i] + self.size[i], c.x.size
        if b <= n and c.rows is not None:
            sx, sy = np.add.reduce(c.rows[1:, a:b], axis=1).tolist()
            return sx / self.size[i], sy / self.size[i]
        x, y = (
            (c.x[a:b], c.y[a:b])
            if b <= n
            else (np.concatenate((c.x[a:], c.x[: b - n])), np.concatenate((c.y[a:], c.y[: b - n])))
        )
        size = self.size[i]
        return float(np.add.reduce(x)) / size, float(np.add.reduce(y)) / size

    def cluster(self, c: Cloud, i: int) -> Cluster:
        """Run ``i`` as a :class:`Cluster`: its means (m, :meth:`mean`), figures and members."""
        return Cluster(*self.mean(c, i), self.nearest[i], self.width[i], self.members(c.x.size, i))


def runs(c: Cloud, gap: float) -> Runs:
    """The runs of :func:`clusters` (cut where consecutive points are more than ``gap`` m apart), their figures (m)
    from one pass over the cloud (``reduceat`` over the segments
    between cuts, the segment that wraps past the last point joined to the first one), so the cost is linear in
    the points and the means wait until a run is asked for."""
    n = c.x.size
    if n == 0:
        return Runs([], [], [], [], [], [], [], [])
    rows = np.stack((c.range, c.x, c.y)) if c.rows is None else c.rows
    native = kernels.KERNELS
    found = None if native is None else native.runs(rows, gap)
    if found is None:
        return _runs(rows, gap)
    first, size, near, x0, x1, y0, y1 = found
    width = list(map(math.hypot, map(operator.sub, x1, x0), map(operator.sub, y1, y0)))
    return Runs(first, size, near, width, x0, x1, y0, y1)


def _runs(rows: F64, gap: float) -> Runs:
    """:func:`runs` of a cloud of at least one point given as its ``rows`` (range, x, y in m): the numpy twin of
    ``behaviours._kernels.runs`` (which leaves a value not finite, and a distance at the gap's edge, to it). A
    figure of zero is +0.0 in both."""
    n = rows.shape[1]
    to_next = np.empty((2, n))  # from point i to point i+1 (mod n), in x and in y
    np.subtract(rows[1:, 1:], rows[1:, :-1], out=to_next[:, :-1])
    np.subtract(rows[1:, 0], rows[1:, -1], out=to_next[:, -1])
    cuts = np.flatnonzero(_beyond(to_next[0], to_next[1], gap))
    bounds = cuts[:-1] + 1 if cuts.size and cuts[-1] == n - 1 else cuts + 1  # a cut after the last: none wraps
    bounds = np.concatenate(([0], bounds))
    least, most = np.minimum.reduceat(rows, bounds, axis=1), np.maximum.reduceat(rows[1:], bounds, axis=1)
    least += 0.0  # a zero as +0.0: which of two signed zeros a reduction keeps is its order's, not the data's
    most += 0.0
    near, x0, y0 = least.tolist()
    x1, y1 = most.tolist()
    first = bounds.tolist()
    size = [b - a for a, b in zip(first, [*first[1:], n], strict=True)]
    if first[-1] != first[0] and cuts[-1] != n - 1:  # the last segment runs on into the first: one run
        first[0], size[0] = first.pop(), size.pop() + size[0]
        near[0], x0[0], y0[0] = min(near[0], near.pop()), min(x0[0], x0.pop()), min(y0[0], y0.pop())
        x1[0], y1[0] = max(x1[0], x1.pop()), max(y1[0], y1.pop())
    figures = [v[1:] + v[:1] for v in (first, size, near, x0, x1, y0, y1)]  # from the run after the first cut
    first, size, near, x0, x1, y0, y1 = figures
    width = list(map(math.hypot, map(operator.sub, x1, x0), map(operator.sub, y1, y0)))
    return Runs(first, size, near, width, x0, x1, y0, y1)


def _beyond(dx: F64, dy: F64, gap: float) -> npt.NDArray[np.bool_]:
    """``hypot(dx, dy) > gap`` (m), from the squares: ``dx^2 + dy^2`` is within a few roundings of the true square
    of the distance, so beyond a margin of 1e-12 of ``gap^2`` it decides alone; ``np.hypot`` decides the rest."""
    square = dx * dx
    square += dy * dy
    g2 = gap * gap
    out: npt.NDArray[np.bool_] = square > g2
    unsure = np.flatnonzero(np.abs(square - g2) <= 1e-12 * g2)
    if unsure.size:
        out[unsure] = np.hypot(dx[unsure], dy[unsure]) > gap
    return out


def step_time(last: float | None, now: float, params: Params) -> float:
    """The time (s) since the last call, in ``[0, params.period]`` (``period`` on the first call)."""
    if last is None:
        return params.period
    return min(max(now - last, 0.0), params.period)


def _toward(prev: float, want: float, rate: float) -> float:
    """``want``, except that a growing magnitude may grow by at most ``rate`` from ``prev`` (braking is at once)."""
    if prev * want < 0.0:
        prev = 0.0
    if abs(want) <= abs(prev):
        return want
    return prev + math.copysign(min(abs(want - prev), rate), want)


def shape(prev: Twist, want: Twist, dt: float, params: Params) -> Twist:
    """``want`` limited to ``max_speed`` / ``max_turn_rate`` and rate-limited from ``prev`` over ``dt`` s: growing
    speeds by ``linear_accel`` / ``angular_accel``; smaller ones (braking, stopping) are passed at once."""
    x = min(max(float(want.linear_x), -params.max_speed), params.max_speed)
    z = min(max(float(want.angular_z), -params.max_turn_rate), params.max_turn_rate)
    if not math.isfinite(x):
        x = 0.0
    if not math.isfinite(z):
        z = 0.0
    return Twist(
        _toward(prev.linear_x, x, params.linear_accel * dt), _toward(prev.angular_z, z, params.angular_accel * dt)
    )


def ramp(free: float, params: Params) -> float:
    """The fraction (0..1) of full speed allowed with ``free`` m of travel: 0 at <= 0, 1 from ``brake_distance``."""
    if not free > 0.0:
        return 0.0
    return min(1.0, free / params.brake_distance)


class Motion(NamedTuple):
    """The robot's motion over ``dt`` s at a command (an arc: the chord at half the turn, then the turn), as
    :func:`ego` takes it out of a point: the chord ``ax``, ``ay`` (m) and the turn's cosine and sine, computed
    once for every point it is taken out of (:func:`motion`)."""

    ax: float
    ay: float
    cos: float
    sin: float

    def ego(self, x: float, y: float) -> tuple[float, float]:
        """The point (``x``, ``y``) m of the robot frame, in the frame the robot reaches after the motion."""
        px, py = x - self.ax, y - self.ay
        return self.cos * px + self.sin * py, -self.sin * px + self.cos * py


def motion(command: Twist, dt: float) -> Motion:
    """The :class:`Motion` of ``dt`` s at ``command`` (m/s, rad/s)."""
    turn = command.angular_z * dt
    ahead = command.linear_x * dt
    return Motion(ahead * math.cos(turn / 2), ahead * math.sin(turn / 2), math.cos(turn), math.sin(turn))


def ego(x: float, y: float, command: Twist, dt: float) -> tuple[float, float]:
    """The point (``x``, ``y``) m of the robot frame, in the frame the robot reaches after ``dt`` s at ``command``
    (an arc: the chord at half the turn, then the turn; :meth:`Motion.ego`)."""
    return motion(command, dt).ego(x, y)


def ego_all(points: Iterable[tuple[float, float]], command: Twist, dt: float) -> tuple[tuple[float, float], ...]:
    """:func:`ego` of each of ``points`` (x, y in m): the same values, the motion's sines and cosines taken once."""
    m = motion(command, dt)
    return tuple(m.ego(x, y) for x, y in points)
