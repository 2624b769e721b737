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
    bearing pi stays whole) are more than ``gap`` m apart."""
    n = c.x.size
    if n == 0:
        return []
    step = np.hypot(np.roll(c.x, -1) - c.x, np.roll(c.y, -1) - c.y)  # from point i to point i+1 (mod n)
    cuts = np.flatnonzero(step > gap)
    if cuts.size == 0:
        runs = [np.arange(n)]
    else:
        order = np.roll(np.arange(n), -(int(cuts[0]) + 1))  # start right after a cut
        ends = np.flatnonzero(step[order] > gap) + 1
        runs = np.split(order, ends[:-1])
    out = []
    for idx in runs:
        width = math.hypot(float(np.ptp(c.x[idx])), float(np.ptp(c.y[idx])))
        out.append(Cluster(float(c.x[idx].mean()), float(c.y[idx].mean()), float(c.range[idx].min()), width, idx))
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
