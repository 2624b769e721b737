"""Differential tests: the C core (ld19._native.NativeCore) against the pure-Python reference (PureCore).

Both cores are fed the same adversarial streams in the same chunks; after every chunk they must return the same
packets and agree on every counter, the pending bytes and the last health/device-info frames. The pure core takes
a byte loop below 8 * 47 bytes and a numpy path above, so both of its paths are compared with C.
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable, Sequence

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ld19
import ld19.testing
from ld19._py.frames import PureCore
from ld19.crc import crc8
from ld19.protocol import PACKET_DTYPE

if "c" in ld19.BACKENDS:
    from ld19._native import NativeCore

# Without the C extension every test here is skipped, each one counted and the reason shown in the summary (-ra),
# instead of one silent module skip. CI builds the extension (LD19_REQUIRE_C=1, test_backends.py) and fails on any
# skipped test (LD19_NO_SKIPS=1, see conftest.py).
pytestmark = pytest.mark.skipif(
    "c" not in ld19.BACKENDS,
    reason="the C extension ld19._native is not built (reinstall with a C compiler): C core not compared",
)

COUNTERS = ("bytes_fed", "packets", "crc_errors", "rejected", "bytes_skipped", "health_frames", "info_frames")
RULE = ld19.get_model("LD19").plausibility
LIMITS = (RULE.max_speed, RULE.samples_per_second)
NOGIL_MIN = 8192  # the C binding (_bind/bind.h) scans inputs of at least this many bytes without the GIL
MAX_EXAMPLES = settings.default.max_examples
# Bytes that matter to the scanner: header, the three type bytes; garbage is biased toward them.
SPECIAL = (0x54, 0x2C, 0xE0, 0x0F)


# ----------------------------------------------------------------------------------------------------------------
# Frames and streams


def with_crc(body: bytes) -> bytes:
    return body + bytes((crc8(body),))


def packet(body45: bytes) -> bytes:
    """A CRC-valid measurement packet from 44 arbitrary payload bytes (mostly implausible fields: rejected)."""
    return with_crc(b"\x54\x2c" + body45[:44])


def plausible(body44: bytes) -> bytes:
    """A packet taken by the decoder: the 36 point bytes of ``body44`` kept, plausible header fields around them."""
    header = (3600).to_bytes(2, "little") + (body44[2] * 100).to_bytes(2, "little")
    tail = ((body44[2] * 100 + 880) % 36000).to_bytes(2, "little") + (body44[40] * 100).to_bytes(2, "little")
    return packet(header + body44[4:40] + tail)


def health(code: int) -> bytes:
    return with_crc(bytes((0x54, 0xE0, code)))


def info(body20: bytes) -> bytes:
    return with_crc(b"\x54\x0f" + body20[:20])


special_byte = st.one_of(st.sampled_from(SPECIAL), st.integers(0, 255))
garbage = st.lists(special_byte, max_size=60).map(bytes)
good_packet = st.one_of(
    ld19.testing.packets(min_size=1, max_size=1, realistic=False, as_bytes=True),  # plausible: taken
    st.binary(min_size=44, max_size=44).map(packet),
    ld19.testing.edge_frames().map(lambda frame: frame[0]),  # at or one unit beyond a plausibility limit
)
#: Header fields at and one unit either side of each plausibility limit (speed, start, end, timestamp).
EDGES = tuple(
    (f["speed"], f["start_angle"], f["end_angle"], f["timestamp"]) for f, _ in ld19.testing.edge_packets("LD19")
)
good_health = st.integers(0, 255).map(health)
good_info = st.binary(min_size=20, max_size=20).map(info)
good_frame = st.one_of(good_packet, good_packet, good_packet, good_health, good_info)


@st.composite
def damaged_frame(draw: st.DrawFn) -> bytes:
    """A good frame with one flipped bit, a replaced byte or cut short."""
    frame = bytearray(draw(good_frame))
    kind = draw(st.sampled_from(["flip", "byte", "cut"]))
    i = draw(st.integers(0, len(frame) - 1))
    if kind == "flip":
        frame[i] ^= 1 << draw(st.integers(0, 7))
    elif kind == "byte":
        frame[i] = draw(special_byte)
    else:
        del frame[i:]
    return bytes(frame)


segment = st.one_of(good_frame, good_frame, damaged_frame(), garbage)
stream = st.lists(segment, max_size=30).map(b"".join)


@st.composite
def chunked(draw: st.DrawFn, data: bytes) -> list[bytes]:
    """Cut ``data`` at random points (empty chunks included)."""
    cuts = sorted(draw(st.lists(st.integers(0, len(data)), max_size=12)))
    bounds = [0, *cuts, len(data)]
    return [data[a:b] for a, b in itertools.pairwise(bounds)]


def rng_packet(rng: np.random.Generator) -> bytes:
    """A CRC-valid packet: three times in four with plausible header fields (taken), one in ten at or one unit
    beyond a plausibility limit (taken or rejected), else arbitrary (rejected)."""
    body = bytearray(rng.bytes(44))
    draw = rng.random()
    if draw > 0.9:
        speed, start, end, ts = EDGES[int(rng.integers(0, len(EDGES)))]
        body[0:4] = speed.to_bytes(2, "little") + start.to_bytes(2, "little")
        body[40:44] = end.to_bytes(2, "little") + ts.to_bytes(2, "little")
    elif draw < 0.75:
        speed = int(rng.integers(0, RULE.max_speed + 1))
        start = int(rng.integers(0, 36000))
        widest = (3 * 1100 * speed + 200 * RULE.samples_per_second) // RULE.samples_per_second
        end = (start + int(rng.integers(0, min(widest, 35999) + 1))) % 36000
        body[0:4] = speed.to_bytes(2, "little") + start.to_bytes(2, "little")
        body[40:44] = end.to_bytes(2, "little") + int(rng.integers(0, 30000)).to_bytes(2, "little")
    return packet(bytes(body))


def rng_stream(seed: int, segments: int) -> bytes:
    """A long adversarial stream from a seeded generator (fast for streams too big for hypothesis to draw)."""
    rng = np.random.default_rng(seed)
    out = bytearray()
    for kind in rng.choice(8, size=segments, p=[0.4, 0.08, 0.07, 0.15, 0.1, 0.1, 0.05, 0.05]):
        if kind == 0:
            out += rng_packet(rng)
        elif kind == 1:
            out += health(int(rng.integers(0, 256)))
        elif kind == 2:
            out += info(rng.bytes(20))
        elif kind == 3:  # flipped bit
            frame = bytearray(rng_packet(rng))
            frame[rng.integers(0, 47)] ^= 1 << int(rng.integers(0, 8))
            out += frame
        elif kind == 4:  # truncated frame
            frame = rng_packet(rng) if rng.random() < 0.5 else info(rng.bytes(20))
            out += frame[: int(rng.integers(1, len(frame)))]
        elif kind == 5:  # garbage biased toward special bytes
            size = int(rng.integers(1, 80))
            pick = rng.integers(0, 2, size=size).astype(bool)
            out += (
                np.where(pick, rng.choice(SPECIAL, size=size), rng.integers(0, 256, size=size))
                .astype(np.uint8)
                .tobytes()
            )
        elif kind == 6:  # uniform garbage
            out += rng.bytes(int(rng.integers(1, 200)))
        else:  # a run of 54 bytes then a frame
            out += b"\x54" * int(rng.integers(1, 4)) + rng_packet(rng)
    return bytes(out)


# ----------------------------------------------------------------------------------------------------------------
# The comparison


def assert_same_state(c: NativeCore, p: PureCore) -> None:
    for name in COUNTERS:
        assert getattr(c, name) == getattr(p, name), name
    assert c.pending == p.pending
    assert c.last_health == p.last_health
    assert c.last_info == p.last_info
    assert len(c.pending) < 47
    # Every byte fed is accounted for (DecoderStats docstring).
    assert c.bytes_fed == 47 * c.packets + 4 * c.health_frames + 23 * c.info_frames + c.bytes_skipped + len(c.pending)


WRAPPERS: dict[str, Callable[[bytes], bytes | bytearray | memoryview]] = {
    "bytes": bytes,
    "bytearray": bytearray,
    "memoryview": memoryview,
}


def run_both(chunks: Sequence[bytes], wrap: str = "bytes") -> tuple[NativeCore, PureCore, np.ndarray]:
    """Feed both cores chunk by chunk, comparing after every chunk; return the cores and all C packets."""
    c, p = NativeCore(*LIMITS), PureCore(*LIMITS)
    to = WRAPPERS[wrap]
    outs = []
    for chunk in chunks:
        out_c = c.feed(to(chunk))
        out_p = p.feed(to(chunk))
        assert out_c.dtype == PACKET_DTYPE
        assert out_c.ndim == 1
        assert out_c.flags.c_contiguous
        assert out_c.flags.writeable
        assert np.array_equal(out_c, out_p), (out_c, out_p)
        assert_same_state(c, p)
        outs.append(out_c)
    return c, p, np.concatenate(outs) if outs else np.empty(0, dtype=PACKET_DTYPE)


# ----------------------------------------------------------------------------------------------------------------
# Tests


@given(data=st.data(), raw=stream, wrap=st.sampled_from(sorted(WRAPPERS)))
def test_random_streams_random_chunks(data: st.DataObject, raw: bytes, wrap: str) -> None:
    chunks = data.draw(chunked(raw))
    _, _, got = run_both(chunks, wrap)
    # Chunking never changes the result: the whole buffer at once gives the same packets.
    assert np.array_equal(got, ld19.decode(raw, backend="c"))


@given(raw=stream, size=st.integers(1, 60))
def test_small_fixed_chunks(raw: bytes, size: int) -> None:
    """Serial-port style reads: every feed goes through the pure core's byte loop."""
    run_both([raw[i : i + size] for i in range(0, len(raw), size)])


@given(raw=stream)
def test_byte_at_a_time(raw: bytes) -> None:
    run_both([raw[i : i + 1] for i in range(len(raw))])


@settings(max_examples=max(10, MAX_EXAMPLES // 4))
@given(seed=st.integers(0, 2**32 - 1), segments=st.integers(500, 1200), data=st.data())
def test_huge_chunks_and_empty_chunks(seed: int, segments: int, data: st.DataObject) -> None:
    """Chunks beyond the GIL-release threshold, mixed with empty and tiny ones."""
    raw = rng_stream(seed, segments)
    assert len(raw) > 2 * NOGIL_MIN
    cuts = sorted(data.draw(st.lists(st.integers(0, len(raw)), max_size=6)))
    bounds = [0, *cuts, len(raw)]
    chunks: list[bytes] = []
    for a, b in itertools.pairwise(bounds):
        chunks += [raw[a:b], b""]
    wrap = data.draw(st.sampled_from(sorted(WRAPPERS)))
    c, _, _ = run_both(chunks, wrap)
    assert c.bytes_fed == len(raw)


@pytest.mark.parametrize("seed", range(4))
def test_whole_long_stream(seed: int) -> None:
    raw = rng_stream(seed, 3000)
    c, _, got = run_both([raw])
    assert len(got) > 1000
    assert c.crc_errors > 0
    assert c.health_frames > 0
    assert c.info_frames > 0


EXHAUSTIVE = (
    plausible(bytes(range(44)))
    + health(2)
    + b"\x54"
    + plausible(bytes(range(100, 144)))
    + b"\x54\x2c\x00"
    + info(bytes(range(20)))
    + plausible(b"\x54\x2c" * 22)
)


@pytest.mark.parametrize("lead", [0, 8])
def test_every_single_cut(lead: int) -> None:
    """The stream cut at every possible point: frames straddling each cut, in both cores.

    With 8 leading packets, the pieces are long enough for the pure core's numpy path too.
    """
    raw = b"".join(plausible(bytes([k]) * 44) for k in range(lead)) + EXHAUSTIVE
    whole = ld19.decode(raw, backend="python")
    assert len(whole) == 3 + lead
    for i in range(len(raw) + 1):
        _, _, got = run_both([raw[:i], raw[i:]])
        assert np.array_equal(got, whole), i


def test_every_pair_of_cuts() -> None:
    raw = EXHAUSTIVE[:110]
    whole = ld19.decode(raw, backend="python")
    for i in range(0, len(raw) + 1, 2):
        for j in range(i, len(raw) + 1, 3):
            _, _, got = run_both([raw[:i], raw[i:j], raw[j:]])
            assert np.array_equal(got, whole), (i, j)


@pytest.mark.parametrize("prefix", range(47))
def test_pending_prefix_then_large_chunk(prefix: int) -> None:
    """A partial frame kept from the previous call joined to a large chunk (the C core's joint-buffer path)."""
    raw = rng_stream(prefix, 400)
    frame = plausible(bytes(range(44)))
    chunks = [b"\x99" + frame[:prefix], frame[prefix:] + raw]
    run_both(chunks)
    run_both([b"\x54\xe0"[: min(prefix, 2)], b"\x07" + raw[: prefix * 3]])


def test_non_contiguous_memoryview() -> None:
    raw = rng_stream(7, 200)
    doubled = bytes(b for x in raw for b in (x, 0xAA))
    view = memoryview(doubled)[::2]
    assert not view.c_contiguous
    c, p = NativeCore(*LIMITS), PureCore(*LIMITS)
    errors = []
    for core in (c, p):
        with pytest.raises(TypeError, match="must be bytes-like") as info:
            core.feed(view)
        errors.append(str(info.value))
    assert errors[0] == errors[1]
    assert_same_state(c, p)
    assert np.array_equal(c.feed(bytes(view)), p.feed(bytes(view)))  # the same bytes, contiguous: taken alike


def test_other_buffer_types() -> None:
    raw = rng_stream(8, 100)
    c, p = NativeCore(*LIMITS), PureCore(*LIMITS)
    as_array = np.frombuffer(raw[: len(raw) // 2 * 2], dtype=np.uint8).reshape(-1, 2)  # bytes, whatever the shape
    assert np.array_equal(c.feed(as_array), p.feed(as_array))
    assert_same_state(c, p)
    fortran = np.asfortranarray(np.frombuffer(raw[:200], np.uint8).reshape(20, 10))
    wide = np.frombuffer(raw[:200], np.uint16)  # a buffer, but of 2-byte numbers: not a byte stream
    pointers = np.array([raw[:47], raw[47:94]], dtype=object)  # its buffer holds pointers
    for bad in ("not bytes", 5, [0x54, 0x2C], fortran, None, wide, pointers, np.zeros(47, np.float64)):
        messages = []
        for core in (c, p):
            with pytest.raises(TypeError, match="must be bytes-like") as info:
                core.feed(bad)  # type: ignore[arg-type]
            messages.append(str(info.value))
        assert messages[0] == messages[1], messages
    assert_same_state(c, p)


def test_initial_state_and_attributes() -> None:
    c = NativeCore(*LIMITS)
    for name in COUNTERS:
        assert getattr(c, name) == 0
        assert type(getattr(c, name)) is int
    assert c.pending == b""
    assert c.last_health is None
    assert c.last_info is None
    out = c.feed(b"")
    assert out.dtype == PACKET_DTYPE
    assert out.shape == (0,)


def test_independent_instances_in_threads() -> None:
    """Each core owns its state: decoders in parallel threads (GIL released on big inputs) do not interfere."""
    raws = [rng_stream(100 + k, 1500) for k in range(4)]
    expected = [ld19.decode(r, backend="python") for r in raws]
    results: list[np.ndarray | None] = [None] * len(raws)

    def work(k: int) -> None:
        core = NativeCore(*LIMITS)
        parts = [core.feed(raws[k][i : i + 20000]) for i in range(0, len(raws[k]), 20000)]
        results[k] = np.concatenate(parts)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(raws))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got, want in zip(results, expected, strict=True):
        assert got is not None
        assert np.array_equal(got, want)
