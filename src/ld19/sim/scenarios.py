"""The evaluation's named scenarios: a behaviour, a room, a robot and a target, each chosen to show something.

Frames and units: world frame REP-103 (m, rad CCW); target bearings relative to the robot's start heading (deg,
+ = left); speeds m/s; durations s.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Final

from .loop import TargetMotion
from .robot import RobotConfig
from .rooms import pole_room, random_room
from .sensor_config import SensorConfig
from .world import World, room

__all__ = ["SCENARIOS", "TARGET_RADIUS", "CirclingTarget", "Scenario", "world_named"]

TARGET_RADIUS: Final = 0.10  #: m, a leg or a small box


@dataclass(frozen=True, slots=True)
class CirclingTarget(TargetMotion):
    """A target circling the point (``cx``, ``cy``) m at ``orbit`` m from it (its centre's path), at ``rate`` rad/s
    (CCW positive) from ``start`` s, starting at angle ``phase`` rad (world frame)."""

    cx: float = 0.0
    cy: float = 0.0
    orbit: float = 0.5
    rate: float = 0.0
    phase: float = 0.0

    def position(self, t: float) -> tuple[float, float]:
        """The centre (x, y) in m at simulated time ``t`` s."""
        a = self.phase + self.rate * max(t - self.start, 0.0)
        return (self.cx + self.orbit * math.cos(a), self.cy + self.orbit * math.sin(a))


def world_named(name: str) -> World:
    """A built-in room (:data:`~ld19.sim.world.ROOMS`), or ``random<seed>`` / ``poles<seed>`` (seeded rooms);
    coordinates in m, world frame (x, y, counter-clockwise angles)."""
    m = re.fullmatch(r"(random|poles)(\d+)", name)
    if m is None:
        return room(name)
    return (random_room if m.group(1) == "random" else pole_room)(int(m.group(2)))


@dataclass(frozen=True, slots=True)
class Scenario:
    """A named case: ``behaviour`` in ``room`` (see :func:`world_named`) for ``seconds``, a target ``gap`` m away
    at ``bearing_deg`` (none when ``gap`` is None). It walks ``target_walk`` m along the robot's start heading at
    ``target_speed`` m/s from t = 1 s when that is > 0, or circles the robot's start at ``orbit_speed`` m/s (CCW)
    from t = 1 s when that is > 0. Also the robot config, optional sensor options and what it shows."""

    name: str
    behaviour: str
    room: str
    seconds: float
    shows: str
    gap: float | None = None
    bearing_deg: float = 0.0
    target_speed: float = 0.0
    target_walk: float = 1.2
    orbit_speed: float = 0.0
    robot: RobotConfig = field(default_factory=RobotConfig)
    sensor: SensorConfig | None = None

    def target(self, world: World) -> TargetMotion | None:
        """The scenario's target in ``world`` (placed from the start pose), or None."""
        if self.gap is None:
            return None
        x0, y0, yaw = world.start_pose
        t = TargetMotion.relative(world.start_pose, self.gap, math.radians(self.bearing_deg), radius=TARGET_RADIUS)
        if self.orbit_speed > 0:
            orbit = self.gap + TARGET_RADIUS
            phase = yaw + math.radians(self.bearing_deg)
            rate = self.orbit_speed / orbit
            return CirclingTarget(
                t.x, t.y, t.radius, t.reflectivity, start=1.0, cx=x0, cy=y0, orbit=orbit, rate=rate, phase=phase
            )
        v = self.target_speed
        stop = 1.0 + self.target_walk / v if v > 0 else math.inf
        return TargetMotion(t.x, t.y, t.radius, t.reflectivity, v * math.cos(yaw), v * math.sin(yaw), 1.0, stop)


_MID = RobotConfig(footprint_radius=0.30)
_WIDE = RobotConfig(footprint_radius=0.45)


def _follow(name: str, shows: str, gap: float, bearing: float = 0.0, **kw: Any) -> Scenario:
    return Scenario(name, "follow", kw.pop("room", "default"), kw.pop("seconds", 30), shows, gap, bearing, **kw)


def _guard(name: str, shows: str, gap: float, bearing: float, **kw: Any) -> Scenario:
    return Scenario(name, "guard", "default", kw.pop("seconds", 15), shows, gap, bearing, **kw)


#: The named cases, chosen to show the limits of the seed's defaults as well as what works.
SCENARIOS: Final[tuple[Scenario, ...]] = (
    Scenario("avoid-default", "avoid", "default", 120, "120 s in the default room, 0.10 m footprint"),
    Scenario("avoid-table-legs", "avoid", "table_legs", 120, "thin (1.5-2.5 cm) legs, 0.10 m footprint"),
    Scenario("avoid-table-legs-0.30", "avoid", "table_legs", 120, "thin legs, 0.30 m footprint", robot=_MID),
    Scenario("avoid-table-legs-wide", "avoid", "table_legs", 120, "0.45 m footprint > 0.6*sin45 = 0.42 m", robot=_WIDE),
    Scenario("avoid-corridor-wide", "avoid", "corridor", 120, "1.6 m corridor, 0.45 m footprint", robot=_WIDE),
    Scenario("avoid-poles-wide", "avoid", "poles0", 120, "7 poles of 15-40 mm among furniture, 0.45 m", robot=_WIDE),
    _follow("follow-0.4-ahead", "a leg 0.4 m ahead (centre 0.5 m)", 0.4),
    _follow("follow-0.15-ahead", "start inside 0.18 m: backs through the seed's dead band", 0.15),
    _follow("follow-0.20-ahead", "start in the seed's 0.18-0.22 m dead band", 0.2),
    _follow(
        "follow-0.20-noiseless",
        "same, noise-free sensor: nothing moves the seed out of its dead band",
        0.2,
        sensor=SensorConfig(noise_sigma_m=0.0, near_noise_sigma_m=0.0),
    ),
    _follow("follow-30deg", "0.3 m away at 30 deg", 0.3, 30),
    _follow("follow-60deg", "0.3 m away at 60 deg: outside the seed's +-45 window", 0.3, 60),
    _follow("follow-90deg", "0.3 m away at 90 deg", 0.3, 90),
    _follow("follow-135deg", "0.3 m away at 135 deg", 0.3, 135),
    _follow("follow-180deg", "0.3 m away straight behind", 0.3, 180),
    _follow("follow-walks-0.1", "target walks 1.2 m away at 0.1 m/s", 0.3, target_speed=0.1),
    _follow("follow-walks-0.3", "target walks 1.2 m at 0.3 m/s > the seed's speed", 0.3, target_speed=0.3),
    _follow(
        "follow-walks-0.3-corridor",
        "target walks 4 m down the corridor at 0.3 m/s",
        0.3,
        room="corridor",
        target_speed=0.3,
        target_walk=4.0,
    ),
    _guard("guard-30deg", "0.3 m away at +30 deg", 0.3, 30),
    _guard("guard-minus30deg", "0.3 m away at -30 deg", 0.3, -30),
    _guard("guard-44deg", "at 44 deg, just inside the seed's window", 0.3, 44),
    _guard("guard-60deg", "at 60 deg: outside the seed's window", 0.3, 60),
    _guard("guard-90deg", "at 90 deg", 0.3, 90),
    _guard("guard-minus120deg", "at -120 deg", 0.3, -120),
    _guard("guard-135deg", "at 135 deg", 0.3, 135),
    _guard("guard-180deg", "straight behind", 0.3, 180),
    _guard("guard-30deg-far", "0.7 m away at 30 deg: beyond the seed's 0.6 m threshold", 0.7, 30),
    _guard("guard-circling", "circles the robot at 0.3 m/s, centre 0.5 m away", 0.4, 0, seconds=20, orbit_speed=0.3),
)
