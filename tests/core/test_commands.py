"""Command frames of the LD14P: the published bytes, the value field, validation, and the models that take none."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from ld19.commands import (
    COMMAND_LEN,
    CommandNotSupportedError,
    encode_command,
    encode_scan_hz,
    encode_start,
    encode_stop,
    require_commands,
)
from support.oracle import bitwise_crc8

# The LD14P's frames as published (KAIA.AI LDS library / lds2d tests / makerspet.com LD14P tutorial): see
# ld19.commands for the sources. 6 Hz = 2160 deg/s = 0x0870, little-endian.
DOCUMENTED_START = bytes.fromhex("54 A0 04 00 00 00 00 5E")
DOCUMENTED_STOP = bytes.fromhex("54 A1 04 00 00 00 00 4A")
DOCUMENTED_6_HZ = bytes.fromhex("54 A2 04 70 08 00 00 A1")


def test_frames_are_byte_identical_to_the_published_ones() -> None:
    assert encode_start() == encode_start("LD14P") == DOCUMENTED_START
    assert encode_stop() == DOCUMENTED_STOP
    assert encode_scan_hz(6) == encode_scan_hz(6.0, "ldrobot-ld14p") == DOCUMENTED_6_HZ


@pytest.mark.parametrize("frame", [DOCUMENTED_START, DOCUMENTED_STOP, DOCUMENTED_6_HZ])
def test_published_frames_carry_the_packet_crc(frame: bytes) -> None:
    assert len(frame) == COMMAND_LEN
    assert bitwise_crc8(frame) == 0  # the LD19 packet's CRC-8 (poly 0x4D) over the whole frame is zero


@given(st.floats(2.0, 8.0))
def test_any_rate_in_range_is_encoded_as_whole_degrees_per_second(hz: float) -> None:
    frame = encode_scan_hz(hz)
    assert frame[:3] == b"\x54\xa2\x04"
    assert int.from_bytes(frame[3:7], "little") == round(360 * hz)
    assert bitwise_crc8(frame) == 0


def test_rate_range_ends() -> None:
    assert encode_scan_hz(2)[3:7] == (720).to_bytes(4, "little")
    assert encode_scan_hz(8)[3:7] == (2880).to_bytes(4, "little")
    for hz in (1.99, 8.01, 0, -6):
        with pytest.raises(ValueError, match=r"outside the LD14P's rotation range 2-8 Hz"):
            encode_scan_hz(hz)
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match=r"must be a finite number \(revolutions per second\)"):
            encode_scan_hz(bad)
    for wrong in (True, "6"):  # the one rule: a wrong type is a TypeError
        with pytest.raises(TypeError, match=r"hz must be a real number \(revolutions per second\)"):
            encode_scan_hz(wrong)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["LD19", "LD06", "STL-27L", "STL-19P"])
def test_pwm_models_are_refused_with_the_way_their_speed_is_set(name: str) -> None:
    for encode in (encode_start, encode_stop, lambda m: encode_scan_hz(6, m)):
        with pytest.raises(CommandNotSupportedError, match=rf"the {name} takes no commands .* PWM signal on its PWM"):
            encode(name)
    with pytest.raises(ValueError, match=r"Models that take commands: LD14P$"):
        require_commands(name)


def test_a_model_without_published_commands_is_refused() -> None:
    with pytest.raises(CommandNotSupportedError, match="no command frames are published for the LD14"):
        encode_start("LD14")


def test_only_models_marked_as_commandable_take_commands() -> None:
    takers = {name for name, m in ld19.MODELS.items() if m.takes_commands}
    assert takers == {"LD14P"}
    assert require_commands("ld14p") is ld19.MODELS["LD14P"]


def test_generic_frame_validation() -> None:
    frame = encode_command(0xA8)  # the SDK's "get motor board firmware" id: encodable, not offered as a command
    assert frame[:7] == bytes.fromhex("54 A8 04 00 00 00 00") and bitwise_crc8(frame) == 0
    with pytest.raises(ValueError, match=r"code=256 is out of range: expected 0..255"):
        encode_command(256)
    with pytest.raises(ValueError, match=r"value=-1 is out of range"):
        encode_command(0xA2, -1)
    with pytest.raises(TypeError, match=r"value must be an integer 0..4294967295 \(the command.s 32-bit value\)"):
        encode_command(0xA2, 1.5)  # type: ignore[arg-type]
