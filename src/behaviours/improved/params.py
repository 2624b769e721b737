"""Parameters of the improved family: every constant named, in SI units, validated on construction.

Frames and units: robot frame REP-103 (x forward, y left, angles counter-clockwise, 0 = straight ahead); m, m/s,
rad, rad/s, s.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Final

from ..checks import Limit, bounded, instance, real

__all__ = ["LIMITS", "Params", "checked_params"]

LIMITS: Final[Mapping[str, Limit]] = MappingProxyType(
    {
        "threshold": Limit(0.1, 5.0, "m"),
        "footprint_radius": Limit(0.0, 2.0, "m", lo_open=True),
        "margin": Limit(0.0, 1.0, "m"),
        "speed": Limit(0.0, 5.0, "m/s", lo_open=True),
        "max_speed": Limit(0.0, 5.0, "m/s", lo_open=True),
        "max_turn_rate": Limit(0.0, 20.0, "rad/s", lo_open=True),
        "linear_accel": Limit(0.0, 50.0, "m/s^2", lo_open=True),
        "angular_accel": Limit(0.0, 200.0, "rad/s^2", lo_open=True),
        "lookahead": Limit(0.0, 20.0, "m", lo_open=True),
        "brake_distance": Limit(0.0, 5.0, "m", lo_open=True),
        "turn_cost": Limit(0.0, 10.0, "m/rad"),
        "hold_cost": Limit(0.0, 10.0, "m/rad"),
        "escape_cost": Limit(0.0, 10.0, "m/rad"),
        "follow_distance": Limit(0.0, 5.0, "m", lo_open=True),
        "target_max_width": Limit(0.0, 5.0, "m", lo_open=True),
        "cluster_gap": Limit(0.0, 1.0, "m", lo_open=True),
        "track_gate": Limit(0.0, 5.0, "m", lo_open=True),
        "track_timeout": Limit(0.0, 10.0, "s"),
        "heading_gain": Limit(0.0, 50.0, "rad/s per rad", lo_open=True),
        "distance_gain": Limit(0.0, 50.0, "m/s per m", lo_open=True),
        "latency": Limit(0.0, 1.0, "s"),
        "period": Limit(0.0, 1.0, "s", lo_open=True),
        "goal_tolerance": Limit(0.0, 5.0, "m", lo_open=True),
    }
)
"""Every field's allowed values (:class:`behaviours.checks.Limit`, in the field's units); besides,
``max_speed >= speed``."""


@dataclass(frozen=True, slots=True)
class Params:
    """Parameters of :func:`~behaviours.improved.avoid`, :func:`~behaviours.improved.follow`,
    :func:`~behaviours.improved.guard` and :func:`~behaviours.improved.goto`. A field of the wrong type raises
    :class:`TypeError`, a value out of range :class:`ValueError`, each naming the field and its range (:data:`LIMITS`;
    plain built-in errors: ``behaviours`` imports nothing from ld19).

    Attributes
    ----------
    threshold
        follow and guard acquire a target whose nearest point is within this distance (m).
    footprint_radius
        radius of the robot's circular footprint around the scan origin (m).
    margin
        clearance kept beyond the footprint (m); "blocked" means within ``footprint_radius + margin``.
    speed
        avoid's cruise speed (m/s).
    max_speed
        the linear speed limit of every command (m/s), >= ``speed``; follow may use it to keep up,
        avoid drives at it while escaping an area it made no progress in.
    max_turn_rate
        the angular speed limit of every command (rad/s).
        linear_accel, angular_accel: the rate limits of growing commands (m/s^2, rad/s^2); braking is immediate.
    lookahead
        avoid's horizon (m): a heading free this far counts as fully open.
    brake_distance
        the forward (or backward) speed ramps down linearly to 0 as the free travel along the
        current heading falls from this distance (m) to 0.
    turn_cost
        avoid's preference for straight on, in m of free travel per rad of heading change.
    hold_cost
        avoid's preference for the heading it chose last, m per rad (against dithering).
    escape_cost
        while avoid escapes an area it made no progress in, its preference for the escape heading
        (m of free travel per rad away from it; ``hold_cost`` otherwise).
    follow_distance
        follow keeps the target's nearest point this far from the scan origin (m).
    target_max_width
        a cluster of points wider than this (m, first to last point) is not a target (a wall).
    cluster_gap
        consecutive points (in angle order) further apart than this (m) start a new cluster.
    track_gate
        the tracked target is the cluster nearest to its prediction within this distance (m).
    track_timeout
        a target not seen for longer than this (s) is dropped (coasted until then).
    heading_gain
        P gain of the heading loops (rad/s per rad).
    distance_gain
        P gain of follow's distance loop (m/s per m).
    latency
        the age (s) of a scan's returns when it is processed, and the delay until its command acts: the
        tracker turns what it sees by the last yaw rate times this, and the heading loops predict this far.
    period
        the nominal time between scans (s), used for the first call and as the rate limits' longest step.
    goal_tolerance
        goto has reached its goal when the goal is at most this far from the scan origin (m).
    """

    threshold: float = 0.8
    footprint_radius: float = 0.10
    margin: float = 0.05
    speed: float = 0.2
    max_speed: float = 0.35
    max_turn_rate: float = 2.0
    linear_accel: float = 1.0
    angular_accel: float = 8.0
    lookahead: float = 2.0
    brake_distance: float = 0.25
    turn_cost: float = 0.25
    hold_cost: float = 0.15
    escape_cost: float = 1.0
    follow_distance: float = 0.3
    target_max_width: float = 0.6
    cluster_gap: float = 0.1
    track_gate: float = 0.3
    track_timeout: float = 0.5
    heading_gain: float = 4.0
    distance_gain: float = 2.0
    latency: float = 0.12
    period: float = 0.1
    goal_tolerance: float = 0.15

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, real(f.name, getattr(self, f.name)))
        for name, limit in LIMITS.items():
            bounded(name, getattr(self, name), limit)
        if self.max_speed < self.speed:
            raise ValueError(f"max_speed must be >= speed ({self.speed:g} m/s), got {self.max_speed!r}")

    @property
    def clearance(self) -> float:
        """``footprint_radius + margin`` (m): the half-width of every swept corridor."""
        return self.footprint_radius + self.margin


def checked_params(params: object) -> Params:
    """``params`` if it is the improved family's :class:`Params`, else a ``TypeError`` saying so (the seed family's
    ``behaviours.Params`` included). Unitless."""
    return instance("params", params, Params, "a behaviours.improved.Params (the improved family's parameters)")
