"""An independent reference decoder for the tests: naive, slow and written differently on purpose.

It walks the stream one index at a time, checks CRCs with a table it derives from the bit-by-bit definition, and
parses fields with ``struct``; it shares no code with ``ld19`` (not even the CRC table), so agreement with it is
evidence, not tautology.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

FRAME_LENGTH = {0x2C: 47, 0xE0: 4, 0x0F: 23}


def bitwise_crc8(data: bytes) -> int:
    """CRC-8, poly x^8 + x^6 + x^3 + x^2 + 1 (0x4D), MSB first, computed one bit at a time."""
    crc = 0
    for byte in data:
        for bit in range(7, -1, -1):
            top = ((crc >> 7) & 1) ^ ((byte >> bit) & 1)
            crc = (crc << 1) & 0xFF
            if top:
                crc ^= 0x4D
    return crc


# The remainder of each byte value alone, from the definition above: then one look-up per byte (a stream's every
# candidate frame is checked, and the stateful tests decode the whole stream again after each step).
_REMAINDER = tuple(bitwise_crc8(bytes((b,))) for b in range(256))


def crc8(data: bytes) -> int:
    """:func:`bitwise_crc8`, a byte at a time: the same value for any ``data`` (tests/core/test_protocol.py)."""
    crc = 0
    for byte in data:
        crc = _REMAINDER[crc ^ byte]
    return crc


def possible(packet: tuple[int, int, int, int, tuple[int, ...], tuple[int, ...]], max_speed: int, sps: int) -> bool:
    """The plausibility rule, restated: angles below 360.00 degrees, timestamp below 30 s, speed at most max_speed,
    and a span no wider than 3x the speed's 11 sample periods plus 2 degrees (compared in exact fractions)."""
    from fractions import Fraction

    speed, start, end, stamp = packet[:4]
    if max(start, end) > 35999 or stamp > 29999 or speed > max_speed:
        return False
    span = end - start if end >= start else end + 36000 - start  # 0.01 degree
    return Fraction(span) <= Fraction(3 * 11 * 100 * speed, sps) + 200


def parse_packet(frame: bytes) -> tuple[int, int, int, int, tuple[int, ...], tuple[int, ...]]:
    """(speed, start_angle, end_angle, timestamp, distances, intensities) of a 47-byte frame."""
    speed, start = struct.unpack_from("<HH", frame, 2)
    points = [struct.unpack_from("<HB", frame, 6 + 3 * i) for i in range(12)]
    end, stamp = struct.unpack_from("<HH", frame, 42)
    return speed, start, end, stamp, tuple(p[0] for p in points), tuple(p[1] for p in points)


@dataclass
class OracleResult:
    packets: list[tuple[int, int, int, int, tuple[int, ...], tuple[int, ...]]] = field(default_factory=list)
    packet_offsets: list[int] = field(default_factory=list)
    other_frames: list[bytes] = field(default_factory=list)
    other_offsets: list[int] = field(default_factory=list)
    crc_errors: int = 0
    rejected: int = 0
    bytes_skipped: int = 0
    pending: bytes = b""


def oracle_decode(stream: bytes, max_speed: int = 9360, sps: int = 4500) -> OracleResult:
    """Decode ``stream`` as if it were fed in one piece (an LD19's plausibility limits by default)."""
    res = OracleResult()
    i = 0
    while i < len(stream):
        if stream[i] != 0x54:
            res.bytes_skipped += 1
            i += 1
            continue
        if i + 1 == len(stream):
            break
        length = FRAME_LENGTH.get(stream[i + 1])
        if length is None:
            res.bytes_skipped += 1
            i += 1
            continue
        if i + length > len(stream):
            break
        frame = stream[i : i + length]
        if crc8(frame) != 0:
            res.crc_errors += 1
            res.bytes_skipped += 1
            i += 1
            continue
        if length == 47:
            packet = parse_packet(frame)
            if not possible(packet, max_speed, sps):
                res.rejected += 1
                res.bytes_skipped += 1
                i += 1
                continue
            res.packets.append(packet)
            res.packet_offsets.append(i)
        else:
            res.other_frames.append(frame)
            res.other_offsets.append(i)
        i += length
    res.pending = stream[i:]
    return res
