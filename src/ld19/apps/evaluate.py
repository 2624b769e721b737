"""Evaluation of the behaviour families (``seed``, ``improved``) in seeded random rooms and named scenarios.

Every run is the full closed loop of :func:`ld19.sim.loop.run` (sensor bytes, decoder, assembler, behaviour, base).
Parameters are never tuned here: each family's defaults, ``behaviours.registry.PARAMS[family]()`` (the JSON's
``params`` records each family's values as run, read from the classes that define them), except that the improved
family is told the robot's footprint radius (``footprint_radius``), which the seed has no parameter for. The robot
is the default :class:`~ld19.sim.robot.RobotConfig` unless a run says otherwise. The metrics are those of
:mod:`ld19.sim.metrics`; random seeds name rooms (``random_room(seed)``) and the sensor noise of their runs.

Random rooms (:func:`~ld19.sim.rooms.random_room` seeds ``seed .. seed + rooms - 1``): avoid with each footprint of
:data:`FOOTPRINTS`; follow with a 0.1 m target at a gap of 0.1-0.6 m and a bearing within +-120 deg; guard with one
at 0.2-0.5 m within +-180 deg. Thin-pole rooms (:func:`~ld19.sim.rooms.pole_room`, the same seeds, a quarter as
many): avoid with each footprint. Targets are drawn from a generator seeded by ``(seed, room index)`` and redrawn
when they would overlap an obstacle; every family meets the same rooms and targets. The nearest thing may be a wall
or a leg rather than the target: that is what the behaviours really meet, and it shows in the results.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Final

import numpy as np

import behaviours

from ..errors import LD19ValueError
from ..sim.loop import Progress, RunResult, TargetMotion, run
from ..sim.metrics import FOLLOW_BEARING_TOL, FOLLOW_GOAL, FOLLOW_TOL, evaluate_run
from ..sim.robot import RobotConfig
from ..sim.rooms import pole_room, random_room
from ..sim.scenarios import SCENARIOS, TARGET_RADIUS, Scenario, world_named
from ..sim.world import World
from .report import render_tables

__all__ = [
    "AVOID_SECONDS",
    "FAMILY_CHOICES",
    "FOLLOW_SECONDS",
    "FOOTPRINTS",
    "GUARD_SECONDS",
    "QUICK_ROOMS",
    "QUICK_SCALE",
    "QUICK_SCENARIOS",
    "run_evaluation",
]

AVOID_SECONDS: Final = 60.0  #: simulated seconds of each random-room avoid run
FOLLOW_SECONDS: Final = 20.0  #: simulated seconds of each random-room follow run
GUARD_SECONDS: Final = 10.0  #: simulated seconds of each random-room guard run
FOOTPRINTS: Final = (0.10, 0.30, 0.45)  #: m, the footprint radii of the random-room avoid runs
FOLLOW_TARGETS: Final = ((0.1, 0.6), 120.0)  #: gap range (m) and bearing bound (deg) of follow's targets
GUARD_TARGETS: Final = ((0.2, 0.5), 180.0)  #: the same for guard
FAMILY_CHOICES: Final = (*behaviours.FAMILIES, "both")  #: ``--family``: one family, or every one side by side
#: ``--quick``: random rooms (each with its pole room)
QUICK_ROOMS: Final = 1
#: ``--quick``: the named scenarios, one per behaviour
QUICK_SCENARIOS: Final = ("avoid-table-legs", "follow-0.4-ahead", "guard-30deg")
#: ``--quick``: every run this fraction of its usual simulated seconds
QUICK_SCALE: Final = 0.25

Tick = Callable[[RunResult | None, float, str], None]


def _families(family: str) -> tuple[str, ...]:
    if family not in FAMILY_CHOICES:
        raise LD19ValueError(f"family must be one of {', '.join(FAMILY_CHOICES)}, got {family!r}")
    return tuple(behaviours.FAMILIES) if family == "both" else (family,)


def family_params(family: str, robot: RobotConfig) -> Any:
    """The family's default parameters, told the robot's footprint radius if the family has such a parameter."""
    cls = behaviours.registry.PARAMS[family]
    names = {f.name for f in dataclasses.fields(cls)}
    return cls(footprint_radius=robot.footprint_radius) if "footprint_radius" in names else cls()


def _run(world: World, family: str, behaviour: str, secs: float, seed: int, **kw: Any) -> RunResult:
    robot = kw.pop("robot", None) or RobotConfig()
    params = family_params(family, robot)
    return run(world, behaviour, family=family, params=params, seconds=secs, seed=seed, robot=robot, **kw)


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


def _room_runs(
    kind: str, world: World, i: int, seed: int, families: Sequence[str], tick: Tick, scale: float
) -> list[dict[str, Any]]:
    """Avoid with every footprint in ``world``, then (``kind`` "random" only, not "poles") follow and guard; each
    run ``scale`` times its usual length."""
    records: list[dict[str, Any]] = []
    room_seed = seed + i
    head = {"set": kind, "room": world.name, "room_seed": room_seed}
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), i, 0xE7A1]))
    follow_t = _place(world, rng, *FOLLOW_TARGETS)
    guard_t = _place(world, rng, *GUARD_TARGETS)
    for family in families:
        jobs: list[tuple[str, float, TargetMotion | None, float]] = [
            ("avoid", AVOID_SECONDS * scale, None, fp) for fp in FOOTPRINTS
        ]
        if kind == "random":
            jobs += [
                ("follow", FOLLOW_SECONDS * scale, follow_t, 0.10),
                ("guard", GUARD_SECONDS * scale, guard_t, 0.10),
            ]
        for behaviour, secs, target, fp in jobs:
            res = _run(world, family, behaviour, secs, room_seed, target=target, robot=RobotConfig(footprint_radius=fp))
            rec = head | {"family": family, "behaviour": behaviour, "footprint_radius_m": fp}
            records.append(rec | evaluate_run(res))
            tick(res, secs, f"{family} {behaviour} {world.name}")
    return records


def _scenario_runs(
    scenarios: Sequence[Scenario], families: Sequence[str], tick: Tick, seed: int, scale: float
) -> list[dict[str, Any]]:
    records = []
    for named in scenarios:
        sc = dataclasses.replace(named, seconds=named.seconds * scale)
        for family in families:
            world = world_named(sc.room)
            target, sensor = sc.target(world), sc.sensor or None
            res = _run(world, family, sc.behaviour, sc.seconds, seed, target=target, robot=sc.robot, sensor=sensor)
            rec: dict[str, Any] = {"scenario": sc.name, "family": family, "behaviour": sc.behaviour, "room": sc.room}
            rec |= {"seconds": sc.seconds, "shows": sc.shows, "footprint_radius_m": sc.robot.footprint_radius}
            records.append(rec | evaluate_run(res))
            tick(res, sc.seconds, f"{family} {sc.name}")
    return records


def pole_rooms(rooms: int) -> int:
    """How many thin-pole rooms go with ``rooms`` random rooms: a quarter, rounded up."""
    return -(-rooms // 4)


def run_evaluation(
    rooms: int,
    seed: int,
    out_json: Path | None,
    progress: Progress | None = None,
    family: str = "seed",
    scenario_names: Sequence[str] | None = None,
    force: bool = False,
    seconds_scale: float = 1.0,
) -> int:
    """Evaluate ``family`` (``seed``, ``improved`` or ``both``) in ``rooms`` random rooms, :func:`pole_rooms` thin-pole
    rooms and the named :data:`~ld19.sim.scenarios.SCENARIOS` (only those in ``scenario_names`` if given); print
    markdown tables, write ``out_json`` (every run listed) if given; return 0. ``progress(done_s, total_s, label)``
    receives simulated seconds done and in total. ``seconds_scale`` (> 0) multiplies every run's simulated seconds
    (``--quick``: :data:`QUICK_SCALE`). An existing ``out_json`` is refused before the run unless ``force``; the file
    is published whole (the command line's output rule).
    """
    from .cli.safety import refuse_existing, safe_output

    if rooms < 0:
        raise LD19ValueError("rooms must be >= 0")
    if out_json is not None:
        refuse_existing(out_json, force=force)
    families = _families(family)
    unknown = sorted(set(scenario_names or ()) - {s.name for s in SCENARIOS})
    if unknown or not 0 < seconds_scale <= 1e6:
        raise LD19ValueError(
            f"scenario_names {unknown} are not scenarios, or seconds_scale={seconds_scale!r} is not > 0"
        )
    scenarios = [s for s in SCENARIOS if scenario_names is None or s.name in scenario_names]
    wall0 = time.perf_counter()
    per_room = len(FOOTPRINTS) * AVOID_SECONDS + FOLLOW_SECONDS + GUARD_SECONDS
    total = (
        len(families)
        * seconds_scale
        * (rooms * per_room + pole_rooms(rooms) * len(FOOTPRINTS) * AVOID_SECONDS + sum(s.seconds for s in scenarios))
    )
    done = 0.0

    def tick(res: RunResult | None, secs: float, label: str) -> None:
        nonlocal done
        done += secs
        if progress is not None:
            progress(done, total, label)

    records = [
        r
        for i in range(rooms)
        for r in _room_runs("random", random_room(seed + i), i, seed, families, tick, seconds_scale)
    ]
    for i in range(pole_rooms(rooms)):
        records += _room_runs("poles", pole_room(seed + i), i, seed, families, tick, seconds_scale)
    scenario_records = _scenario_runs(scenarios, families, tick, seed, seconds_scale)
    report = {
        "families": list(families),
        "rooms": rooms,
        "pole_rooms": pole_rooms(rooms),
        "seed": seed,
        "params": {f: repr(family_params(f, RobotConfig())) for f in families},
        "speed_m_s": {f: family_params(f, RobotConfig()).speed for f in families},
        "footprints_m": list(FOOTPRINTS),
        "seconds_per_room": {
            "avoid": AVOID_SECONDS * seconds_scale,
            "follow": FOLLOW_SECONDS * seconds_scale,
            "guard": GUARD_SECONDS * seconds_scale,
        },
        "seconds_scale": seconds_scale,
        "targets": {"follow": FOLLOW_TARGETS, "guard": GUARD_TARGETS, "radius_m": TARGET_RADIUS},
        "follow_goal_m": FOLLOW_GOAL,
        "follow_tolerance": {"distance_m": FOLLOW_TOL, "bearing_deg": math.degrees(FOLLOW_BEARING_TOL)},
        "wall_time_s": round(time.perf_counter() - wall0, 2),
        "simulated_s": total,
        "random": records,
        "scenarios": scenario_records,
    }
    print(render_tables(report))
    if out_json is not None:
        with safe_output(out_json, force=force) as tmp:
            tmp.write_text(json.dumps(report, indent=1, allow_nan=False) + "\n")
    return 0
