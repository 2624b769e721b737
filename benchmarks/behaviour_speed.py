"""Per-call cost of the behaviours beside the original node's callback, and the robot's whole step.

    python benchmarks/behaviour_speed.py [--rounds 7] [--big 100000]

All in one process, best of ``--rounds`` rounds, on the scans of ``behaviour_scans.py`` (a sinusoidal room with a
post); in section 1 each behaviour's rounds are interleaved with the original node's (:func:`race`), so that a load
that comes and goes falls on both:

Times are this thread's CPU time (``time.thread_time``), so the waits of a busy machine are not counted.

1. per call (us) on a 450-point ``ld19.Scan`` (LD19) and a 2000-beam LaserScan (STL-27L size): the original node's
   callback restated in plain numpy (``OriginalNode``, on the same ranges as a Python list), the seed family and
   ``behaviours.improved``, each behaviour with the ratio to the original's same mode;
2. goto of both families (``behaviours.goto``, ``behaviours.improved.goto``, the goal 2 m ahead and 0.5 m to the
   left) on the same scans, with the ratio to the original node's avoid (issue 27's target: improved at most 10x);
3. the improved family on a LaserScan of ``--big`` ranges (ms per call; target: under 50 ms for 100,000);
4. the robot's step: the bytes of one revolution -> ``Stream.feed`` -> behaviour -> twist, for each behaviour of
   both families, for an LD19 (450 points) and an STL-27L (2160 points) at 10 Hz, per step (us) and as a share of
   the scan period (0.1 s).

Each behaviour runs from the state its previous call on the same scan returned (the seed avoid from ``None``:
with its state it would sit out the timed turn the scan starts), ``now`` advancing 0.1 s a call.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import timeit
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import behaviour_scans as bs
import behaviours
import ld19
from behaviours.registry import FAMILIES, PARAMS

MODES = {"avoid": 1, "follow": 2, "guard": 3}


def best_us(fn: Callable[[], object], rounds: int) -> float:
    """The best of ``rounds`` rounds of ``fn``'s CPU time per call (us; this thread's, so time spent waiting for a
    busy machine's cores is not counted); each round is about 0.1 s of calls."""
    return race([fn], rounds)[0]


def race(fns: list[Callable[[], object]], rounds: int) -> list[float]:
    """The best round's CPU time per call (us, this thread's) of each of ``fns``, their rounds interleaved (one
    round of each in turn, ``rounds`` times; about 0.05 s of calls a round), so that a load that comes and goes
    on a shared machine falls on all of them alike and their ratios hold."""
    timers = [timeit.Timer(fn, timer=time.thread_time) for fn in fns]
    numbers = [max(1, t.autorange()[0] // 4) for t in timers]
    best = [math.inf] * len(fns)
    for _ in range(rounds):
        for k, (t, number) in enumerate(zip(timers, numbers, strict=True)):
            best[k] = min(best[k], t.timeit(number) / number * 1e6)
    return best


def stepper(family: str, name: str, scan: Any) -> Callable[[], object]:
    """A call of ``family``'s ``name`` on ``scan`` from the state its last call returned (see the module)."""
    fn = FAMILIES[family][name]
    params = PARAMS[family]()
    box: dict[str, Any] = {"t": 0.0, "state": None}
    keep = not (family == "seed" and name == "avoid")

    def call() -> object:
        box["t"] += 0.1
        twist, state = fn(scan, box["state"], now=box["t"], params=params)
        if keep:
            box["state"] = state
        return twist

    call()
    return call


def original(name: str, scan: Any) -> Callable[[], object]:
    """A call of the original node's callback in ``name``'s mode on ``scan``'s ranges (a Python list)."""
    if hasattr(scan, "ranges"):
        ranges, inc = np.asarray(scan.ranges, dtype=np.float64).tolist(), float(scan.angle_increment)
    else:
        ranges, inc = scan.range.tolist(), 2 * math.pi / len(scan.range)
    node = bs.OriginalNode(MODES[name])

    def call() -> object:
        node.timestamp = 0.0  # no timed turn in progress: the node looks at every scan, as the seed avoid above
        node.callback(ranges, inc)
        return node.published

    return call


def per_call(rounds: int) -> None:
    """Section 1: per-call costs and ratios, each behaviour raced against the original's same mode."""
    scans = {"450-point ld19.Scan (LD19)": bs.ld19_scan("LD19"), "2000-beam LaserScan (STL-27L)": bs.laserscan()}
    for label, scan in scans.items():
        print(f"\n{label}: us per call (ratio to the original node's same behaviour, measured beside it)")
        rows: dict[str, list[str]] = {"original node": [], **{family: [] for family in FAMILIES}}
        for name in MODES:
            times = race([original(name, scan)] + [stepper(f, name, scan) for f in FAMILIES], rounds)
            rows["original node"].append(f"{name} {times[0]:8.1f}        ")
            for family, us in zip(FAMILIES, times[1:], strict=True):
                rows[family].append(f"{name} {us:8.1f} ({us / times[0]:5.2f}x)")
        for family, cells in rows.items():
            print(f"  {family:15} " + "  ".join(cells))


GOTO_GOAL = (2.0, 0.5)
"""m, robot frame: goto's goal in the benchmark (ahead and to the left, beyond the room's post)."""


def goto_stepper(family: str, scan: Any) -> Callable[[], object]:
    """A call of ``family``'s goto on ``scan`` toward :data:`GOTO_GOAL` from the state its last call returned."""
    fn = behaviours.improved.goto if family == "improved" else behaviours.goto
    params = PARAMS[family]()
    box: dict[str, Any] = {"t": 0.0, "state": None}

    def call() -> object:
        box["t"] += 0.1
        twist, box["state"] = fn(scan, box["state"], now=box["t"], goal=GOTO_GOAL, params=params)
        return twist

    call()
    return call


def per_call_goto(rounds: int) -> None:
    """Section 2: goto's per-call cost and its ratio to the original node's avoid on the same scan."""
    scans = {"450-point ld19.Scan (LD19)": bs.ld19_scan("LD19"), "2000-beam LaserScan (STL-27L)": bs.laserscan()}
    print("\ngoto: us per call (ratio to the original node's avoid on the same scan)")
    for label, scan in scans.items():
        base = best_us(original("avoid", scan), rounds)
        cells = []
        for family in FAMILIES:
            us = best_us(goto_stepper(family, scan), rounds)
            cells.append(f"{family} {us:8.1f} ({us / base:4.2f}x)")
        print(f"  {label:30} original avoid {base:8.1f}   " + "  ".join(cells))


def big(rounds: int, n: int) -> None:
    """Section 3: the improved family on ``n`` ranges (the room, finely sampled)."""
    lasers = bs.laserscan(2000)
    angle = -math.pi + 2 * math.pi * np.arange(n) / n
    idx = np.round((angle + math.pi) / lasers.angle_increment).astype(int) % 2000
    scan = SimpleNamespace(ranges=np.asarray(lasers.ranges)[idx], angle_increment=2 * math.pi / n, angle_min=-math.pi)
    print(f"\n{n} ranges: ms per call")
    for family in FAMILIES:
        cells = [f"{name} {best_us(stepper(family, name, scan), min(rounds, 3)) / 1e3:7.2f}" for name in MODES]
        print(f"  {family:15} " + "  ".join(cells))


def robot_step(rounds: int, turns: int = 50) -> None:
    """Section 4: bytes of a revolution -> Stream.feed -> behaviour -> twist, ``turns`` revolutions a round."""
    print("\nrobot step, bytes of one revolution -> Stream.feed -> behaviour -> twist: us per step (% of 0.1 s)")
    for model in ("LD19", "STL-27L"):
        warm, revs = bs.turns(model, turns)
        print(f"  {model:8} Stream.feed alone {_step_us(model, warm, revs, None, rounds):8.1f}")
        for family in FAMILIES:
            cells = []
            for name in MODES:
                us = _step_us(model, warm, revs, (family, name), rounds)
                cells.append(f"{name} {us:8.1f} ({us / 1e3:5.2f} %)")
            print(f"  {model:8} {family:17} " + "  ".join(cells))


def _step_us(model: str, warm: bytes, revs: list[bytes], which: tuple[str, str] | None, rounds: int) -> float:
    """The best round's CPU time per robot step (us, this thread's): a fresh stream fed the warm-up, then each
    revolution's bytes in turn, each scan it returns given to the behaviour (from the state its last call
    returned)."""
    fn = None if which is None else FAMILIES[which[0]][which[1]]
    params = None if which is None else PARAMS[which[0]]()
    best = math.inf
    for _ in range(rounds):
        stream = ld19.Stream(model)
        stream.feed(warm)
        state, now, steps = None, 0.0, 0
        t0 = time.thread_time()
        for data in revs:
            for scan in stream.feed(data):
                steps += 1
                if fn is not None:
                    now += 0.1
                    _twist, state = fn(scan, state, now=now, params=params)
        seconds = time.thread_time() - t0
        if steps < len(revs) - 1:
            raise RuntimeError(f"{model}: {steps} scans from {len(revs)} revolutions")
        best = min(best, seconds / steps)
    return best * 1e6


def build_parser() -> argparse.ArgumentParser:
    """The command line: ``--rounds`` per figure, ``--big`` ranges for the linear-cost row, ``--only goto``."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--big", type=int, default=100_000)
    parser.add_argument("--only", choices=["goto"], default=None)
    return parser


def main() -> int:
    """Run the four sections and print their tables (``--only goto``: the goto section alone)."""
    args = build_parser().parse_args()
    print(f"behaviours {behaviours.__file__}, numpy {np.__version__}, {time.strftime('%Y-%m-%d %H:%M UTC')}")
    per_call_goto(args.rounds)
    if args.only == "goto":
        return 0
    per_call(args.rounds)
    big(args.rounds, args.big)
    robot_step(args.rounds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
