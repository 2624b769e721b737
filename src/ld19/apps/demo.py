"""The demo: one closed-loop run of a behaviour in a built-in room, a printed summary, a PNG and an optional JSON.

The behaviour is a registry entry (:mod:`ld19.sim.registry`: by name the seed family's for the library's, or a
plug-in's) with its default parameters, and its target the entry's ``demo_target``. World frame REP-103 (m,
rad); simulated seconds. For follow a leg-sized target (r = 0.1 m) stands with its near surface 0.4 m straight
ahead of the start (centre 0.5 m); for guard 0.3 m away, 30 degrees to the left.
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

from ..sim.loop import Progress, RunResult, TargetMotion, run
from ..sim.registry import BehaviourEntry, resolve
from ..sim.world import World, room

__all__ = ["demo_target", "format_summary", "run_demo"]

PLOT_HINT = "matplotlib is not installed: pip install matplotlib to draw the PNG"


def demo_target(behaviour: str | BehaviourEntry, world: World) -> TargetMotion | None:
    """The demo's target for ``behaviour`` in ``world`` (its entry's ``demo_target``, placed from the start pose),
    or None (avoid's)."""
    entry = resolve(behaviour)
    return None if entry.demo_target is None else entry.demo_target(world)


def format_summary(result: RunResult, wall_time: float) -> str:
    """A few lines: counts, distance driven (m), collisions, wall time (s) and the final target geometry."""
    lines = [
        f"{result.behaviour} in room {result.world.name!r}: {result.seconds:g} simulated s in {wall_time:.1f} s wall",
        f"scans {result.scans}  packets {result.packets}  CRC errors {result.crc_errors}  lost {result.lost_packets}",
        f"distance driven {result.distance:.2f} m  collisions {result.collision_count}"
        + (f" (first at {result.first_collision_time:.1f} s)" if result.first_collision_time is not None else ""),
    ]
    if result.target_distance is not None and result.target_bearing is not None:
        d, b = float(result.target_distance[-1]), math.degrees(float(result.target_bearing[-1]))
        lines.append(f"target: final distance {d:.3f} m (nearest surface), bearing {b:+.1f} deg")
    return "\n".join(lines)


def run_demo(
    behaviour: str | BehaviourEntry,
    room_name: str,
    seconds: float,
    seed: int,
    out_png: Path,
    out_json: Path | None,
    progress: Progress | None = None,
    force: bool = False,
) -> int:
    """Run ``behaviour`` for ``seconds`` simulated s in built-in room ``room_name``, the sensor's noise drawn from
    random seed ``seed``.

    Prints the summary, writes ``out_png`` (world-frame picture: room, path, last scan, summary box) and, if given,
    ``out_json`` (:meth:`RunResult.summary` plus the wall time). ``progress(done_s, total_s, label)`` is called about
    once a simulated second. Returns 0, or 2 when matplotlib is missing (the summary and JSON are still produced).
    Both files are written by the command line's output rule: an existing one is refused, before the run, unless
    ``force``; each is published whole.
    """
    from .cli.safety import refuse_existing, safe_output

    entry = resolve(behaviour)
    for path in (out_png, out_json):
        if path is not None:
            refuse_existing(path, force=force)
    wall0 = time.perf_counter()
    world = room(room_name)
    result = run(world, entry, seconds=seconds, seed=seed, target=demo_target(entry, world), progress=progress)
    text = format_summary(result, time.perf_counter() - wall0)
    summary: dict[str, Any] = result.summary()
    status = 0
    if importlib.util.find_spec("matplotlib") is None:
        print(text)
        print(PLOT_HINT, file=sys.stderr)
        status = 2
    else:
        with safe_output(out_png, force=force) as tmp:
            _plot(result, tmp, entry, room_name, seed, text)
        text = format_summary(result, time.perf_counter() - wall0)
        print(text)
        print(f"wrote {out_png}")
    summary["wall_time_s"] = round(time.perf_counter() - wall0, 3)
    if out_json is not None:
        with safe_output(out_json, force=force) as tmp:
            tmp.write_text(json.dumps(summary, indent=1) + "\n")
        print(f"wrote {out_json}")
    return status


def _plot(result: RunResult, path: Path, entry: BehaviourEntry, room_name: str, seed: int, text: str) -> None:
    """The demo's picture of ``result`` at ``path`` (world frame REP-103, metres)."""
    from .plot import plot_run

    target = result.target
    targets = [] if result.target_xy is None or target is None else [(*result.target_xy[-1], target.radius)]
    plot_run(
        result.world,
        result.path,
        path,
        last_scan_xy=result.last_scan_xy,
        footprint_radius=result.robot.footprint_radius,
        collisions=result.collision_xy,
        targets=[(float(x), float(y), float(r)) for x, y, r in targets],
        title=f"ld19 closed loop: {entry.name} in {room_name!r} (noise seed {seed}, the {entry.family} family's "
        "defaults)",
        summary=text,
    )
