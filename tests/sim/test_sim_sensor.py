"""The virtual LD19's byte stream, checked through the project's own decoder."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from ld19.protocol import TIMESTAMP_MODULO, DeviceInfo
from ld19.sim import VirtualLD19, circular_room, crc8_rows, encode_packets, room
from ld19.testing import to_bytes

FS = 4500
PPS = FS / 12  # LD19 packets per second


def native_angles(packets: np.ndarray) -> np.ndarray:
    """Per-point native angles in degrees, as the protocol reference defines them."""
    start = packets["start_angle"].astype(np.float64)
    diff = (packets["end_angle"].astype(np.float64) - start + 36000) % 36000
    return ((start[:, None] + diff[:, None] * np.arange(12) / 11) % 36000) / 100


def test_packet_rate_is_exact() -> None:
    sensor = VirtualLD19(room("default"))
    packets = ld19.decode(sensor.advance(10.0))
    assert len(packets) == 3750
    assert sensor.packet_index == 3750
    # awkward chunks: the count is floor(total time * 375) at every step
    total = Fraction(10)
    for dt in (Fraction(1, 7), Fraction(1, 60), Fraction(1, 3), Fraction(1, 1000)) * 25:
        sensor.advance(dt)
        total += dt
        assert sensor.packet_index == math.floor(total * 375)


def test_packets_n_and_truth_shapes() -> None:
    sensor = VirtualLD19(room("default"))
    data = sensor.packets(10)
    assert len(data) == 470 and len(ld19.decode(data)) == 10
    assert sensor.time == pytest.approx(10 * 12 / FS)
    t = sensor.last_truth
    assert t.range_m.shape == t.angle_deg.shape == t.distance_mm.shape == (10, 12)
    assert list(t.packet_index) == list(range(10))
    assert sensor.packets(0) == b""
    assert len(sensor.last_truth.packet_index) == 0


def test_other_models_rates() -> None:
    sensor = VirtualLD19(room("default"), model="STL-27L")
    assert len(ld19.decode(sensor.advance(1.0), "STL-27L")) == 21600 // 12
    ld14 = VirtualLD19(room("default"), model="LD14")
    assert len(ld19.decode(ld14.advance(Fraction(6, 5)))) == 230  # 1.2 s * 2300 / 12 = 230 exactly
    # a float dt is taken exactly as the binary number it is: 1.2 is a hair below 6/5, so one packet short
    assert len(ld19.decode(VirtualLD19(room("default"), model="LD14").advance(1.2))) == 229


@pytest.mark.parametrize("hz", [5.0, 10.0, 13.0])
def test_speed_field_and_angular_step(hz: float) -> None:
    sensor = VirtualLD19(room("default"), scan_hz=hz, speed_jitter=0.002)
    packets = ld19.decode(sensor.advance(4.0))
    speed = packets["speed"].astype(np.float64)
    nominal = 360 * hz
    assert abs(speed.mean() - nominal) < 0.001 * nominal
    assert np.all(np.abs(speed - nominal) <= 3 * 0.002 * nominal + 1)
    assert speed.std() > 0  # there is jitter
    # 12 points span 11 sample intervals at speed / 4500 deg per sample
    span = (packets["end_angle"].astype(np.int64) - packets["start_angle"] + 36000) % 36000
    np.testing.assert_allclose(span, speed * 11 / FS * 100, atol=1.5)
    # consecutive packets continue where the previous one stopped (one more sample interval)
    gap = (packets["start_angle"][1:].astype(np.int64) - packets["end_angle"][:-1] + 36000) % 36000
    np.testing.assert_allclose(gap, speed[:-1] / FS * 100, atol=1.5)
    # revolutions per second = scan_hz: count the wraps of the start angle
    wraps = np.count_nonzero(np.diff(packets["start_angle"].astype(np.int64)) < 0)
    assert abs(wraps - 4.0 * hz) <= 1


def test_scan_hz_range_and_motor_lag() -> None:
    with pytest.raises(ValueError, match="scan_hz"):
        VirtualLD19(room("default"), scan_hz=20.0)
    sensor = VirtualLD19(room("default"), scan_hz=10.0, motor_tau_s=0.25)
    sensor.advance(0.5)
    sensor.set_scan_hz(5.0)
    assert sensor.scan_hz == 5.0
    first = ld19.decode(sensor.advance(0.1))["speed"]
    assert first[0] > 3400  # the motor cannot change instantly
    later = ld19.decode(sensor.advance(2.0))["speed"]
    assert abs(later[-100:].astype(float).mean() - 1800) < 10


def test_timestamp_is_ms_of_first_point_and_wraps() -> None:
    sensor = VirtualLD19(room("open"), start_timestamp_ms=29_000)
    packets = ld19.decode(sensor.advance(35.0))
    ts = packets["timestamp"].astype(np.int64)
    assert ts.max() < TIMESTAMP_MODULO
    assert np.count_nonzero(np.diff(ts) < 0) == 2  # wraps after 1 s and after 31 s
    p = np.arange(len(ts))
    np.testing.assert_array_equal(ts, (29_000 + p * 12_000 // FS) % TIMESTAMP_MODULO)


def test_circular_room_distances_within_noise() -> None:
    radius = 3.0
    sensor = VirtualLD19(circular_room(radius), dropout=0.002, seed=3)
    packets = ld19.decode(sensor.advance(4.0))
    d = packets["distance"].astype(np.float64).ravel()
    ret = d > 0
    assert 0.0005 < 1 - ret.mean() < 0.005  # random no-returns at about the configured rate
    err = d[ret] - radius * 1000
    assert abs(err.mean()) < 1.0
    assert 9.0 < err.std() < 11.0  # sigma 10 mm beyond 0.3 m
    assert np.mean(np.abs(err) <= 30) > 0.99  # 3 sigma
    inten = packets["intensity"].ravel()
    assert np.all(inten[~ret] == 0)
    assert 190 < inten[ret].mean() < 230  # white-ish surface, head-on, within 6 m


def test_near_range_noise_and_range_limits() -> None:
    near = ld19.decode(VirtualLD19(circular_room(0.2), dropout=0).advance(2.0))["distance"].astype(float).ravel()
    assert abs(near.mean() - 200) < 1.5 and 13.0 < near.std() < 17.0
    for radius in (0.015, 12.5):  # below 0.02 m and beyond 12 m: no return
        packets = ld19.decode(VirtualLD19(circular_room(radius)).advance(0.5))
        assert not packets["distance"].any() and not packets["intensity"].any()
    # dark surfaces return over a shorter range than the 12 m of a 70 % target
    dark = ld19.decode(VirtualLD19(circular_room(8.0, reflectivity=0.1)).advance(0.5))
    assert not dark["distance"].any()
    bright = ld19.decode(VirtualLD19(circular_room(8.0, reflectivity=0.9)).advance(0.5))
    assert (bright["distance"] > 0).mean() > 0.99
    # intensity falls with distance beyond 6 m
    assert bright["intensity"][bright["distance"] > 0].mean() < 0.8 * 208


def test_native_angles_are_clockwise() -> None:
    world = circular_room(6.0)
    world.add_target(0.0, 2.0, radius=0.2)  # on the robot's left (+y) when it faces +x
    sensor = VirtualLD19(world, pose=(0.0, 0.0, 0.0))
    packets = ld19.decode(sensor.advance(0.5))
    angles = native_angles(packets)
    hit = (packets["distance"] > 0) & (packets["distance"] < 3000)
    assert hit.sum() > 10
    assert np.all(np.abs(angles[hit] - 270) < 6)
    # turn the robot to face +y: the target is now straight ahead (native 0)
    sensor.set_pose(0.0, 0.0, math.pi / 2)
    packets = ld19.decode(sensor.advance(0.5))
    angles = native_angles(packets)
    hit = (packets["distance"] > 0) & (packets["distance"] < 3000)
    assert np.all(np.minimum(angles[hit], 360 - angles[hit]) < 6)


def test_decoded_stream_matches_ground_truth() -> None:
    sensor = VirtualLD19(room("default"), seed=11)
    packets = ld19.decode(sensor.advance(1.0))
    truth = sensor.last_truth
    np.testing.assert_array_equal(packets["distance"], truth.distance_mm)
    np.testing.assert_array_equal(packets["intensity"], truth.intensity)
    np.testing.assert_array_equal(packets["speed"], truth.speed)
    ret = packets["distance"] > 0
    err = packets["distance"][ret] / 1000 - truth.range_m[ret]
    assert np.all(np.abs(err) < 0.06)  # 6 sigma (15 mm below 0.3 m)
    # decoded angles agree with the exact angles within the 0.01 deg rounding
    diff = (native_angles(packets) - truth.angle_deg + 180) % 360 - 180
    assert np.abs(diff).max() < 0.011
    # the robot moved: the wall ahead (x = 2.5) comes closer
    ahead = truth.angle_deg.ravel() < 0.5
    assert truth.range_m.ravel()[ahead] == pytest.approx(2.5, abs=0.01)
    sensor.set_pose(1.0, 0.0, 0.0)
    sensor.advance(0.2)
    t = sensor.last_truth
    assert t.range_m.ravel()[t.angle_deg.ravel() < 0.5] == pytest.approx(1.5, abs=0.01)
    assert (t.pose == (1.0, 0.0, 0.0)).all()


def test_byte_damage_is_counted_as_crc_errors() -> None:
    sensor = VirtualLD19(room("default"), bit_error_rate=2e-4, seed=5)
    dec = ld19.Decoder()
    packets = dec.feed(sensor.advance(10.0))
    damaged = int(sensor.last_truth.damaged.sum())
    assert 200 < damaged < 400  # 3750 packets * 376 bits * 2e-4 ~ 280
    assert abs(len(packets) - (3750 - damaged)) <= 2
    s = dec.stats
    # a flipped header byte leaves no candidate frame (2 of 47 bytes); every other damaged packet fails its CRC
    assert 0.85 * damaged <= s.crc_errors <= 1.1 * damaged + 5
    assert s.bytes_fed == 3750 * 47


def test_dropped_packets_reduce_the_count() -> None:
    sensor = VirtualLD19(room("default"), packet_loss=0.05, seed=2)
    dec = ld19.Decoder()
    packets = dec.feed(sensor.advance(10.0))
    dropped = int(sensor.last_truth.dropped.sum())
    assert abs(dropped - 187.5) < 4 * math.sqrt(3750 * 0.05 * 0.95)
    assert len(packets) == 3750 - dropped == sensor.packets_sent
    assert sensor.packets_dropped == dropped
    assert dec.stats.crc_errors == 0
    kept = sensor.last_truth.packet_index[~sensor.last_truth.dropped]
    first_ts = (kept * 12_000 // FS) % TIMESTAMP_MODULO
    np.testing.assert_array_equal(packets["timestamp"], first_ts)


def test_deterministic_and_chunking_independent() -> None:
    def make(seed: int) -> VirtualLD19:
        return VirtualLD19(room("default"), seed=seed, bit_error_rate=1e-4, packet_loss=0.01, health_hz=1.0)

    whole = make(1).advance(3.0)
    assert whole == make(1).advance(3.0)
    assert whole != make(2).advance(3.0)
    chunked = make(1)
    assert b"".join(chunked.advance(Fraction(1, 100)) for _ in range(300)) == whole
    floats = make(1)
    assert b"".join(floats.advance(0.125) for _ in range(24)) == whole
    by_packets = make(1)
    data = b"".join(by_packets.packets(n) for n in (1, 10, 100, 1000))
    assert whole.startswith(data[: len(data) - 4 * 10])  # health frames may fall at the boundary


def test_health_frames_and_device_info() -> None:
    info = DeviceInfo(speed=3600, product_version=1, serial_number=123456789, hw_version=2, fw_version=3)
    sensor = VirtualLD19(room("default"), health_hz=2.0, health_code=0x02, device_info=info)
    dec = ld19.Decoder()
    packets = dec.feed(sensor.advance(3.0))
    assert len(packets) == 1125
    assert dec.stats.health_frames == 6 and dec.stats.info_frames == 1
    assert dec.stats.crc_errors == 0 and dec.stats.bytes_skipped == 0
    assert dec.health is not None and dec.health.window_occluded
    assert dec.device_info == info
    assert VirtualLD19(room("default")).advance(3.0).count(bytes([0x54, 0xE0])) == 0  # off by default


def test_validation() -> None:
    with pytest.raises(ValueError, match="dt"):
        VirtualLD19(room("default")).advance(-1.0)
    with pytest.raises(ValueError, match="packet_loss"):
        VirtualLD19(room("default"), packet_loss=2.0)
    with pytest.raises(ValueError, match="pose"):
        VirtualLD19(room("default")).set_pose(math.nan, 0, 0)


def test_numpy_backend_gives_the_same_bytes() -> None:
    a = VirtualLD19(room("table_legs"), caster="numba").advance(0.5)
    b = VirtualLD19(room("table_legs"), caster="numpy").advance(0.5)
    assert a == b


@given(
    n=st.integers(1, 5),
    data=st.data(),
)
def test_fast_encoder_matches_encode_packet(n: int, data: st.DataObject) -> None:
    u16 = st.integers(0, 0xFFFF)
    angle = st.integers(0, 35999)
    rows = [
        {
            "speed": data.draw(u16),
            "start_angle": data.draw(angle),
            "end_angle": data.draw(angle),
            "timestamp": data.draw(st.integers(0, TIMESTAMP_MODULO - 1)),
            "distances": data.draw(st.lists(u16, min_size=12, max_size=12)),
            "intensities": data.draw(st.lists(st.integers(0, 255), min_size=12, max_size=12)),
        }
        for _ in range(n)
    ]
    raw = encode_packets(
        np.array([r["speed"] for r in rows]),
        np.array([r["start_angle"] for r in rows]),
        np.array([r["end_angle"] for r in rows]),
        np.array([r["timestamp"] for r in rows]),
        np.array([r["distances"] for r in rows]),
        np.array([r["intensities"] for r in rows]),
    )
    assert raw.shape == (n, 47)
    assert raw.tobytes() == b"".join(ld19.encode_packet(**r) for r in rows)  # type: ignore[arg-type]


def test_fast_encoder_matches_on_a_simulated_stream() -> None:
    sensor = VirtualLD19(room("default"))
    data = sensor.advance(0.2)
    t = sensor.last_truth
    packets = ld19.decode(data)
    assert to_bytes(packets) == data  # each packet re-encoded by ld19.encode_packet
    assert len(t.packet_index) == len(packets)


@pytest.mark.parametrize("rows", [1, 10, 63, 64, 500])
def test_crc8_rows_both_paths(rows: int) -> None:
    block = np.random.default_rng(rows).integers(0, 256, (rows, 46), dtype=np.uint8)
    assert list(crc8_rows(block)) == [ld19.crc8(row.tobytes()) for row in block]


def test_mount_offset() -> None:
    # the sensor 0.2 m ahead of the robot centre, turned to face backwards
    sensor = VirtualLD19(room("default"), pose=(0.0, 0.0, 0.0), mount=(0.2, 0.0, math.pi))
    assert sensor.sensor_pose == pytest.approx((0.2, 0.0, math.pi))
    sensor.advance(0.2)
    t = sensor.last_truth
    front = (t.angle_deg < 0.5) | (t.angle_deg > 359.5)
    assert t.range_m[front] == pytest.approx(2.7, abs=0.01)  # the wall at x = -2.5, seen from x = 0.2
    left = np.abs(t.angle_deg - 270) < 0.5  # the sensor's left is the robot's right (-y): wall at y = -2
    assert t.range_m[left] == pytest.approx(2.0, abs=0.01)


def test_motion_within_a_call() -> None:
    sensor = VirtualLD19(circular_room(5.0), pose=(0.0, 0.0, 0.0))
    sensor.advance(1.0, to_pose=(1.0, 0.0, 0.0))
    t = sensor.last_truth
    assert sensor.pose == (1.0, 0.0, 0.0)
    x = t.pose[:, 0]
    np.testing.assert_allclose(x, np.clip(t.time_s, 0, 1), atol=1e-9)  # linear in time over the call
    front = t.angle_deg < 1.0
    # straight ahead the round wall is 5 - x away, x being where the robot was when that point was measured
    x_point = np.clip(t.time_s[:, None] + np.arange(12) / FS, 0, 1)
    np.testing.assert_allclose(t.range_m[front], 5.0 - x_point[front], atol=1e-3)
    # yaw turns the short way round, across +-pi
    sensor = VirtualLD19(circular_room(5.0), pose=(0.0, 0.0, 3.0))
    sensor.advance(0.5, to_pose=(0.0, 0.0, -3.0))
    yaw = sensor.last_truth.pose[:, 2]
    assert np.all(np.diff(yaw) >= 0) and yaw[-1] == pytest.approx(2 * math.pi - 3.0, abs=0.01)


def test_each_model_turns_at_its_own_default_rate() -> None:
    ld14p = VirtualLD19(room("default"), model="LD14P")  # 6 Hz by default, as the LD14P datasheet says
    assert ld14p.scan_hz == 6.0
    assert abs(float(ld19.decode(ld14p.advance(0.5))["speed"].mean()) - 2160) < 20
    assert VirtualLD19(room("default")).scan_hz == 10.0
    with pytest.raises(ValueError, match=r"scan_hz=10 is outside the LD14P's range 2-8 Hz"):
        VirtualLD19(room("default"), model="LD14P", scan_hz=10)
