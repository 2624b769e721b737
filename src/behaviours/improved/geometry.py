"""Geometry shared by the improved behaviours: returns as points, swept corridors, clusters, command shaping.

Frame: the robot frame at the time of the scan, REP-103 (x forward, y left, angles CCW in rad, 0 = ahead); metres.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ..inputs import points, usable
from ..twist import Twist
from .params import Params

__all__ = [
    "Cloud",
    "Cluster",
    "cloud",
    "clusters",
    "ego",
    "free_travel",
    "free_travel_ahead",
    "free_travel_along",
    "free_travel_around",
    "ramp",
    "shape",
    "step_time",
    "wrap_angle",
]

F64 = npt.NDArray[np.float64]


def wrap_angle(a: float) -> float:
    """``a`` (rad) wrapped to ``[-pi, pi)``."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Cloud(NamedTuple):
    """The scan's returns, in increasing angle: ``angle`` (rad), ``range`` (m), ``x``, ``y`` (m); ``scan_time`` is
    the scan's duration (s; its ``scan_time`` attribute, else 0), which bounds how skewed the points are."""

    angle: F64
    range: F64
    x: F64
    y: F64
    scan_time: float


def cloud(scan: Any) -> Cloud:
    """The usable returns of ``scan`` (either shape; finite, > 0, within its ``range_min``/``range_max``), as points
    in metres in the robot frame (REP-103: x forward, y left) with their bearings in radians and ranges in metres."""
    p = points(scan)
    ok = usable(p)
    order = np.argsort(p.angle[ok], kind="stable")
    a, r = p.angle[ok][order], p.range[ok][order]
    t = float(getattr(scan, "scan_time", 0.0) or 0.0)
    return Cloud(a, r, r * np.cos(a), r * np.sin(a), t if math.isfinite(t) and t > 0 else 0.0)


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


def free_travel_around(c: Cloud, headings: F64, *half_widths: float) -> list[F64]:
    """:func:`free_travel` for ``headings`` (rad) that divide the whole circle evenly from -pi (``-pi + k * 2 pi /
    len(headings)``, as :data:`behaviours.improved.avoid.HEADINGS`), for each of ``half_widths`` (m, one for every
    point): the same values, one array per width, in time linear in the number of points.

    A point at range ``r`` can only stop a heading within ``asin(w / r)`` of its bearing (within pi/2 of it once
    ``r <= w``): further to one side and it passes beside the disc, behind and it only gets further away. So each
    point is paired with the headings within that angle of its bearing for the widest ``w`` (plus
    :data:`_MARGIN`), every pair is computed as :func:`free_travel` computes it (``x cos h + y sin h`` along,
    ``-x sin h + y cos h`` across), and the minimum per heading is taken over the pairs:
    the same minimum over the same values.
    """
    m, n = headings.size, c.x.size
    if n == 0 or m == 0:
        return [np.full(headings.shape, np.inf) for _ in half_widths]
    spacing = 2.0 * math.pi / m
    where = (c.angle + math.pi) / spacing  # the point's bearing, in headings from the first
    reach = np.arcsin(np.minimum(max(half_widths) / c.range, 1.0)) / spacing + _MARGIN
    lo = np.ceil(where - reach).astype(np.intp)
    count = np.minimum(np.floor(where + reach).astype(np.intp) - lo + 1, m)
    # Pair k of a point is heading lo + k, stored at lo + k + m in three turns of headings (-m/4 <= lo < 5m/4).
    h = np.arange(int(count.sum())) + np.repeat(lo + m - (np.cumsum(count) - count), count)
    x, y = np.repeat(c.x, count), np.repeat(c.y, count)
    cs, sn = np.tile(np.cos(headings), 3)[h], np.tile(np.sin(headings), 3)[h]
    s = x * cs + y * sn
    lat2 = (-x * sn + y * cs) ** 2
    ahead = s > 0.0
    out = []
    for w in half_widths:
        depth2 = np.asarray(w, dtype=np.float64) ** 2 - lat2
        hit = (depth2 > 0.0) & ahead
        best = np.full(3 * m, np.inf)
        np.minimum.at(best, h[hit], s[hit] - np.sqrt(depth2[hit]))
        out.append(best.reshape(3, m).min(axis=0))
    return out


def free_travel_ahead(c: Cloud, half_width: F64 | float, mask: npt.NDArray[np.bool_] | None = None) -> float:
    """:func:`free_travel` straight ahead (heading 0), with one ``half_width`` (m) for all points or one per point,
    of the points ``mask`` keeps (all by default): the same value (along is ``x``, across is ``y`` exactly at
    heading 0), without the headings' axis."""
    return free_travel_along(c, 1.0, 0.0, half_width, mask)


def free_travel_along(
    c: Cloud, cos_h: float, sin_h: float, half_width: F64 | float, mask: npt.NDArray[np.bool_] | None = None
) -> float:
    """:func:`free_travel` along the one heading whose cosine and sine are ``cos_h``, ``sin_h`` (as ``np.cos`` and
    ``np.sin`` give them), for a disc of ``half_width`` (m, one or one per point) among the points ``mask`` keeps:
    the same value (m), computed over the points alone."""
    w2 = np.broadcast_to(np.asarray(half_width, dtype=np.float64) ** 2, c.x.shape)
    x, y = (c.x, c.y) if mask is None else (c.x[mask], c.y[mask])
    if mask is not None:
        w2 = w2[mask]
    s = x * cos_h + y * sin_h
    depth2 = w2 - (-x * sin_h + y * cos_h) ** 2
    hit = (depth2 > 0.0) & (s > 0.0)
    if not hit.any():
        return math.inf
    return float((s[hit] - np.sqrt(depth2[hit])).min())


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
    bearing pi stays whole) are more than ``gap`` m apart. The runs' figures come from one pass over the cloud
    (``reduceat`` over the runs, but for the means), so the cost is linear in the points."""
    n = c.x.size
    if n == 0:
        return []
    step = np.hypot(_to_next(c.x), _to_next(c.y))  # from point i to point i+1 (mod n)
    cuts = np.flatnonzero(step > gap)
    if cuts.size == 0:
        order, starts = np.arange(n), np.zeros(1, dtype=np.intp)
    else:
        after = int(cuts[0]) + 1  # start right after a cut
        order = np.concatenate((np.arange(after, n), np.arange(after)))
        starts = np.concatenate(([0], np.flatnonzero(step[order] > gap)[:-1] + 1))
    x, y, r = c.x[order], c.y[order], c.range[order]
    near = np.minimum.reduceat(r, starts)
    wx = np.maximum.reduceat(x, starts) - np.minimum.reduceat(x, starts)
    wy = np.maximum.reduceat(y, starts) - np.minimum.reduceat(y, starts)
    wx, wy = wx.tolist(), wy.tolist()
    ends = np.append(starts[1:], n)
    return [  # the means as ``mean`` sums (reduceat rounds differently): the same bits as one run at a time
        Cluster(float(x[a:b].mean()), float(y[a:b].mean()), float(near[i]), math.hypot(wx[i], wy[i]), order[a:b])
        for i, (a, b) in enumerate(zip(starts.tolist(), ends.tolist(), strict=True))
    ]


def _to_next(v: F64) -> F64:
    """``v[i + 1] - v[i]`` for each ``i``, the last one to ``v[0]`` (``np.roll(v, -1) - v``)."""
    out = np.empty_like(v)
    np.subtract(v[1:], v[:-1], out=out[:-1])
    out[-1] = v[0] - v[-1]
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


def ego(x: float, y: float, command: Twist, dt: float) -> tuple[float, float]:
    """The point (``x``, ``y``) m of the robot frame, in the frame the robot reaches after ``dt`` s at ``command``
    (an arc: the chord at half the turn, then the turn)."""
    turn = command.angular_z * dt
    ahead = command.linear_x * dt
    px, py = x - ahead * math.cos(turn / 2), y - ahead * math.sin(turn / 2)
    c, s = math.cos(turn), math.sin(turn)
    return c * px + s * py, -s * px + c * py
