"""Hypothesis strategies for damaged byte streams with their exact ground truth (:func:`streams`, :func:`build_stream`).

A :class:`RecordedStream` is a stream of consecutive packets after a damage plan (:class:`Damage`) with the packets
a decoder must return for it, exactly; see :mod:`ld19.testing` for the overview.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final, Literal

import numpy as np

from .._py.frames import plausible_wire
from ..crc import crc8
from ..errors import LD19ValueError
from ..protocol import FRAME_LENGTHS, HEADER, PACKET_LEN, Model, Plausibility, get_model
from ._hypothesis import strategies as st
from .strategies import _packet_array, _sync_biased_byte, garbage, other_frames, to_bytes

__all__ = ["DAMAGE_KINDS", "Damage", "DamageKind", "RecordedStream", "build_stream", "streams"]

#: One kind of damage to a byte stream (see :func:`streams`).
DamageKind = Literal["garbage", "flip", "drop", "insert", "truncate", "neutralise"]

#: The damage ``streams`` can apply, in the order examples shrink toward (``"neutralise"`` is not drawn: see
#: :class:`RecordedStream`).
DAMAGE_KINDS: Final[tuple[DamageKind, ...]] = ("garbage", "flip", "drop", "insert", "truncate")


@dataclass(frozen=True, slots=True)
class Damage:
    """One change ``streams`` made to a clean stream.

    - ``"garbage"``: ``value`` (bytes) inserted before packet ``packet`` (``packet == len(packets)``: after the
      last one), at offset ``at`` of the final data;
    - ``"flip"``: bit ``value`` of byte ``at`` of packet ``packet`` flipped;
    - ``"drop"``: byte ``at`` of packet ``packet`` removed;
    - ``"insert"``: byte ``value`` inserted at index ``at`` (1..46) of packet ``packet``;
    - ``"truncate"``: the stream cut to ``at`` bytes (``value`` bytes removed from its end);
    - ``"neutralise"``: byte ``at`` of the data (a 0x54 outside every intact frame that started a false frame
      passing the CRC) replaced by ``value`` (0x55), so that the ground truth stays exact.

    Indices within a packet refer to its bytes as they were when that change was applied (changes to one packet
    apply in order).
    """

    kind: DamageKind
    packet: int | None
    at: int
    value: int | bytes = 0


@dataclass(frozen=True, slots=True, repr=False)
class RecordedStream:
    """A byte stream of consecutive packets, possibly damaged, with its exact ground truth.

    ``data`` is what a decoder is fed; ``frames`` are the 47-byte clean packets the sensor sent, in order;
    ``survivors`` the indices of the packets that must decode (exactly these, in this order, and nothing else) and
    ``offsets`` where each starts in ``data``; ``extra_frames`` the ``(offset, frame)`` of intact health/device-info
    frames, which a decoder must also recognise; ``damage`` what was done (:class:`Damage`), in order.

    The truth is exact by construction: a packet survives when its 47 bytes are intact in ``data``; and any other
    position outside intact frames where a 0x54 starts a frame that passes the 8-bit CRC (a false frame in
    garbage or in a damaged packet, probability about 1/256 per candidate) has its 0x54 changed to 0x55 (a
    ``"neutralise"`` damage). Then the greedy resynchronising rule of the decoder takes exactly the intact frames.
    """

    data: bytes
    frames: tuple[bytes, ...]
    survivors: tuple[int, ...]
    offsets: tuple[int, ...]
    extra_frames: tuple[tuple[int, bytes], ...]
    damage: tuple[Damage, ...]
    model: str = "LD19"

    @property
    def packets(self) -> np.ndarray:
        """All the clean packets the sensor sent (``PACKET_DTYPE``)."""
        from .._py.frames import packets_from_wire

        return packets_from_wire(b"".join(self.frames))

    @property
    def expected(self) -> np.ndarray:
        """The packets a decoder must return for ``data`` (``PACKET_DTYPE``): ``packets[survivors]``."""
        return self.packets[list(self.survivors)]

    @property
    def clean(self) -> bytes:
        """The undamaged stream: all frames back to back."""
        return b"".join(self.frames)

    @property
    def lost(self) -> tuple[int, ...]:
        """Indices of the packets the damage destroyed."""
        kept = set(self.survivors)
        return tuple(i for i in range(len(self.frames)) if i not in kept)

    def __repr__(self) -> str:
        return (
            f"RecordedStream(model={self.model!r}, bytes={len(self.data)}, packets={len(self.frames)}, "
            f"survivors={self.survivors}, extra_frames={len(self.extra_frames)}, damage={self.damage!r})"
        )


_Event = tuple[str, int, int, int | bytes]  # kind, packet, index, value


@st.composite
def _event(draw: st.DrawFn, n: int, kinds: Sequence[str], max_garbage: int) -> _Event:
    kind = draw(st.sampled_from(kinds))
    if kind == "garbage":
        return ("garbage", draw(st.integers(0, n)), 0, draw(garbage(min_size=1, max_size=max_garbage)))
    i = draw(st.integers(0, n - 1))
    if kind == "flip":
        return ("flip", i, draw(st.integers(0, PACKET_LEN - 1)), draw(st.integers(0, 7)))
    if kind == "drop":
        return ("drop", i, draw(st.integers(0, PACKET_LEN - 1)), 0)
    return ("insert", i, draw(st.integers(1, PACKET_LEN - 1)), draw(_sync_biased_byte()))


def _false_frame_at(data: bytearray, pos: int, last_intact: int, rule: Plausibility) -> bool:
    """Whether a decoder would take (or wait on) a frame starting at ``pos``, a 0x54 outside every intact frame."""
    n = len(data)
    length = FRAME_LENGTHS.get(data[pos + 1]) if pos + 1 < n else None
    if length is None:
        return False
    if pos + length > n:
        # an incomplete candidate makes a decoder wait for more bytes, holding back any (short) intact frame after it
        return pos < last_intact
    frame = bytes(data[pos : pos + length])
    return crc8(frame) == 0 and (length != PACKET_LEN or plausible_wire(frame, rule))


def _neutralise(data: bytearray, intact: Sequence[tuple[int, int]], rule: Plausibility) -> list[Damage]:
    """Break every false frame outside the intact frames (see :class:`RecordedStream`); return what was changed."""
    covered = np.zeros(len(data) + 1, dtype=bool)
    for a, length in intact:
        covered[a : a + length] = True
    last = max((a for a, _ in intact), default=-1)
    changes: list[Damage] = []
    while True:  # each change removes a 0x54 outside the intact frames, so this ends
        found = False
        pos = data.find(HEADER)
        while pos >= 0:
            if not covered[pos] and _false_frame_at(data, pos, last, rule):
                data[pos] = HEADER ^ 0x01
                changes.append(Damage("neutralise", None, pos, HEADER ^ 0x01))
                found = True
            pos = data.find(HEADER, pos + 1)
        if not found:
            return changes


def _damage_packets(frames: Sequence[bytes], events: Sequence[_Event]) -> tuple[list[bytearray], list[Damage]]:
    """Apply the single-byte ``events`` ("flip", "drop", "insert") to copies of ``frames``, in order."""
    body = [bytearray(f) for f in frames]
    damage: list[Damage] = []
    for kind, i, at, value in events:
        if kind == "garbage":
            continue
        b = body[i]
        at = min(at, len(b) - 1) if kind != "insert" else min(at, len(b))
        if kind == "flip":
            assert isinstance(value, int)
            b[at] ^= 1 << value
        elif kind == "drop":
            del b[at]
        elif kind == "insert":
            assert isinstance(value, int)
            b.insert(at, value)
        else:
            raise LD19ValueError(f"unknown damage kind {kind!r}: expected garbage, flip, drop or insert")
        damage.append(Damage(kind, i, at, value))  # type: ignore[arg-type]
    return body, damage


def _lay_out(
    body: Sequence[bytearray], events: Sequence[_Event], extras: Sequence[tuple[int, bytes]]
) -> tuple[bytearray, list[tuple[int, int]], list[tuple[int, bytes]], list[Damage]]:
    """The packets with the garbage of ``events`` and the ``extras`` frames placed before them.

    Returns the bytes, each packet's ``(offset, length)``, each extra frame's ``(offset, frame)`` and the garbage
    damage with its final offsets.
    """
    n = len(body)
    before: list[list[tuple[str, bytes]]] = [[] for _ in range(n + 1)]
    for kind, i, _, value in events:
        if kind == "garbage":
            assert isinstance(value, bytes)
            before[i].append(("garbage", value))
    for i, frame in extras:
        before[i].append(("frame", frame))
    out = bytearray()
    regions: list[tuple[int, int]] = []
    placed: list[tuple[int, bytes]] = []
    damage: list[Damage] = []
    for i in range(n + 1):
        for what, seg in before[i]:
            if what == "garbage":
                damage.append(Damage("garbage", i, len(out), seg))
            else:
                placed.append((len(out), seg))
            out += seg
        if i < n:
            regions.append((len(out), len(body[i])))
            out += body[i]
    return out, regions, placed, damage


def build_stream(
    frames: Sequence[bytes],
    events: Sequence[_Event] = (),
    *,
    extras: Sequence[tuple[int, bytes]] = (),
    truncate: int = 0,
    model: str = "LD19",
) -> RecordedStream:
    """Assemble a :class:`RecordedStream` from clean 47-byte ``frames`` and a damage plan (what ``streams`` draws).

    ``events`` are ``(kind, packet, index, value)`` for kinds ``"garbage"`` (index ignored, value bytes),
    ``"flip"``, ``"drop"`` and ``"insert"`` (see :class:`Damage`); ``extras`` are ``(before_packet, frame)`` other
    frames to place; ``truncate`` is how many bytes to cut off the end. The ground truth is computed exactly.
    """
    body, changed = _damage_packets(frames, events)
    out, regions, placed, damage = _lay_out(body, events, extras)
    damage += changed
    if truncate:
        cut = max(len(out) - truncate, 0)
        damage.append(Damage("truncate", None, cut, len(out) - cut))
        del out[cut:]
    survivors = tuple(
        i for i, (a, length) in enumerate(regions) if a + length <= len(out) and out[a : a + length] == frames[i]
    )
    offsets = tuple(regions[i][0] for i in survivors)
    kept = tuple((a, f) for a, f in placed if a + len(f) <= len(out))
    intact = [(a, PACKET_LEN) for a in offsets] + [(a, len(f)) for a, f in kept]
    damage += _neutralise(out, intact, get_model(model).plausibility)
    return RecordedStream(bytes(out), tuple(frames), survivors, offsets, kept, tuple(damage), model)


@st.composite
def _streams(
    draw: st.DrawFn,
    m: Model,
    min_packets: int,
    max_packets: int,
    kinds: tuple[str, ...],
    max_damage: int,
    max_garbage: int,
    extra: bool,
    realistic: bool,
) -> RecordedStream:
    arr = draw(_packet_array(m, min_packets, max_packets, realistic, True, None))
    wire = to_bytes(arr)
    frames = [wire[k : k + PACKET_LEN] for k in range(0, len(wire), PACKET_LEN)]
    n = len(frames)
    usable = [k for k in kinds if k != "truncate" and (n > 0 or k == "garbage")]
    events = draw(st.lists(_event(n, usable, max_garbage), max_size=max_damage)) if usable and max_damage else []
    extras = draw(st.lists(st.tuples(st.integers(0, n), other_frames()), max_size=3)) if extra else []
    truncate = 0
    if "truncate" in kinds and n > 0:
        truncate = draw(st.one_of(st.just(0), st.integers(1, 2 * PACKET_LEN)))
    return build_stream(frames, events, extras=extras, truncate=truncate, model=m.name)


def streams(
    model: str | Model = "LD19",
    *,
    min_packets: int = 0,
    max_packets: int = 10,
    damage: Sequence[DamageKind] | bool = True,
    max_damage: int = 4,
    max_garbage: int = 64,
    extra_frames: bool = False,
    realistic: bool = True,
) -> st.SearchStrategy[RecordedStream]:
    """Byte streams of ``min_packets..max_packets`` consecutive packets with optional damage and exact truth.

    ``damage`` is ``True`` (all of :data:`DAMAGE_KINDS`), ``False`` (a clean stream) or a subset of
    ``("garbage", "flip", "drop", "insert", "truncate")``; up to ``max_damage`` garbage bursts (1..``max_garbage``
    bytes biased toward sync bytes, see :func:`garbage`) and single-byte changes are applied (several may hit one
    packet), then, with ``"truncate"``, up to 94 bytes may be cut off the end. ``extra_frames`` also places up to
    three valid health/device-info frames between packets (never damaged). ``realistic`` as in :func:`packets`.
    The example is a :class:`RecordedStream`: feed ``.data`` and compare with ``.expected``.

    Shrinks toward fewer packets, fewer damage events (no damage at all), garbage before the first packet,
    shorter garbage, no truncation, no extra frames.
    """
    m = get_model(model)
    if damage is True:
        kinds: tuple[str, ...] = DAMAGE_KINDS
    elif damage is False:
        kinds = ()
    else:
        kinds = tuple(damage)
        unknown = sorted(set(kinds) - set(DAMAGE_KINDS))
        if unknown:
            raise LD19ValueError(f"unknown damage {', '.join(unknown)}: expected some of {', '.join(DAMAGE_KINDS)}")
    if not 0 <= min_packets <= max_packets:
        raise LD19ValueError(f"need 0 <= min_packets <= max_packets, got {min_packets}, {max_packets}")
    return _streams(m, min_packets, max_packets, kinds, max_damage, max_garbage, extra_frames, realistic)
