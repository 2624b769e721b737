"""Mode 3 of the seed: guard, i.e. turn on the spot to face the nearest point within the threshold.

Frames: bearings counter-clockwise from straight ahead (rad); ``angular_z`` in rad/s (+ = left), ``linear_x`` is
always 0; ``now`` in seconds on any monotonic clock.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from . import pid
from .follow import _yaw
from .inputs import check_now
from .params import Params, checked_params, checked_state
from .pid import FRESH, PIDState
from .twist import STOP, Twist
from .window import ScanLike, nearest_of, sweep

__all__ = ["GuardState", "guard"]

_DEFAULT = Params()


@dataclass(frozen=True, slots=True)
class GuardState:
    """Guard's memory. ``GuardState()`` (or passing ``None``) is the state right after entering the behaviour.
    Times in s (the caller's ``now``), commands in m/s and rad/s.

    Attributes
    ----------
    yaw
        the yaw PID (shared with follow in the seed, see :class:`~behaviours.follow.FollowState`).
    command
        the command the base is executing: the last one the seed robot published (STOP at first).
    published
        True if the seed robot would publish this call's twist; False when the sweep holds at most one
        valid reading, in which case the returned twist is ``command``, kept from before.
    """

    yaw: PIDState = FRESH
    command: Twist = STOP
    published: bool = False


def guard(
    scan: ScanLike, state: GuardState | None = None, *, now: float, params: Params = _DEFAULT
) -> tuple[Twist, GuardState]:
    """One step of guarding: return ``(twist, new_state)`` (``angular.z`` in rad/s, counter-clockwise positive,
    REP-103; ``linear.x`` always 0 m/s); ``now`` in s, ranges in m, bearings in rad; pure, reads no clock.

    Needs more than one valid reading in the window, else nothing is published (the last command is returned,
    ``published`` False). Then, as follow's yaw loop: if the nearest reading is within the threshold and its
    bearing's magnitude exceeds ``yaw_deadband``, update the yaw PID with ``-bearing`` and
    ``z = clamp(output, -w, w)``; otherwise clear it and ``z = 0``; ``|z| < z_zero`` gives 0. ``x`` is always 0.

    ``state=None`` starts the yaw PID's clock at ``now`` (see :mod:`behaviours.pid`); a non-finite ``now`` raises
    :class:`ValueError`.
    """
    now = check_now(now)
    params = checked_params(params)
    state = GuardState(pid.start(now)) if state is None else checked_state(state, GuardState)
    target = nearest_of(sweep(scan, params), 2)
    if target is None:
        new = state if not state.published else replace(state, published=False)
        return new.command, new
    dist, bearing = target
    yaw, z = _yaw(state.yaw, bearing, dist < params.threshold, now, params)
    twist = Twist(0.0, z)
    return twist, GuardState(yaw, twist, True)
