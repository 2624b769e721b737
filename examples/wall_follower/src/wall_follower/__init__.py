"""Follow the wall on the right at a set distance: a behaviour of one's own for ld19.

``follow_wall(scan, state, *, now, params) -> (Twist, WallState)`` is a pure function, like the library's
behaviours: ``scan`` is LaserScan-shaped or point-shaped (read by :func:`behaviours.inputs.points`), ``now`` in
seconds, and nothing reads a clock. Robot frame REP-103: x forward, y left, angles counter-clockwise, so the right
is at -90 degrees. :data:`ENTRY` is what the entry point ``wall_follow`` in ``ld19.behaviours`` names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from behaviours.checks import Limit, bounded, instance, real
from behaviours.checks import state as known_state
from behaviours.inputs import check_now, points, usable
from behaviours.twist import Twist
from ld19.sim.registry import BehaviourEntry, Report, Trials

from .evaluation import wall_metrics, wall_outcome, wall_table

__all__ = ["ENTRY", "Params", "WallState", "follow_wall"]

LIMITS = {
    "distance": Limit(0.1, 2.0, "m"),
    "speed": Limit(0.0, 1.0, "m/s", lo_open=True),
    "gain": Limit(0.0, 20.0, "rad/s per m"),
    "align": Limit(0.0, 20.0, "rad/s per rad"),
    "max_turn": Limit(0.0, 5.0, "rad/s", lo_open=True),
    "front_stop": Limit(0.1, 3.0, "m"),
    "reach": Limit(0.1, 12.0, "m"),
}


@dataclass(frozen=True, slots=True)
class Params:
    """``distance`` (m) kept to the wall on the right, ``speed`` (m/s) forward, ``gain`` (rad/s per m of distance
    error), ``align`` (rad/s per rad the wall's nearest point is off the robot's right, -90 deg), ``max_turn`` (rad/s),
    ``front_stop`` (m: nearer than this ahead, turn left on the spot), ``reach`` (m: a wall farther than this on the
    right is not followed; the robot drives straight on to find one). Checked when made: a wrong type is a
    ``TypeError``, a value out of range a ``ValueError``, each naming the field."""

    distance: float = 0.4
    speed: float = 0.15
    gain: float = 2.0
    align: float = 1.5
    max_turn: float = 1.0
    front_stop: float = 0.45
    reach: float = 1.0

    def __post_init__(self) -> None:
        for name, limit in LIMITS.items():
            bounded(name, real(name, getattr(self, name)), limit)


@dataclass(frozen=True, slots=True)
class WallState:
    """What the last call saw: ``right`` (m, NaN when no wall was seen) and whether it ``published``."""

    right: float = math.nan
    published: bool = False


def _nearest(angle: Any, rng: Any, lo: float, hi: float) -> tuple[float, float]:
    """The nearest usable range (m) at bearings in [lo, hi] rad and its bearing (rad); NaNs if none."""
    inside = (angle >= lo) & (angle <= hi)
    if not inside.any():
        return math.nan, math.nan
    k = int(np.argmin(np.where(inside, rng, np.inf)))
    return float(rng[k]), float(angle[k])


def follow_wall(scan: Any, state: WallState | None, *, now: float, params: Params) -> tuple[Twist, WallState]:
    """One step (``now`` in s): turn left on the spot when the way ahead is blocked, drive straight on when no
    wall is within reach on the right, else drive on steering the distance to the wall's nearest point (m) toward
    ``params.distance`` and its bearing toward the robot's right (-90 deg)."""
    check_now(now)
    params = instance("params", params, Params, "a wall_follower.Params")
    known_state(state, WallState)
    p = points(scan)
    ok = usable(p)
    angle, rng = p.angle[ok], p.range[ok]
    front, _ = _nearest(angle, rng, -math.radians(30), math.radians(30))
    right, bearing = _nearest(angle, rng, -math.radians(150), -math.radians(30))
    if not np.isnan(front) and front < params.front_stop:
        return Twist(0.0, params.max_turn), WallState(right, True)
    if np.isnan(right) or right > params.reach:
        return Twist(params.speed, 0.0), WallState(right, True)
    turn = -params.gain * (right - params.distance) + params.align * (bearing + math.pi / 2)
    turn = min(max(turn, -params.max_turn), params.max_turn)
    return Twist(params.speed, turn), WallState(right, True)


#: The registration the entry point names: the policy, its parameters and state, and how ld19 evaluates it.
ENTRY = BehaviourEntry(
    "wall_follow",
    "wall",
    follow_wall,
    Params,
    WallState,
    trials=Trials(seconds=30.0),
    metrics=wall_metrics,
    report=Report(wall_table, wall_outcome),
)
