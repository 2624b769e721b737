"""Parameters of the improved family: every constant named, in SI units, validated on construction.

Frames and units: robot frame REP-103 (x forward, y left, angles counter-clockwise, 0 = straight ahead); m, m/s,
rad, rad/s, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..checks import real

__all__ = ["Params"]

# field: (lowest, highest, lowest included): every field is a finite real number in this range
_RANGES: dict[str, tuple[float, float, bool]] = {
    "threshold": (0.1, 5.0, True),
    "footprint_radius": (0.0, 2.0, False),
    "margin": (0.0, 1.0, True),
    "speed": (0.0, 5.0, False),
    "max_speed": (0.0, 5.0, False),
    "max_turn_rate": (0.0, 20.0, False),
    "linear_accel": (0.0, 50.0, False),
    "angular_accel": (0.0, 200.0, False),
    "lookahead": (0.0, 20.0, False),
    "brake_distance": (0.0, 5.0, False),
    "turn_cost": (0.0, 10.0, True),
    "hold_cost": (0.0, 10.0, True),
    "escape_cost": (0.0, 10.0, True),
    "follow_distance": (0.0, 5.0, False),
    "target_max_width": (0.0, 5.0, False),
    "cluster_gap": (0.0, 1.0, False),
    "track_gate": (0.0, 5.0, False),
    "track_timeout": (0.0, 10.0, True),
    "heading_gain": (0.0, 50.0, False),
    "distance_gain": (0.0, 50.0, False),
    "latency": (0.0, 1.0, True),
    "period": (0.0, 1.0, False),
}


@dataclass(frozen=True, slots=True)
class Params:
    """Parameters of :func:`~behaviours.improved.avoid`, :func:`~behaviours.improved.follow` and
    :func:`~behaviours.improved.guard`. A field of the wrong type raises :class:`TypeError`, a value out of range
    :class:`ValueError`, each naming the field and its range (plain built-in errors: ``behaviours`` imports nothing
    from ld19).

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

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            lo, hi, closed = _RANGES[f.name]
            value = real(f.name, value)
            if not (math.isfinite(value) and (lo <= value if closed else lo < value) and value <= hi):
                bracket = "[" if closed else "("
                raise ValueError(f"{f.name} must be a finite number in {bracket}{lo:g}, {hi:g}], got {value!r}")
            object.__setattr__(self, f.name, value)
        if self.max_speed < self.speed:
            raise ValueError(f"max_speed must be >= speed ({self.speed:g} m/s), got {self.max_speed!r}")

    @property
    def clearance(self) -> float:
        """``footprint_radius + margin`` (m): the half-width of every swept corridor."""
        return self.footprint_radius + self.margin
