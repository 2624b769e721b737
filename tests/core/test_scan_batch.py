"""Fixed-bin LaserScans in bulk (ld19.laserscans, ScanAssembler.push_laserscans) equal the per-scan path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from ld19.scan import Direction
from support.scan_synth import synth_packets, wall_distance


def assert_same(batch: ld19.LaserScans, singles: list[ld19.LaserScan]) -> None:
    assert len(batch) == len(singles)
    for row, one in zip(batch, singles, strict=True):
        np.testing.assert_array_equal(row.ranges, one.ranges)  # NaN-aware, bit-exact
        np.testing.assert_array_equal(row.intensities, one.intensities)
        fields = ("stamp", "angle_min", "angle_max", "angle_increment", "range_min", "range_max")
        for field in (*fields, "time_increment", "scan_time"):  # bit for bit: one formula in C and in Python
            assert getattr(row, field) == getattr(one, field), field


@given(
    n=st.integers(0, 400),
    start=st.floats(0, 359.9),
    bins=st.sampled_from([1, 90, 360, 451, 1000]),
    angle_min=st.sampled_from([-math.pi, 0.0, 1.0, -5.0]),
    drop=st.sets(st.integers(0, 399), max_size=4),
    direction=st.sampled_from(["ccw", "cw"]),
)
def test_bulk_binning_equals_per_scan(
    n: int, start: float, bins: int, angle_min: float, drop: set[int], direction: Direction
) -> None:
    data = b"".join(synth_packets(n, start_deg=start, distance=wall_distance(1500, 30), drop=drop))
    singles = [s.to_laserscan(bins, angle_min, direction) for s in ld19.scans(data, flush=False) if s.complete]
    assert_same(ld19.laserscans(data, bins=bins, angle_min=angle_min, direction=direction), singles)


@given(st.lists(st.integers(1, 60), min_size=1, max_size=30))
def test_push_laserscans_in_chunks(sizes: list[int]) -> None:
    packets = ld19.decode(b"".join(synth_packets(sum(sizes), distance=wall_distance(900))))
    bulk, per_scan = ld19.ScanAssembler(body_radius=0.05), ld19.ScanAssembler(body_radius=0.05)
    got: list[ld19.LaserScan] = []
    want: list[ld19.LaserScan] = []
    at = 0
    for size in sizes:
        chunk, host = packets[at : at + size], 100.0 + at / 375
        got += list(bulk.push_laserscans(chunk, host_time=host))
        want += [s.to_laserscan() for s in per_scan.push(chunk, host_time=host) if s.complete]
        at += size
    assert_same(ld19.LaserScans(*_stack(got)) if got else ld19.laserscans(b""), want)


def _stack(rows: list[ld19.LaserScan]) -> tuple[object, ...]:
    first = rows[0]
    return (
        np.array([r.stamp for r in rows]),
        first.angle_min,
        first.angle_max,
        first.angle_increment,
        np.array([r.time_increment for r in rows]),
        np.array([r.scan_time for r in rows]),
        first.range_min,
        first.range_max,
        np.stack([r.ranges for r in rows]),
        np.stack([r.intensities for r in rows]),
    )


def test_empty_and_shapes() -> None:
    empty = ld19.laserscans(b"", bins=10)
    assert len(empty) == 0 and empty.ranges.shape == (0, 10) and list(empty) == []
    data = b"".join(synth_packets(200))
    batch = ld19.laserscans(data)
    assert batch.ranges.shape == (len(batch), 360) and batch.ranges.dtype == np.float32
    assert batch.angle_min + 360 * batch.angle_increment == pytest.approx(batch.angle_min + 2 * math.pi)
    with pytest.raises(ValueError, match="bins=0 is out of range"):
        ld19.laserscans(data, bins=0)


@given(
    mirrored=st.booleans(),
    yaw=st.floats(-2 * math.pi, 2 * math.pi),
    sectors=st.lists(st.tuples(st.floats(-6.0, 6.0), st.floats(-6.0, 6.0)), max_size=3),
    body=st.floats(0, 1.0),
    min_intensity=st.integers(0, 255),
    range_max=st.floats(0.5, 12.0),
    near_filter=st.booleans(),
    include_incomplete=st.booleans(),
    chunk=st.integers(1, 200),
)
def test_every_option_bins_the_same_in_bulk(
    mirrored: bool,
    yaw: float,
    sectors: list[tuple[float, float]],
    body: float,
    min_intensity: int,
    range_max: float,
    near_filter: bool,
    include_incomplete: bool,
    chunk: int,
) -> None:
    config = {
        "mirrored": mirrored,
        "yaw_offset": yaw,
        "masked_sectors": [(a, b) for a, b in sectors if abs(a - b) > 1e-9],
        "body_radius": body,
        "min_intensity": min_intensity,
        "range_max": range_max,
        "near_filter": near_filter,
        "include_incomplete": include_incomplete,
    }
    packets = ld19.decode(
        b"".join(
            synth_packets(
                160,
                start_deg=17.0,
                distance=lambda a: (a * 97) % 9000,
                intensity=lambda a: int(a * 13) % 256,
                drop=[50],
            )
        )
    )
    direction = "cw" if chunk % 2 else "ccw"
    bulk = ld19.ScanAssembler(bins=500, angle_min=0.5, direction=direction, **config)
    per_scan = ld19.ScanAssembler(**config)
    got: list[ld19.LaserScan] = []
    want: list[ld19.LaserScan] = []
    for at in range(0, len(packets), chunk):
        got += list(bulk.push_laserscans(packets[at : at + chunk]))
        want += [s.to_laserscan(500, 0.5, direction) for s in per_scan.push(packets[at : at + chunk])]
    assert len(want) >= 2
    assert all(s.complete for s in per_scan.flush()) or include_incomplete
    assert_same(ld19.LaserScans(*_stack(got)), want)
    assert bulk.stats.scans == per_scan.stats.scans
    assert bulk.stats.lost_packets == per_scan.stats.lost_packets
