"""Decoder properties against the independent oracle, for every built backend."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from ld19.testing import RecordedStream, streams
from support.oracle import bitwise_crc8, oracle_decode
from support.strategies import (
    SYNC_BYTES,
    as_tuples,
    chunkings,
    garbage,
    mixed_stream,
    other_frame,
    packet_bytes,
    packet_fields,
)

packet_lists = st.lists(packet_bytes, min_size=1, max_size=8)


def feed_all(decoder: ld19.Decoder, chunks: list[bytes]) -> np.ndarray:
    parts = [decoder.feed(c) for c in chunks]
    assert all(p.dtype == ld19.PACKET_DTYPE for p in parts)
    return np.concatenate(parts)


def assert_matches_oracle(decoder: ld19.Decoder, packets: np.ndarray, stream: bytes) -> None:
    ref = oracle_decode(stream)
    stats = decoder.stats
    assert as_tuples(packets) == ref.packets
    assert stats.packets == len(ref.packets)
    assert stats.crc_errors == ref.crc_errors
    assert stats.rejected == ref.rejected
    assert stats.bytes_skipped == ref.bytes_skipped
    assert decoder.pending == ref.pending
    assert stats.health_frames == sum(f[1] == 0xE0 for f in ref.other_frames)
    assert stats.info_frames == sum(f[1] == 0x0F for f in ref.other_frames)
    assert_accounting(stats)


def assert_accounting(stats: ld19.DecoderStats) -> None:
    """Nothing is dropped uncounted: every byte fed is in a frame, skipped, or still buffered."""
    assert stats.buffered < ld19.PACKET_LEN
    assert stats.bytes_fed == (
        47 * stats.packets + 4 * stats.health_frames + 23 * stats.info_frames + stats.bytes_skipped + stats.buffered
    )


@given(packet_fields())
def test_round_trip(backend: str, fields: dict[str, object]) -> None:
    (p,) = ld19.decode(ld19.encode_packet(**fields), backend=backend)  # type: ignore[arg-type]
    assert int(p["speed"]) == fields["speed"]
    assert int(p["start_angle"]) == fields["start_angle"]
    assert int(p["end_angle"]) == fields["end_angle"]
    assert int(p["timestamp"]) == fields["timestamp"]
    assert p["distance"].tolist() == fields["distances"]
    assert p["intensity"].tolist() == fields["intensities"]


@given(st.data(), mixed_stream)
def test_chunking_never_changes_the_result(backend: str, data: st.DataObject, stream: bytes) -> None:
    whole = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    whole_packets = whole.feed(stream)
    chunked = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    chunked_packets = feed_all(chunked, data.draw(chunkings(stream)))
    assert np.array_equal(whole_packets, chunked_packets)
    assert whole.stats == chunked.stats
    assert_matches_oracle(chunked, chunked_packets, stream)


@given(st.data(), packet_lists)
def test_every_cut_of_a_clean_stream(backend: str, data: st.DataObject, frames: list[bytes]) -> None:
    stream = b"".join(frames)
    cut = data.draw(st.integers(0, len(stream)))
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    packets = feed_all(dec, [stream[:cut], stream[cut:]])
    assert len(packets) == len(frames)
    assert dec.stats.bytes_skipped == 0 and dec.stats.crc_errors == 0 and dec.pending == b""


@given(streams(damage=("garbage",), max_damage=6, max_garbage=120, extra_frames=True, realistic=False))
def test_garbage_never_hides_a_following_packet(backend: str, stream: RecordedStream) -> None:
    # ld19.testing's truth is exact: the rare false frame in garbage that passes the 8-bit CRC is neutralised by
    # construction, so no draw is set aside.
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    packets = dec.feed(stream.data)
    assert np.array_equal(packets, stream.expected)
    assert stream.survivors == tuple(range(len(stream.frames)))
    assert_matches_oracle(dec, packets, stream.data)
    assert oracle_decode(stream.data).packet_offsets == list(stream.offsets)


@given(streams(damage=("flip", "drop", "insert"), min_packets=1, max_packets=6, max_damage=1), st.data())
def test_one_damaged_byte_loses_at_most_that_packet(backend: str, stream: RecordedStream, data: st.DataObject) -> None:
    hit = {d.packet for d in stream.damage if d.kind != "neutralise"}
    assert len(hit) <= 1 and set(stream.lost) <= hit
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    packets = feed_all(dec, data.draw(chunkings(stream.data)))
    assert np.array_equal(packets, stream.expected)
    if stream.lost:
        # The remains of the damaged packet are all counted: skipped, or held back when it was the last one.
        assert dec.stats.bytes_skipped + dec.stats.buffered >= 46
    assert_matches_oracle(dec, packets, stream.data)


@given(streams(max_packets=12, max_damage=8, extra_frames=True), st.data())
def test_any_damage_loses_exactly_the_damaged_packets(
    backend: str, stream: RecordedStream, data: st.DataObject
) -> None:
    damaged = {d.packet for d in stream.damage if d.kind in ("flip", "drop", "insert")}
    cut_off = set(stream.lost) - damaged  # the rest was cut off the end: a suffix, after the last survivor
    assert not cut_off or (
        any(d.kind == "truncate" for d in stream.damage) and min(cut_off) > max(stream.survivors, default=-1)
    )
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    packets = feed_all(dec, data.draw(chunkings(stream.data)))
    assert np.array_equal(packets, stream.expected)
    assert dec.stats.health_frames + dec.stats.info_frames == len(stream.extra_frames)
    assert_matches_oracle(dec, packets, stream.data)


@given(st.lists(st.binary(max_size=300), max_size=10))
def test_random_bytes_never_crash_or_grow_the_buffer(backend: str, chunks: list[bytes]) -> None:
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    for chunk in chunks:
        dec.feed(chunk)
        assert_accounting(dec.stats)
    whole = ld19.Decoder(backend=backend).feed(b"".join(chunks))  # type: ignore[arg-type]
    assert_matches_oracle(dec, whole, b"".join(chunks))


@given(st.lists(st.lists(st.sampled_from([*SYNC_BYTES, 0x00]), max_size=400).map(bytes), max_size=6))
def test_sync_byte_storms_keep_the_buffer_bounded(backend: str, chunks: list[bytes]) -> None:
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    for chunk in chunks:
        dec.feed(chunk)
        assert_accounting(dec.stats)


@given(st.data(), mixed_stream, mixed_stream)
def test_two_decoders_do_not_share_state(backend: str, data: st.DataObject, a: bytes, b: bytes) -> None:
    alone_a, alone_b = ld19.decode(a, backend=backend), ld19.decode(b, backend=backend)  # type: ignore[arg-type]
    dec_a, dec_b = ld19.Decoder(backend=backend), ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    chunks_a, chunks_b = data.draw(chunkings(a)), data.draw(chunkings(b))
    got_a, got_b = [], []
    for k in range(max(len(chunks_a), len(chunks_b))):
        if k < len(chunks_a):
            got_a.append(dec_a.feed(chunks_a[k]))
        if k < len(chunks_b):
            got_b.append(dec_b.feed(chunks_b[k]))
    assert np.array_equal(np.concatenate(got_a), alone_a)
    assert np.array_equal(np.concatenate(got_b), alone_b)


def test_double_header_is_resynchronised(backend: str) -> None:
    frame = ld19.encode_packet(
        speed=3600, start_angle=100, end_angle=1060, timestamp=5, distances=[500] * 12, intensities=[9] * 12
    )
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    packets = dec.feed(b"\x54" + frame + b"\x54\x54\x2c" + frame)
    assert len(packets) == 2
    assert dec.stats.bytes_skipped == 4  # the leading 0x54 and the three bytes of "54 54 2C"
    # b"\x54\x2c" + first 45 bytes of the second frame is a complete candidate whose CRC fails: counted.
    assert dec.stats.crc_errors == 1


def test_other_frames_are_recognised_counted_and_exposed(backend: str) -> None:
    info = ld19.DeviceInfo(speed=3600, product_version=1, serial_number=42, hw_version=3, fw_version=0x010203)
    frame = ld19.encode_packet(
        speed=3600, start_angle=0, end_angle=960, timestamp=0, distances=[1] * 12, intensities=[2] * 12
    )
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    assert dec.health is None and dec.device_info is None
    stream = ld19.encode_health(0x01) + frame + ld19.encode_device_info(info) + ld19.encode_health(0x02) + frame
    packets = dec.feed(stream)
    assert len(packets) == 2
    assert dec.stats.health_frames == 2 and dec.stats.info_frames == 1
    assert dec.stats.bytes_skipped == 0 and dec.stats.crc_errors == 0
    assert dec.health == ld19.Health(code=0x02)
    assert dec.health.window_occluded and not dec.health.motor_stall
    assert dec.device_info == info


@given(st.lists(st.one_of(other_frame, packet_bytes), max_size=10), st.data())
def test_other_frames_any_chunking(backend: str, frames: list[bytes], data: st.DataObject) -> None:
    stream = b"".join(frames)
    dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    packets = feed_all(dec, data.draw(chunkings(stream)))
    assert len(packets) == sum(len(f) == 47 for f in frames)
    assert dec.stats.bytes_skipped == 0
    assert_matches_oracle(dec, packets, stream)


def test_empty_and_type_of_input(backend: str) -> None:
    frame = ld19.encode_packet(
        speed=1, start_angle=2, end_angle=3, timestamp=4, distances=[5] * 12, intensities=[6] * 12
    )
    for kind in (bytes, bytearray, memoryview):
        dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
        assert len(dec.feed(kind(b""))) == 0
        assert len(dec.feed(kind(frame))) == 1
    assert len(ld19.decode(b"", backend=backend)) == 0  # type: ignore[arg-type]


def test_unknown_backend_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="unknown backend 'rust': expected 'c', 'python'"):
        ld19.Decoder(backend="rust")  # type: ignore[arg-type]


def test_unknown_model_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="unknown lidar model"):
        ld19.Decoder("LD20")


@pytest.mark.slow
@given(st.lists(st.one_of(packet_bytes, garbage, other_frame), min_size=10, max_size=40), st.integers(1, 300))
def test_vector_and_byte_loop_paths_agree(backend: str, pieces: list[bytes], chunk: int) -> None:
    """A whole log goes through the pure core's numpy path, small reads through its byte loop: same result."""
    stream = b"".join(pieces)
    whole = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    whole_packets = whole.feed(stream)
    small = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
    small_packets = feed_all(small, [stream[i : i + chunk] for i in range(0, len(stream), chunk)])
    assert np.array_equal(whole_packets, small_packets)
    assert whole.stats == small.stats
    assert whole.health == small.health and whole.device_info == small.device_info
    assert_matches_oracle(whole, whole_packets, stream)


# Fixed examples of the smallest damage: one bit of the CRC byte, or one bit of a header byte with the CRC made to
# match the damaged frame (so only the header check can reject it). The packet is chosen so that no byte after its
# first is 0x54 (asserted below), so by hand the damaged frame costs exactly its 47 bytes, skipped one at a time.
GOOD = (3600, 1000, 1880, 1234, tuple(500 + k for k in range(12)), (200,) * 12)  # the oracle's packet tuple


def good_frame() -> bytes:
    speed, start, end, stamp, distances, intensities = GOOD
    frame = ld19.encode_packet(
        speed=speed,
        start_angle=start,
        end_angle=end,
        timestamp=stamp,
        distances=list(distances),
        intensities=list(intensities),
    )
    assert frame[46] == bitwise_crc8(frame[:46])  # its CRC byte, by the oracle's bitwise CRC
    return frame


def damaged_frame(kind: str, bit: int) -> bytes:
    frame = bytearray(good_frame())
    if kind == "crc":
        frame[46] ^= 1 << bit
    else:
        frame[0 if kind == "header" else 1] ^= 1 << bit
        frame[46] = bitwise_crc8(bytes(frame[:46]))  # a CRC that matches the damaged header
        assert bitwise_crc8(bytes(frame)) == 0
    assert 0x54 not in frame[1:] and frame[1] not in (0xE0, 0x0F)  # so the hand count below holds
    return bytes(frame)


@pytest.mark.parametrize("bit", range(8))
@pytest.mark.parametrize("kind", ["crc", "header", "type"])
def test_every_single_bit_flip_of_the_crc_and_header_bytes_is_rejected(backend: str, kind: str, bit: int) -> None:
    good, bad = good_frame(), damaged_frame(kind, bit)
    for before, after in ((0, 1), (8, 8)):  # a short read (the pure core's byte loop), a long one (its numpy path)
        dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
        packets = dec.feed(good * before + bad + good * after)
        assert as_tuples(packets) == [GOOD] * (before + after)  # the damaged frame is gone, its neighbours intact
        assert dec.stats.crc_errors == (1 if kind == "crc" else 0)  # a bad header is no candidate frame at all
        assert dec.stats.bytes_skipped == 47 and dec.pending == b""
