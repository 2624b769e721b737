"""The decoder tests' strategies: thin names over ld19.testing (the generators users get), plus ``as_tuples``."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import strategies as st

import ld19.testing
from ld19.testing import SYNC_BYTES, chunkings

__all__ = [
    "SYNC_BYTES",
    "as_tuples",
    "chunkings",
    "edge_packet",
    "garbage",
    "mixed_stream",
    "other_frame",
    "packet_bytes",
    "packet_fields",
]


def packet_fields() -> st.SearchStrategy[dict[str, Any]]:
    """Keyword arguments of ``ld19.encode_packet`` over the whole valid range of every field."""
    return ld19.testing.packet_fields(realistic=False)


#: One packet over the whole wire range of every field (the decoder must accept anything after 54 2C).
packet_bytes = ld19.testing.packets(min_size=1, max_size=1, realistic=False, as_bytes=True)
#: One CRC-valid packet at, or one unit beyond, a plausibility limit of the LD19 (taken or rejected by the rule).
edge_packet = ld19.testing.edge_frames().map(lambda frame: frame[0])
#: Garbage biased to sync bytes, up to 120 bytes.
garbage = ld19.testing.garbage(max_size=120)
other_frame = ld19.testing.other_frames()
#: A stream of packets, other frames and garbage in any order.
mixed_stream = st.lists(st.one_of(packet_bytes, packet_bytes, edge_packet, garbage, other_frame), max_size=12).map(
    b"".join
)


def as_tuples(packets: np.ndarray) -> list[tuple[Any, ...]]:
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
