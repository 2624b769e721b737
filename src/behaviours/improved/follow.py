"""Improved following: track one target and hold its nearest point at ``follow_distance``, facing it.

Frames and units: robot frame REP-103 (x forward, y left, rad CCW); m, m/s, rad/s, s.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..twist import STOP, Twist
from .geometry import free_travel_ahead_of, free_travel_along, ramp, shape
from .params import Params
from .track import TargetState, face, observe

__all__ = ["FollowState", "follow"]

FollowState = TargetState
"""Follow's state: a :class:`~behaviours.improved.track.TargetState` (shared with guard)."""

_DEFAULT = Params()
_AHEAD_BEHIND = np.array([0.0, math.pi])


def follow(
    scan: Any, state: TargetState | None = None, *, now: float, params: Params = _DEFAULT
) -> tuple[Twist, TargetState]:
    """One step of following: return ``(twist, new_state)``; pure, reads no clock.

    Algorithm: the target is tracked from scan to scan (:func:`~behaviours.improved.track.observe`: acquired as the
    nearest small cluster within ``threshold`` at any bearing, then kept by gated association and an alpha-beta
    filter, so it is not swapped for a nearer wall or leg). The yaw rate faces it without overshoot
    (:func:`~behaviours.improved.track.face`, with the target's orbit rate fed forward). The linear speed is
    ``(radial speed of the target + distance_gain * (nearest - follow_distance)) * cos(bearing)``: it closes the
    distance error along the heading only, keeps up with a target walking away (up to ``max_speed``), and backs
    off when too close. Forward speed is ramped down by the free travel ahead of everything but the target, and
    backward speed by the free travel behind (:func:`~behaviours.improved.geometry.ramp`); then the command is
    limited and rate-limited. No target: it stops.

    Guarantees: ``|linear_x| <= max_speed``, ``|angular_z| <= max_turn_rate``; no forward command when any return
    (the target's included) lies within ``footprint_radius + margin`` straight ahead, no backward one when one lies
    so close behind. ``now`` must be finite (s).
    """
    st, obs = observe(scan, state, now, params)
    track = obs.track
    if track is None:
        twist = shape(st.command, STOP, obs.dt, params)
        return twist, TargetState(None, twist, obs.now, obs.cloud.bearings)
    bearing = track.bearing
    error = track.nearest - params.follow_distance
    x = (track.radial_speed + params.distance_gain * error) * math.cos(bearing)
    c = obs.cloud
    radius = params.clearance
    if x > 0:
        ahead, clear = free_travel_ahead_of(c, radius, obs.target)  # everything, and all but the target
        x = 0.0 if ahead <= 0 else x * ramp(clear, params)
    elif x < 0:
        cos_h, sin_h = np.cos(_AHEAD_BEHIND)[1], np.sin(_AHEAD_BEHIND)[1]  # straight behind, as free_travel has it
        x *= ramp(free_travel_along(c, float(cos_h), float(sin_h), radius), params)
    twist = shape(st.command, Twist(x, face(track, st.command, params)), obs.dt, params)
    return twist, TargetState(track, twist, obs.now, obs.cloud.bearings)
