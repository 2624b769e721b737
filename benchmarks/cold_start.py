"""Time and memory from process start to the first complete scan through ``ld19.Stream`` on a recorded stream,
and to the first twist of each behaviour.

    python benchmarks/cold_start.py [--runs 5]

Each run is a fresh interpreter with an empty numba cache (``NUMBA_CACHE_DIR`` set to a new empty folder, so any
JIT compile would count), reading a 2 s recording of the virtual LD19 in 256-byte reads until ``Stream.feed``
returns a scan, and then (for the twist rows) giving that scan to one behaviour of ``behaviours.FAMILIES``, as a
robot program's first step. Printed: wall seconds from spawn to exit (best and median) and the child's peak RSS
(MiB). Targets (issue: the robot path): <= 0.3 s and <= 60 MiB.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

CHILD = """
import sys
import ld19
stream = ld19.Stream("LD19")
with open(sys.argv[1], "rb") as f:
    while chunk := f.read(256):
        if scans := stream.feed(chunk):
            break
if len(sys.argv) > 2:
    from behaviours.registry import FAMILIES, PARAMS
    family, name = sys.argv[2].split("/")
    twist, _ = FAMILIES[family][name](scans[0], None, now=0.0, params=PARAMS[family]())
assert "numba" not in sys.modules, "numba was imported on the streaming path"
with open("/proc/self/status") as status:  # VmHWM: this process's own peak resident set since exec
    print(next(line.split()[1] for line in status if line.startswith("VmHWM:")))
"""


def measure(recording: str, behaviour: str | None = None) -> tuple[float, float, float]:
    """(wall seconds, CPU seconds, peak RSS in MiB) of one fresh process reaching its first scan, or the first
    twist of ``behaviour`` (``"family/name"``) on it. The CPU time (user + system) is what a busy machine does not
    inflate."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        t0, cpu0 = time.perf_counter(), _children_cpu()
        argv = [sys.executable, "-c", CHILD, recording, *([behaviour] if behaviour else [])]
        run = subprocess.run(argv, env=env, check=True, capture_output=True)
        seconds, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    return seconds, cpu, int(run.stdout.split()[-1]) / 1024  # VmHWM is in KiB


def _children_cpu() -> float:
    """User + system CPU seconds of the finished child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    from ld19.sim import VirtualLD19, room

    with tempfile.NamedTemporaryFile(suffix=".bin", delete=False) as f:
        f.write(VirtualLD19(room("default")).advance(2.0))
    try:
        targets = [
            None,
            *(f"{family}/{name}" for family in ("seed", "improved") for name in ("avoid", "follow", "guard")),
        ]
        for target in targets:
            results = [measure(f.name, target) for _ in range(args.runs)]
            times = [t for t, _, _ in results]
            cpu = min(c for _, c, _ in results)
            peak = max(m for _, _, m in results)
            best, median = min(times), statistics.median(times)
            what = "first complete scan" if target is None else f"first twist of {target}"
            print(f"{what:32}: best {best:.3f} s, median {median:.3f} s (CPU {cpu:.3f} s); peak RSS {peak:.1f} MiB")
    finally:
        os.unlink(f.name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
