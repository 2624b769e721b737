"""Behaviour parameters: every constant of the seed robot as a named, documented, validated field.

Frames and units: angles in radians (counter-clockwise positive, 0 = straight ahead), distances in metres,
speeds in m/s, angular speeds in rad/s, durations in seconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Final

from .checks import Limit, bounded, instance, real, state, three_reals
from .pid import INTEGRAL_LIMIT, Gains

YAW_GAINS = Gains(1.6, 0.0, 0.16)
"""The seed's yaw PID gains (kp, ki, kd)."""
DIST_GAINS = Gains(1.7, 0.0, 0.16)
"""The seed's distance PID gains (kp, ki, kd)."""

__all__ = ["DIST_GAINS", "LIMITS", "YAW_GAINS", "Params", "checked_params", "checked_state"]


LIMITS: Final[Mapping[str, Limit]] = MappingProxyType(
    {
        "threshold": Limit(0.3, 1.5, "m"),
        "scan_angle": Limit(0.0, math.pi / 2, "rad", shown="[0, pi/2]"),
        "speed": Limit(0.0, 5.0, "m/s", lo_open=True),
        "half_angle": Limit(0.0, math.pi, "rad", lo_open=True, shown="(0, pi]"),
        "turn_rate_factor": Limit(0.0, 50.0, "rad/m", lo_open=True),
        "turn_speed_divisor": Limit(1.0, 100.0, ""),
        "side_turn_angle": Limit(0.0, 2 * math.pi, "rad", shown="[0, 2 pi]"),
        "both_turn_angle": Limit(0.0, 2 * math.pi, "rad", shown="[0, 2 pi]"),
        "turn_duration_divisor": Limit(0.1, 100.0, ""),
        "yaw_deadband": Limit(0.0, math.pi, "rad", shown="[0, pi]"),
        "dist_setpoint": Limit(0.0, 5.0, "m"),
        "dist_band": Limit(0.0, 5.0, "m"),
        "z_zero": Limit(0.0, 10.0, "rad/s"),
        "x_zero": Limit(0.0, 5.0, "m/s"),
        "integral_limit": Limit(0.0, 1000.0, "error units x s"),
        "yaw_gains": Limit(-1000.0, 1000.0, "per gain (kp, ki, kd)"),
        "dist_gains": Limit(-1000.0, 1000.0, "per gain (kp, ki, kd)"),
        "goal_tolerance": Limit(0.0, 5.0, "m", lo_open=True),
    }
)
"""Every field's allowed values (:class:`behaviours.checks.Limit`, in the field's units; the gains' limit holds for
each of ``kp``, ``ki``, ``kd``). The seed's own three are checked first and in its order (``threshold``,
``scan_angle``, ``speed``); the upper bounds of the rest keep every command and turn time finite (``speed`` at most
5 m/s, turns at most ``50 * speed`` rad/s, forward speed while turning at most ``speed``, turns at most
``2 pi / 0.1 / w`` s)."""


@dataclass(frozen=True, slots=True)
class Params:
    """Parameters of avoid / follow / guard. Defaults are the values the seed robot runs with after entering a mode.

    The three user-settable values are checked first and in the seed's order (``threshold``, ``scan_angle``,
    ``speed``); a field of the wrong type raises :class:`TypeError` and a value out of range :class:`ValueError`,
    each naming the field and what it allows (the plain built-in errors: ``behaviours`` imports nothing from ld19,
    so these are not ``ld19.LD19Error``), so an invalid set is rejected as a whole. Every field's range is in
    :data:`LIMITS` (the gains: each of kp, ki, kd in [-1000, 1000]); the upper bounds are this library's, the seed
    has none (``speed=1e308`` made its turn rate infinite). Use
    :func:`dataclasses.replace` to derive a changed set (it validates again).

    Attributes
    ----------
    threshold
        obstacle / target distance (m), in [0.3, 1.5]. Readings ``<=`` (avoid) or ``<`` (follow, guard)
        this distance count.
    scan_angle
        full width of the window looked at (rad), in [0, pi/2]; the window is +-scan_angle/2 around
        straight ahead. The seed's constructor says 360 deg, but entering a mode sets 90 deg, the default here.
    speed
        cruise speed (m/s), in (0, 5]. Avoid drives at ``speed`` (``speed/turn_speed_divisor`` while turning);
        follow's linear command is clamped to +-speed.
    yaw_gains
        PID gains of the yaw (turn) loop; feedback is minus the target bearing (rad), output in rad/s.
    dist_gains
        PID gains of the distance loop; feedback is ``threshold/2 - dist`` (m), output in m/s.
    half_angle
        half of the usable field of view (rad), in (0, pi]: the left and right halves hold
        ``int(half_angle / angle_increment)`` samples each (the seed's 240 deg field of view).
    turn_rate_factor
        angular speeds are limited to / turned at ``turn_rate_factor * speed`` (rad/s), in (0, 50] rad/m.
    turn_speed_divisor
        forward speed while avoid turns is ``speed / turn_speed_divisor`` (m/s), in [1, 100].
    side_turn_angle
        the nominal angle of avoid's one-side turn (rad), in [0, 2 pi]. The turn lasts
        ``side_turn_angle / w / turn_duration_divisor`` s, so the default "90 deg" really turns 45 deg.
    both_turn_angle
        the nominal angle of avoid's turn when both sides are blocked (rad), in [0, 2 pi]; the default
        "180 deg" really turns 90 deg.
    turn_duration_divisor
        the divisor of the turn durations above, in [0.1, 100] (the seed's ``/ 2``).
    yaw_deadband
        follow and guard turn only when the target bearing's magnitude exceeds this (rad), in [0, pi].
    dist_setpoint
        centre of follow's distance deadband (m), in [0, 5]; a separate constant from the distance the
        PID steers to (``threshold / 2``), as in the seed.
    dist_band
        half-width of follow's distance deadband (m), in [0, 5]: no linear command while
        ``|dist_setpoint - dist| <= dist_band``.
    z_zero
        an angular command with magnitude below this is sent as 0 (rad/s), in [0, 10].
    x_zero
        a linear command (follow) with magnitude below this is sent as 0 (m/s), in [0, 5].
    integral_limit
        PID integral clamp (+-, error units * s), in [0, 1000].
    goal_tolerance
        goto has reached its goal when it is at most this far (m), in (0, 5]; not the seed's (it has no goto).
    """

    threshold: float = 0.6
    scan_angle: float = math.radians(90)
    speed: float = 0.2
    yaw_gains: Gains = YAW_GAINS
    dist_gains: Gains = DIST_GAINS
    half_angle: float = math.radians(120)
    turn_rate_factor: float = 6.0
    turn_speed_divisor: float = 6.0
    side_turn_angle: float = math.radians(90)
    both_turn_angle: float = math.radians(180)
    turn_duration_divisor: float = 2.0
    yaw_deadband: float = math.radians(5)
    dist_setpoint: float = 0.2
    dist_band: float = 0.02
    z_zero: float = 0.008
    x_zero: float = 0.05
    integral_limit: float = INTEGRAL_LIMIT
    goal_tolerance: float = 0.15

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.endswith("_gains"):
                checked: object = Gains(*three_reals(f.name, value, "kp, ki, kd"))
            else:
                checked = real(f.name, value)
            object.__setattr__(self, f.name, checked)
        for name, limit in LIMITS.items():  # the seed's order first: threshold, scan_angle, speed
            value = getattr(self, name)
            for k, v in enumerate(value) if name.endswith("_gains") else ((None, value),):
                bounded(name if k is None else f"{name}[{k}]", v, limit)

    @property
    def turn_rate(self) -> float:
        """``w = turn_rate_factor * speed`` (rad/s): avoid's turn rate and the clamp of follow / guard's yaw."""
        return self.turn_rate_factor * self.speed


checked_state = state
"""The state rule, :func:`behaviours.checks.state` (kept under its former name)."""


def checked_params(params: object) -> Params:
    """``params`` if it is the seed family's :class:`Params`, else a ``TypeError`` saying so (the improved family's
    ``behaviours.improved.Params`` included). Unitless."""
    return instance("params", params, Params, "a behaviours.Params (the seed family's parameters)")
