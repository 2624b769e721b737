"""A go-to-goal in the seed's idioms: its avoid within the threshold, else its yaw PID toward the goal.

Not one of the seed robot's modes (it has none that drives to a point): the simplest goto built from its parts,
so that both families have the same four behaviours. Frames: the goal in the robot frame (x forward, y left, m),
bearings counter-clockwise from straight ahead (rad); ``linear_x`` in m/s, ``angular_z`` in rad/s (+ = left);
``now`` in seconds on any monotonic clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from . import pid
from .avoid import AvoidState, avoid
from .checks import point
from .follow import _yaw
from .inputs import check_now
from .params import Params, checked_params, checked_state
from .pid import PIDState
from .twist import STOP, Twist
from .window import ScanLike, valid, window

__all__ = ["GotoState", "goto"]

_DEFAULT = Params()
_ENTERED = AvoidState()


@dataclass(frozen=True, slots=True)
class GotoState:
    """Goto's memory. ``GotoState()`` (or passing ``None``) is the state right after entering the behaviour.

    Attributes
    ----------
    yaw
        the yaw PID toward the goal (feedback: minus the goal's bearing, rad).
    avoid
        the seed avoid's state, which drives while an obstacle is within the threshold or its timed turn lasts.
    command
        the command the base is executing (STOP at first).
    published
        True if this call's twist is a new command; False while avoid publishes nothing (its timed turn).
    reached
        the goal was within ``goal_tolerance`` (m) at this call; the twist is then zero.
    """

    yaw: PIDState = pid.FRESH
    avoid: AvoidState = _ENTERED
    command: Twist = STOP
    published: bool = False
    reached: bool = False


def goto(
    scan: ScanLike, state: GotoState | None = None, *, now: float, goal: Any, params: Params = _DEFAULT
) -> tuple[Twist, GotoState]:
    """One step toward ``goal`` (x, y in m, robot frame): return ``(twist, new_state)``; pure, reads no clock.

    * Within ``goal_tolerance`` of the goal: ``(0, 0)``, ``reached``; the yaw PID is cleared.
    * While a valid reading of the seed's window (``+-scan_angle/2``) is within ``threshold`` (m), or the seed
      avoid's timed turn lasts: the seed :func:`~behaviours.avoid` decides (its twist, its ``published``).
    * Otherwise the yaw loop of follow and guard on the goal's bearing (``z = clamp(output, -w, w)``, the
      ``yaw_deadband`` and ``z_zero`` as theirs); forward at ``min(speed, kp * distance)`` (``kp`` of
      ``dist_gains``) when the goal's bearing is within the window, else turning on the spot.

    ``state=None`` starts the yaw PID's clock at ``now``; a non-finite ``now`` raises :class:`ValueError`, a goal
    that is not two finite numbers a :class:`TypeError` or :class:`ValueError`.
    """
    now = check_now(now)
    params = checked_params(params)
    gx, gy = point("goal", goal)
    st = GotoState(pid.start(now)) if state is None else checked_state(state, GotoState)
    distance, bearing = math.hypot(gx, gy), math.atan2(gy, gx)
    if distance <= params.goal_tolerance:
        return STOP, GotoState(pid.clear(st.yaw), st.avoid, STOP, True, True)
    win = window(scan, params)
    near = [v for v in (valid(win.left), valid(win.right)) if v.size]
    if not now >= st.avoid.turn_until or any(float(v.min()) <= params.threshold for v in near):
        twist, turned = avoid(scan, st.avoid, now=now, params=params)
        return twist, GotoState(pid.clear(st.yaw), turned, twist, turned.published, False)
    yaw, z = _yaw(st.yaw, bearing, True, now, params)
    ahead = abs(bearing) <= params.scan_angle / 2
    x = min(params.speed, params.dist_gains.kp * distance) if ahead else 0.0
    twist = Twist(x, z)
    return twist, GotoState(yaw, st.avoid, twist, True, False)
