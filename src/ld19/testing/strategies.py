"""Hypothesis strategies for the LD19 wire protocol: packets, other frames, noise and chunkings.

Damaged streams with their exact ground truth are in :mod:`ld19.testing.damaged`; see :mod:`ld19.testing` for the
overview. Every strategy here is deterministic given hypothesis' choices, so
failing examples shrink and replay.
"""

from __future__ import annotations

import itertools
import math
import struct
from collections.abc import Sequence
from typing import Any, Final, Literal, overload

import numpy as np

from ..crc import crc8
from ..errors import LD19ValueError
from ..protocol import (
    ANGLE_MODULO,
    PACKET_DTYPE,
    POINTS_PER_PACKET,
    TIMESTAMP_MODULO,
    DeviceInfo,
    Model,
    encode_device_info,
    encode_health,
    encode_packet,
    get_model,
)
from ._hypothesis import strategies as st

__all__ = [
    "SYNC_BYTES",
    "chunkings",
    "edge_frames",
    "edge_packets",
    "garbage",
    "other_frames",
    "packet_fields",
    "packets",
    "raw_packet",
    "to_bytes",
]

#: Bytes that make a decoder look twice: the header and the three frame-type bytes.
SYNC_BYTES: Final = (0x54, 0x2C, 0xE0, 0x0F)

_U16 = st.integers(0, 0xFFFF)


def _sync_biased_byte() -> st.SearchStrategy[int]:
    return st.one_of(st.integers(0, 255), st.sampled_from(SYNC_BYTES))


def _biased(raw: bytes, selectors: bytes) -> bytes:
    """``raw``, each byte whose selector has its top bit set replaced by the sync byte the selector's low bits pick."""
    return bytes(SYNC_BYTES[s & 3] if s & 0x80 else b for b, s in zip(raw, selectors, strict=True))


@st.composite
def _garbage(draw: st.DrawFn, min_size: int, max_size: int) -> bytes:
    # Two draws of bytes for the whole burst, not three choices per byte (a list of one_of): hypothesis' cost is
    # per choice, and such bursts were the slowest part of generating and shrinking damaged streams.
    raw = draw(st.binary(min_size=min_size, max_size=max_size))
    return _biased(raw, draw(st.binary(min_size=len(raw), max_size=len(raw))))


def garbage(*, min_size: int = 0, max_size: int = 64) -> st.SearchStrategy[bytes]:
    """Random bytes of ``min_size..max_size``, about half of them sync bytes (0x54, 0x2C, 0xE0, 0x0F).

    Such bursts start false frames far more often than uniform noise. Shrinks toward shorter bursts of 0x00.
    """
    return _garbage(min_size, max_size)


def other_frames() -> st.SearchStrategy[bytes]:
    """Valid health (4 bytes) and device-info (23 bytes) frames of newer firmware, CRC included.

    Shrinks toward a health frame with code 0.
    """
    return st.one_of(
        st.integers(0, 255).map(encode_health),
        st.builds(
            DeviceInfo,
            speed=_U16,
            product_version=_U16,
            serial_number=st.integers(0, (1 << 64) - 1),
            hw_version=st.integers(0, 0xFFFFFFFF),
            fw_version=st.integers(0, 0xFFFFFFFF),
        ).map(encode_device_info),
    )


def _edge_biased(lo: int, hi: int) -> st.SearchStrategy[int]:
    """Integers ``lo..hi``, drawn at either end one time in three: a rule's limits are where bugs hide."""
    return st.one_of(st.integers(lo, hi), st.sampled_from((lo, hi)))


def _twelve(elements: st.SearchStrategy[int]) -> st.SearchStrategy[list[int]]:
    return st.lists(elements, min_size=POINTS_PER_PACKET, max_size=POINTS_PER_PACKET)


def _speed_range(m: Model) -> tuple[int, int]:
    lo, hi = m.scan_hz
    return math.ceil(360 * lo), math.floor(360 * hi)


def _distance_mm(m: Model, no_return: bool) -> st.SearchStrategy[int]:
    lo, hi = m.range_m
    valid = st.integers(math.ceil(lo * 1000), math.floor(hi * 1000))
    return st.one_of(valid, st.just(0)) if no_return else valid


@st.composite
def _fields(
    draw: st.DrawFn, m: Model, realistic: bool, no_return: bool, speed: int | None, start_angle: int | None
) -> dict[str, Any]:
    if not realistic:
        rule = m.plausibility
        sp = draw(_edge_biased(0, rule.max_speed))
        start = draw(_edge_biased(0, ANGLE_MODULO - 1))
        sps = rule.samples_per_second
        widest = min((3 * 1100 * sp + 200 * sps) // sps, ANGLE_MODULO - 1)  # the widest span the rule allows
        return {
            "speed": sp,
            "start_angle": start,
            "end_angle": (start + draw(_edge_biased(0, widest))) % ANGLE_MODULO,
            "timestamp": draw(_edge_biased(0, TIMESTAMP_MODULO - 1)),
            "distances": draw(_twelve(_U16)),
            "intensities": draw(_twelve(st.integers(0, 255))),
        }
    sp = draw(st.integers(*_speed_range(m))) if speed is None else speed
    start = draw(st.integers(0, ANGLE_MODULO - 1)) if start_angle is None else start_angle
    step = sp / m.samples_per_second  # degrees between consecutive points
    return {
        "speed": sp,
        "start_angle": start,
        "end_angle": round(start + 100 * (POINTS_PER_PACKET - 1) * step) % ANGLE_MODULO,
        "timestamp": draw(st.integers(0, TIMESTAMP_MODULO - 1)),
        "distances": draw(_twelve(_distance_mm(m, no_return))),
        "intensities": draw(_twelve(st.integers(0, 255))),
    }


def packet_fields(
    model: str | Model = "LD19", *, realistic: bool = True, no_return: bool = True
) -> st.SearchStrategy[dict[str, Any]]:
    """Keyword arguments of one measurement packet for :func:`ld19.encode_packet` (raw units).

    ``realistic=True`` (the default): ``speed`` is ``360 * scan_hz`` deg/s for a rotation rate within the model's
    range (5..13 Hz: 1800..4680), ``end_angle`` is ``start_angle`` plus 11 angular steps of ``speed /
    samples_per_second`` degrees (modulo 360), distances lie within the model's range in mm, or are 0 (no return)
    when ``no_return``; intensities 0..255, any timestamp. ``realistic=False``: every field over the whole range a
    decoder must accept (:class:`ld19.Plausibility`: any speed up to the model's ``max_speed``, any span the rule
    allows, unrelated start angles and timestamps, any u16 distance), for decoder tests.

    Shrinks toward 5 Hz (``realistic=False``: speed 0, span 0), start angle 0, timestamp 0, the model's minimum
    range (then no return) and intensity 0.
    """
    return _fields(get_model(model), realistic, no_return, None, None)


_WIRE = struct.Struct("<BBHH" + "HB" * POINTS_PER_PACKET + "HH")


def raw_packet(
    speed: int,
    start_angle: int,
    end_angle: int,
    timestamp: int,
    distances: Sequence[int] = (0,) * POINTS_PER_PACKET,
    intensities: Sequence[int] = (0,) * POINTS_PER_PACKET,
) -> bytes:
    """The 47 wire bytes of a measurement packet with any u16 header fields and a correct CRC-8, possible or not
    (``ld19.encode_packet`` refuses impossible fields): raw units, deg/s, 0.01 degree, ms, mm, 0..255."""
    points = [v for pair in zip(distances, intensities, strict=True) for v in pair]
    body = _WIRE.pack(0x54, 0x2C, speed, start_angle, *points, end_angle, timestamp)
    return body + bytes((crc8(body),))


def edge_packets(model: str | Model = "LD19") -> tuple[tuple[dict[str, int], bool], ...]:
    """Header fields at each limit of the plausibility rule (:class:`ld19.Plausibility`) and one unit either side,
    each with whether a decoder must take it: timestamp 29999/30000/30001 ms, start and end angle 35999/36000/36001
    (0.01 degree), speed ``max_speed`` -1/0/+1 (deg/s), the span ``(end - start) mod 36000`` at its widest -1/0/+1
    (0.01 degree; unwrapped and across 0 degrees), and the widest span at speed 0. Other fields sit well inside.
    The verdicts are restated here from the rule's documented arithmetic, not computed by ld19."""
    rule = get_model(model).plausibility
    sps, top = rule.samples_per_second, rule.max_speed
    speed = min(3600, top)  # a 10 Hz turn (or the fastest allowed)

    def widest(sp: int) -> int:
        return (3 * 1100 * sp + 200 * sps) // sps  # the largest span * sps <= 3 * 1100 * sp + 200 * sps

    out: list[tuple[dict[str, int], bool]] = []
    for d in (-1, 0, 1):
        # spans of 1 degree: within the rule at any speed and rate (it allows 2 degrees even at speed 0)
        out.append(({"speed": speed, "start_angle": 100, "end_angle": 200, "timestamp": 30000 + d}, d < 0))
        out.append(({"speed": speed, "start_angle": 36000 + d, "end_angle": 100 + d, "timestamp": 5}, d < 0))
        out.append(({"speed": speed, "start_angle": 35900 + d, "end_angle": 36000 + d, "timestamp": 5}, d < 0))
        out.append(({"speed": top + d, "start_angle": 100, "end_angle": 100, "timestamp": 5}, d <= 0))
        for sp in (speed, 0):
            span = widest(sp) + d
            out.append(({"speed": sp, "start_angle": 1000, "end_angle": 1000 + span, "timestamp": 5}, d <= 0))
            wrap = 35900  # the span crosses 0 degrees: end < start on the wire
            out.append(({"speed": sp, "start_angle": wrap, "end_angle": (wrap + span) % 36000, "timestamp": 5}, d <= 0))
    return tuple(out)


def edge_frames(model: str | Model = "LD19") -> st.SearchStrategy[tuple[bytes, bool]]:
    """``(wire bytes, taken)``: a CRC-valid packet from :func:`edge_packets` (fields at or one unit beyond a
    plausibility limit), with random points, and whether a decoder must take it."""
    points = st.tuples(_twelve(_U16), _twelve(st.integers(0, 255)))
    return st.tuples(st.sampled_from(edge_packets(model)), points).map(
        lambda case: (raw_packet(**case[0][0], distances=case[1][0], intensities=case[1][1]), case[0][1])
    )


def _to_array(fields: Sequence[dict[str, Any]]) -> np.ndarray:
    out = np.zeros(len(fields), PACKET_DTYPE)
    for k, f in enumerate(fields):
        out[k] = (f["speed"], f["start_angle"], f["end_angle"], f["timestamp"], f["distances"], f["intensities"])
    return out


def to_bytes(arr: np.ndarray) -> bytes:
    """The wire bytes (47 per packet, CRC included, by ``ld19.encode_packet``) of a ``PACKET_DTYPE`` array."""
    return b"".join(
        encode_packet(
            speed=int(p["speed"]),
            start_angle=int(p["start_angle"]),
            end_angle=int(p["end_angle"]),
            timestamp=int(p["timestamp"]),
            distances=p["distance"],
            intensities=p["intensity"],
        )
        for p in arr
    )


@st.composite
def _packet_array(
    draw: st.DrawFn, m: Model, min_size: int, max_size: int, realistic: bool, no_return: bool, scan_hz: float | None
) -> np.ndarray:
    # Lists (not a drawn count then a loop) so that the shrinker can delete any packet, not only the last ones.
    if not realistic:
        return _to_array(draw(st.lists(_fields(m, False, no_return, None, None), min_size=min_size, max_size=max_size)))
    speed = round(360 * scan_hz) if scan_hz is not None else draw(st.integers(*_speed_range(m)))
    start = draw(st.integers(0, ANGLE_MODULO - 1)) / 100  # degrees, native frame
    t0 = draw(st.integers(0, TIMESTAMP_MODULO - 1))
    points = st.tuples(_twelve(_distance_mm(m, no_return)), _twelve(st.integers(0, 255)))
    readings = draw(st.lists(points, min_size=min_size, max_size=max_size))
    step = speed / m.samples_per_second
    sps = m.samples_per_second
    fields = []
    for k, (distances, intensities) in enumerate(readings):
        first = k * POINTS_PER_PACKET  # index of the packet's first point since the start
        fields.append(
            {
                "speed": speed,
                "start_angle": round(100 * (start + first * step)) % ANGLE_MODULO,
                "end_angle": round(100 * (start + (first + POINTS_PER_PACKET - 1) * step)) % ANGLE_MODULO,
                "timestamp": (t0 + (first * 1000) // sps) % TIMESTAMP_MODULO,
                "distances": distances,
                "intensities": intensities,
            }
        )
    return _to_array(fields)


@overload
def packets(
    model: str | Model = ...,
    *,
    min_size: int = ...,
    max_size: int = ...,
    realistic: bool = ...,
    no_return: bool = ...,
    scan_hz: float | None = ...,
    as_bytes: Literal[False] = ...,
) -> st.SearchStrategy[np.ndarray]: ...


@overload
def packets(
    model: str | Model = ...,
    *,
    min_size: int = ...,
    max_size: int = ...,
    realistic: bool = ...,
    no_return: bool = ...,
    scan_hz: float | None = ...,
    as_bytes: Literal[True],
) -> st.SearchStrategy[bytes]: ...


def packets(
    model: str | Model = "LD19",
    *,
    min_size: int = 1,
    max_size: int = 8,
    realistic: bool = True,
    no_return: bool = True,
    scan_hz: float | None = None,
    as_bytes: bool = False,
) -> st.SearchStrategy[np.ndarray] | st.SearchStrategy[bytes]:
    """``min_size..max_size`` valid measurement packets as a ``PACKET_DTYPE`` array (or wire bytes).

    With ``realistic`` (the default) the packets are consecutive, as a turning sensor sends them: one speed
    (``360 * scan_hz`` deg/s; ``scan_hz`` drawn from the model's range unless given), each packet starting one
    angular step after the previous one's last point, timestamps advancing by 12 sample periods (modulo 30000 ms),
    fields as in :func:`packet_fields`. With ``realistic=False`` each packet is independent over the whole wire
    range. ``as_bytes=True`` gives the concatenated 47-byte frames (CRC included) instead of the array;
    ``packets(...).map(ld19.testing.to_bytes)`` does the same for an array you also want to keep.

    Shrinks toward fewer packets (``min_size``), 5 Hz, angle 0, timestamp 0, then the fields' own minima.
    """
    m = get_model(model)
    if not 0 <= min_size <= max_size:
        raise LD19ValueError(f"need 0 <= min_size <= max_size, got {min_size}, {max_size}")
    if scan_hz is not None and not m.scan_hz[0] <= scan_hz <= m.scan_hz[1]:
        raise LD19ValueError(f"scan_hz={scan_hz} is outside the {m.name}'s range {m.scan_hz[0]:g}-{m.scan_hz[1]:g} Hz")
    arrays = _packet_array(m, min_size, max_size, realistic, no_return, scan_hz)
    return arrays.map(to_bytes) if as_bytes else arrays


# ---------------------------------------------------------------------------------------------------------------
# Chunkings


@st.composite
def _chunkings(draw: st.DrawFn, data: bytes, max_chunks: int) -> list[bytes]:
    n = len(data)
    if draw(st.booleans()):  # fixed-size reads, as ``port.read(size)`` returns them
        size = draw(st.integers(1, max(n, 1)))
        return [data[a : a + size] for a in range(0, n, size)] or [b""]
    cuts = sorted(draw(st.lists(st.integers(0, n), max_size=max_chunks - 1)))
    return [data[a:b] for a, b in itertools.pairwise([0, *cuts, n])]


def chunkings(data: bytes, *, max_chunks: int = 24) -> st.SearchStrategy[list[bytes]]:
    """Ways a serial port may deliver ``data``: a list of chunks whose concatenation is ``data``.

    Either cuts at up to ``max_chunks - 1`` random points (empty chunks, single bytes and large chunks all occur)
    or fixed-size reads of 1..len(data) bytes. Shrinks toward a single chunk holding all of ``data``.
    """
    if max_chunks < 1:
        raise LD19ValueError("max_chunks must be >= 1")
    return _chunkings(bytes(data), max_chunks)
