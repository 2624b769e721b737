"""Hypothesis strategies for the decoder tests: packets, biased garbage, damaged streams and chunkings."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from hypothesis import strategies as st

import ld19

u16 = st.integers(0, 0xFFFF)
angle = st.integers(0, 35999)


@st.composite
def packet_fields(draw: st.DrawFn) -> dict[str, Any]:
    """Keyword arguments of ``ld19.encode_packet`` over the whole valid range of every field."""
    return {
        "speed": draw(u16),
        "start_angle": draw(angle),
        "end_angle": draw(angle),
        "timestamp": draw(st.integers(0, 29999)),
        "distances": draw(st.lists(u16, min_size=12, max_size=12)),
        "intensities": draw(st.lists(st.integers(0, 255), min_size=12, max_size=12)),
    }


packet_bytes = packet_fields().map(lambda f: ld19.encode_packet(**f))

#: Bytes that look like the start of a frame far more often than uniform noise does.
SYNC_BYTES = (0x54, 0x2C, 0xE0, 0x0F)
garbage_byte = st.one_of(st.sampled_from(SYNC_BYTES), st.integers(0, 255))
garbage = st.lists(garbage_byte, max_size=120).map(bytes)

other_frame = st.one_of(
    st.integers(0, 255).map(ld19.encode_health),
    st.builds(
        ld19.DeviceInfo,
        speed=u16,
        product_version=u16,
        serial_number=st.integers(0, (1 << 64) - 1),
        hw_version=st.integers(0, 0xFFFFFFFF),
        fw_version=st.integers(0, 0xFFFFFFFF),
    ).map(ld19.encode_device_info),
)

#: A stream of packets, other frames and garbage in any order.
mixed_stream = st.lists(st.one_of(packet_bytes, packet_bytes, garbage, other_frame), max_size=12).map(b"".join)


@st.composite
def chunkings(draw: st.DrawFn, data: bytes) -> list[bytes]:
    """``data`` cut at sorted random points (empty chunks included), as a serial port might deliver it."""
    cuts = sorted(draw(st.lists(st.integers(0, len(data)), max_size=20)))
    bounds = [0, *cuts, len(data)]
    return [data[a:b] for a, b in itertools.pairwise(bounds)]


def as_tuples(packets: np.ndarray) -> list[tuple[int, int, int, int, tuple[int, ...], tuple[int, ...]]]:
    """Decoded packets in the oracle's representation."""
    return [
        (
            int(p["speed"]),
            int(p["start_angle"]),
            int(p["end_angle"]),
            int(p["timestamp"]),
            tuple(int(d) for d in p["distance"]),
            tuple(int(i) for i in p["intensity"]),
        )
        for p in packets
    ]
