"""Scan assembly: geometry, partition of points into revolutions, chunking, lost packets, timing, LaserScan."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ld19
import ld19.testing
from ld19.filters import NO_RETURN, OUT_OF_RANGE
from support.scan_synth import packets_per_turn, synth_packets, wall_distance

speeds = st.integers(min_value=1800, max_value=4680)  # 5..13 Hz
starts = st.floats(min_value=0.0, max_value=359.99)


def assemble_one_by_one(packets: np.ndarray, **config: object) -> list[ld19.Scan]:
    asm = ld19.ScanAssembler(include_incomplete=True, **config)
    out: list[ld19.Scan] = []
    for k in range(len(packets)):
        out += asm.push(packets[k : k + 1])
    return out + asm.flush()


def assert_same_scans(a: list[ld19.Scan], b: list[ld19.Scan]) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for name in ("angle", "range", "intensity", "time", "native_angle", "distance_mm", "flags"):
            np.testing.assert_array_equal(getattr(x, name), getattr(y, name), err_msg=name)
        for name in ("start_time", "duration", "frequency", "complete", "lost_packets"):
            assert getattr(x, name) == getattr(y, name), name


@given(r=st.integers(min_value=100, max_value=11000), speed=speeds, start=starts)
def test_circle_gives_its_radius_everywhere(r: int, speed: int, start: float) -> None:
    n = math.ceil(3 * packets_per_turn(speed))
    scans = ld19.scans(
        b"".join(synth_packets(n, speed=speed, start_deg=start, distance=lambda a: r)), include_incomplete=True
    )
    full = [s for s in scans if s.complete]
    assert len(full) >= 1
    for s in scans:
        assert np.all(s.valid)
        np.testing.assert_allclose(s.range, r / 1000, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.hypot(*s.xy().T), r / 1000, atol=1e-9)
    for s in full:  # a complete scan covers the whole turn, one point per sample
        assert len(s) == pytest.approx(4500 * 360 / speed, abs=2)


@given(d=st.integers(min_value=200, max_value=3000), normal=st.floats(min_value=0, max_value=359.0), speed=speeds)
def test_wall_at_distance_d_reads_d_over_cos(d: int, normal: float, speed: int) -> None:
    n = math.ceil(2.5 * packets_per_turn(speed))
    scans = ld19.scans(
        b"".join(synth_packets(n, speed=speed, distance=wall_distance(d, normal))), include_incomplete=True
    )
    seen = 0
    for s in scans:
        v = s.valid
        # In the robot frame (CCW) the wall normal lies at -normal.
        expected = d / 1000 / np.cos(s.angle[v] + math.radians(normal))
        np.testing.assert_allclose(s.range[v], expected, atol=0.0006)
        far = s.distance_mm[~v] > 12000  # grazing incidence beyond the LD19's 12 m
        assert np.all(s.flags[~v][~far] == NO_RETURN)  # behind the wall: no return
        assert np.all(s.flags[~v][far] == OUT_OF_RANGE)
        # every valid point lies on the wall line: projection on the normal is d
        xy = s.xy(valid_only=True)
        normal_dir = np.array([math.cos(-math.radians(normal)), math.sin(-math.radians(normal))])
        np.testing.assert_allclose(xy @ normal_dir, d / 1000, atol=0.0006)
        seen += int(v.sum())
    assert seen > 0


@given(
    n=st.integers(min_value=1, max_value=130),
    start=starts,
    speed=speeds,
    drops=st.sets(st.integers(min_value=0, max_value=129), max_size=6),
)
def test_every_point_in_exactly_one_scan_in_order(n: int, start: float, speed: int, drops: set[int]) -> None:
    data = b"".join(synth_packets(n, speed=speed, start_deg=start, drop=drops))
    packets = ld19.decode(data)
    scans = ld19.scans(packets, include_incomplete=True)
    assert sum(len(s) for s in scans) == 12 * len(packets)
    if scans:
        dist = np.concatenate([s.distance_mm for s in scans])
        np.testing.assert_array_equal(dist, packets["distance"].reshape(-1))
        t = np.concatenate([s.time for s in scans]).reshape(-1, 12)
        assert np.all(np.diff(t, axis=1) > 0)  # within a packet: strictly increasing
        assert np.all(np.diff(t[:, 0]) > 0)  # packet timestamps: strictly increasing
        assert np.all(np.diff(t.reshape(-1)) > -0.001)  # across packets: the stamps' 1 ms quantisation only
    for s in scans:
        assert len(s) > 0
        assert np.all(np.diff(s.native_angle) > 0), "native angles strictly increase within a scan"
        assert np.all((s.native_angle >= 0) & (s.native_angle < 360))
        assert np.all((s.angle >= -math.pi) & (s.angle < math.pi))
        assert np.all(np.diff(np.unwrap(s.angle)) < 0), "CW sensor: robot-frame angle decreases in time"


@given(
    cuts=st.lists(st.integers(min_value=0, max_value=40), min_size=1, max_size=30),
    start=starts,
    drops=st.sets(st.integers(min_value=0, max_value=159), max_size=4),
    gap_at=st.integers(min_value=0, max_value=159),
    near=st.booleans(),
)
def test_chunking_never_changes_the_scans(
    cuts: list[int], start: float, drops: set[int], gap_at: int, near: bool
) -> None:
    first = synth_packets(gap_at, start_deg=start, drop=drops, distance=lambda a: 800 + 5 * a)
    second = synth_packets(160 - gap_at, start_deg=start + 90, t0=5.0, distance=lambda a: 4000 - 3 * a)
    packets = ld19.decode(b"".join(first + second))
    whole = ld19.scans(packets, near_filter=near, include_incomplete=True)
    asm = ld19.ScanAssembler(include_incomplete=True, near_filter=near)
    chunked: list[ld19.Scan] = []
    pos = 0
    for c in cuts:
        chunked += asm.push(packets[pos : pos + c])
        pos += c
    chunked += asm.push(packets[pos:])
    chunked += asm.flush()
    assert_same_scans(whole, chunked)
    assert_same_scans(whole, assemble_one_by_one(packets, near_filter=near))


@given(
    speed=speeds,
    start=starts,
    where=st.floats(min_value=0.05, max_value=0.95),
    run=st.integers(min_value=1, max_value=5),
)
def test_dropped_packets_are_detected_and_counted(speed: int, start: float, where: float, run: int) -> None:
    per_turn = packets_per_turn(speed)
    n = math.ceil(4 * per_turn)
    first = math.floor(1.5 * per_turn + where * per_turn)
    drops = set(range(first, first + run))
    scans = ld19.scans(b"".join(synth_packets(n, speed=speed, start_deg=start, drop=drops)), include_incomplete=True)
    assert sum(s.lost_packets for s in scans) == run
    intact = ld19.scans(b"".join(synth_packets(n, speed=speed, start_deg=start)), include_incomplete=True)
    assert sum(s.lost_packets for s in intact) == 0
    assert [s.complete for s in scans] == [s.complete for s in intact]


def test_lost_packet_is_charged_to_its_own_revolution() -> None:
    per_turn = packets_per_turn()  # 37.5
    scans = ld19.scans(
        b"".join(synth_packets(200, drop={60})), include_incomplete=True
    )  # packet 60: middle of the second turn
    assert [s.lost_packets for s in scans] == [0, 1, 0, 0, 0, 0]
    assert len(scans[1]) == round(12 * per_turn) - 12


def test_ld06_manual_packet_rate_is_not_a_loss() -> None:
    # The LD06 manual's packet: 2152 deg/s, ~2300 samples/s; its point spacing is twice the speed/4500 estimate.
    scans = ld19.scans(b"".join(synth_packets(200, speed=2152, sps=2300)), model="LD06", include_incomplete=True)
    assert sum(s.lost_packets for s in scans) == 0
    assert sum(s.complete for s in scans) >= 3


@given(t0=st.floats(min_value=29.0, max_value=29.99), speed=speeds)
def test_timestamps_survive_the_30000_ms_wrap(t0: float, speed: int) -> None:
    n = math.ceil(25 * packets_per_turn(speed))  # > 1 s of data, across the wrap
    scans = ld19.scans(b"".join(synth_packets(n, speed=speed, t0=t0)), include_incomplete=True)
    assert all(s.lost_packets == 0 for s in scans)
    t = np.concatenate([s.time for s in scans])
    assert np.all(np.diff(t[::12]) > 0)
    assert t[0] == pytest.approx(t0 % 30, abs=0.001)
    assert t[-1] - t[0] == pytest.approx((12 * n - 1) / 4500, abs=0.002)
    assert t[-1] > 30.0
    for s in scans:
        if s.complete:
            assert s.duration == pytest.approx(360 / speed, abs=0.003)


@given(speed=speeds, start=starts)
def test_frequency_matches_the_encoded_speed(speed: int, start: float) -> None:
    scans = ld19.scans(
        b"".join(synth_packets(math.ceil(3 * packets_per_turn(speed)), speed=speed, start_deg=start)),
        include_incomplete=True,
    )
    for s in scans:
        assert s.frequency == pytest.approx(speed / 360, rel=1e-12)
        if s.complete:
            # device-clock duration agrees with the speed field (ms timestamps: ~1 ms jitter)
            assert (len(s) - 1) / 4500 == pytest.approx(s.duration, abs=0.0015)


def test_time_gap_starts_a_fresh_incomplete_scan() -> None:
    a = synth_packets(100)
    b = synth_packets(100, t0=(100 * 12) / 4500 + 0.2, start_deg=(100 * 12 * 0.8) % 360)  # 0.2 s of silence
    scans = ld19.scans(b"".join(a + b), include_incomplete=True)
    assert [s.complete for s in scans] == [False, True, False, False, True, True, False]
    assert sum(s.lost_packets for s in scans) == 0
    assert np.all(np.diff(np.concatenate([s.time for s in scans])[::12]) > 0)


def test_angle_jump_and_step_backwards_reset() -> None:
    a = synth_packets(100)
    jump = synth_packets(100, t0=100 * 12 / 4500, start_deg=(100 * 12 * 0.8 + 180) % 360)
    scans = ld19.scans(b"".join(a + jump), include_incomplete=True)
    assert sum(s.lost_packets for s in scans) == 0
    assert [s.complete for s in scans] == [False, True, False, False, True, False]
    back = synth_packets(100, t0=100 * 12 / 4500, start_deg=(100 * 12 * 0.8 - 5) % 360)
    scans = ld19.scans(b"".join(a + back), include_incomplete=True)
    assert [s.complete for s in scans] == [False, True, False, False, True, True, False]


def test_device_clock_going_backwards_resets_and_stays_monotonic() -> None:
    a = synth_packets(100, t0=20.0)
    b = synth_packets(100, t0=0.0, start_deg=(100 * 12 * 0.8) % 360)  # the device rebooted
    scans = ld19.scans(b"".join(a + b), include_incomplete=True)
    assert [s.complete for s in scans][:3] == [False, True, False]
    assert np.all(np.diff(np.concatenate([s.time for s in scans])[::12]) >= 0)


def test_first_partial_revolution_is_incomplete_and_can_be_dropped() -> None:
    data = b"".join(synth_packets(120, start_deg=200))
    scans = ld19.scans(data, include_incomplete=True)
    assert [s.complete for s in scans] == [False, True, True, False]
    assert scans[0].native_angle[0] == 200.0
    only = ld19.scans(data, include_incomplete=False)
    assert [s.complete for s in only] == [True, True]
    assert_same_scans(only, scans[1:3])


def test_a_point_landing_exactly_on_zero_starts_the_next_scan() -> None:
    # At 3600 deg/s points are 0.8 deg apart from 0: packet 37 spans 355.2..364.0 and its point 6 is exactly 360.
    scans = ld19.scans(b"".join(synth_packets(200)), include_incomplete=True)
    for s in scans[1:]:
        assert s.native_angle[0] == 0.0
    for s in scans[:-1]:
        assert s.native_angle[-1] == 359.2


def test_points_sit_exactly_on_packet_ends() -> None:
    packets = ld19.decode(b"".join(synth_packets(80, speed=3333, start_deg=1.234)))
    scans = ld19.scans(packets, include_incomplete=True)
    native = np.concatenate([s.native_angle for s in scans]).reshape(-1, 12)
    np.testing.assert_array_equal(native[:, 0], packets["start_angle"] / 100)
    np.testing.assert_array_equal(native[:, -1], packets["end_angle"] / 100)


def test_stalled_motor_gives_bounded_incomplete_scans() -> None:
    stream = [  # speed 0: every point at 10 degrees, forever
        ld19.encode_packet(
            speed=0,
            start_angle=1000,
            end_angle=1000,
            timestamp=(3 * k) % 30000,
            distances=[500] * 12,
            intensities=[100] * 12,
        )
        for k in range(1000)
    ]
    asm = ld19.ScanAssembler(include_incomplete=True)
    out = []
    for chunk in range(0, 1000, 7):
        out += asm.push(ld19.decode(b"".join(stream[chunk : chunk + 7])))
        assert asm.pending_points <= 1800
    assert len(out) >= 5 and not any(s.complete for s in out)
    assert all(len(s) <= 1800 for s in out)  # two turns at 5 Hz, the slowest rated speed


@given(
    dist=st.lists(st.integers(min_value=0, max_value=12000), min_size=38 * 12, max_size=38 * 12),
    inten=st.integers(min_value=0, max_value=255),
    bins=st.sampled_from([1, 7, 90, 360, 720, 1000]),
    angle_min=st.floats(min_value=-2 * math.pi, max_value=2 * math.pi),  # the allowed angles: one turn either way
)
def test_laserscan_bins_hold_the_minimum(dist: list[int], inten: int, bins: int, angle_min: float) -> None:
    d = iter(dist)
    packets = synth_packets(38 * 3, distance=lambda a: next(d, 1000), intensity=lambda a: (int(a * 7) + inten) % 256)
    scan = next(s for s in ld19.scans(b"".join(packets), include_incomplete=True) if s.complete)
    ls = scan.to_laserscan(bins=bins, angle_min=angle_min)
    inc = 2 * math.pi / bins
    assert ls.angle_increment == pytest.approx(inc)
    assert ls.angle_max == pytest.approx(angle_min + (bins - 1) * inc)
    assert ls.ranges.dtype == np.float32 and ls.intensities.dtype == np.float32 and len(ls.ranges) == bins
    assert ls.scan_time == pytest.approx(1 / scan.frequency)
    assert ls.time_increment == pytest.approx(-1 / scan.frequency / bins)  # ccw bins run against the turn
    # stamp: when the beam swept bin 0's centre, counted clockwise from the first point (0..one turn later)
    sweep = ((scan.angle[0] - (angle_min + inc / 2)) % (2 * math.pi)) / (2 * math.pi)
    assert ls.stamp == pytest.approx(scan.start_time + sweep / scan.frequency, abs=1e-12)
    b = np.floor(((scan.angle - angle_min) % (2 * math.pi)) / inc).astype(int)
    b = np.minimum(b, bins - 1)
    for k in range(bins):
        sel = (b == k) & scan.valid
        if not sel.any():
            assert np.isnan(ls.ranges[k]) and np.isnan(ls.intensities[k])
            continue
        j = np.flatnonzero(sel)[np.argmin(scan.range[sel])]
        assert ls.ranges[k] == np.float32(scan.range[j])
        assert ls.intensities[k] == scan.intensity[j]


def test_default_bins_are_filled_by_a_10hz_ld19() -> None:
    scan = next(s for s in ld19.scans(b"".join(synth_packets(120)), include_incomplete=True) if s.complete)
    ls = scan.to_laserscan()
    assert len(ls.ranges) == 360 and not np.isnan(ls.ranges).any()
    assert ls.angle_min == -math.pi and ls.angle_max == pytest.approx(math.pi - math.radians(1))


def test_laserscan_rejects_bad_arguments() -> None:
    scan = ld19.scans(b"".join(synth_packets(40)), include_incomplete=True)[0]
    with pytest.raises(ValueError, match="bins"):
        scan.to_laserscan(bins=0)
    with pytest.raises(ValueError, match="angle_min"):
        scan.to_laserscan(angle_min=math.inf)


def test_scan_arrays_are_read_only_and_push_checks_its_input() -> None:
    scan = ld19.scans(b"".join(synth_packets(40)), include_incomplete=True)[0]
    with pytest.raises(ValueError):
        scan.range[0] = 1.0
    with pytest.raises(TypeError, match="PACKET_DTYPE"):
        ld19.ScanAssembler(include_incomplete=True).push(np.zeros(3))  # type: ignore[arg-type]
    assert ld19.ScanAssembler(include_incomplete=True).push(np.empty(0, ld19.PACKET_DTYPE)) == []


def test_returned_scans_never_alias_internal_buffers() -> None:
    a = synth_packets(1, distance=lambda a: 800)
    b = synth_packets(60, t0=5.0, start_deg=90, distance=lambda a: 3000)
    packets = ld19.decode(b"".join(a + b))
    asm = ld19.ScanAssembler(include_incomplete=True)
    first = asm.push(packets[:1]) + asm.push(packets[1:2])  # a one-packet scan, closed by a reset
    assert len(first) == 1 and len(first[0]) == 12
    for k in range(2, len(packets)):
        asm.push(packets[k : k + 1])
    assert np.all(first[0].distance_mm == 800) and np.all(first[0].range == 0.8)


@settings(max_examples=min(settings.default.max_examples, 30))
@given(ld19.testing.scans(), st.sampled_from([90, 360, 720]))
def test_laserscan_keeps_the_nearest_point_of_realistic_scans(scan: ld19.Scan, bins: int) -> None:
    ls = scan.to_laserscan(bins)
    if scan.valid.any():
        assert np.float32(np.nanmin(scan.range)) == np.nanmin(ls.ranges)
        assert np.count_nonzero(np.isfinite(ls.ranges)) <= min(bins, int(scan.valid.sum()))
    else:
        assert np.all(np.isnan(ls.ranges))
