"""The commands of the virtual LD19: ``demo``, ``evaluate`` and ``emulate`` (no hardware needed).

World frame REP-103 (metres, radians counter-clockwise); ``demo`` and ``evaluate`` count simulated seconds,
``emulate`` runs in real time.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .options import (
    add_behaviour,
    add_force,
    add_goal,
    add_hz,
    add_model,
    add_noise_seed,
    add_room,
    add_seconds,
    goal_for,
    number,
)
from .parser import Command
from .progress import ProgressBar
from .safety import stops_held

if TYPE_CHECKING:
    from ...io.pty import PtyLidar
    from ...sim import VirtualLD19

__all__ = ["DEMO", "EMULATE", "EVALUATE"]


def _demo_options(p: argparse.ArgumentParser) -> None:
    add_behaviour(
        p,
        "the behaviour driving the robot: avoid obstacles, follow the nearest object, guard (turn to face it), or "
        "goto (drive to --goal; the run ends there) (default: avoid)",
        default="avoid",
    )
    add_goal(p, "in the world frame of the virtual room (--room), where the robot starts at its start pose")
    add_room(p)
    p.add_argument("--seconds", type=number("--seconds"), default=60.0, help="simulated seconds (default: 60)")
    add_noise_seed(p)
    p.add_argument("--out", default="ld19-demo.png", help="PNG picture to write (default: ld19-demo.png)")
    p.add_argument("--json", default=None, help="also write the summary as JSON to this file")
    add_force(p)


def _demo(args: argparse.Namespace) -> int:
    from ..demo import run_demo

    goal = goal_for(args.behaviour, args.goal)
    out = Path(args.out)
    out = out if out.suffix else out.with_name(out.name + ".png")  # what matplotlib would write
    return run_demo(
        behaviour=args.behaviour,
        room_name=args.room,
        seconds=args.seconds,
        seed=args.seed,
        out_png=out,
        out_json=Path(args.json) if args.json else None,
        progress=ProgressBar(),
        force=args.force,
        goal=goal,
    )


#: ``ld19 demo``: a closed-loop run on the virtual LD19, with a picture.
DEMO = Command("demo", "closed-loop demo on the virtual LD19 (no hardware needed)", _demo_options, _demo)


def _evaluate_options(p: argparse.ArgumentParser) -> None:
    from ..evaluate import FAMILY_CHOICES

    p.add_argument(
        "--rooms", type=number("--rooms"), default=None, help="random rooms per behaviour (default: 100, ~8 min)"
    )
    p.add_argument(
        "--scenarios",
        type=_scenario_names,
        default=None,
        metavar="all|none|NAME[,NAME...]",
        help="the named scenarios to run: all (the default: 28 runs, about a minute per family), none, or names "
        "separated by commas (a wrong name lists them all)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a quick look (well under a minute): 1 random room and one named scenario per behaviour, each run a "
        "quarter as long (--rooms and --scenarios still apply); goto: one goal course of each kind, at its full time "
        "limit",
    )
    p.add_argument(
        "--seed",
        type=number("--seed"),
        default=0,
        help="random seed of the first room; room i has seed + i, which also seeds its sensor noise (default: 0)",
    )
    p.add_argument(
        "--json",
        default="ld19-evaluation.json",
        help="JSON file to write the results to (default: ld19-evaluation.json in the current directory)",
    )
    p.add_argument(
        "--behaviours",
        "--behaviors",
        type=_behaviour_names,
        default=None,
        metavar="NAME[,NAME...]",
        help="the behaviours to evaluate, separated by commas: the library's (the default: avoid, follow, guard; "
        "goto, which steers to a goal, runs on the seeded goal courses instead of the rooms: about 120 courses, "
        "minutes) or an installed plug-in's (run in its own family when it has none of --family)",
    )
    p.add_argument(
        "--family",
        default="seed",
        choices=list(FAMILY_CHOICES),
        help="behaviour family: seed (the seed robot's exact behaviours), improved (behaviours.improved), or both "
        "side by side (default: seed)",
    )
    p.add_argument(
        "--kinds",
        type=_course_kinds,
        default=None,
        metavar="KIND[,KIND...]",
        help="goto: only the goal courses of these kinds, separated by commas (poles, office, utrap, forest, behind, "
        "inside; default: all; with --quick the first of each)",
    )
    p.add_argument(
        "--jobs",
        type=number("--jobs"),
        default=None,
        metavar="N",
        help="goto: drive the goal courses in N worker processes, the same results as one (default: the cores this "
        "process may use)",
    )
    add_force(p)


def _listed(text: str, known: Sequence[str], what: str) -> tuple[str, ...]:
    """Names separated by commas, each one of ``known``; a wrong one is refused, listing ``what`` is expected."""
    names = tuple(n.strip() for n in text.split(","))
    unknown = [n for n in names if n not in known]
    if unknown:
        raise argparse.ArgumentTypeError(f"{', '.join(map(repr, unknown))}: expected {what} among {', '.join(known)}")
    return names


def _course_kinds(text: str) -> tuple[str, ...]:
    """``--kinds``: names of :data:`ld19.sim.courses.FAMILIES`, separated by commas (a wrong one lists them)."""
    from ...sim.courses import FAMILIES

    return _listed(text, tuple(FAMILIES), "kinds")


def _jobs(args: argparse.Namespace) -> int:
    """``--jobs``, or the cores this process may use (all the machine's where that is not known)."""
    import os

    if args.jobs is not None:
        return int(args.jobs)
    affinity = getattr(os, "sched_getaffinity", None)
    return len(affinity(0)) if affinity is not None else os.cpu_count() or 1


def _scenario_names(text: str) -> tuple[str, ...] | None:
    """``--scenarios``: ``all`` (``None``), ``none`` (``()``) or names of :data:`ld19.sim.scenarios.SCENARIOS`."""
    from ...sim.scenarios import SCENARIOS

    if text in ("all", "none"):
        return None if text == "all" else ()
    return _listed(text, tuple(s.name for s in SCENARIOS), "all, none or names")


def _behaviour_names(text: str) -> tuple[str, ...]:
    """``--behaviours``: names of the registry's behaviours, separated by commas (a wrong one lists them)."""
    from ...sim.registry import behaviour_registry

    return _listed(text, tuple(behaviour_registry().names), "names")


def _evaluate(args: argparse.Namespace) -> int:
    from ..evaluate import QUICK_ROOMS, QUICK_SCALE, QUICK_SCENARIOS, run_evaluation
    from ..goal_evaluation import QUICK_COURSES, kind_courses

    if args.kinds is not None:
        course_names: tuple[str, ...] | None = kind_courses(args.kinds, quick=args.quick)
    else:
        course_names = QUICK_COURSES if args.quick else None
    rooms = args.rooms if args.rooms is not None else QUICK_ROOMS if args.quick else 100
    scenarios = args.scenarios if args.scenarios is not None or not args.quick else QUICK_SCENARIOS
    return run_evaluation(
        rooms=rooms,
        seed=args.seed,
        out_json=Path(args.json),
        progress=ProgressBar(),
        family=args.family,
        force=args.force,
        scenario_names=scenarios,
        seconds_scale=QUICK_SCALE if args.quick else 1.0,
        behaviour_names=args.behaviours,
        course_names=course_names,
        jobs=_jobs(args),
    )


#: ``ld19 evaluate``: every behaviour over the scenarios, as metrics tables.
EVALUATE = Command(
    "evaluate",
    "evaluate the behaviours over many random rooms and named scenarios (default 100 rooms: minutes)",
    _evaluate_options,
    _evaluate,
    description="Run avoid, follow and guard (or --behaviours) in closed loop in --rooms random rooms each, and "
    "the named scenarios, and write the results as JSON. The default of 100 rooms takes about 8 minutes per family on "
    "2 cores; the time grows with --rooms.",
)


def _emulate_options(p: argparse.ArgumentParser) -> None:
    from ...sim.registry import behaviour_registry

    add_model(p)
    add_room(p)
    add_hz(p)
    add_noise_seed(p)
    p.add_argument(
        "--drive",
        default=None,
        metavar="|".join((*behaviour_registry().names, "path:FILE")),
        help="move the robot the sensor sits on: closed loop on a behaviour (its commands drive a simulated base "
        "from the scans the sensor sends), or path:FILE, lines of 'time_s x_m y_m yaw_rad' (world frame) followed "
        "exactly; the pose is printed on stderr each second (default: the robot stands still)",
    )
    add_goal(p, "in the world frame of the virtual room (--room), for --drive goto")
    p.add_argument("--link", default=None, help="path of the symlink to create (default: a temporary ttyLD19)")
    add_seconds(p)


def _emulate(args: argparse.Namespace) -> int:
    from ...io.pty import PtyLidar
    from ...protocol import get_model

    goal_for(args.drive, args.goal, "--drive")  # before the port opens
    # The port first, its path printed at once; the simulator is built and warmed up after (a reader that opens
    # the port meanwhile waits for its first bytes), so a program started right after this line finds the port.
    pty = PtyLidar(lambda: _emulated_sensor(args), link=args.link, baud=get_model(args.model).baud)
    try:  # from the first line on, a stop (Ctrl-C, SIGTERM, SIGHUP) is the normal end, link removed
        print(pty.open(), flush=True)
        with stops_held():  # pty.start() loads the compiled ray caster
            pty.start()
        moving = "" if args.drive is None else f", robot driven by {args.drive}"
        print(
            f"virtual {args.model} in room {args.room!r} at {pty.sensor.scan_hz:g} Hz{moving} on {pty.path} -> "
            f"{pty.slave_path} (Ctrl-C to stop)",
            file=sys.stderr,
        )
        _emulate_until(pty, args.seconds, args.drive is not None)
    except KeyboardInterrupt:
        pass
    finally:
        pty.stop()
    return 0


def _emulated_sensor(args: argparse.Namespace) -> VirtualLD19:
    """The virtual sensor the options describe: standing still, or driven (``--drive``)."""
    from ...sim import VirtualLD19, room
    from ...sim.drive import DrivenLD19, parse_drive

    world = room(args.room)
    options = {"model": args.model, "scan_hz": args.hz, "seed": args.seed, "keep_truth": False}
    drive = None if args.drive is None else parse_drive(args.drive)
    return VirtualLD19(world, **options) if drive is None else DrivenLD19(world, drive, goal=args.goal, **options)


def _emulate_until(pty: PtyLidar, seconds: float | None, report: bool) -> None:
    """Wait ``seconds`` (``None``: forever); with a moving robot print its pose on stderr once a second."""
    end = math.inf if seconds is None else time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        time.sleep(min(left, 1.0))
        if report:
            with pty.lock:
                t, (x, y, yaw) = pty.sensor.time, pty.sensor.pose
            print(f"t={t:.1f} s pose x={x:+.3f} m y={y:+.3f} m yaw={math.degrees(yaw):+.1f} deg", file=sys.stderr)
            sys.stderr.flush()


#: ``ld19 emulate``: the virtual LD19 on a pseudo-terminal, as a stand-in serial port.
EMULATE = Command("emulate", "run the virtual LD19 on a pseudo-terminal and print its path", _emulate_options, _emulate)
