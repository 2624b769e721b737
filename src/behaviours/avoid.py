"""Mode 1 of the seed: obstacle avoidance with timed turns and a turn-direction memory.

Frames: bearings counter-clockwise from straight ahead (rad); the returned :class:`~behaviours.Twist` has
``linear_x`` in m/s and ``angular_z`` in rad/s (+ = left). ``now`` is in seconds on any monotonic clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .inputs import check_now
from .params import Params, checked_params, checked_state
from .twist import STOP, Twist
from .window import ScanLike, halves, sweep

__all__ = ["BOTH_BLOCKED", "CLEAR", "LEFT_BLOCKED", "RIGHT_BLOCKED", "AvoidState", "avoid"]

CLEAR = 0
"""Last action: nothing within the threshold, drove straight on."""
LEFT_BLOCKED = 1
"""Last action: obstacle on the left only (turned right unless the previous action was 2 or 3)."""
RIGHT_BLOCKED = 2
"""Last action: obstacle on the right only (turned left unless the previous action was 1 or 3)."""
BOTH_BLOCKED = 3
"""Last action: obstacles on both sides (turned left, for longer)."""

_DEFAULT = Params()


@dataclass(frozen=True, slots=True)
class AvoidState:
    """Avoid's memory. ``AvoidState()`` (or passing ``None``) is the state right after entering the behaviour.

    Attributes
    ----------
    last_act
        the last action, one of CLEAR (0), LEFT_BLOCKED (1), RIGHT_BLOCKED (2), BOTH_BLOCKED (3).
    turn_until
        the time (s) before which a timed turn is in progress and scans are ignored.
    command
        the command the base is executing: the last one the seed robot published (STOP at first).
    published
        True if this call's twist is a new command the seed robot would publish now; False if it would
        publish nothing (a timed turn is in progress, or too little valid data), in which case the returned
        twist is ``command``, the one the base keeps executing.
    """

    last_act: int = CLEAR
    turn_until: float = -math.inf
    command: Twist = STOP
    published: bool = False


def avoid(
    scan: ScanLike, state: AvoidState | None = None, *, now: float, params: Params = _DEFAULT
) -> tuple[Twist, AvoidState]:
    """One step of obstacle avoidance: return ``(twist, new_state)``; pure, reads no clock.

    While ``now < state.turn_until`` nothing is looked at. Otherwise, with ``dl`` / ``dr`` the nearest valid
    readings of the left / right window (both need more than one valid reading, else nothing is published) and
    ``w = turn_rate_factor * speed``:

    * left blocked (``dl <= threshold < dr``): ``(speed/6, -w)``, or ``+w`` if the last action was 2 or 3;
      last action 1; turn for ``side_turn_angle / w / 2`` s.
    * both blocked: ``(speed/6, +w)``; last action 3; turn for ``both_turn_angle / w / 2`` s.
    * right blocked (``dr <= threshold < dl``): ``(speed/6, +w)``, or ``-w`` if the last action was 1 or 3;
      last action 2; turn for ``side_turn_angle / w / 2`` s.
    * otherwise: ``(speed, 0)``; last action 0; no turn.

    Whenever nothing is published the returned twist is the last command (``state.command``) and
    ``state.published`` is False. A non-finite ``now`` raises :class:`ValueError` (an infinite one would end
    every turn at once, or never let one end).
    """
    now = check_now(now)
    params = checked_params(params)
    state = _ENTERED if state is None else checked_state(state, AvoidState)
    if not now >= state.turn_until:
        return _keep(state)
    nl, dl, nr, dr = halves(sweep(scan, params))
    if not (nl > 1 and nr > 1):
        return _keep(state)
    t = params.threshold
    w = params.turn_rate
    turn_x = params.speed / params.turn_speed_divisor
    if dl <= t and dr > t:
        z = w if state.last_act not in (CLEAR, LEFT_BLOCKED) else -w
        act, duration = LEFT_BLOCKED, params.side_turn_angle / w / params.turn_duration_divisor
        twist = Twist(turn_x, z)
    elif dl <= t and dr <= t:
        act, duration = BOTH_BLOCKED, params.both_turn_angle / w / params.turn_duration_divisor
        twist = Twist(turn_x, w)
    elif dl > t and dr <= t:
        z = -w if state.last_act not in (CLEAR, RIGHT_BLOCKED) else w
        act, duration = RIGHT_BLOCKED, params.side_turn_angle / w / params.turn_duration_divisor
        twist = Twist(turn_x, z)
    else:
        new = AvoidState(CLEAR, state.turn_until, Twist(params.speed, 0.0), True)
        return new.command, new
    new = AvoidState(act, now + duration, twist, True)
    return twist, new


_ENTERED = AvoidState()  # frozen: the one state on entering, shared


def _keep(state: AvoidState) -> tuple[Twist, AvoidState]:
    new = state if not state.published else replace(state, published=False)
    return new.command, new
