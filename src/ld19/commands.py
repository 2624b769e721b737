"""Command frames for the sensors that take commands on their UART (the LD14P): start, stop, set the scan rate.

Pure functions from validated values to bytes (sans-I/O); ``ld19.io.serial`` sends them. A frame is 8 bytes::

    54  code  04  value (u32, little-endian)  crc8

with the packet protocol's header and CRC-8 (``ld19.crc.crc8`` over the first 7 bytes). Sources: the frame
layout (header, command id, data length, 32-bit data, CRC) and the ids 0xA0 start, 0xA1 stop, 0xA2 set the scan
frequency are LDROBOT's own, from ``ldlidar_protocol.h`` of ldlidar_sdk v3.3.1 (``LidarCmdDataType``,
``LidarCmdModeEnum``). The complete frames ``54 A0 04 00 00 00 00 5E`` (start), ``54 A1 04 00 00 00 00 4A`` (stop)
and ``54 A2 04 70 08 00 00 A1`` (6 Hz) are those published for the LD14P by KAIA.AI (the LDS library, the lds2d
driver and its tests, and the makerspet.com LD14P tutorial, tested there on a sensor). That the set-frequency
value is the rate in degrees per second (6 Hz = 2160 = 0x0870) comes from those same third-party sources: no
LDROBOT document readable by this project states the unit. The sensor's acknowledgements are not decoded (their
layout is not published); ``ld19.Decoder`` skips them like any other unknown bytes.
"""

from __future__ import annotations

from typing import Final

from .crc import crc8
from .errors import CommandNotSupportedError, LD19ValueError
from .protocol import HEADER, MODELS, Model, get_model
from .validation import integer, real

__all__ = [
    "COMMAND_LEN",
    "SET_SCAN_HZ",
    "START",
    "STOP",
    "CommandNotSupportedError",
    "decode_commands",
    "encode_command",
    "encode_scan_hz",
    "encode_start",
    "encode_stop",
    "require_commands",
]

START: Final = 0xA0  #: start scanning (spin up and stream)
STOP: Final = 0xA1  #: stop scanning (motor off, no packets)
SET_SCAN_HZ: Final = 0xA2  #: set the rotation rate; value = degrees per second
#: Bytes in one command frame (header, command, length, value, CRC).
COMMAND_LEN: Final = 8
_DATA_LEN: Final = 4  # the third byte: length of the value field


def encode_command(code: int, value: int = 0) -> bytes:
    """Encode one 8-byte command frame: command id ``code`` (0..255) and its 32-bit ``value`` (0..2**32-1)."""
    integer("code", code, 0, 0xFF, "a command id")
    integer("value", value, 0, 0xFFFFFFFF, "the command's 32-bit value")
    body = bytes((HEADER, code, _DATA_LEN)) + value.to_bytes(_DATA_LEN, "little")
    return body + bytes((crc8(body),))


def decode_commands(data: bytes) -> tuple[list[tuple[int, int]], bytes]:
    """The whole, CRC-valid command frames in ``data`` as ``(code, value)`` pairs, in order, and the bytes left
    that may begin a frame (feed them back with the next bytes). Anything else is skipped a byte at a time, as the
    packet decoder skips unknown bytes. What a virtual sensor that takes commands reads from its port."""
    found: list[tuple[int, int]] = []
    i = 0
    while (i := data.find(bytes((HEADER,)), i)) >= 0 and len(data) - i >= COMMAND_LEN:
        frame = data[i : i + COMMAND_LEN]
        if frame[2] == _DATA_LEN and crc8(frame[:-1]) == frame[-1]:
            found.append((frame[1], int.from_bytes(frame[3:7], "little")))
            i += COMMAND_LEN
        else:
            i += 1
    return found, (data[i:] if i >= 0 else b"")


def require_commands(model: str | Model) -> Model:
    """The :class:`~ld19.Model` named ``model`` if it takes command frames, else :class:`CommandNotSupportedError`
    saying how that model's speed is set instead."""
    m = get_model(model)
    if m.takes_commands:
        return m
    takers = ", ".join(name for name, other in MODELS.items() if other.takes_commands)
    if m.speed_control == "pwm":
        how = (
            f"the {m.name} takes no commands on its UART: its rotation speed is set by a PWM signal on its PWM pin "
            "(LD06/LD19: 20-50 kHz, about 40 % duty for 10 Hz; pin left floating: the sensor's own 10 Hz)"
        )
    else:
        how = f"no command frames are published for the {m.name}, so ld19 sends none to it"
    raise CommandNotSupportedError(f"{how}. Models that take commands: {takers}")


def encode_start(model: str | Model = "LD14P") -> bytes:
    """The frame that starts ``model`` scanning (motor on, packets streaming)."""
    require_commands(model)
    return encode_command(START)


def encode_stop(model: str | Model = "LD14P") -> bytes:
    """The frame that stops ``model`` (motor off, no packets until the next start)."""
    require_commands(model)
    return encode_command(STOP)


def encode_scan_hz(hz: float, model: str | Model = "LD14P") -> bytes:
    """The frame that sets ``model``'s rotation rate to ``hz`` revolutions per second (within ``Model.scan_hz``).

    The frame carries whole degrees per second (``round(360 * hz)``), so the rate is set to 1/360 Hz.
    """
    m = require_commands(model)
    real("hz", hz, what="revolutions per second")
    lo, hi = m.scan_hz
    if not lo <= hz <= hi:
        raise LD19ValueError(f"hz={hz:g} is outside the {m.name}'s rotation range {lo:g}-{hi:g} Hz")
    return encode_command(SET_SCAN_HZ, round(360 * hz))
