"""Behaviour parameters: every constant of the seed robot as a named, documented, validated field.

Frames and units: angles in radians (counter-clockwise positive, 0 = straight ahead), distances in metres,
speeds in m/s, angular speeds in rad/s, durations in seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TypeVar

from .checks import real, three_reals
from .pid import INTEGRAL_LIMIT, Gains

YAW_GAINS = Gains(1.6, 0.0, 0.16)
"""The seed's yaw PID gains (kp, ki, kd)."""
DIST_GAINS = Gains(1.7, 0.0, 0.16)
"""The seed's distance PID gains (kp, ki, kd)."""

__all__ = ["DIST_GAINS", "YAW_GAINS", "Params", "checked_state"]


def _bad(name: str, value: object, allowed: str) -> ValueError:
    return ValueError(f"{name} must be {allowed}, got {value!r}")


@dataclass(frozen=True, slots=True)
class Params:
    """Parameters of avoid / follow / guard. Defaults are the values the seed robot runs with after entering a mode.

    The three user-settable values are checked first and in the seed's order (``threshold``, ``scan_angle``,
    ``speed``); a field of the wrong type raises :class:`TypeError` and a value out of range :class:`ValueError`,
    each naming the field and what it allows (the plain built-in errors: ``behaviours`` imports nothing from ld19,
    so these are not ``ld19.LD19Error``), so an invalid set is rejected as a whole. Use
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
        cruise speed (m/s), > 0. Avoid drives at ``speed`` (``speed/turn_speed_divisor`` while turning);
        follow's linear command is clamped to +-speed.
    yaw_gains
        PID gains of the yaw (turn) loop; feedback is minus the target bearing (rad), output in rad/s.
    dist_gains
        PID gains of the distance loop; feedback is ``threshold/2 - dist`` (m), output in m/s.
    half_angle
        half of the usable field of view (rad), in (0, pi]: the left and right halves hold
        ``int(half_angle / angle_increment)`` samples each (the seed's 240 deg field of view).
    turn_rate_factor
        angular speeds are limited to / turned at ``turn_rate_factor * speed`` (rad/s), > 0.
    turn_speed_divisor
        forward speed while avoid turns is ``speed / turn_speed_divisor`` (m/s), > 0.
    side_turn_angle
        the nominal angle of avoid's one-side turn (rad), >= 0. The turn lasts
        ``side_turn_angle / w / turn_duration_divisor`` s, so the default "90 deg" really turns 45 deg.
    both_turn_angle
        the nominal angle of avoid's turn when both sides are blocked (rad), >= 0; the default
        "180 deg" really turns 90 deg.
    turn_duration_divisor
        the divisor of the turn durations above, > 0 (the seed's ``/ 2``).
    yaw_deadband
        follow and guard turn only when the target bearing's magnitude exceeds this (rad), >= 0.
    dist_setpoint
        centre of follow's distance deadband (m), >= 0; a separate constant from the distance the
        PID steers to (``threshold / 2``), as in the seed.
    dist_band
        half-width of follow's distance deadband (m), >= 0: no linear command while
        ``|dist_setpoint - dist| <= dist_band``.
    z_zero
        an angular command with magnitude below this is sent as 0 (rad/s), >= 0.
    x_zero
        a linear command (follow) with magnitude below this is sent as 0 (m/s), >= 0.
    integral_limit
        PID integral clamp (+-, error units * s), >= 0.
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

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.endswith("_gains"):
                checked: object = Gains(*three_reals(f.name, value, "kp, ki, kd"))
            else:
                checked = real(f.name, value)
            object.__setattr__(self, f.name, checked)
        # The seed's order: threshold, scan_angle, speed.
        if not 0.3 <= self.threshold <= 1.5:
            raise _bad("threshold", self.threshold, "in [0.3, 1.5] m")
        if not 0.0 <= self.scan_angle <= math.pi / 2:
            raise _bad("scan_angle", self.scan_angle, "in [0, pi/2] rad (0 to 90 degrees)")
        if not (self.speed > 0.0 and math.isfinite(self.speed)):
            raise _bad("speed", self.speed, "> 0 m/s (finite)")
        if not 0.0 < self.half_angle <= math.pi:
            raise _bad("half_angle", self.half_angle, "in (0, pi] rad")
        for name in ("turn_rate_factor", "turn_speed_divisor", "turn_duration_divisor"):
            value = getattr(self, name)
            if not (value > 0.0 and math.isfinite(value)):
                raise _bad(name, value, "> 0 (finite)")
        for name in (
            "side_turn_angle",
            "both_turn_angle",
            "yaw_deadband",
            "dist_setpoint",
            "dist_band",
            "z_zero",
            "x_zero",
            "integral_limit",
        ):
            value = getattr(self, name)
            if not (value >= 0.0 and math.isfinite(value)):
                raise _bad(name, value, ">= 0 (finite)")

    @property
    def turn_rate(self) -> float:
        """``w = turn_rate_factor * speed`` (rad/s): avoid's turn rate and the clamp of follow / guard's yaw."""
        return self.turn_rate_factor * self.speed


_S = TypeVar("_S")


def checked_state(state: object, cls: type[_S]) -> _S:
    """``state`` if it is a ``cls`` (what the behaviour returned last), a fresh ``cls()`` for ``None``; otherwise a
    ``TypeError`` saying what to pass (a state of another behaviour, say, instead of an ``AttributeError`` later).
    Unitless: the state's fields keep their own units."""
    if state is None:
        return cls()
    if not isinstance(state, cls):
        raise TypeError(
            f"state must be a {cls.__name__} (the state this behaviour returned) or None, got {type(state).__name__}"
        )
    return state
