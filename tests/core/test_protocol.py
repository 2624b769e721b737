"""The wire protocol: CRC-8, the manual's packet, the encoders and the model table."""

from __future__ import annotations

import crcmod
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from ld19.crc import CRC_TABLE
from support.oracle import bitwise_crc8, crc8, parse_packet
from support.strategies import packet_fields

MANUAL_PACKET = bytes.fromhex(
    "54 2C 68 08 AB 7E E0 00 E4 DC 00 E2 D9 00 E5 D5 00 E3 D3 00 E4 D0 00 E9 CD 00 E4 CA 00"
    "E2 C7 00 E9 C5 00 E5 C2 00 E5 C0 00 E5 BE 82 3A 1A 50"
)
MANUAL_DISTANCES = [224, 220, 217, 213, 211, 208, 205, 202, 199, 197, 194, 192]
MANUAL_INTENSITIES = [228, 226, 229, 227, 228, 233, 228, 226, 233, 229, 229, 229]


def test_crc_check_value() -> None:
    assert ld19.crc8(b"123456789") == 0xC3


def test_crc_table_matches_crcmod() -> None:
    reference = crcmod.mkCrcFun(0x14D, initCrc=0, rev=False, xorOut=0)
    assert list(CRC_TABLE) == [reference(bytes([b])) for b in range(256)]


@given(st.binary(max_size=200))
def test_crc_matches_bitwise_and_crcmod(data: bytes) -> None:
    reference = crcmod.mkCrcFun(0x14D, initCrc=0, rev=False, xorOut=0)
    assert ld19.crc8(data) == bitwise_crc8(data) == crc8(data) == reference(data)


def test_manual_packet_crc() -> None:
    assert MANUAL_PACKET[-1] == 0x50
    assert ld19.crc8(MANUAL_PACKET[:-1]) == 0x50
    assert ld19.crc8(MANUAL_PACKET) == 0


def test_manual_packet_decodes_to_documented_values(backend: str) -> None:
    packets = ld19.decode(MANUAL_PACKET, backend=backend)  # type: ignore[arg-type]
    assert packets.dtype == ld19.PACKET_DTYPE
    assert len(packets) == 1
    p = packets[0]
    assert p["speed"] == 2152
    assert p["start_angle"] == 32427  # 324.27 deg
    assert p["end_angle"] == 33470  # 334.70 deg
    assert p["timestamp"] == 6714
    assert p["distance"].tolist() == MANUAL_DISTANCES
    assert p["intensity"].tolist() == MANUAL_INTENSITIES


def test_encode_reproduces_the_manual_packet() -> None:
    encoded = ld19.encode_packet(
        speed=2152,
        start_angle=32427,
        end_angle=33470,
        timestamp=6714,
        distances=MANUAL_DISTANCES,
        intensities=MANUAL_INTENSITIES,
    )
    assert encoded == MANUAL_PACKET


@given(packet_fields())
def test_encode_is_parsed_back_by_the_oracle(fields: dict[str, object]) -> None:
    frame = ld19.encode_packet(**fields)  # type: ignore[arg-type]
    assert len(frame) == ld19.PACKET_LEN
    assert frame[:2] == b"\x54\x2c"
    assert bitwise_crc8(frame) == 0
    assert parse_packet(frame) == (
        fields["speed"],
        fields["start_angle"],
        fields["end_angle"],
        fields["timestamp"],
        tuple(fields["distances"]),  # type: ignore[arg-type]
        tuple(fields["intensities"]),  # type: ignore[arg-type]
    )


GOOD = {
    "speed": 3600,
    "start_angle": 0,
    "end_angle": 960,
    "timestamp": 0,
    "distances": [1000] * 12,
    "intensities": [200] * 12,
}


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("speed", 70000, "speed=70000 is out of range: expected 0..65535"),
        ("speed", -1, "speed=-1 is out of range"),
        ("start_angle", 36000, r"start_angle=36000 is out of range: expected 0..35999 \(0.01 degree\)"),
        ("end_angle", -5, "end_angle=-5 is out of range"),
        ("timestamp", 30000, r"timestamp=30000 is out of range: expected 0..29999 \(milliseconds\)"),
        ("distances", [1000] * 11, "distances must hold exactly 12 values, got 11"),
        ("distances", [1000] * 11 + [65536], r"distances\[11\]=65536 is out of range"),
        ("intensities", [256] + [0] * 11, r"intensities\[0\]=256 is out of range: expected 0..255"),
    ],
)
def test_encode_rejects_out_of_range_fields(field: str, value: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ld19.encode_packet(**{**GOOD, field: value})  # type: ignore[arg-type]


@pytest.mark.parametrize("value", [1.5, "10", True, None])
def test_encode_rejects_non_integers(value: object) -> None:
    with pytest.raises(TypeError, match="speed must be an integer"):
        ld19.encode_packet(**{**GOOD, "speed": value})  # type: ignore[arg-type]


def test_models_table() -> None:
    assert set(ld19.MODELS) == {"LD06", "LD19", "STL-19P", "STL-27L", "STL-06P", "STL-26", "LD14P", "LD14"}
    ld19_model = ld19.get_model("ld19")
    assert (ld19_model.baud, ld19_model.samples_per_second, ld19_model.packets_per_second) == (230400, 4500, 375)
    assert ld19_model.link_load == pytest.approx(0.765, abs=5e-4)
    assert (ld19_model.scan_hz, ld19_model.default_hz, ld19_model.range_m) == ((5.0, 13.0), 10.0, (0.02, 12.0))
    assert ld19_model.speed_control == "pwm" and not ld19_model.takes_commands
    stl = ld19.MODELS["STL-27L"]
    assert (stl.baud, stl.samples_per_second, stl.packets_per_second) == (921600, 21600, 1800)
    assert stl.link_load == pytest.approx(0.918, abs=5e-4)
    assert ld19.MODELS["LD14"].baud == 115200
    assert ld19.MODELS["STL-26"].link_load is None
    # LD14P datasheet (Waveshare D200 wiki): 0.1-8 m, 4000 Hz, 230400, 6 Hz by default, 2-8 Hz set by command
    ld14p = ld19.MODELS["LD14P"]
    assert (ld14p.baud, ld14p.samples_per_second, ld14p.range_m) == (230400, 4000, (0.1, 8.0))
    assert (ld14p.scan_hz, ld14p.default_hz, ld14p.takes_commands) == ((2.0, 8.0), 6.0, True)
    stl19p = ld19.MODELS["STL-19P"]  # DTOF, 5000 measurements/s (youyeetoo wiki), 230400 (Waveshare D500, lds2d)
    assert (stl19p.ranging, stl19p.baud, stl19p.samples_per_second, stl19p.speed_control) == (
        "DTOF",
        230400,
        5000,
        "pwm",
    )
    for m in ld19.MODELS.values():
        lo, hi = m.scan_hz
        assert 0 < lo <= m.default_hz <= hi and 0 < m.range_m[0] < m.range_m[1]


@pytest.mark.parametrize(
    ("spelling", "name"),
    [
        ("LD19", "LD19"),
        ("LDROBOT-LD19", "LD19"),
        ("ldrobot_ld19", "LD19"),
        ("Ld19", "LD19"),
        ("LDROBOT LD19", "LD19"),
        ("STL19P", "STL-19P"),
        ("ldrobot-stl-19p", "STL-19P"),
        ("stl_27l", "STL-27L"),
        ("LDLiDAR LD14P", "LD14P"),  # the vendor SDK's own spelling
        ("ld14", "LD14"),
    ],
)
def test_model_names_users_type_resolve(spelling: str, name: str) -> None:
    assert ld19.get_model(spelling) is ld19.MODELS[name]


def test_stl19p_decodes() -> None:
    decoder = ld19.Decoder("STL19P")
    assert decoder.model.name == "STL-19P"
    assert len(decoder.feed(MANUAL_PACKET)) == 1


@pytest.mark.parametrize("bad", ["LD99", "LDROBOT", "", "LD19X", "RPLIDAR-LD19"])
def test_unknown_models_list_the_known_names(bad: str) -> None:
    known = "LD06, LD19, STL-19P, STL-27L, STL-06P, STL-26, LD14P, LD14"
    with pytest.raises(ValueError, match=rf"unknown lidar model {bad!r}: expected one of {known} \(any case"):
        ld19.get_model(bad)
    with pytest.raises(TypeError, match="model must be a model name"):
        ld19.get_model(19)  # type: ignore[arg-type]


def test_health_and_device_info_round_trip() -> None:
    frame = ld19.encode_health(0x03)
    assert frame[:3] == b"\x54\xe0\x03" and len(frame) == 4 and bitwise_crc8(frame) == 0
    health = ld19.Health.from_bytes(frame)
    assert health.motor_stall and health.window_occluded
    info = ld19.DeviceInfo(speed=3600, product_version=2, serial_number=0x0123456789ABCDEF, hw_version=5, fw_version=7)
    frame = ld19.encode_device_info(info)
    assert len(frame) == 23 and frame[:2] == b"\x54\x0f" and bitwise_crc8(frame) == 0
    assert frame[6:10] == (0x01234567).to_bytes(4, "little")  # sn_high comes first
    assert ld19.DeviceInfo.from_bytes(frame) == info
