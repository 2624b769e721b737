"""Scan-assembly benchmarks (pytest-benchmark): run with ``pytest benchmarks/bench_scan.py``.

Not collected by the normal test run (``testpaths = ["tests"]``). The stream is 100 s of a 10 Hz LD19 (37,500
packets, 1,000 turns) in a 4 x 6 m rectangular room, encoded with a vectorised equivalent of ``encode_packet``
(checked against it). Decoding uses the pure-Python backend unless ``LD19_BENCH_BACKEND=c``.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import pytest

import ld19
from ld19.protocol import CRC_TABLE, HEADER, VER_LEN, WIRE_DTYPE

N_PACKETS = 37_500
SPEED = 3600  # deg/s: 10 Hz
SPS = 4500
BACKEND: Any = os.environ.get("LD19_BENCH_BACKEND", "python")


def room_distances(native_deg: np.ndarray) -> np.ndarray:
    """Millimetres from a sensor at (0.5, -1.0) to the walls of the room x in [-2, 2], y in [-3, 3] (metres)."""
    theta = -np.radians(native_deg)  # native clockwise -> robot counter-clockwise
    c, s = np.cos(theta), np.sin(theta)
    x0, y0 = 0.5, -1.0
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (2 - x0) / c, np.where(c < 0, (-2 - x0) / c, np.inf))
        ty = np.where(s > 0, (3 - y0) / s, np.where(s < 0, (-3 - y0) / s, np.inf))
    return np.round(np.minimum(tx, ty) * 1000)


def encode_stream(n: int = N_PACKETS) -> bytes:
    """``n`` packets of the room, with timestamps starting at 29 s (so the 30 s wrap happens early)."""
    k = np.arange(n)
    step = SPEED / SPS
    a0 = step * 12 * k
    start = np.round(a0 * 100).astype(np.int64) % 36000
    end = np.round((a0 + 11 * step) * 100).astype(np.int64) % 36000
    diff = (end - start) % 36000
    native = ((start[:, None] + diff[:, None] * np.arange(12) / 11) % 36000) / 100
    dist = room_distances(native).astype(np.uint16)
    wire = np.zeros(n, WIRE_DTYPE)
    wire["header"], wire["ver_len"], wire["speed"] = HEADER, VER_LEN, SPEED
    wire["start_angle"], wire["end_angle"] = start, end
    wire["timestamp"] = np.floor((29.0 + 12 * k / SPS) * 1000 + 0.5).astype(np.int64) % 30000
    wire["points"]["distance"] = dist
    wire["points"]["intensity"] = 200
    raw = wire.view(np.uint8).reshape(n, -1)
    table = np.frombuffer(CRC_TABLE, np.uint8)
    crc = np.zeros(n, np.uint8)
    for col in raw[:, :-1].T:
        crc = table[crc ^ col]
    raw[:, -1] = crc
    return raw.tobytes()


@pytest.fixture(scope="module")
def stream() -> bytes:
    data = encode_stream()
    p = ld19.decode(data[: 47 * 3])
    check = ld19.encode_packet(
        speed=SPEED,
        start_angle=int(p["start_angle"][1]),
        end_angle=int(p["end_angle"][1]),
        timestamp=int(p["timestamp"][1]),
        distances=p["distance"][1],
        intensities=p["intensity"][1],
    )
    assert data[47:94] == check
    return data


@pytest.fixture(scope="module")
def packets(stream: bytes) -> np.ndarray:
    return ld19.decode(stream, backend=BACKEND)


def _warm(packets: np.ndarray) -> None:
    ld19.scans(packets[:100])[0].to_laserscan()  # JIT-load the kernels outside the timing


def test_bytes_to_complete_laserscans(benchmark: Any, stream: bytes) -> None:
    """Whole buffer: bytes -> packets (pure decoder) -> complete scans -> fixed-bin LaserScans."""
    _warm(ld19.decode(stream[: 47 * 100]))

    def run() -> list[ld19.LaserScan]:
        scans = ld19.scans(stream, backend=BACKEND, flush=False)
        return [s.to_laserscan() for s in scans if s.complete]

    out = benchmark(run)
    assert len(out) == 998 and not any(np.isnan(ls.ranges).any() for ls in out)
    benchmark.extra_info["packets_per_second"] = N_PACKETS / benchmark.stats.stats.mean
    benchmark.extra_info["backend"] = BACKEND


def test_packets_to_complete_laserscans(benchmark: Any, packets: np.ndarray) -> None:
    """The assembly stage alone: decoded packets -> complete scans -> fixed-bin LaserScans."""
    _warm(packets)

    def run() -> list[ld19.LaserScan]:
        return [s.to_laserscan() for s in ld19.scans(packets, flush=False) if s.complete]

    out = benchmark(run)
    assert len(out) == 998
    benchmark.extra_info["packets_per_second"] = N_PACKETS / benchmark.stats.stats.mean


def test_packets_to_complete_scans(benchmark: Any, packets: np.ndarray) -> None:
    """Assembly without binning: decoded packets -> complete scans."""
    out = benchmark(lambda: [s for s in ld19.scans(packets, flush=False) if s.complete])
    assert len(out) == 998
    benchmark.extra_info["packets_per_second"] = N_PACKETS / benchmark.stats.stats.mean


def test_push_one_packet_at_a_time(benchmark: Any, packets: np.ndarray) -> None:
    """Streaming: ``push`` of one packet per call (with a host time), 37,500 calls; target <= 10 us per packet."""
    singles = [packets[k : k + 1] for k in range(N_PACKETS)]
    hosts = [1000.0 + k * 12 / SPS for k in range(N_PACKETS)]

    def run() -> int:
        asm = ld19.ScanAssembler()
        n = 0
        for p, h in zip(singles, hosts, strict=True):
            n += len(asm.push(p, h))
        return n

    n = benchmark.pedantic(run, rounds=5, iterations=1)
    assert n == 1000
    per_packet = benchmark.stats.stats.mean / N_PACKETS
    benchmark.extra_info["us_per_packet"] = per_packet * 1e6
    benchmark.extra_info["packets_per_second"] = 1 / per_packet


def test_push_one_packet_with_laserscans(benchmark: Any, packets: np.ndarray) -> None:
    """Streaming as a ROS node would: one packet per push, a LaserScan for every complete scan."""
    _warm(packets)
    singles = [packets[k : k + 1] for k in range(N_PACKETS)]

    def run() -> int:
        asm = ld19.ScanAssembler()
        n = 0
        for p in singles:
            for s in asm.push(p):
                if s.complete:
                    s.to_laserscan()
                    n += 1
        return n

    assert benchmark.pedantic(run, rounds=5, iterations=1) == 998
    per_packet = benchmark.stats.stats.mean / N_PACKETS
    benchmark.extra_info["us_per_packet"] = per_packet * 1e6
    benchmark.extra_info["packets_per_second"] = 1 / per_packet


def test_room_geometry_is_what_the_benchmark_claims() -> None:
    """Sanity: the benchmark room reads back as the rectangle it was built from."""
    scans = [s for s in ld19.scans(encode_stream(400)) if s.complete]
    xy = scans[0].xy(valid_only=True) + [0.5, -1.0]
    on_wall = np.minimum(np.abs(np.abs(xy[:, 0]) - 2), np.abs(np.abs(xy[:, 1]) - 3))
    assert on_wall.max() < 0.001
    assert math.isclose(scans[0].frequency, 10.0)
