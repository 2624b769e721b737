"""Improved goto's memory of its way: where it is held in one spot, and the spots it was trapped in.

Frames and units: the robot frame REP-103 (x forward, y left, rad CCW) and a frame fixed to the ground at the goal
(x, y m; its axes those of the robot frame at the first call, turned by the base's turn since: dead reckoning of
the yaw from the commands); m, rad, s. Pure functions; every value bounded (:data:`TRAPS` marks at most).
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

__all__ = ["HOLD", "SPOT", "TRAPS", "TRAP_COST", "TRAP_REACH", "Spot", "Traps", "held", "place", "trap_cost", "turned"]

F64 = npt.NDArray[np.float64]

SPOT: Final = 0.45
"""m: the robot is held in one spot while it stays within this of where it came to it (so within a circle of
this radius)."""
HOLD: Final = 6.0
"""s: held in one spot this long, the robot is trapped there: the spot is marked (:data:`TRAPS`) and the way it
was going given up."""
TRAPS: Final = 8
"""The trapped spots remembered (the most recent; a bound on the state's size)."""
TRAP_REACH: Final = 0.7
"""m: a heading whose estimate's point lies within this of a marked spot is costed :data:`TRAP_COST`, falling
linearly to nothing at this distance."""
TRAP_COST: Final = 1.5
"""m: what a marked spot adds at its centre to the path estimate of a heading leading back to it (a pocket it
was trapped in is tried again only once every other way is that much worse)."""

Spot = tuple[float, float, float]
"""Where the robot came to the spot it is held in (x, y m in the goal's frame) and when (s)."""
Traps = tuple[tuple[float, float], ...]
"""The trapped spots (x, y m in the goal's frame), the most recent last."""


def turned(
    yaw: float, rate: float, last: float | None, now: float, command: float, accel: float
) -> tuple[float, float]:
    """The yaw (rad) and turn rate (rad/s) of the base at ``now`` (s), from ``yaw`` and ``rate`` at ``last`` (s;
    ``None`` before the first call): the rate goes to the last ``command`` (rad/s) at ``accel`` (rad/s^2, speeding
    up and slowing down alike, as a base follows its commands) and the yaw turns by it over the time since."""
    if last is None:
        return yaw, rate
    gap = max(now - last, 0.0)
    settle = min(abs(command - rate) / accel, gap)
    reached = rate + math.copysign(accel * settle, command - rate)
    return yaw + 0.5 * (rate + reached) * settle + reached * (gap - settle), reached


def place(yaw: float, gx: float, gy: float) -> tuple[float, float]:
    """The robot in the goal's frame (x, y m), the goal at (``gx``, ``gy``) m in the robot frame, ``yaw`` (rad)
    the robot frame's turn from the goal frame's axes."""
    c, s = math.cos(yaw), math.sin(yaw)
    return -(c * gx - s * gy), -(s * gx + c * gy)


def held(spot: Spot | None, x: float, y: float, now: float) -> tuple[Spot, bool]:
    """The spot after this call, the robot at (``x``, ``y``) m at ``now`` (s), and whether it has been held in it
    for :data:`HOLD` s (then the spot begins again here): a new spot when it is farther than :data:`SPOT` from
    the last one's start."""
    if spot is None or math.hypot(x - spot[0], y - spot[1]) > SPOT or now < spot[2]:
        return (x, y, now), False
    if now - spot[2] > HOLD:
        return (x, y, now), True
    return spot, False


def trap_cost(traps: Traps, yaw: float, gx: float, gy: float, px: F64, py: F64) -> F64 | None:
    """Per heading: what the marked spots ``traps`` (goal frame) add to the path estimate of a heading whose
    estimate's point is (``px``, ``py``) m in the robot frame (the goal at ``gx``, ``gy`` m, ``yaw`` rad): up to
    :data:`TRAP_COST` each, falling linearly to nothing :data:`TRAP_REACH` from it; ``None`` when no spot is
    marked."""
    if not traps:
        return None
    m = np.array(traps)
    c, s = math.cos(yaw), math.sin(yaw)
    rx, ry = c * m[:, 0] + s * m[:, 1] + gx, -s * m[:, 0] + c * m[:, 1] + gy  # the marks in the robot frame
    far = np.hypot(px[:, None] - rx, py[:, None] - ry)
    out: F64 = np.maximum(1.0 - far / TRAP_REACH, 0.0).sum(axis=1) * TRAP_COST
    return out
