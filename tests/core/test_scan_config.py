"""Each scan option does what it says (each test fails if its option is ignored), and bad values are rejected."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from ld19.filters import BODY, LOW_INTENSITY, MASKED, NEAR_FILTER, NO_RETURN, OUT_OF_RANGE
from support.scan_synth import full_scan, synth_packets


def at(scan: ld19.Scan, native_deg: float) -> int:
    return int(np.argmin(np.abs(scan.native_angle - native_deg)))


def test_native_clockwise_becomes_counter_clockwise() -> None:
    scan = full_scan(distance=lambda a: 1000)
    k = at(scan, 90.3)  # native 90 deg clockwise = the sensor's right
    assert scan.native_angle[k] == 90.4
    assert scan.angle[k] == pytest.approx(-math.radians(90.4))
    x, y = scan.xy()[k]
    assert x == pytest.approx(-math.sin(math.radians(0.4))) and y == pytest.approx(-math.cos(math.radians(0.4)))
    assert np.all(np.diff(np.unwrap(scan.angle)) < 0)


def test_mirrored_mounting_flips_the_direction() -> None:
    scan = full_scan(distance=lambda a: 1000, mirrored=True)
    k = at(scan, 90.3)
    assert scan.angle[k] == pytest.approx(math.radians(90.4))
    assert scan.xy()[k][1] == pytest.approx(math.cos(math.radians(0.4)))
    assert np.all(np.diff(np.unwrap(scan.angle)) > 0)


@given(yaw=st.floats(min_value=-2 * math.pi, max_value=2 * math.pi))
def test_yaw_offset_rotates_the_scan(yaw: float) -> None:
    base = full_scan()
    turned = full_scan(yaw_offset=yaw)
    delta = (turned.angle - base.angle - yaw + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(delta, 0, atol=1e-9)
    assert np.all((turned.angle >= -math.pi) & (turned.angle < math.pi))


def test_masked_sectors_several_and_wrapping() -> None:
    sectors = [(3.0, -3.0), (0.5, 1.0)]  # the first wraps across +-pi
    scan = full_scan(masked_sectors=sectors)
    a = scan.angle
    inside = (np.abs(a) >= 3.0) | ((a >= 0.5) & (a <= 1.0))
    assert inside.sum() > 20
    np.testing.assert_array_equal((scan.flags & MASKED) != 0, inside)
    assert np.all(np.isnan(scan.range[inside])) and not np.any(np.isnan(scan.range[~inside]))
    assert not np.any(full_scan().flags & MASKED)


def test_body_radius_flags_the_robot_itself() -> None:
    scan = full_scan(distance=lambda a: 120 if a < 180 else 800, body_radius=0.15)
    near = scan.native_angle < 180
    np.testing.assert_array_equal(scan.flags == BODY, near)
    assert np.all(np.isnan(scan.range[near])) and np.all(scan.range[~near] == 0.8)
    assert np.all(full_scan(distance=lambda a: 120 if a < 180 else 800).valid)


def test_range_limits_default_to_the_model_and_can_be_set() -> None:
    dist = lambda a: 15000 if a < 90 else (300 if a < 180 else 1000)  # noqa: E731
    scan = full_scan(distance=dist)  # LD19: 0.02..12 m
    np.testing.assert_array_equal(scan.flags == OUT_OF_RANGE, scan.native_angle < 90)
    assert scan.range_min == 0.02 and scan.range_max == 12.0
    assert np.all(full_scan(distance=dist, model="STL-27L").valid)  # STL-27L reaches 25 m
    tight = full_scan(distance=dist, range_min=0.5, range_max=20.0)
    np.testing.assert_array_equal(tight.flags == OUT_OF_RANGE, (tight.native_angle >= 90) & (tight.native_angle < 180))
    assert tight.to_laserscan().range_min == 0.5 and tight.to_laserscan().range_max == 20.0


def test_min_intensity_flags_weak_returns() -> None:
    scan = full_scan(intensity=lambda a: 10 if a < 100 else 200, min_intensity=50)
    np.testing.assert_array_equal(scan.flags == LOW_INTENSITY, scan.native_angle < 100)
    assert np.all(full_scan(intensity=lambda a: 10 if a < 100 else 200).valid)


def test_no_return_is_flagged_and_nan() -> None:
    scan = full_scan(distance=lambda a: 0 if 10 <= a < 30 else 1000)
    gone = (scan.native_angle >= 10) & (scan.native_angle < 30)
    np.testing.assert_array_equal(scan.flags == NO_RETURN, gone)
    assert np.all(np.isnan(scan.range[gone]))
    assert np.all(np.isnan(scan.to_laserscan(bins=36, angle_min=0.0).ranges[34]))  # robot -20..-10 deg


def _near_world(a: float) -> tuple[float, int]:
    """(mm, intensity) by native degree: a 1 m circle with spikes and groups the near filter must judge."""
    if 100.0 <= a < 100.5:
        return 300, 100  # lone spike, dim: removed
    if 200.0 <= a < 200.5:
        return 300, 230  # lone spike, bright (>= 220): kept
    if 250.0 <= a < 253.5:
        return 2000, 10  # small group (5 points), very dim: removed
    if 300.0 <= a < 303.5:
        return 2000, 100  # small group, ordinary: kept
    if 50.0 <= a < 50.5:
        return 6000, 10  # beyond 5 m: never touched
    if a >= 358.0 or a < 1.0:
        return 2500, 100  # 4 points across 0/360: one group of 4 once merged (kept); 2 + 2 would be removed
    return 1000, 200


def test_near_filter_matches_the_vendor_rules() -> None:
    dist, inten = (lambda a: _near_world(a)[0]), (lambda a: _near_world(a)[1])
    scan = full_scan(distance=dist, intensity=inten, near_filter=True)
    a = scan.native_angle
    removed = ((a >= 100) & (a < 100.5)) | ((a >= 250) & (a < 253.5))
    assert removed.sum() == 1 + 4  # points every 0.8 degree
    np.testing.assert_array_equal((scan.flags & NEAR_FILTER) != 0, removed)
    assert np.all(np.isnan(scan.range[removed]))
    np.testing.assert_array_equal(scan.distance_mm[removed], [300, 2000, 2000, 2000, 2000])  # raw kept
    assert scan.valid.sum() == len(scan) - 5
    off = full_scan(distance=dist, intensity=inten)
    assert off.valid.all()


def test_max_gap_time_decides_between_lost_packets_and_a_reset() -> None:
    a = synth_packets(100)
    gap = 6 * 12 / 4500  # 6 packets missing: 16 ms, 57.6 deg
    b = synth_packets(100, t0=100 * 12 / 4500 + gap, start_deg=(100 * 12 * 0.8 + gap * 3600) % 360)
    data = b"".join(a + b)
    lenient = ld19.scans(data, include_incomplete=True)  # default 50 ms: the packets are counted as lost
    assert sum(s.lost_packets for s in lenient) == 6
    assert sum(not s.complete for s in lenient) == 2  # only the stream's first and last partial turns
    strict = ld19.scans(data, max_gap_time=0.01, include_incomplete=True)
    assert sum(s.lost_packets for s in strict) == 0
    assert sum(not s.complete for s in strict) == 4


def test_max_gap_angle_decides_between_lost_packets_and_a_reset() -> None:
    a = synth_packets(100)
    b = synth_packets(100, t0=100 * 12 / 4500 + 1 / 60, start_deg=(100 * 12 * 0.8 + 60) % 360)  # 60 deg, 6.25 pkts
    data = b"".join(a + b)
    assert sum(s.lost_packets for s in ld19.scans(data, include_incomplete=True)) == 6
    strict = ld19.scans(data, max_gap_angle=math.radians(30), include_incomplete=True)
    assert sum(s.lost_packets for s in strict) == 0
    assert sum(not s.complete for s in strict) == 4


def test_include_incomplete() -> None:
    data = b"".join(synth_packets(120, start_deg=100))
    assert [s.complete for s in ld19.scans(data, include_incomplete=True)] == [False, True, True, False]
    assert [s.complete for s in ld19.scans(data, include_incomplete=False)] == [True, True]


def test_host_window_bounds_the_memory_of_the_estimator() -> None:
    packets = ld19.decode(b"".join(synth_packets(375 * 6)))  # 6 s
    for window, expected in ((1.0, 100.5), (30.0, 100.0)):
        asm = ld19.ScanAssembler(include_incomplete=True, host_window=window)
        for k in range(len(packets)):
            t = float(packets["timestamp"][k]) / 1000 + 11 * 0.8 / 3600 + 47 * 10 / 230400
            step = 0.5 if k >= 375 * 3 else 0.0  # the host clock steps forward by 0.5 s after 3 s
            asm.push(packets[k : k + 1], host_time=t + 100.0 + step)
        assert asm.clock_offset == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("yaw_offset", 7.0, "yaw_offset"),
        ("yaw_offset", math.nan, "yaw_offset"),
        ("range_min", -1.0, "range_min"),
        ("range_max", 0.01, "range_max"),
        ("body_radius", -0.1, "body_radius"),
        ("min_intensity", 256, "min_intensity"),
        ("max_gap_time", 0.0, "max_gap_time"),
        ("max_gap_angle", 7.0, "max_gap_angle"),
        ("host_window", -1.0, "host_window"),
        ("masked_sectors", [(1.0, 1.0)], r"masked_sectors\[0\]"),
        ("masked_sectors", [(0.0, 9.0)], r"masked_sectors\[0\]\[1\]"),
    ],
)
def test_bad_values_raise_value_errors_naming_the_field(option: str, value: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ld19.ScanAssembler(**{option: value})


@pytest.mark.parametrize(
    ("option", "value"),
    [("mirrored", 1), ("min_intensity", 1.5), ("masked_sectors", [1.0]), ("range_min", "near"), ("bogus", 1)],
)
def test_wrong_types_raise_type_errors(option: str, value: object) -> None:
    with pytest.raises(TypeError, match=option):
        ld19.ScanAssembler(**{option: value})
