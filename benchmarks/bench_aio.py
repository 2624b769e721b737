"""CPU per sensor and latency of ``ld19.aio`` against the blocking ``Lidar`` read in a thread, on real ptys.

    python benchmarks/bench_aio.py [--seconds 20] [--sensors 1 2] [--modes aio thread aio-thread]

A writer thread in this process plays each sensor: it writes the synthetic 10 Hz LD19 stream of ``streams.py`` to
a raw pty one 47-byte packet at a time, on the packet's own schedule (375 packets/s, the LD19's wire rate), and
notes the host time just after writing the packet that completes each revolution (the one whose bytes let the
stream close it). A child process reads the sensors for ``--seconds``:

- ``aio``: one event loop, ``async for`` over each ``ld19.aio`` lidar (the port's readiness, no thread);
- ``thread``: one thread per sensor, iterating a blocking ``ld19.Lidar`` (the consumer is that thread);
- ``aio-thread``: ``ld19.aio`` with ``reader="thread"`` (the fallback where the loop cannot watch descriptors).

The child reports its CPU time (user + system, ``time.process_time``) from its first scan to the end, and the
host time each scan reached the consumer; latency is that minus the writer's time for the scan's last packet
(matched by the scan's device start time). Figures: CPU in percent of one core per sensor, latency median and
99th percentile in milliseconds.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import subprocess
import sys
import threading
import time
import tty
from collections.abc import Callable

import numpy as np

import ld19
import ld19.aio
from streams import clean_stream  # this script's directory is on the path

PACKET = 47
PERIOD = 1.0 / 375.0  # s between packets: 4500 samples/s, 12 per packet


def closing_packets(data: bytes) -> dict[float, int]:
    """``{scan start time (device s, rounded): index of the packet that completes it}``, from a Stream fed one
    packet at a time (what the reader sees, at the finest cut)."""
    stream = ld19.Stream("LD19")
    out = {}
    for k in range(len(data) // PACKET):
        for scan in stream.feed(data[k * PACKET : (k + 1) * PACKET]):
            out[round(scan.start_time, 4)] = k
    return out


def write_paced(masters: list[int], data: bytes, seconds: float, start: threading.Event) -> list[list[float]]:
    """Write ``data`` to every pty master, one packet per ``PERIOD``; the host time after each packet's write."""
    count = min(len(data) // PACKET, int(seconds / PERIOD))
    times = [[0.0] * count for _ in masters]
    start.wait()
    t0 = time.monotonic()
    for k in range(count):
        delay = t0 + k * PERIOD - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        packet = data[k * PACKET : (k + 1) * PACKET]
        for i, master in enumerate(masters):
            try:
                os.write(master, packet)
            except BlockingIOError:  # the reader has finished: nobody drains the pty any more
                continue
            times[i][k] = time.monotonic()
    return times


def run(mode: str, sensors: int, seconds: float) -> dict[str, float]:
    """One child reading ``sensors`` ptys for ``seconds`` in ``mode``: CPU per sensor (%) and latencies (ms)."""
    data = clean_stream(int((seconds + 5) * 375))
    closes = closing_packets(data)
    ptys = [os.openpty() for _ in range(sensors)]
    for master, slave in ptys:
        tty.setraw(slave)
        os.set_blocking(master, False)
    paths = [os.ttyname(slave) for _, slave in ptys]
    child = subprocess.Popen(
        [sys.executable, __file__, "--child", mode, "--seconds", str(seconds), *paths],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "ready"
    start = threading.Event()
    result: list[list[list[float]]] = []
    writer = threading.Thread(target=lambda: result.append(write_paced([m for m, _ in ptys], data, seconds + 2, start)))
    writer.start()
    start.set()
    report = json.loads(child.stdout.read())
    child.wait()
    writer.join()
    for master, slave in ptys:
        os.close(master)
        os.close(slave)
    latencies = []
    for i, arrivals in enumerate(report["arrivals"]):
        for start_time, arrived in arrivals:
            k = closes.get(round(start_time, 4))
            if k is not None and result[0][i][k] > 0:
                latencies.append(arrived - result[0][i][k])
    lat = np.array(latencies) * 1e3
    return {
        "cpu_percent_per_sensor": 100 * report["cpu"] / report["wall"] / sensors,
        "scans_per_s_per_sensor": report["scans"] / report["wall"] / sensors,
        "latency_ms_median": float(np.median(lat)),
        "latency_ms_p99": float(np.percentile(lat, 99)),
        "latency_samples": len(lat),
    }


def child(mode: str, paths: list[str], seconds: float) -> None:
    """Read the ports in ``mode`` for ``seconds`` after the first scan; print one JSON report."""
    arrivals: list[list[tuple[float, float]]] = [[] for _ in paths]
    clock: dict[str, float] = {}

    def got(i: int, scan: ld19.Scan) -> bool:
        now = time.monotonic()
        if not clock:
            clock.update(t0=now, cpu0=time.process_time())
        arrivals[i].append((scan.start_time, now))
        return now - clock["t0"] > seconds

    if mode == "thread":
        _read_in_threads(paths, got)
    else:
        asyncio.run(_read_in_loop(paths, got, "thread" if mode == "aio-thread" else "fd"))
    cpu, wall = time.process_time() - clock["cpu0"], time.monotonic() - clock["t0"]
    print(json.dumps({"cpu": cpu, "wall": wall, "scans": sum(map(len, arrivals)), "arrivals": arrivals}))


def _read_in_threads(paths: list[str], got: Callable[[int, ld19.Scan], bool]) -> None:
    lidars = [ld19.open(p, "LD19") for p in paths]
    print("ready", flush=True)

    def read(i: int) -> None:
        for scan in lidars[i]:
            if got(i, scan):
                return

    threads = [threading.Thread(target=read, args=(i,)) for i in range(len(paths))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for lidar in lidars:
        lidar.close()


async def _read_in_loop(paths: list[str], got: Callable[[int, ld19.Scan], bool], reader: ld19.aio.Reader) -> None:
    lidars = [ld19.aio.open(p, "LD19", reader=reader) for p in paths]
    print("ready", flush=True)

    async def read(i: int) -> None:
        async for scan in lidars[i]:
            if got(i, scan):
                return

    async with asyncio.TaskGroup() as group:
        for i in range(len(paths)):
            group.create_task(read(i))
    for lidar in lidars:
        await lidar.aclose()


def main() -> None:
    """Run the modes, interleaved, ``--repeat`` times for each sensor count; print each run and the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--sensors", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--modes", nargs="+", default=["aio", "thread", "aio-thread"])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--child", default=None)
    parser.add_argument("paths", nargs="*")
    args = parser.parse_args()
    if args.child:
        child(args.child, args.paths, args.seconds)
        return
    header = f"{'mode':12} {'sensors':>7} {'CPU %/sensor':>12} {'scans/s':>8} {'latency median':>15} {'p99':>8}"
    print(header)
    runs: dict[tuple[str, int], list[dict[str, float]]] = {}
    for sensors in args.sensors:
        for _ in range(args.repeat):
            for mode in args.modes:
                r = run(mode, sensors, args.seconds)
                runs.setdefault((mode, sensors), []).append(r)
                print(_row(mode, sensors, r), flush=True)
    print(f"medians of {args.repeat} runs, {args.seconds:g} s each")
    print(header)
    for (mode, sensors), rs in runs.items():
        print(_row(mode, sensors, {k: float(np.median([r[k] for r in rs])) for k in rs[0]}))


def _row(mode: str, sensors: int, r: dict[str, float]) -> str:
    return (
        f"{mode:12} {sensors:7d} {r['cpu_percent_per_sensor']:12.2f} {r['scans_per_s_per_sensor']:8.2f} "
        f"{r['latency_ms_median']:12.2f} ms {r['latency_ms_p99']:5.2f} ms"
    )


if __name__ == "__main__":
    main()
