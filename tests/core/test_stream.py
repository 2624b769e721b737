"""ld19.Stream: the compiled pipeline equals its pure-Python twin and an independent oracle on hostile input.

The differential tests feed both backends the same adversarial byte streams (damage, garbage biased to 0x54/0x2C,
impossible fields, time gaps and clock wraps, a stalled motor) in the same random chunks with host times, and
compare every returned scan bit for bit and every counter after every chunk. ``scan_oracle`` is a naive,
independently written partition of the same packets. The assembler is also fed arbitrary ``PACKET_DTYPE`` values
directly: it must never raise, never lose a point uncounted, and agree between backends.
"""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import ld19
from ld19.testing import chunkings, garbage, packets, streams
from support.oracle import bitwise_crc8
from support.scan_oracle import oracle_scans

pytestmark = pytest.mark.skipif("c" not in ld19.BACKENDS, reason="the C extension is not built: nothing to compare")

SCAN_ARRAYS = ("angle", "range", "intensity", "time", "native_angle", "distance_mm", "flags")
SCAN_VALUES = ("start_time", "duration", "frequency", "complete", "lost_packets", "clock_offset", "range_min")
CONFIGS = (
    ld19.ScanConfig(include_incomplete=True),
    ld19.ScanConfig(),
    ld19.ScanConfig(
        include_incomplete=True,
        near_filter=True,
        mirrored=True,
        yaw_offset=-1.0,
        masked_sectors=((2.8, -2.8), (0.5, 0.7)),
        body_radius=0.3,
        min_intensity=40,
        range_max=6.0,
    ),
)


def raw_packet(speed: int, start: int, end: int, ts: int, distance: int = 1000, intensity: int = 200) -> bytes:
    """A CRC-valid 47-byte packet with any u16 header fields (encode_packet refuses impossible ones)."""
    body = struct.pack("<BBHH", 0x54, 0x2C, speed, start) + struct.pack("<HB", distance, intensity) * 12
    body += struct.pack("<HH", end, ts)
    return body + bytes((bitwise_crc8(body),))


def assert_same_scans(c: list[ld19.Scan], p: list[ld19.Scan]) -> None:
    assert len(c) == len(p)
    for a, b in zip(c, p, strict=True):
        for name in SCAN_ARRAYS:
            x, y = getattr(a, name), getattr(b, name)
            assert x.dtype == y.dtype and not x.flags.writeable and not y.flags.writeable, name
            assert np.array_equal(x, y, equal_nan=True), name
        for name in SCAN_VALUES:
            assert getattr(a, name) == getattr(b, name), name


def assert_accounted(stats: ld19.StreamStats) -> None:
    """Every byte and every point is somewhere: in a frame, skipped, buffered; returned, dropped, or pending."""
    assert stats.bytes_fed == 47 * stats.packets + 4 * stats.health_frames + 23 * stats.info_frames + (
        stats.bytes_skipped + stats.buffered
    )
    assert 12 * stats.assembled == stats.points_returned + stats.points_dropped + stats.pending_points
    assert stats.buffered < 47


#: LaserScan layouts (bins, angle_min, direction) the backends must bin alike: ld19's, the vendor node's two.
LAYOUTS = [(360, -math.pi, "ccw"), (360, 0.0, "ccw"), (360, 0.0, "cw"), (451, 1.3, "cw")]


def run_both(
    chunks: list[bytes], config: ld19.ScanConfig, laserscans: bool = False, layout: tuple[int, float, str] = LAYOUTS[0]
) -> list[ld19.Scan]:
    bins, angle_min, direction = layout
    c, p = (
        ld19.Stream(config=config, bins=bins, angle_min=angle_min, direction=direction, backend=b)  # type: ignore[arg-type]
        for b in ("c", "python")
    )
    out: list[ld19.Scan] = []
    for k, chunk in enumerate(chunks):
        host = 1000.0 + 0.01 * k + (0.003 if k % 3 else 0.0)  # jittered arrivals
        if laserscans:
            lc, lp = c.feed_laserscans(chunk, host), p.feed_laserscans(chunk, host_time=host)
            for name in ("stamp", "time_increment", "scan_time", "ranges", "intensities", "lost_packets"):
                assert np.array_equal(getattr(lc, name), getattr(lp, name), equal_nan=True), name
            assert (lc.angle_min, lc.angle_increment) == (lp.angle_min, lp.angle_increment)
        else:
            sc, sp = c.feed(chunk, host_time=host), p.feed(chunk, host)
            assert_same_scans(sc, sp)
            out += sc
        assert c.stats == p.stats
        assert c.pending == p.pending
        assert_accounted(c.stats)
    fc, fp = c.flush(), p.flush()
    assert_same_scans(fc, fp)
    assert c.stats == p.stats and c.clock_offset is None and p.clock_offset is None
    return out + fc


@given(
    streams(max_packets=120, max_damage=10, max_garbage=100, extra_frames=True),
    st.data(),
    st.sampled_from(range(len(CONFIGS))),
)
def test_backends_agree_on_damaged_streams(stream: ld19.testing.RecordedStream, data: st.DataObject, k: int) -> None:
    chunks = data.draw(chunkings(stream.data))
    run_both(chunks, CONFIGS[k])
    run_both(chunks, CONFIGS[k], laserscans=True, layout=data.draw(st.sampled_from(LAYOUTS)))


@st.composite
def hostile(draw: st.DrawFn) -> bytes:
    """Plausible packets with arbitrary headers (jumps, wraps, gaps, stalls), impossible ones, biased garbage."""
    pieces = draw(
        st.lists(
            st.one_of(
                packets(min_size=1, max_size=40, realistic=True, as_bytes=True),
                packets(min_size=1, max_size=3, realistic=False, as_bytes=True),
                st.builds(
                    raw_packet,
                    st.integers(0, 0xFFFF),
                    st.integers(0, 0xFFFF),
                    st.integers(0, 0xFFFF),
                    st.integers(0, 0xFFFF),
                ),
                garbage(max_size=80),
            ),
            max_size=12,
        )
    )
    return b"".join(pieces)


@given(hostile(), st.data(), st.sampled_from(range(len(CONFIGS))))
def test_backends_agree_on_hostile_streams(raw: bytes, data: st.DataObject, k: int) -> None:
    run_both(data.draw(chunkings(raw)), CONFIGS[k])


def as_oracle_packets(arr: np.ndarray) -> list[tuple]:  # type: ignore[type-arg]
    return [
        (int(p["speed"]), int(p["start_angle"]), int(p["end_angle"]), int(p["timestamp"]), tuple(p["distance"]), ())
        for p in arr
    ]


@given(hostile(), st.data())
@example(raw_packet(3600, 36100, 100, 10) * 3, None)  # the 141-byte crash: start >= 36000, end below it
def test_scans_match_the_independent_oracle(raw: bytes, data: st.DataObject | None) -> None:
    decoded = ld19.decode(raw, backend="python")
    want, _ = oracle_scans(as_oracle_packets(decoded))
    for backend in ld19.BACKENDS:
        stream = ld19.Stream(config=ld19.ScanConfig(include_incomplete=True), backend=backend)
        chunks = data.draw(chunkings(raw)) if data is not None else [raw]
        got = [s for chunk in chunks for s in stream.feed(chunk)] + stream.flush()
        assert len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            assert (len(g), g.complete, g.lost_packets) == (len(w.native), w.complete, w.lost)
            assert g.native_angle.tolist() == w.native
            assert g.time.tolist() == w.time
            assert g.angle.tolist() == w.angle
            assert g.distance_mm.tolist() == w.distance


def test_the_141_byte_crash_input_is_rejected_and_counted() -> None:
    raw = raw_packet(3600, 36100, 100, 10) + raw_packet(3600, 36500, 50, 20) + raw_packet(3600, 65535, 0, 30)
    assert len(raw) == 141
    for backend in ld19.BACKENDS:
        stream = ld19.Stream(backend=backend)
        assert stream.feed(raw) == [] and stream.flush() == []
        s = stream.stats
        assert (s.packets, s.rejected, s.crc_errors, s.assembled) == (0, 3, 0, 0)
        assert_accounted(s)


def test_biased_garbage_never_crashes_and_is_accounted() -> None:
    rng = np.random.default_rng(7)
    size = 1 << 20
    pick = rng.integers(0, 2, size).astype(bool)
    raw = np.where(pick, rng.choice([0x54, 0x2C], size), rng.integers(0, 256, size)).astype(np.uint8).tobytes()
    results = []
    for backend in ld19.BACKENDS:
        stream = ld19.Stream(config=ld19.ScanConfig(include_incomplete=True), backend=backend)
        out = [s for at in range(0, size, 4096) for s in stream.feed(raw[at : at + 4096])]
        assert_accounted(stream.stats)
        assert stream.stats.rejected > 0  # CRC-valid nonsense exists in 1 MiB of such noise, and is refused
        results.append((stream.stats, [(len(s), s.start_time) for s in out]))
    assert results[0] == results[-1]


record = st.tuples(
    st.integers(0, 0xFFFF),
    st.integers(0, 0xFFFF),
    st.integers(0, 0xFFFF),
    st.integers(0, 0xFFFF),
    st.lists(st.integers(0, 0xFFFF), min_size=12, max_size=12),
    st.lists(st.integers(0, 255), min_size=12, max_size=12),
)


@given(st.lists(record, max_size=60), st.lists(st.integers(1, 20), min_size=1), st.booleans())
def test_assembler_survives_any_packet_values(rows: list[tuple], sizes: list[int], near: bool) -> None:  # type: ignore[type-arg]
    arr = np.array(rows, dtype=ld19.PACKET_DTYPE) if rows else np.empty(0, ld19.PACKET_DTYPE)
    rule = ld19.get_model("LD19").plausibility
    possible = sum(bool(rule.accepts(*map(int, r[:4]))) for r in rows)
    outs = []
    for backend in ld19.BACKENDS:
        asm = ld19.ScanAssembler(include_incomplete=True, near_filter=near, backend=backend)
        got, at, k = [], 0, 0
        while at < len(arr):
            size = sizes[k % len(sizes)]
            got += asm.push(arr[at : at + size], host_time=float(at))
            at, k = at + size, k + 1
        got += asm.flush()
        s = asm.stats
        assert (s.assembled, s.rejected) == (possible, len(rows) - possible)
        assert sum(len(x) for x in got) == 12 * possible == s.points_returned  # every point in exactly one scan
        assert all(len(x) > 0 and np.all(np.diff(x.time) >= 0) for x in got)
        outs.append(got)
    assert_same_scans(outs[0], outs[-1])


def test_only_complete_scans_by_default_and_the_partials_are_counted() -> None:
    from ld19.sim import VirtualLD19, room

    raw = VirtualLD19(room("default")).advance(1.05)
    for backend in ld19.BACKENDS:
        stream = ld19.Stream(backend=backend)
        out = stream.feed(raw) + stream.flush()
        assert out and all(s.complete for s in out)
        s = stream.stats
        assert s.scans == len(out) and s.partial_scans == s.partial_dropped == 2  # the first turn and the flushed
        assert s.points_dropped > 0 and s.pending_points == 0
        assert_accounted(s)


def test_keyword_and_positional_host_time_and_its_errors_are_the_same_in_both_backends() -> None:
    messages = []
    for backend in ld19.BACKENDS:
        stream = ld19.Stream(backend=backend)
        stream.feed(b"", 1.0)
        stream.feed(b"", host_time=np.float64(2.0))
        errors = []
        for bad, kind in (("now", TypeError), (math.nan, ValueError), (math.inf, ValueError), (True, TypeError)):
            with pytest.raises(kind, match="host_time") as info:
                stream.feed(b"", host_time=bad)
            errors.append(str(info.value))
        with pytest.raises(TypeError):
            stream.feed(b"", 1.0, 2.0)  # type: ignore[call-arg]
        messages.append(errors)
    assert messages[0] == messages[-1]


def test_decode_refuses_an_ld19_log_and_names_the_reader(tmp_path: object) -> None:
    from ld19.io import LogWriter

    path = f"{tmp_path}/run.ld19"
    with LogWriter(path) as log:
        log.write(raw_packet(3600, 0, 880, 0), 1.0)
    data = open(path, "rb").read()  # noqa: SIM115
    for call in (ld19.decode, ld19.scans, ld19.laserscans):
        with pytest.raises(ValueError, match=r"ld19 log.*ld19\.io\.read_log"):
            call(data)


def test_stream_config_is_one_frozen_value_and_options_name_the_field() -> None:
    config = ld19.ScanConfig(yaw_offset=math.pi / 2)
    assert ld19.Stream("LD19", config).config is config
    assert ld19.ScanAssembler("LD19", config=config).config is config
    asm = ld19.ScanAssembler("LD19", yaw_offset=math.pi / 2, body_radius=0.1)  # the keyword convenience
    assert asm.config == ld19.ScanConfig(yaw_offset=math.pi / 2, body_radius=0.1)
    with pytest.raises(TypeError, match="pass either config=ScanConfig"):
        ld19.ScanAssembler("LD19", config=config, body_radius=0.1)
    with pytest.raises(TypeError, match=r"unknown scan option.*body: expected some of"):
        ld19.ScanAssembler(body=0.1)
    with pytest.raises(TypeError, match=r"config must be an instance of ld19\.scan_config\.ScanConfig"):
        ld19.Stream("LD19", {"yaw_offset": 1.0})  # type: ignore[arg-type]
    with pytest.raises(ld19.LD19Error, match="min_intensity=300"):
        ld19.ScanConfig(min_intensity=300)  # checked when made, not only when used


@given(
    n=st.integers(1, 400),
    speed=st.sampled_from([300, 1000, 1800, 3600, 4680]),
    start=st.floats(0, 359.9),
    drops=st.sets(st.integers(0, 399), max_size=12),
    jump_at=st.integers(0, 400),
    jump=st.floats(0, 359.9),
)
@example(n=120, speed=3600, start=0.0, drops={36}, jump_at=400, jump=0.0)  # the gap's midpoint before 0 deg
@example(n=120, speed=3600, start=0.0, drops={37}, jump_at=400, jump=0.0)  # a packet straddling 0 deg lost
@example(n=120, speed=3600, start=0.0, drops={36, 37, 38}, jump_at=400, jump=0.0)
@example(n=400, speed=300, start=10.0, drops=set(), jump_at=400, jump=0.0)  # 3240-point turns: the guard cuts
def test_lost_packets_and_the_runaway_guard_match_the_oracle(
    n: int, speed: int, start: float, drops: set[int], jump_at: int, jump: float
) -> None:
    """Drops (lost packets), slow turns longer than the guard's 1800 points, an angle jump (a reset)."""
    from support.scan_synth import synth_packets

    raw = b"".join(synth_packets(min(n, jump_at), speed=speed, start_deg=start, drop=drops)) + b"".join(
        synth_packets(max(n - jump_at, 0), speed=speed, start_deg=start + jump, t0=jump_at * 12 / 4500)
    )
    want, _ = oracle_scans(as_oracle_packets(ld19.decode(raw)))
    for backend in ld19.BACKENDS:
        got = ld19.scans(raw, include_incomplete=True, backend=backend)
        summary = [(len(w.native), w.complete, w.lost) for w in want]
        assert [(len(g), g.complete, g.lost_packets) for g in got] == summary
        assert [g.time.tolist() for g in got] == [w.time for w in want]


@given(st.sets(st.integers(0, 199), max_size=10), st.integers(1, 300))
def test_laserscans_count_each_scans_lost_packets(drops: set[int], chunk: int) -> None:
    """``LaserScans.lost_packets`` row ``i`` is the lost packets of the scan ``Stream.feed`` returns as ``i``."""
    from support.scan_synth import synth_packets

    raw = b"".join(synth_packets(200, drop=drops))
    for backend in ld19.BACKENDS:
        want = [s.lost_packets for s in ld19.Stream(backend=backend).feed(raw)]
        stream = ld19.Stream(backend=backend)
        got = [
            int(n)
            for at in range(0, len(raw), chunk)
            for n in stream.feed_laserscans(raw[at : at + chunk]).lost_packets
        ]
        assert got == want and len(got) >= 4
        assert sum(got) == stream.stats.lost_packets


def test_stream_takes_the_scan_options_whole_or_as_keywords() -> None:
    assert ld19.Stream(body_radius=0.1).config == ld19.ScanConfig(body_radius=0.1)
    with pytest.raises(TypeError, match="config"):
        ld19.Stream(config=ld19.ScanConfig(), body_radius=0.1)
    with pytest.raises(TypeError, match="bodyradius"):
        ld19.Stream(bodyradius=0.1)


def test_scanassembler_is_the_stream_under_its_former_name(backend: str) -> None:
    """Bytes fed and the same packets pushed give the same scans, from one class under both names."""
    from support.scan_synth import synth_packets

    assert ld19.ScanAssembler is ld19.Stream
    raw = b"".join(synth_packets(3 * 38))
    fed = ld19.Stream(backend=backend).feed(raw)
    pushed = ld19.ScanAssembler(backend=backend).push(ld19.decode(raw))
    assert len(fed) == len(pushed) >= 2
    for a, b in zip(fed, pushed, strict=True):
        np.testing.assert_array_equal(a.range, b.range)
        np.testing.assert_array_equal(a.time, b.time)


def test_the_packet_count_is_the_snapshots_without_building_it(backend: str) -> None:
    frames = [
        ld19.encode_packet(
            speed=3600,
            start_angle=960 * k,
            end_angle=960 * k + 880,
            timestamp=3 * k,
            distances=[1000] * 12,
            intensities=[200] * 12,
        )
        for k in range(5)
    ]
    stream = ld19.Stream("LD19", backend=backend)
    assert stream.packets == 0
    stream.feed(frames[0] + b"\x54\x2c\x00" + frames[1][:20])  # a false start, and a packet cut in two
    assert stream.packets == stream.stats.packets == 1
    stream.feed(frames[1][20:] + bytes([frames[2][0] ^ 1]) + frames[2][1:] + b"".join(frames[3:]))  # one damaged
    assert stream.packets == stream.stats.packets == 4
