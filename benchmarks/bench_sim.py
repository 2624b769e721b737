"""Speed of the virtual LD19: numba compile/load time and simulated seconds per wall second.

Run: ``python benchmarks/bench_sim.py``. Compile times are measured in fresh subprocesses, once with an empty
numba cache directory (a true first compile) and once reusing it (``cache=True`` loads the machine code).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

_PROBE = (
    "import time; t = time.perf_counter(); import ld19.sim.raycast as r; r.warm_up(); print(time.perf_counter() - t)"
)


def compile_times() -> tuple[float, float]:
    """(first compile, cached load) in seconds, numba import included, each in a fresh interpreter."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = float(
            subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True).stdout
        )
        warm = float(
            subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True).stdout
        )
    return cold, warm


def generation(world_name: str, seconds: float, **options: float) -> tuple[float, int]:
    """Wall time to generate ``seconds`` of device time in one world, and the number of bytes."""
    from ld19.sim import VirtualLD19, random_room, room
    from ld19.sim.raycast import warm_up

    warm_up()
    world = random_room(0, n_boxes=(8, 8), n_circles=(8, 8)) if world_name == "random" else room(world_name)
    sensor = VirtualLD19(world, **options)  # type: ignore[arg-type]
    t = time.perf_counter()
    data = sensor.advance(seconds)
    return time.perf_counter() - t, len(data)


def chunked(seconds: float, dt: float) -> float:
    """Wall time to generate ``seconds`` in steps of ``dt`` (a closed loop at 1/dt Hz)."""
    from ld19.sim import VirtualLD19, room

    sensor = VirtualLD19(room("default"))
    sensor.advance(0.1)
    t = time.perf_counter()
    for _ in range(round(seconds / dt)):
        sensor.advance(dt)
    return time.perf_counter() - t


def main() -> None:
    cold, warm = compile_times()
    print(f"numba kernel: first compile {cold:.2f} s, load from cache {warm:.2f} s (numba import included)")
    for name, opts in (
        ("default", {}),
        ("random", {}),
        ("open", {}),
        ("default", {"bit_error_rate": 1e-4, "packet_loss": 0.01, "health_hz": 1.0}),
    ):
        wall, n = generation(name, 100.0, **opts)
        print(f"100 s of LD19 in {name!r} {opts or ''}: {wall:.3f} s wall ({100 / wall:.0f}x real time, {n} bytes)")
    for dt in (0.02, 0.005):
        wall = chunked(10.0, dt)
        print(f"10 s in steps of {dt * 1000:g} ms: {wall:.3f} s wall ({10 / wall:.0f}x real time)")


if __name__ == "__main__":
    main()
