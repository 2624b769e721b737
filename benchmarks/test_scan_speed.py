"""Scan-assembly benchmarks (pytest-benchmark): run with ``pytest benchmarks/test_scan_speed.py``.

Not collected by the normal test run (``testpaths = ["tests"]``). The stream is 100 s of a 10 Hz LD19 (37,500
packets, 1,000 turns) in a 4 x 6 m rectangular room, encoded with a vectorised equivalent of ``encode_packet``
(checked against it). Decoding uses the default backend (C when built) unless ``LD19_BENCH_BACKEND=python``.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import pytest

import ld19
from ld19.crc import CRC_TABLE
from ld19.protocol import HEADER, VER_LEN, WIRE_DTYPE

N_PACKETS = 37_500
SPEED = 3600  # deg/s: 10 Hz
SPS = 4500
BACKEND: Any = os.environ.get("LD19_BENCH_BACKEND", ld19.BACKEND)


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


@pytest.mark.parametrize("near_filter", [False, True], ids=["plain", "near_filter"])
def test_bytes_to_complete_laserscans(benchmark: Any, stream: bytes, near_filter: bool) -> None:
    """Whole buffer: bytes -> packets -> complete scans -> fixed-bin LaserScans (``ld19.laserscans``).

    Targets (C): >= 10 M packets/s plain, >= 5 M with the near filter."""
    config = ld19.ScanConfig(near_filter=near_filter)
    out = benchmark(lambda: ld19.laserscans(stream, config=config, backend=BACKEND))
    assert len(out) == 998
    assert near_filter or not np.isnan(out.ranges).any()  # the filter empties the bins of what it removes
    benchmark.extra_info["packets_per_second_best"] = N_PACKETS / benchmark.stats.stats.min
    benchmark.extra_info["packets_per_second_mean"] = N_PACKETS / benchmark.stats.stats.mean
    benchmark.extra_info["backend"] = BACKEND


STREAM_MODES = {
    "scans": (None, False),
    "bins": (None, True),
    "near_filter": (ld19.ScanConfig(near_filter=True), False),
}


@pytest.mark.parametrize("mode", sorted(STREAM_MODES))
@pytest.mark.parametrize("chunk", [47, 256])
def test_stream_feed(benchmark: Any, stream: bytes, chunk: int, mode: str) -> None:
    """Streaming bytes -> complete revolutions with ``Stream.feed`` (or ``feed_laserscans`` for "bins"), fed in
    reads of ``chunk`` bytes as a serial port delivers them. Targets (C): <= 0.6 us per packet with 47-byte reads,
    <= 0.3 us with 256-byte reads, at most 1.3x those with bins or the near filter; pure Python <= 10 us (47 B)."""
    pieces = [stream[i : i + chunk] for i in range(0, len(stream), chunk)]
    config, binned = STREAM_MODES[mode]

    def run() -> int:
        s = ld19.Stream("LD19", config, backend=BACKEND)
        feed = s.feed_laserscans if binned else s.feed
        n = 0
        for p in pieces:
            n += len(feed(p))
        return n

    rounds = 3 if BACKEND == "python" else 9
    assert benchmark.pedantic(run, rounds=rounds, iterations=1) == 998
    benchmark.extra_info["us_per_packet_best"] = benchmark.stats.stats.min / N_PACKETS * 1e6
    benchmark.extra_info["us_per_packet_median"] = benchmark.stats.stats.median / N_PACKETS * 1e6
    benchmark.extra_info["backend"] = BACKEND


def test_bytes_to_laserscan_objects(benchmark: Any, stream: bytes) -> None:
    """Whole buffer, one Scan object and one LaserScan per revolution (the per-scan API)."""

    def run() -> list[ld19.LaserScan]:
        return [s.to_laserscan() for s in ld19.scans(stream, backend=BACKEND, flush=False)]

    assert len(benchmark(run)) == 998
    benchmark.extra_info["packets_per_second"] = N_PACKETS / benchmark.stats.stats.mean


def test_packets_to_complete_laserscans(benchmark: Any, packets: np.ndarray) -> None:
    """The assembly stage alone: decoded packets -> complete scans -> fixed-bin LaserScans."""

    def run() -> list[ld19.LaserScan]:
        return [s.to_laserscan() for s in ld19.scans(packets, flush=False, backend=BACKEND)]

    out = benchmark(run)
    assert len(out) == 998
    benchmark.extra_info["packets_per_second"] = N_PACKETS / benchmark.stats.stats.mean


def test_packets_to_complete_scans(benchmark: Any, packets: np.ndarray) -> None:
    """Assembly without binning: decoded packets -> complete scans."""
    out = benchmark(lambda: ld19.scans(packets, flush=False, backend=BACKEND))
    assert len(out) == 998
    benchmark.extra_info["packets_per_second"] = N_PACKETS / benchmark.stats.stats.mean


def test_push_one_packet_at_a_time(benchmark: Any, packets: np.ndarray) -> None:
    """Streaming: ``push`` of one packet per call (with a host time), 37,500 calls; target <= 10 us per packet."""
    singles = [packets[k : k + 1] for k in range(N_PACKETS)]
    hosts = [1000.0 + k * 12 / SPS for k in range(N_PACKETS)]

    def run() -> int:
        asm = ld19.ScanAssembler(backend=BACKEND)
        n = 0
        for p, h in zip(singles, hosts, strict=True):
            n += len(asm.push(p, h))
        return n

    n = benchmark.pedantic(run, rounds=5, iterations=1)
    assert n == 998  # 1000 turns from a reset at 0 deg: the first is incomplete (dropped), the last stays open
    per_packet = benchmark.stats.stats.mean / N_PACKETS
    benchmark.extra_info["us_per_packet"] = per_packet * 1e6
    benchmark.extra_info["packets_per_second"] = 1 / per_packet


def test_push_one_packet_with_laserscans(benchmark: Any, packets: np.ndarray) -> None:
    """Streaming as a ROS node would: one packet per push, a LaserScan for every complete scan."""
    singles = [packets[k : k + 1] for k in range(N_PACKETS)]

    def run() -> int:
        asm = ld19.ScanAssembler(backend=BACKEND)
        n = 0
        for p in singles:
            for s in asm.push(p):
                s.to_laserscan()
                n += 1
        return n

    assert benchmark.pedantic(run, rounds=5, iterations=1) == 998
    per_packet = benchmark.stats.stats.mean / N_PACKETS
    benchmark.extra_info["us_per_packet"] = per_packet * 1e6
    benchmark.extra_info["packets_per_second"] = 1 / per_packet


def test_room_geometry_is_what_the_benchmark_claims() -> None:
    """Sanity: the benchmark room reads back as the rectangle it was built from."""
    scans = ld19.scans(encode_stream(400))
    xy = scans[0].xy(valid_only=True) + np.array([0.5, -1.0])
    on_wall = np.minimum(np.abs(np.abs(xy[:, 0]) - 2), np.abs(np.abs(xy[:, 1]) - 3))
    assert on_wall.max() < 0.001
    assert math.isclose(scans[0].frequency, 10.0)
