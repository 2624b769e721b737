"""Evaluation of the three behaviours, with the seed's default parameters, in seeded random rooms and named cases.

Every run is the full closed loop of :func:`ld19.sim.loop.run` (sensor bytes, decoder, assembler, behaviour, base).
Parameters are never tuned here: ``behaviours.Params()`` (threshold 0.6 m, window +-45 deg, speed 0.2 m/s) and the
default :class:`~ld19.sim.robot.RobotConfig` (footprint radius 0.10 m) unless a named scenario says otherwise.

Metrics (SI units; bearings are the target centre's, in the sensor frame, + = left):

* avoid: contacts of the footprint (each counted once), time of the first one (s), time in contact, distance (m).
* follow: the PID steers the nearest point to ``threshold/2`` = 0.3 m. *Settled* = from some time on until the end
  the target's nearest surface stays within 0.3 +- 0.05 m and its bearing within +-10 deg; the settling time is
  that time. Steady state = the mean over the last second.
* guard: the final heading error |bearing| (deg); *faced* = within the 5 deg deadband.

Random-room targets are drawn from a generator seeded by ``(seed, room index)``; placements that would overlap an
obstacle are redrawn. The nearest point in the window may be a wall rather than the target: that is what the
behaviours really do, and it shows in the results.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

import numpy as np

from .loop import Progress, RunResult, TargetMotion, run
from .report import render_tables
from .robot import RobotConfig
from .world import World, random_room, room

__all__ = [
    "AVOID_SECONDS",
    "FOLLOW_SECONDS",
    "GUARD_SECONDS",
    "SCENARIOS",
    "Scenario",
    "evaluate_run",
    "run_evaluation",
]

AVOID_SECONDS: Final = 60.0  #: simulated seconds of each random-room avoid run
FOLLOW_SECONDS: Final = 20.0  #: simulated seconds of each random-room follow run
GUARD_SECONDS: Final = 10.0  #: simulated seconds of each random-room guard run
TARGET_RADIUS: Final = 0.10  #: m, a leg or a small box
FOLLOW_GOAL: Final = 0.3  #: m, threshold/2 with the default threshold: the distance follow's PID steers to
FOLLOW_TOL: Final = 0.05  #: m, the settling band around FOLLOW_GOAL
FOLLOW_BEARING_TOL: Final = math.radians(10)  #: rad, the settling band of the bearing
GUARD_DEADBAND: Final = math.radians(5)  #: rad, guard's deadband (Params.yaw_deadband)


@dataclass(frozen=True, slots=True)
class Scenario:
    """A named case: ``behaviour`` in built-in ``room`` for ``seconds``, a target ``gap`` m away at ``bearing_deg``
    (none when ``gap`` is None; it walks ``target_walk`` m at ``target_speed`` m/s when that is > 0), the robot
    config, optional sensor options, and what it is meant to show."""

    name: str
    behaviour: str
    room: str
    seconds: float
    shows: str
    gap: float | None = None
    bearing_deg: float = 0.0
    target_speed: float = 0.0  #: m/s, the target walks along the robot's start heading from t = 1 s ...
    target_walk: float = 1.2  #: m, ... for this distance, then stands
    robot: RobotConfig = field(default_factory=RobotConfig)
    sensor: dict[str, Any] = field(default_factory=dict)

    def target(self, world: World) -> TargetMotion | None:
        """The scenario's target in ``world`` (placed from the start pose), or None."""
        if self.gap is None:
            return None
        t = TargetMotion.relative(world.start_pose, self.gap, math.radians(self.bearing_deg), radius=TARGET_RADIUS)
        yaw = world.start_pose[2]
        v = self.target_speed
        stop = 1.0 + self.target_walk / v if v > 0 else math.inf
        return TargetMotion(t.x, t.y, t.radius, t.reflectivity, v * math.cos(yaw), v * math.sin(yaw), 1.0, stop)


_WIDE = RobotConfig(footprint_radius=0.45)

#: The named cases, chosen to show the limits of the seed's defaults as well as what works.
SCENARIOS: Final[tuple[Scenario, ...]] = (
    Scenario("avoid-default", "avoid", "default", 120, "120 s in the default room, 0.10 m footprint"),
    Scenario("avoid-table-legs", "avoid", "table_legs", 120, "thin (1.5-2.5 cm) legs, 0.10 m footprint"),
    Scenario("avoid-table-legs-wide", "avoid", "table_legs", 120, "0.45 m footprint > 0.6*sin45 = 0.42 m", robot=_WIDE),
    Scenario("avoid-corridor-wide", "avoid", "corridor", 120, "1.6 m corridor, 0.45 m footprint", robot=_WIDE),
    Scenario("follow-0.4-ahead", "follow", "default", 30, "a leg 0.4 m ahead (centre 0.5 m)", gap=0.4),
    Scenario(
        "follow-0.15-ahead", "follow", "default", 30, "start inside 0.18 m: backs through the dead band", gap=0.15
    ),
    Scenario("follow-0.20-ahead", "follow", "default", 30, "start in the 0.18-0.22 m dead band", gap=0.2),
    Scenario(
        "follow-0.20-noiseless",
        "follow",
        "default",
        30,
        "same, noise-free sensor: nothing moves it out of the dead band",
        gap=0.2,
        sensor={"noise_sigma_m": 0.0, "near_noise_sigma_m": 0.0},
    ),
    Scenario("follow-30deg", "follow", "default", 30, "0.3 m away at 30 deg", gap=0.3, bearing_deg=30),
    Scenario(
        "follow-60deg",
        "follow",
        "default",
        30,
        "0.3 m away at 60 deg: outside the +-45 window",
        gap=0.3,
        bearing_deg=60,
    ),
    Scenario(
        "follow-walks-0.1", "follow", "default", 30, "target walks 1.2 m away at 0.1 m/s", gap=0.3, target_speed=0.1
    ),
    Scenario(
        "follow-walks-0.3", "follow", "default", 30, "target walks 1.2 m at 0.3 m/s > speed", gap=0.3, target_speed=0.3
    ),
    Scenario("guard-30deg", "guard", "default", 15, "0.3 m away at +30 deg", gap=0.3, bearing_deg=30),
    Scenario("guard-minus30deg", "guard", "default", 15, "0.3 m away at -30 deg", gap=0.3, bearing_deg=-30),
    Scenario("guard-44deg", "guard", "default", 15, "at 44 deg, just inside the window", gap=0.3, bearing_deg=44),
    Scenario("guard-60deg", "guard", "default", 15, "at 60 deg: never seen, never faced", gap=0.3, bearing_deg=60),
    Scenario(
        "guard-30deg-far",
        "guard",
        "default",
        15,
        "0.7 m away at 30 deg: beyond the 0.6 m threshold",
        gap=0.7,
        bearing_deg=30,
    ),
)


def evaluate_run(result: RunResult) -> dict[str, Any]:
    """The metrics of one run (see the module docstring) as a JSON-ready dict."""
    out: dict[str, Any] = {
        "collisions": result.collision_count,
        "first_collision_s": result.first_collision_time,
        "contact_time_s": round(result.contact_time, 3),
        "distance_m": round(result.distance, 3),
        "crc_errors": result.crc_errors,
        "scans": result.scans,
    }
    d, b = result.target_distance, result.target_bearing
    if d is None or b is None:
        return out
    last = result.times >= result.times[-1] - 1.0
    out["start_gap_m"] = round(float(d[0]), 3)
    out["start_bearing_deg"] = round(math.degrees(float(b[0])), 2)
    radius = result.target.radius if result.target is not None else 0.0
    out["start_half_width_deg"] = round(math.degrees(math.asin(radius / (float(d[0]) + radius))), 2)
    out["final_distance_m"] = round(float(np.mean(d[last])), 4)
    out["final_bearing_deg"] = round(math.degrees(float(np.mean(b[last]))), 2)
    out["final_abs_bearing_deg"] = round(math.degrees(float(np.mean(np.abs(b[last])))), 2)
    if result.behaviour == "follow":
        ok = (np.abs(d - FOLLOW_GOAL) <= FOLLOW_TOL) & (np.abs(b) <= FOLLOW_BEARING_TOL)
        bad = np.flatnonzero(~ok)
        settled = bool(ok[-1])
        k = 0 if not len(bad) else int(bad[-1]) + 1
        out["settled"] = settled
        out["settling_s"] = round(float(result.times[k]), 2) if settled else None
        out["distance_error_m"] = round(out["final_distance_m"] - FOLLOW_GOAL, 4)
    elif result.behaviour == "guard":
        out["faced"] = bool(abs(float(b[-1])) <= GUARD_DEADBAND)
        out["heading_error_deg"] = round(math.degrees(abs(float(b[-1]))), 2)
    return out


def _place(world: World, rng: np.random.Generator, gap: tuple[float, float], bearing_deg: float) -> TargetMotion:
    """A still target at a random gap (m) and bearing (within +-bearing_deg), not overlapping any obstacle."""
    t = TargetMotion(0.0, 0.0)
    for _ in range(50):
        g = float(rng.uniform(*gap))
        b = math.radians(float(rng.uniform(-bearing_deg, bearing_deg)))
        t = TargetMotion.relative(world.start_pose, g, b, radius=TARGET_RADIUS)
        if world.is_free(t.x, t.y, TARGET_RADIUS + 0.02):
            return t
    return t  # pragma: no cover - the start's 0.5 m clearance leaves room for a small target


def _random_runs(rooms: int, seed: int, tick: Callable[[RunResult | None, float, str], None]) -> list[dict[str, Any]]:
    records: list[dict[str, Any]] = []
    for i in range(rooms):
        room_seed = seed + i
        world = random_room(room_seed)
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), i, 0xE7A1]))
        follow_t = _place(world, rng, (0.12, 0.5), 70.0)
        guard_t = _place(world, rng, (0.2, 0.5), 90.0)
        for behaviour, secs, target in (
            ("avoid", AVOID_SECONDS, None),
            ("follow", FOLLOW_SECONDS, follow_t),
            ("guard", GUARD_SECONDS, guard_t),
        ):
            res = run(world, behaviour, seconds=secs, seed=room_seed, target=target)
            records.append({"room": world.name, "room_seed": room_seed, "behaviour": behaviour} | evaluate_run(res))
            tick(res, secs, f"{behaviour} {world.name}")
    return records


def _scenario_runs(tick: Callable[[RunResult | None, float, str], None], seed: int) -> list[dict[str, Any]]:
    records = []
    for sc in SCENARIOS:
        world = room(sc.room)
        res = run(
            world,
            sc.behaviour,
            seconds=sc.seconds,
            seed=seed,
            target=sc.target(world),
            robot=sc.robot,
            sensor_options=sc.sensor or None,
        )
        rec = {"scenario": sc.name, "behaviour": sc.behaviour, "room": sc.room, "seconds": sc.seconds}
        rec |= {"shows": sc.shows, "footprint_radius_m": sc.robot.footprint_radius} | evaluate_run(res)
        records.append(rec)
        tick(res, sc.seconds, sc.name)
    return records


def run_evaluation(rooms: int, seed: int, out_json: Path | None, progress: Progress | None = None) -> int:
    """Evaluate avoid, follow and guard in ``rooms`` random rooms (seeds ``seed`` .. ``seed + rooms - 1``) and in
    the named :data:`SCENARIOS`; print markdown tables, write ``out_json`` (if given); return 0.

    ``progress(done_s, total_s, label)`` receives simulated seconds done and in total. Per room: avoid
    ``AVOID_SECONDS``, follow ``FOLLOW_SECONDS``, guard ``GUARD_SECONDS`` (short runs keep 100 rooms to minutes).
    """
    if rooms < 0:
        raise ValueError("rooms must be >= 0")
    wall0 = time.perf_counter()
    total = rooms * (AVOID_SECONDS + FOLLOW_SECONDS + GUARD_SECONDS) + sum(s.seconds for s in SCENARIOS)
    done = 0.0
    sim_wall = 0.0

    def tick(res: RunResult | None, secs: float, label: str) -> None:
        nonlocal done, sim_wall
        done += secs
        sim_wall += res.wall_time if res is not None else 0.0
        if progress is not None:
            progress(done, total, label)

    random_records = _random_runs(rooms, seed, tick)
    scenario_records = _scenario_runs(tick, seed)
    wall = time.perf_counter() - wall0
    report = {
        "rooms": rooms,
        "seed": seed,
        "params": "behaviours.Params() defaults (threshold 0.6 m, scan_angle 90 deg, speed 0.2 m/s)",
        "robot": {"footprint_radius_m": RobotConfig().footprint_radius, "max_linear": RobotConfig().max_linear},
        "seconds_per_room": {"avoid": AVOID_SECONDS, "follow": FOLLOW_SECONDS, "guard": GUARD_SECONDS},
        "follow_goal_m": FOLLOW_GOAL,
        "follow_tolerance": {"distance_m": FOLLOW_TOL, "bearing_deg": math.degrees(FOLLOW_BEARING_TOL)},
        "wall_time_s": round(wall, 2),
        "simulated_s": total,
        "random": random_records,
        "scenarios": scenario_records,
    }
    print(render_tables(report))
    if out_json is not None:
        Path(out_json).write_text(json.dumps(report, indent=1, allow_nan=False) + "\n")
    return 0
