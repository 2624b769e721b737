"""Mode 2 of the seed: follow the nearest point, turning toward it and holding it at about ``threshold / 2``.

Frames: bearings counter-clockwise from straight ahead (rad); ``linear_x`` in m/s, ``angular_z`` in rad/s
(+ = left); ``now`` in seconds on any monotonic clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from . import pid
from .inputs import check_now
from .params import Params, checked_params, checked_state
from .pid import FRESH, PIDState
from .twist import STOP, Twist
from .window import ScanLike, nearest_of, sweep

__all__ = ["FollowState", "follow"]

_DEFAULT = Params()


@dataclass(frozen=True, slots=True)
class FollowState:
    """Follow's memory. ``FollowState()`` (or passing ``None``) is the state right after entering the behaviour.

    Attributes
    ----------
    yaw
        the yaw PID (feedback: minus the target bearing, rad). The seed shares it with guard: pass
        ``GuardState(yaw=follow_state.yaw)`` to switch modes as the robot does.
    dist
        the distance PID (feedback: ``threshold/2 - dist``, m).
    command
        the command the base is executing: the last one the seed robot published (STOP at first).
    published
        True if the seed robot would publish this call's twist; False when the sweep holds no valid
        reading at all, in which case the returned twist is ``command``, kept from before.
    """

    yaw: PIDState = FRESH
    dist: PIDState = FRESH
    command: Twist = STOP
    published: bool = False


def follow(
    scan: ScanLike, state: FollowState | None = None, *, now: float, params: Params = _DEFAULT
) -> tuple[Twist, FollowState]:
    """One step of following: return ``(twist, new_state)`` (``linear.x`` in m/s, ``angular.z`` in rad/s, REP-103:
    positive turns counter-clockwise); ``now`` in s, ranges in m, bearings in rad; pure, reads no clock.

    With ``dist`` / ``bearing`` the nearest valid reading of the window (see :func:`behaviours.window.nearest`):

    * yaw: if ``dist < threshold`` and ``|bearing| > yaw_deadband``, update the yaw PID with ``-bearing`` and
      ``z = clamp(output, -w, w)`` (``w = turn_rate_factor * speed``); else clear the yaw PID and ``z = 0``.
    * distance: if ``dist < threshold`` and ``|dist_setpoint - dist| > dist_band``, update the distance PID with
      ``threshold/2 - dist`` and ``x = clamp(output, -speed, speed)``; else clear it and ``x = 0``.
    * ``|z| < z_zero`` gives ``z = 0``; ``|x| < x_zero`` gives ``x = 0``.

    Nothing within the threshold gives ``(0, 0)``. No valid reading at all: nothing is published, the last
    command is returned and ``published`` is False.

    ``state=None`` enters the behaviour at ``now``: both PID clocks start then (see :mod:`behaviours.pid`), so a
    first update at a later ``now`` has a derivative term. A non-finite ``now`` raises :class:`ValueError`.
    """
    now = check_now(now)
    params = checked_params(params)
    state = FollowState(pid.start(now), pid.start(now)) if state is None else checked_state(state, FollowState)
    target = nearest_of(sweep(scan, params))
    if target is None:
        new = state if not state.published else replace(state, published=False)
        return new.command, new
    dist, bearing = target
    within = dist < params.threshold
    yaw, z = _yaw(state.yaw, bearing, within, now, params)
    if within and abs(params.dist_setpoint - dist) > params.dist_band:
        dist_pid = pid.update(state.dist, params.threshold / 2.0 - dist, now, params.dist_gains, params.integral_limit)
        x = pid.clamp(dist_pid.output, -params.speed, params.speed)
    else:
        dist_pid = pid.clear(state.dist)
        x = 0.0
    if abs(x) < params.x_zero:
        x = 0.0
    twist = Twist(x, z)
    return twist, FollowState(yaw, dist_pid, twist, True)


def _yaw(state: PIDState, bearing: float, within: bool, now: float, params: Params) -> tuple[PIDState, float]:
    """The yaw loop shared by follow and guard: the new yaw PID state and ``angular_z`` (rad/s, zeroed)."""
    if within and abs(bearing) > params.yaw_deadband:
        new = pid.update(state, -bearing, now, params.yaw_gains, params.integral_limit)
        z = pid.clamp(new.output, -params.turn_rate, params.turn_rate)
    else:
        new = pid.clear(state)
        z = 0.0
    if abs(z) < params.z_zero:
        z = 0.0
    if math.isnan(z):  # unreachable: clamp maps NaN to its lower bound
        z = 0.0
    return new, z
