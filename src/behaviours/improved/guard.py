"""Improved guarding: track one target anywhere around the robot and turn on the spot to face it.

Frames and units: robot frame REP-103 (x forward, y left, rad CCW); rad/s, s. ``linear_x`` is always 0.
"""

from __future__ import annotations

from typing import Any

from ..twist import STOP, Twist
from .geometry import shape
from .params import Params
from .track import TargetState, face, observe

__all__ = ["GuardState", "guard"]

GuardState = TargetState
"""Guard's state: a :class:`~behaviours.improved.track.TargetState` (shared with follow)."""

_DEFAULT = Params()


def guard(
    scan: Any, state: TargetState | None = None, *, now: float, params: Params = _DEFAULT
) -> tuple[Twist, TargetState]:
    """One step of guarding: return ``(twist, new_state)``; pure, reads no clock.

    Algorithm: the target is tracked as in :func:`~behaviours.improved.follow` over the whole 360 degrees (the
    LD19 sees all around), and the yaw rate is :func:`~behaviours.improved.track.face`: a latency-predicted
    proportional turn capped by the square-root braking profile ``sqrt(angular_accel * |error|)``, plus the
    target's own orbit rate so that a target circling the robot is kept in front. No target: it stops turning.

    Guarantees: ``linear_x == 0``, ``|angular_z| <= max_turn_rate``, growing turn rates limited by
    ``angular_accel``; ``now`` must be finite (s).
    """
    st, obs = observe(scan, state, now, params)
    want = STOP if obs.track is None else Twist(0.0, face(obs.track, st.command, params))
    twist = shape(st.command, want, obs.dt, params)
    return twist, TargetState(obs.track, twist, obs.now, obs.cloud.bearings)
