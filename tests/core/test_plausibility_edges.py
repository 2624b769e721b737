"""The plausibility rule exactly at its limits, on both backends and through every entry.

A CRC-valid packet is taken only when its header fields are possible (``ld19.Plausibility``; C:
``ld_plausible_fields``). Each case below sits exactly at one limit or one unit either side of it, with every other
field well inside and a correct CRC, so that the rule alone decides. The LD19's numbers are written out here:
``max_speed`` 9360 deg/s (twice 13 Hz), 4500 samples/s, so the widest span at 3600 deg/s is
``(3 * 1100 * 3600 + 200 * 4500) // 4500 = 2840`` (0.01 degree) and 200 at speed 0. The other models' cases come
from ``ld19.testing.edge_packets`` (the same limits restated from the rule's arithmetic).
"""

from __future__ import annotations

import numpy as np
import pytest

import ld19
from ld19.protocol import PACKET_DTYPE
from ld19.testing import edge_packets, raw_packet

#: (speed deg/s, start 0.01 deg, end 0.01 deg, timestamp ms) -> taken by an LD19 decoder
LD19_CASES = {
    (3600, 100, 200, 29999): True,  # the timestamp: the last millisecond before the wrap
    (3600, 100, 200, 30000): False,
    (3600, 100, 200, 30001): False,
    (3600, 35999, 99, 5): True,  # the start angle: 359.99 degrees
    (3600, 36000, 100, 5): False,
    (3600, 36001, 101, 5): False,
    (3600, 35899, 35999, 5): True,  # the end angle
    (3600, 35900, 36000, 5): False,
    (3600, 35901, 36001, 5): False,
    (9359, 100, 100, 5): True,  # the speed: at most twice the fastest rated turn
    (9360, 100, 100, 5): True,
    (9361, 100, 100, 5): False,
    (3600, 1000, 1000 + 2839, 5): True,  # the span at 3600 deg/s
    (3600, 1000, 1000 + 2840, 5): True,
    (3600, 1000, 1000 + 2841, 5): False,
    (3600, 35000, 2840 - 1000, 5): True,  # ... across 0 degrees (end < start on the wire)
    (3600, 35000, 2841 - 1000, 5): False,
    (0, 500, 700, 5): True,  # the span at speed 0: the 2 degrees the rule always allows
    (0, 500, 701, 5): False,
}


def _array(cases: list[tuple[int, int, int, int]]) -> np.ndarray:
    out = np.zeros(len(cases), PACKET_DTYPE)
    for k, (speed, start, end, ts) in enumerate(cases):
        out[k] = (speed, start, end, ts, np.full(12, 1000), np.full(12, 200))
    return out


def _wire(case: tuple[int, int, int, int]) -> bytes:
    speed, start, end, ts = case
    return raw_packet(speed, start, end, ts, [1000] * 12, [200] * 12)


def _taken_by_every_entry(model: str, case: tuple[int, int, int, int], backend: str) -> dict[str, bool]:
    """Whether each entry takes the packet ``case``: Decoder.feed, decode, Stream.feed, ScanAssembler.push."""
    wire = _wire(case)
    decoder = ld19.Decoder(model, backend=backend)
    rows = decoder.feed(wire)
    assert decoder.stats.rejected == (len(rows) == 0)  # a refused CRC-valid packet is counted as rejected
    stream = ld19.Stream(model, backend=backend)
    stream.feed(wire)
    assembler = ld19.ScanAssembler(model, backend=backend)
    assembler.push(_array([case]))
    taken = {
        "Decoder.feed": len(rows) == 1,
        "decode": len(ld19.decode(wire, model, backend=backend)) == 1,
        "Stream.feed": stream.stats.packets == 1 and stream.stats.rejected == 0,
        "ScanAssembler.push": assembler.stats.rejected == 0,
    }
    if taken["Decoder.feed"]:
        assert tuple(int(rows[0][f]) for f in ("speed", "start_angle", "end_angle", "timestamp")) == case
    return taken


@pytest.mark.parametrize("case", list(LD19_CASES), ids=lambda c: "speed{}-start{}-end{}-ts{}".format(*c))
def test_each_limit_of_the_ld19_on_every_entry(case: tuple[int, int, int, int], backend: str) -> None:
    expected = LD19_CASES[case]
    assert _taken_by_every_entry("LD19", case, backend) == dict.fromkeys(
        ("Decoder.feed", "decode", "Stream.feed", "ScanAssembler.push"), expected
    )
    assert bool(ld19.MODELS["LD19"].plausibility.accepts(*case)) == expected


@pytest.mark.parametrize("model", sorted(ld19.MODELS))
def test_each_limit_of_every_model_on_every_entry(model: str, backend: str) -> None:
    cases = edge_packets(model)
    assert sum(taken for _, taken in cases) and sum(not taken for _, taken in cases)  # both sides of each limit
    for fields, expected in cases:
        case = (fields["speed"], fields["start_angle"], fields["end_angle"], fields["timestamp"])
        assert set(_taken_by_every_entry(model, case, backend).values()) == {expected}, (model, case)


def test_the_edges_in_one_stream_between_good_packets(backend: str) -> None:
    """All the LD19 cases in one stream: each refused one costs exactly itself, and the good ones around it stay."""
    cases = list(LD19_CASES)
    wire = b"".join(_wire(c) for c in cases)
    rows = ld19.Decoder("LD19", backend=backend).feed(wire)
    got = [tuple(int(r[f]) for f in ("speed", "start_angle", "end_angle", "timestamp")) for r in rows]
    assert got == [c for c in cases if LD19_CASES[c]]
    assembler = ld19.ScanAssembler("LD19", backend=backend)
    assembler.push(_array(cases))
    assert assembler.stats.rejected == sum(not taken for taken in LD19_CASES.values())
