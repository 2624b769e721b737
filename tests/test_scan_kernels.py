"""The numba kernels agree with the numpy reference implementation of the same rules (ld19.revolutions/filters)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

import ld19
from ld19 import _kernels
from ld19.filters import packet_geometry, point_flags, robot_angles
from ld19.revolutions import LastPacket, boundaries, lost_targets, packet_events
from ld19.scan_config import ScanConfig
from scan_synth import synth_packets


def stream(start: float, drops: set[int], gap_at: int, jump: float, speed: int) -> np.ndarray:
    a = synth_packets(gap_at, speed=speed, start_deg=start, drop=drops)
    b = synth_packets(90 - gap_at, speed=speed, start_deg=start + jump, t0=gap_at * 12 / 4500 + 0.02)
    return ld19.decode(b"".join(a + b))


@given(
    start=st.floats(min_value=0, max_value=359.9),
    drops=st.sets(st.integers(min_value=0, max_value=89), max_size=8),
    gap_at=st.integers(min_value=0, max_value=90),
    jump=st.floats(min_value=0, max_value=359.9),
    speed=st.sampled_from([0, 1000, 2152, 3600, 4680]),
    skip=st.integers(min_value=0, max_value=11),
    limit=st.sampled_from([100, 450, 1800]),
    final=st.booleans(),
    with_prev=st.booleans(),
    max_gap_ms=st.sampled_from([5.0, 50.0]),
    max_gap_units=st.sampled_from([2000.0, 9000.0]),
)
def test_segment_kernel_matches_the_reference(
    start: float,
    drops: set[int],
    gap_at: int,
    jump: float,
    speed: int,
    skip: int,
    limit: int,
    final: bool,
    with_prev: bool,
    max_gap_ms: float,
    max_gap_units: float,
) -> None:
    packets = stream(start, drops, gap_at, jump, speed)
    prev = LastPacket(35000, 35900, 29990, speed, 123456) if with_prev else None
    if prev is None:
        skip = 0
    ev = packet_events(packets, prev, 4500, max_gap_ms, max_gap_units)
    pos, kind = boundaries(ev, skip, limit, final)
    targets, counts = lost_targets(ev, skip)
    got = _kernels.segment(
        packets["start_angle"].astype(np.int64),
        packets["end_angle"].astype(np.int64),
        packets["timestamp"].astype(np.int64),
        packets["speed"].astype(np.int64),
        np.array(prev if prev is not None else (0, 0, 0, 0, 0), np.int64),
        prev is not None,
        skip,
        limit,
        final,
        4500,
        max_gap_ms,
        max_gap_units,
    )
    for name, ref, val in zip(
        ("t_ms", "pos", "kind", "lost_pos", "lost_count"), (ev.t_ms, pos, kind, targets, counts), got, strict=True
    ):
        np.testing.assert_array_equal(val, ref, err_msg=name)


@given(
    start=st.floats(min_value=0, max_value=359.9),
    speed=st.sampled_from([0, 2152, 3600]),
    first=st.integers(min_value=0, max_value=30),
    mirrored=st.booleans(),
    yaw=st.floats(min_value=-2 * math.pi, max_value=2 * math.pi),
    sectors=st.lists(
        st.tuples(st.floats(min_value=-6.0, max_value=6.0), st.floats(min_value=-6.0, max_value=6.0)), max_size=3
    ),
    min_intensity=st.integers(min_value=0, max_value=255),
    body=st.floats(min_value=0, max_value=2.0),
)
# A point a hair outside a sector's start: numpy's % folded -1e-298 to 2*pi, the kernel to 0 (found by the ci profile).
@example(start=0.0, speed=0, first=0, mirrored=False, yaw=0.0, sectors=[(1e-298, 1.0)], min_intensity=0, body=0.0)
def test_points_kernel_matches_the_reference(
    start: float,
    speed: int,
    first: int,
    mirrored: bool,
    yaw: float,
    sectors: list[tuple[float, float]],
    min_intensity: int,
    body: float,
) -> None:
    sectors = [(a, b) for a, b in sectors if (b - a) % (2 * math.pi) != 0]
    packets = ld19.decode(
        b"".join(
            synth_packets(
                40,
                speed=speed,
                start_deg=start,
                distance=lambda a: (a * 97) % 14000,
                intensity=lambda a: int(a * 13) % 256,
            )
        )
    )
    cfg = ScanConfig(
        mirrored=mirrored, yaw_offset=yaw, masked_sectors=tuple(sectors), body_radius=body, min_intensity=min_intensity
    ).resolve(ld19.get_model("LD19"))
    t_ms = np.cumsum(np.full(len(packets), 3, np.int64))
    stop = 12 * len(packets) - 5
    dist = np.ascontiguousarray(packets["distance"]).reshape(-1)
    inten = np.ascontiguousarray(packets["intensity"]).reshape(-1)
    native, t = packet_geometry(packets, t_ms, 4500)
    native_deg = native[first:stop] / 100
    angle = robot_angles(native_deg, mirrored, yaw)
    flags, rng = point_flags(dist[first:stop], inten[first:stop], angle, cfg)
    got = _kernels.points(
        packets["start_angle"],
        packets["end_angle"],
        packets["speed"],
        t_ms,
        dist,
        inten,
        first,
        stop,
        4500,
        mirrored,
        (yaw + math.pi) % (2 * math.pi),
        np.array(cfg.masked_sectors, np.float64).reshape(-1, 2),
        cfg.range_min,
        cfg.range_max,
        cfg.body_radius,
        cfg.min_intensity,
    )
    np.testing.assert_array_equal(got[0], native_deg)
    np.testing.assert_allclose(got[1], t[first:stop], rtol=0, atol=1e-12)
    np.testing.assert_allclose(got[2], angle, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(got[4], flags)
    np.testing.assert_array_equal(got[3], rng)
