"""The evaluation's metrics of one closed-loop run, in SI units (bearings: the target centre's, sensor frame, + = left).

* avoid: contacts of the footprint (each counted once), the first one's time (s), time in contact (s), distance
  (m), forward progress (m: the path's displacement along the robot's heading, forward parts only) and *trapped*
  time: the longest stretch (s) in which the robot's positions (every 0.25 s) all lie inside one circle of radius
  0.5 m (the smallest enclosing circle of the stretch, exactly).
* follow: *settled* = from some time on until the end the target's nearest surface stays within
  :data:`FOLLOW_GOAL` +- :data:`FOLLOW_TOL` and its bearing within +-10 deg; the settling time is that time. For a
  moving target, the largest distance error (m) from one second after it starts moving to the end.
* guard: *faced* = the final bearing within 5 deg; the facing time (s) is when it came within 5 deg for good;
  overshoot (deg) the furthest the bearing went past zero, to the side opposite the one from which it first came
  within 30 deg; for a moving target the largest
  |bearing| from one second after it starts moving to the end.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Final

import numpy as np
import numpy.typing as npt

from .loop import RunResult

if TYPE_CHECKING:
    from .registry import BehaviourEntry

__all__ = [
    "FOLLOW_BEARING_TOL",
    "FOLLOW_GOAL",
    "FOLLOW_TOL",
    "GUARD_DEADBAND",
    "TRAP_RADIUS",
    "avoid_metrics",
    "enclosing_radius",
    "evaluate_run",
    "follow_metrics",
    "guard_metrics",
    "trapped_seconds",
]

FOLLOW_GOAL: Final = 0.3  #: m, the seed's threshold/2 and the improved family's follow_distance
FOLLOW_TOL: Final = 0.05  #: m, the settling band around FOLLOW_GOAL
FOLLOW_BEARING_TOL: Final = math.radians(10)  #: rad, the settling band of the bearing
GUARD_DEADBAND: Final = math.radians(5)  #: rad, "faced"
TRAP_RADIUS: Final = 0.5  #: m, see the module docstring

F64 = npt.NDArray[np.float64]


def _circle(a: F64, b: F64, c: F64 | None = None) -> tuple[F64, float]:
    """The circle (centre, radius m) with ``a`` and ``b`` as diameter, or through ``a``, ``b``, ``c`` (the widest
    pair's when they are collinear)."""
    if c is None:
        centre = (a + b) / 2
        return centre, float(np.hypot(*(a - centre)))
    d = 2 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    if abs(d) < 1e-12:
        pairs = [(a, b), (a, c), (b, c)]
        return max((_circle(u, v) for u, v in pairs), key=lambda cr: cr[1])
    bb, cc = b - a, c - a
    ux = (cc[1] * (bb @ bb) - bb[1] * (cc @ cc)) / d
    uy = (bb[0] * (cc @ cc) - cc[0] * (bb @ bb)) / d
    return a + np.array([ux, uy]), float(np.hypot(ux, uy))


def enclosing_radius(points: F64) -> float:
    """The radius (m) of the smallest circle holding all ``points`` (N, 2) m (Welzl's algorithm, iterative form,
    on a fixed shuffle: expected linear time)."""
    pts = points[np.random.default_rng(0).permutation(len(points))]
    if len(pts) == 0:
        return 0.0
    centre, r = pts[0], 0.0
    eps = 1e-9
    for i in range(1, len(pts)):
        if np.hypot(*(pts[i] - centre)) <= r + eps:
            continue
        centre, r = pts[i], 0.0
        for j in range(i):
            if np.hypot(*(pts[j] - centre)) <= r + eps:
                continue
            centre, r = _circle(pts[i], pts[j])
            for k in range(j):
                if np.hypot(*(pts[k] - centre)) > r + eps:
                    centre, r = _circle(pts[i], pts[j], pts[k])
    return r


def trapped_seconds(times: F64, xy: F64, radius: float = TRAP_RADIUS, every: float = 0.25) -> float:
    """The longest stretch (s) in which all positions ``xy`` (N, 2) m, sampled every ``every`` s, lie inside one
    circle of ``radius`` m (two pointers; a stretch whose diameter exceeds ``2 * radius`` is refused at once)."""
    stride = max(1, round(every / (float(times[1] - times[0]) if len(times) > 1 else every)))
    t, p = times[::stride], xy[::stride]
    best, lo = 0.0, 0
    for hi in range(len(t)):
        while lo < hi and (
            float(np.max(np.hypot(*(p[lo:hi] - p[hi]).T))) > 2 * radius or enclosing_radius(p[lo : hi + 1]) > radius
        ):
            lo += 1
        best = max(best, float(t[hi] - t[lo]))
    return best


def _settling(ok: npt.NDArray[np.bool_], times: F64) -> float | None:
    """The time from which ``ok`` holds to the end, or None when it does not hold at the end."""
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float(times[0 if not len(bad) else int(bad[-1]) + 1])


def _overshoot(b: F64) -> float:
    """How far (deg) the bearing went past zero, to the side opposite the one it first came within 30 deg from."""
    near = np.flatnonzero(np.abs(b) < math.radians(30))
    if not len(near):
        return 0.0
    k = int(near[0])
    side = 1.0 if b[k] >= 0 else -1.0
    return max(0.0, math.degrees(float(np.max(-side * b[k:]))))


def avoid_metrics(result: RunResult) -> dict[str, Any]:
    """avoid's measures: forward progress (m) and the longest trapped stretch (s); see the module docstring."""
    step = np.diff(result.path[:, :2], axis=0)
    heading = result.path[:-1, 2]
    forward = np.clip(step[:, 0] * np.cos(heading) + step[:, 1] * np.sin(heading), 0.0, None)
    return {
        "forward_m": round(float(forward.sum()), 3),
        "trapped_s": round(trapped_seconds(result.times, result.path[:, :2]), 2),
    }


def _moving(result: RunResult) -> tuple[bool, npt.NDArray[np.bool_]]:
    """Whether the target moves, and the rows from one second after it starts moving."""
    target = result.target
    moving = target is not None and target.position(result.seconds) != target.position(0.0)
    return moving, result.times >= (target.start if target is not None else 0.0) + 1.0


def follow_metrics(result: RunResult) -> dict[str, Any]:
    """follow's measures (settled, settling time s, distance error m; see the module docstring); none without a
    target."""
    d, b = result.target_distance, result.target_bearing
    if d is None or b is None:
        return {}
    last = result.times >= result.times[-1] - 1.0
    ok = (np.abs(d - FOLLOW_GOAL) <= FOLLOW_TOL) & (np.abs(b) <= FOLLOW_BEARING_TOL)
    settle = _settling(ok, result.times)
    out: dict[str, Any] = {"settled": settle is not None, "settling_s": None if settle is None else round(settle, 2)}
    out["distance_error_m"] = round(float(np.mean(d[last])) - FOLLOW_GOAL, 4)
    moving, after = _moving(result)
    if moving:
        out["moving_max_distance_error_m"] = round(float(np.max(np.abs(d[after] - FOLLOW_GOAL))), 4)
    return out


def guard_metrics(result: RunResult) -> dict[str, Any]:
    """guard's measures (faced, facing time s, heading error and overshoot deg; see the module docstring); none
    without a target."""
    b = result.target_bearing
    if b is None:
        return {}
    facing = _settling(np.abs(b) <= GUARD_DEADBAND, result.times)
    out: dict[str, Any] = {"faced": bool(abs(float(b[-1])) <= GUARD_DEADBAND)}
    out["facing_s"] = None if facing is None else round(facing, 2)
    out["heading_error_deg"] = round(math.degrees(abs(float(b[-1]))), 2)
    out["overshoot_deg"] = round(_overshoot(b), 2)
    moving, after = _moving(result)
    if moving:
        out["moving_max_error_deg"] = round(math.degrees(float(np.max(np.abs(b[after])))), 2)
    return out


def _target(result: RunResult) -> dict[str, Any]:
    """The target's geometry at the start and over the last second (any behaviour's run with a target)."""
    d, b = result.target_distance, result.target_bearing
    if d is None or b is None:
        return {}
    last = result.times >= result.times[-1] - 1.0
    radius = result.target.radius if result.target is not None else 0.0
    return {
        "start_gap_m": round(float(d[0]), 3),
        "start_bearing_deg": round(math.degrees(float(b[0])), 2),
        "start_half_width_deg": round(math.degrees(math.asin(radius / (float(d[0]) + radius))), 2),
        "final_distance_m": round(float(np.mean(d[last])), 4),
        "final_bearing_deg": round(math.degrees(float(np.mean(b[last]))), 2),
        "final_abs_bearing_deg": round(math.degrees(float(np.mean(np.abs(b[last])))), 2),
    }


def evaluate_run(result: RunResult, entry: BehaviourEntry | None = None) -> dict[str, Any]:
    """The metrics of one run (see the module docstring) as a JSON-ready dict; each key ends in its unit (``_s``,
    ``_m``, ``_deg``) unless it is a count or a flag. The common ones (contacts, distance, the target's geometry),
    then the behaviour's own: ``entry.metrics`` (default: the registry's entry of ``result.behaviour``)."""
    from .registry import resolve

    entry = resolve(result.behaviour) if entry is None else entry
    out: dict[str, Any] = {
        "collisions": result.collision_count,
        "first_collision_s": result.first_collision_time,
        "contact_time_s": round(result.contact_time, 3),
        "distance_m": round(result.distance, 3),
        "crc_errors": result.crc_errors,
        "scans": result.scans,
    }
    out |= _target(result)
    return out | ({} if entry.metrics is None else entry.metrics(result))
