"""Evaluation of the behaviour families (``seed``, ``improved``) in seeded random rooms and named scenarios.

Every run is the full closed loop of :func:`ld19.sim.loop.run` (sensor bytes, decoder, assembler, behaviour, base).
The behaviours are the registry's entries (:mod:`ld19.sim.registry`; the library's by default, a plug-in's by
name). Parameters are never tuned here: each entry's defaults (the JSON's ``params`` records each family's values
as run, read from the classes that define them), except that a ``Params`` with a ``footprint_radius`` field (the
improved family's) is told the robot's footprint radius, which the seed has no parameter for. The robot
is the default :class:`~ld19.sim.robot.RobotConfig` unless a run says otherwise. The metrics are those of
:mod:`ld19.sim.metrics`; random seeds name rooms (``random_room(seed)``) and the sensor noise of their runs.

Random rooms (:func:`~ld19.sim.rooms.random_room` seeds ``seed .. seed + rooms - 1``): each behaviour as its entry's
``trials`` say (:data:`ld19.sim.library.TOOLS`): avoid for 60 s with each footprint of 0.10, 0.30 and 0.45 m; follow (20
s) with a 0.1 m target at a gap of 0.1-0.6 m and a bearing within +-120 deg; guard (10 s) with one at 0.2-0.5 m within
+-180 deg; a behaviour without trials of its own for 20 s with no target. Thin-pole rooms
(:func:`~ld19.sim.rooms.pole_room`, the same seeds, a quarter as many): avoid with each footprint. Targets are drawn
from a generator seeded by ``(seed, room index)`` and redrawn when they would overlap an obstacle; every family meets
the same rooms and targets. The nearest thing may be a wall or a leg rather than the target: that is what the behaviours
really meet, and it shows in the results.

A behaviour that steers to a goal (an entry with ``goal`` set: goto) has no random-room runs: it is evaluated on the
seeded goal courses instead (:mod:`ld19.apps.goal_evaluation`), and only when named (``behaviour_names``), so the
default evaluation is the three behaviours' alone.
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
from ..sim.registry import BehaviourEntry, Trials, behaviour_registry
from ..sim.robot import RobotConfig
from ..sim.rooms import pole_room, random_room
from ..sim.scenarios import SCENARIOS, TARGET_RADIUS, Scenario, world_named
from ..sim.world import World
from .goal_evaluation import chosen_courses, goal_report
from .report import render_tables

__all__ = [
    "FAMILY_CHOICES",
    "QUICK_ROOMS",
    "QUICK_SCALE",
    "QUICK_SCENARIOS",
    "evaluated",
    "run_evaluation",
]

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


def evaluated(chosen: Sequence[str | BehaviourEntry] | None, families: Sequence[str]) -> list[BehaviourEntry]:
    """The entries an evaluation runs: for each of ``chosen`` (default: the library's behaviours that take no goal)
    given by name, its entries in ``families`` (all its own when it has none there: a plug-in's family); an entry as
    it is."""
    registry = behaviour_registry()
    out: list[BehaviourEntry] = []
    default = [n for n in registry.library if not registry.get(n).goal]
    for item in default if chosen is None else chosen:
        if isinstance(item, BehaviourEntry):
            out.append(item)
            continue
        found = registry.entries(item)
        out += [e for e in found if e.family in families] or list(found)
    return out


def _run(world: World, entry: BehaviourEntry, secs: float, seed: int, **kw: Any) -> RunResult:
    robot = kw.pop("robot", None) or RobotConfig()
    params = entry.told(robot.footprint_radius)
    return run(world, entry, params=params, seconds=secs, seed=seed, robot=robot, **kw)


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


def _by_name(entries: Sequence[BehaviourEntry]) -> dict[str, Trials]:
    """Each behaviour's trials, from its first entry, in order (none for a behaviour that steers to a goal)."""
    out: dict[str, Trials] = {}
    for entry in (e for e in entries if not e.goal):
        out.setdefault(entry.name, entry.trials)
    return out


def _room_runs(
    kind: str, world: World, i: int, seed: int, entries: Sequence[BehaviourEntry], tick: Tick, scale: float
) -> list[dict[str, Any]]:
    """Every entry's runs in ``world`` (``kind`` "random", or "poles": only those whose trials say so), each
    ``scale`` times its usual length; the targets drawn per behaviour, the same for every family."""
    records: list[dict[str, Any]] = []
    room_seed = seed + i
    head = {"set": kind, "room": world.name, "room_seed": room_seed}
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), i, 0xE7A1]))
    targets = {n: _place(world, rng, *t.target) for n, t in _by_name(entries).items() if t.target is not None}
    for family in dict.fromkeys(e.family for e in entries):
        mine = (e for e in entries if e.family == family and not e.goal)
        for entry in (e for e in mine if kind == "random" or e.trials.poles):
            secs, target = entry.trials.seconds * scale, targets.get(entry.name)
            for fp in entry.trials.footprints:
                res = _run(world, entry, secs, room_seed, target=target, robot=RobotConfig(footprint_radius=fp))
                rec = head | {"family": family, "behaviour": entry.name, "footprint_radius_m": fp}
                records.append(rec | evaluate_run(res, entry))
                tick(res, secs, f"{family} {entry.name} {world.name}")
    return records


def _scenario_runs(
    scenarios: Sequence[Scenario], entries: Sequence[BehaviourEntry], tick: Tick, seed: int, scale: float
) -> list[dict[str, Any]]:
    records = []
    for named in scenarios:
        sc = dataclasses.replace(named, seconds=named.seconds * scale)
        for entry in (e for e in entries if e.name == sc.behaviour):
            world = world_named(sc.room)
            target, sensor = sc.target(world), sc.sensor or None
            res = _run(world, entry, sc.seconds, seed, target=target, robot=sc.robot, sensor=sensor)
            rec: dict[str, Any] = {"scenario": sc.name, "family": entry.family, "behaviour": sc.behaviour}
            rec |= {"room": sc.room, "seconds": sc.seconds, "shows": sc.shows}
            rec["footprint_radius_m"] = sc.robot.footprint_radius
            records.append(rec | evaluate_run(res, entry))
            tick(res, sc.seconds, f"{entry.family} {sc.name}")
    return records


def pole_rooms(rooms: int) -> int:
    """How many thin-pole rooms go with ``rooms`` random rooms: a quarter, rounded up."""
    return -(-rooms // 4)


def _total(entries: Sequence[BehaviourEntry], rooms: int, scenarios: Sequence[Scenario], scale: float) -> float:
    """The simulated seconds of the whole evaluation."""
    entries = [e for e in entries if not e.goal]
    per_room = sum(len(e.trials.footprints) * e.trials.seconds for e in entries)
    per_pole_room = sum(len(e.trials.footprints) * e.trials.seconds for e in entries if e.trials.poles)
    named = sum(s.seconds for s in scenarios for e in entries if e.name == s.behaviour)
    return scale * (rooms * per_room + pole_rooms(rooms) * per_pole_room + named)


def _header(entries: Sequence[BehaviourEntry], families: Sequence[str], scale: float) -> dict[str, Any]:
    """The report's description of what ran: families, their parameters in the rooms (footprint 0.10 m), speeds
    (m/s), the footprints (m), each behaviour's seconds per room and its targets (gap range m, bearing bound deg);
    the goal courses' parameters are their own (``goals``)."""
    first: dict[str, BehaviourEntry] = {}
    for entry in entries:
        first.setdefault(entry.family, entry)
    order = [f for f in families if f in first] + [f for f in first if f not in families]
    in_rooms = [f for f in order if any(e.family == f and not e.goal for e in entries)]
    trials = _by_name(entries)
    told = {f: first[f].told(RobotConfig().footprint_radius) for f in in_rooms}
    return {
        "families": order,
        "params": {f: repr(p) for f, p in told.items()},
        "speed_m_s": {f: getattr(p, "speed", None) for f, p in told.items()},
        "footprints_m": list(dict.fromkeys(fp for t in trials.values() for fp in t.footprints)),
        "seconds_per_room": {n: t.seconds * scale for n, t in trials.items()},
        "seconds_scale": scale,
        "targets": {n: t.target for n, t in trials.items() if t.target is not None} | {"radius_m": TARGET_RADIUS},
    }


def run_evaluation(
    rooms: int,
    seed: int,
    out_json: Path | None,
    progress: Progress | None = None,
    family: str = "seed",
    scenario_names: Sequence[str] | None = None,
    force: bool = False,
    seconds_scale: float = 1.0,
    behaviour_names: Sequence[str | BehaviourEntry] | None = None,
    course_names: Sequence[str] | None = None,
    jobs: int = 1,
) -> int:
    """Evaluate ``family`` (``seed``, ``improved`` or ``both``) in ``rooms`` random rooms, :func:`pole_rooms` thin-pole
    rooms and the named :data:`~ld19.sim.scenarios.SCENARIOS` of the behaviours evaluated (only those in
    ``scenario_names`` if given); print markdown tables, write ``out_json`` (every run listed) if given; return 0.
    ``behaviour_names`` are the behaviours (names or entries, see :func:`evaluated`; default: the library's), each run
    as its entry's ``trials`` say. ``progress(done_s, total_s, label)`` receives simulated seconds done and in total.
    ``seconds_scale`` (> 0) multiplies every run's simulated seconds (``--quick``: :data:`QUICK_SCALE`). An existing
    ``out_json`` is refused before the run unless ``force``; the file is published whole (the command line's output
    rule). A behaviour that steers to a goal runs on the goal courses ``course_names`` (``FAMILY-SEED``; ``None``:
    all), at their full time limits, listed under the report's ``goals``, driven by ``jobs`` worker processes (1: in
    this process; the same report either way, see :func:`~ld19.apps.goal_evaluation.goal_report`).
    """
    from .cli.safety import refuse_existing, safe_output

    if rooms < 0:
        raise LD19ValueError("rooms must be >= 0")
    if out_json is not None:
        refuse_existing(out_json, force=force)
    families = _families(family)
    entries = evaluated(behaviour_names, families)
    unknown = sorted(set(scenario_names or ()) - {s.name for s in SCENARIOS})
    if unknown or not 0 < seconds_scale <= 1e6:
        raise LD19ValueError(
            f"scenario_names {unknown} are not scenarios, or seconds_scale={seconds_scale!r} is not > 0"
        )
    scenarios = [s for s in SCENARIOS if scenario_names is None or s.name in scenario_names]
    steering = [e for e in entries if e.goal]
    chosen = chosen_courses(course_names) if steering else []
    wall0 = time.perf_counter()
    total = _total(entries, rooms, scenarios, seconds_scale) + len(steering) * sum(c.seconds for c in chosen)
    done = 0.0

    def tick(res: RunResult | None, secs: float, label: str) -> None:
        nonlocal done
        done += secs
        if progress is not None:
            progress(done, total, label)

    in_rooms = rooms if len(steering) < len(entries) else 0  # no room is built for goto alone
    records = [
        r
        for i in range(in_rooms)
        for r in _room_runs("random", random_room(seed + i), i, seed, entries, tick, seconds_scale)
    ]
    for i in range(pole_rooms(in_rooms)):
        records += _room_runs("poles", pole_room(seed + i), i, seed, entries, tick, seconds_scale)
    scenario_records = _scenario_runs(scenarios, entries, tick, seed, seconds_scale)
    goal_part = goal_report(steering, chosen, lambda secs, label: tick(None, secs, label), jobs) if steering else None
    head = _header(entries, families, seconds_scale)
    report = {"families": head.pop("families"), "rooms": in_rooms, "pole_rooms": pole_rooms(in_rooms), "seed": seed}
    report |= head | {
        "follow_goal_m": FOLLOW_GOAL,
        "follow_tolerance": {"distance_m": FOLLOW_TOL, "bearing_deg": math.degrees(FOLLOW_BEARING_TOL)},
        "wall_time_s": round(time.perf_counter() - wall0, 2),
        "simulated_s": total,
        "random": records,
        "scenarios": scenario_records,
    }
    if goal_part is not None:
        report["goals"] = goal_part
    print(render_tables(report, entries))
    if out_json is not None:
        with safe_output(out_json, force=force) as tmp:
            tmp.write_text(json.dumps(report, indent=1, allow_nan=False) + "\n")
    return 0
