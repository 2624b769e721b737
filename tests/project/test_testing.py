"""ld19.testing: the strategies generate valid data, the stream truth is exact, fixtures work, failures shrink."""

from __future__ import annotations

import asyncio
import itertools
import math
import os
import subprocess
import sys
import time
from typing import TYPE_CHECKING

import numpy as np
import pytest
import serial
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st

import ld19
from ld19.filters import NO_RETURN
from ld19.testing import (
    AsyncVirtualLidar,
    RecordedStream,
    build_stream,
    chunkings,
    laserscans,
    packet_fields,
    packets,
    recorded_stream,
    scans,
    streams,
    to_bytes,
)
from support.oracle import oracle_decode
from support.strategies import as_tuples

if TYPE_CHECKING:
    from ld19.aio import AsyncLidar
    from ld19.io.pty import PtyLidar

LD19 = ld19.get_model("LD19")


def check_realistic(arr: np.ndarray, model: ld19.Model = LD19) -> None:
    """Realistic, consecutive packets: speed in range, 11 steps per packet, next start one step on, ranges."""
    sps = model.samples_per_second
    lo, hi = model.range_m
    assert arr.dtype == ld19.PACKET_DTYPE
    assert len(set(arr["speed"].tolist())) <= 1
    for p in arr:
        assert 360 * model.scan_hz[0] <= p["speed"] <= 360 * model.scan_hz[1]
        step = int(p["speed"]) / sps * 100  # 0.01 degree per point
        assert abs((int(p["end_angle"]) - int(p["start_angle"])) % 36000 - 11 * step) <= 1
        d = p["distance"]
        assert np.all((d == 0) | ((d >= lo * 1000) & (d <= hi * 1000)))
    for a, b in itertools.pairwise(arr):
        step = int(a["speed"]) / sps * 100
        assert abs((int(b["start_angle"]) - int(a["start_angle"])) % 36000 - 12 * step) <= 1
        dt = (int(b["timestamp"]) - int(a["timestamp"])) % 30000
        assert dt in (12000 // sps, 12000 // sps + 1)


@given(packets(max_size=12))
def test_packets_are_valid_realistic_and_decode_to_themselves(arr: np.ndarray) -> None:
    check_realistic(arr)
    assert np.array_equal(ld19.decode(to_bytes(arr)), arr)


@given(st.sampled_from(sorted(ld19.MODELS)), st.data())
def test_packets_of_every_model(name: str, data: st.DataObject) -> None:
    model = ld19.get_model(name)
    wire = data.draw(packets(name, min_size=0, max_size=4, as_bytes=True))
    arr = ld19.decode(wire, name)
    assert len(wire) == 47 * len(arr)
    check_realistic(arr, model)


@given(packet_fields())
def test_packet_fields_encode(fields: dict[str, object]) -> None:
    check_realistic(ld19.decode(ld19.encode_packet(**fields)))  # type: ignore[arg-type]


@given(packets(scan_hz=10.0, no_return=False, min_size=2))
def test_packets_parameters(arr: np.ndarray) -> None:
    assert set(arr["speed"].tolist()) == {3600}
    assert np.all(arr["distance"] > 0)


def test_bad_parameters_are_value_errors() -> None:
    with pytest.raises(ValueError, match="scan_hz"):
        packets(scan_hz=20.0)
    with pytest.raises(ValueError, match="min_size"):
        packets(min_size=3, max_size=2)
    with pytest.raises(ValueError, match="unknown damage"):
        streams(damage=["fire"])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="convention"):
        laserscans(convention="ros")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="unknown scan option"):
        scans(mirrorred=True)


def assert_truth(stream: RecordedStream, chunks: list[bytes]) -> None:
    """The truth is exact: every backend, any chunking and the independent oracle agree with it."""
    assert b"".join(chunks) == stream.data
    for backend in ld19.BACKENDS:
        dec = ld19.Decoder(backend=backend)
        got = np.concatenate([dec.feed(c) for c in chunks])
        assert np.array_equal(got, stream.expected)
        assert dec.stats.packets == len(stream.survivors)
        assert dec.stats.health_frames + dec.stats.info_frames == len(stream.extra_frames)
    ref = oracle_decode(stream.data)
    assert ref.packets == as_tuples(stream.expected)
    assert ref.packet_offsets == list(stream.offsets)
    assert ref.other_offsets == [a for a, _ in stream.extra_frames]
    for i, a in zip(stream.survivors, stream.offsets, strict=True):
        assert stream.data[a : a + 47] == stream.frames[i]


@pytest.mark.slow
@settings(max_examples=max(settings.default.max_examples * 5, 200))
@given(streams(max_packets=8, max_damage=8, max_garbage=120, extra_frames=True), st.data())
def test_stream_truth_is_exact(stream: RecordedStream, data: st.DataObject) -> None:
    assert_truth(stream, data.draw(chunkings(stream.data)))
    assert np.array_equal(stream.packets, ld19.decode(stream.clean))
    assert sorted(stream.survivors + stream.lost) == list(range(len(stream.frames)))


@given(streams(damage=False))
def test_clean_streams_lose_nothing(stream: RecordedStream) -> None:
    assert stream.damage == () and stream.data == stream.clean
    assert stream.survivors == tuple(range(len(stream.frames)))
    check_realistic(stream.packets)


def test_false_frames_are_neutralised_exactly() -> None:
    # garbage that is itself a valid packet, and a 54 2C ... that a following health frame would wait behind
    frame = to_bytes(np.zeros(1, ld19.PACKET_DTYPE))
    health = ld19.encode_health(0)
    s = build_stream([frame], [("garbage", 0, 0, frame), ("garbage", 1, 0, b"\x54\x2c")], extras=[(1, health)])
    kinds = [d.kind for d in s.damage]
    assert kinds.count("neutralise") == 2
    assert s.survivors == (0,) and s.offsets == (47,) and s.extra_frames == ((96, health),)
    assert_truth(s, [s.data])


def test_neutralising_never_touches_an_intact_frame() -> None:
    # a packet whose payload holds 54 2C: false candidates inside an intact frame are harmless and left alone
    frame = ld19.encode_packet(
        speed=3600, start_angle=0, end_angle=880, timestamp=0, distances=[0x2C54] * 12, intensities=[0x54] * 12
    )
    s = build_stream([frame, frame])
    assert s.data == frame + frame and s.damage == ()


@given(st.binary(max_size=300), st.data())
def test_chunkings_concatenate_back(data: bytes, draw: st.DataObject) -> None:
    chunks = draw.draw(chunkings(data, max_chunks=5))
    assert b"".join(chunks) == data
    assert len(chunks) >= 1


def test_chunkings_shrink_to_one_chunk_and_reach_tiny_and_empty_chunks() -> None:
    data = bytes(range(100))
    assert find(chunkings(data), lambda c: True) == [data]
    assert find(chunkings(data), lambda c: b"" in c) is not None
    assert find(chunkings(data), lambda c: len(c) == len(data)) == [bytes((b,)) for b in data]


@settings(max_examples=min(settings.default.max_examples, 25))
@given(scans())
def test_scans_are_complete_revolutions(scan: ld19.Scan) -> None:
    assert scan.complete and scan.lost_packets == 0
    assert np.all(np.diff(scan.native_angle) > 0)
    assert scan.native_angle[-1] - scan.native_angle[0] > 350
    assert LD19.scan_hz[0] - 0.1 <= scan.frequency <= LD19.scan_hz[1] + 0.1
    assert np.array_equal(np.isnan(scan.range), scan.flags != 0)


@settings(max_examples=min(settings.default.max_examples, 10))
@given(scans("LD14P"))
def test_scans_of_a_model_with_another_rotation_range(scan: ld19.Scan) -> None:
    assert scan.complete and 2.0 - 0.1 <= scan.frequency <= 8.0 + 0.1  # the LD14P: 2-8 Hz, 6 by default
    assert 500 - 2 <= len(scan) <= 2000 + 2  # 4000 samples/s


@settings(max_examples=min(settings.default.max_examples, 25))
@given(scans(worlds="synthetic", scan_hz=10.0, max_invalid=30))
def test_synthetic_scans_and_invalid_points(scan: ld19.Scan) -> None:
    assert 445 <= len(scan) <= 455
    assert np.all(scan.flags[scan.distance_mm == 0] & NO_RETURN)


@pytest.mark.slow
def test_scans_from_worlds_see_their_geometry() -> None:
    s = find(scans(worlds="circles", scan_hz=10.0, max_invalid=0), lambda s: np.isfinite(s.range).sum() > 400)
    assert np.nanmax(s.range) <= 12.0
    s = find(scans(worlds="room", max_invalid=0), lambda s: True)
    assert np.isfinite(s.range).mean() > 0.9 and np.nanmin(s.range) > 0.5  # the start pose has 0.5 m clearance


@settings(max_examples=min(settings.default.max_examples, 25))
@given(laserscans())
def test_laserscans_follow_their_convention(ls: ld19.LaserScan) -> None:
    n = len(ls.ranges)
    assert ls.ranges.dtype == np.float32 and len(ls.intensities) == n
    assert math.isclose(ls.angle_max, ls.angle_min + (n - 1) * ls.angle_increment, abs_tol=1e-9)
    if ls.angle_min == 0.0:
        assert math.isclose(ls.angle_increment * n, 2 * math.pi) or math.isclose(
            ls.angle_increment * (n - 1), 2 * math.pi
        )
    else:
        assert ls.angle_min == -math.pi and math.isclose(ls.angle_increment * n, 2 * math.pi)
    r = ls.ranges
    assert np.all(np.isnan(r) | (r == 0) | np.isinf(r) | ((r >= 0.02) & (r <= 12.5)))


@pytest.mark.slow
def test_laserscans_mix_in_nan_zero_and_inf() -> None:
    found = find(
        laserscans(convention="seed", samples=90, worlds="synthetic"),
        lambda ls: bool(np.any(ls.ranges == 0) and np.any(np.isinf(ls.ranges)) and np.any(np.isnan(ls.ranges))),
    )
    assert found.angle_min == 0.0 and len(found.ranges) == 90
    vendor = find(laserscans(convention="vendor", samples=100, max_invalid=0), lambda ls: True)
    assert vendor.ranges[-1] == vendor.ranges[0] or (np.isnan(vendor.ranges[-1]) and np.isnan(vendor.ranges[0]))
    assert math.isclose(vendor.angle_increment, 2 * math.pi / 99)


# -- shrinking: a failing user property reduces to a small example -------------------------------------------------

# Derandomized: the shrinker stops at a local minimum now and then (a stream with two damages where one would do,
# seen in one of several runs of the whole suite), and a test of the README's command must not fail by chance.
QUIET = settings(database=None, suppress_health_check=list(HealthCheck), max_examples=500, derandomize=True)


@pytest.mark.slow
def test_a_failing_stream_property_shrinks_to_one_packet_and_one_damage() -> None:
    # a buggy user property: "a stream never loses a packet"
    minimal = find(streams(), lambda s: len(s.lost) > 0, settings=QUIET)
    assert len(minimal.frames) == 1 and len(minimal.damage) == 1
    assert minimal.damage[0].kind in ("flip", "drop", "insert", "truncate")
    assert len(minimal.data) <= 48


@pytest.mark.slow
def test_a_failing_packet_property_shrinks_to_one_packet() -> None:
    minimal = find(packets(), lambda a: bool(np.any(a["distance"] > 5000)), settings=QUIET)
    assert len(minimal) == 1 and np.count_nonzero(minimal["distance"] > 5000) == 1


@pytest.mark.slow
def test_garbage_shrinks_short() -> None:
    minimal = find(streams(damage=["garbage"]), lambda s: len(s.data) > len(s.clean) + 3, settings=QUIET)
    assert len(minimal.frames) == 0 and len(minimal.data) == 4


# -- fixtures and plugin --------------------------------------------------------------------------------------------


def test_lidar_stream_fixture(lidar_stream: RecordedStream) -> None:
    assert len(lidar_stream.frames) == 750  # 2 s of an LD19
    assert 0 < len(lidar_stream.lost) <= 12
    assert_truth(lidar_stream, [lidar_stream.data[:1000], lidar_stream.data[1000:]])


@pytest.mark.ld19_stream(seconds=0.5, seed=3, damage=False)
def test_lidar_stream_fixture_marker(lidar_stream: RecordedStream) -> None:
    assert lidar_stream.damage == () and len(lidar_stream.survivors) == 187
    assert recorded_stream(0.5, seed=3, damage=False) == lidar_stream


@pytest.mark.ld19_world("corridor")
def test_virtual_lidar_fixture(virtual_lidar: PtyLidar) -> None:
    assert virtual_lidar.sensor.world.name == "corridor"
    with serial.Serial(virtual_lidar.path, 230400, timeout=0.05) as port:
        data = bytearray()
        deadline = time.monotonic() + 60  # a count to wait for, not a span: generous for a busy machine
        while len(data) <= 47 * 40:
            assert time.monotonic() < deadline, f"{len(data)} bytes within 60 s"
            data += port.read(4096)
    assert len(ld19.decode(bytes(data))) >= 30


@pytest.mark.parametrize("virtual_lidar", ["table_legs"], indirect=True)
def test_virtual_lidar_indirect(virtual_lidar: PtyLidar) -> None:
    assert virtual_lidar.sensor.world.name == "table_legs" and os.path.exists(virtual_lidar.path)


@pytest.mark.ld19_world("corridor")
def test_async_virtual_lidar_fixture(async_virtual_lidar: AsyncVirtualLidar) -> None:
    assert async_virtual_lidar.device.sensor.world.name == "corridor"

    async def first(lidar: AsyncLidar) -> tuple[bool, bool]:
        scan = await lidar.next_scan(timeout=10.0)
        return scan.complete, lidar.closed

    assert async_virtual_lidar.run(first) == (True, False)  # the lidar open while main runs...

    async def mine() -> bool:
        async with async_virtual_lidar.open(keep=2) as lidar:
            return (await lidar.next_scan(timeout=10.0)).complete

    assert asyncio.run(mine())  # ... and closed afterwards: a test's own loop can open it again


@pytest.mark.slow
def test_plugin_is_registered_and_lazy(tmp_path: object) -> None:
    # A run that uses none of it loads only the plugin's own small modules (no numpy, simulator or strategies).
    code = (
        "import sys, pytest\n"
        "pytest.main(['-q', '-p', 'no:cacheprovider', '--co', *sys.argv[2:], sys.argv[1]])\n"
        "print(' '.join(sorted(sys.modules)))\n"
    )
    test = os.path.join(str(tmp_path), "test_plain.py")
    with open(test, "w") as f:
        f.write("def test_nothing():\n    pass\n")

    def modules(*args: str) -> set[str]:
        run = subprocess.run([sys.executable, "-c", code, test, *args], capture_output=True, text=True, check=True)
        return set(run.stdout.strip().splitlines()[-1].split())

    added = modules() - modules("-p", "no:ld19")
    assert "ld19.testing.plugin" in added
    small = {
        "ld19",
        "ld19._lazy",
        "ld19.errors",  # ld19 imports its errors at once (a few classes, no imports)
        "ld19.testing",
        "ld19.testing.plugin",
        "ld19.testing.profiles",
        "ld19.testing._hypothesis",
    }
    assert added <= small
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "--fixtures", "-p", "no:cacheprovider", test],
        capture_output=True,
        text=True,
        cwd=str(tmp_path),
    )
    assert "virtual_lidar" in out.stdout and "lidar_stream" in out.stdout and "async_virtual_lidar" in out.stdout


@pytest.mark.slow
def test_plugin_registers_the_profiles_for_the_command_line(tmp_path: object) -> None:
    test = os.path.join(str(tmp_path), "test_profile.py")
    with open(test, "w") as f:
        f.write(
            "from hypothesis import settings\n"
            "def test_profile():\n"
            "    assert settings.get_current_profile_name() == 'ld19-ci'\n"
            "    assert settings.default.max_examples == 200 and settings.default.derandomize\n"
        )
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--hypothesis-profile=ld19-ci", test],
        capture_output=True,
        text=True,
        cwd=str(tmp_path),
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_import_ld19_does_not_import_testing_and_a_missing_hypothesis_is_explained() -> None:
    code = (
        "import sys\n"
        "import ld19\n"
        "assert 'ld19.testing' not in sys.modules and 'hypothesis' not in sys.modules\n"
        "sys.modules['hypothesis'] = None  # as if it were not installed\n"
        "import ld19.testing\n"
        "try:\n"
        "    from ld19.testing import streams\n"
        "except ImportError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pip install hypothesis" in out.stdout and "pip install '.[test]'" in out.stdout
