"""Per-bin times of LaserScans: ``stamp + i * time_increment`` is when bin ``i`` was swept, checked against the
per-point device times ``Scan.time`` (an independent source: the packets' own timestamps and speed), for both bin
directions, both backends, the per-scan and the bulk path, mounted and mirrored sensors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ld19
from support.scan_synth import synth_packets, wall_distance

TWO_PI = 2 * math.pi
# sps=4000: packets 3 ms apart, so their millisecond timestamps are exact and Scan.time is exact to rounding.
DATA = b"".join(synth_packets(4 * 4000 // 12, sps=4000, distance=wall_distance(1500, 30)))
BACKENDS = ["c", "python"] if ld19.BACKEND == "c" else ["python"]


def bin_of(angle: np.ndarray, angle_min: float, direction: str, bins: int) -> np.ndarray:
    """Bin index of robot-frame angles: counter-clockwise from angle_min, or clockwise from it."""
    x = (angle - angle_min) if direction == "ccw" else (angle_min - angle)
    return np.minimum(np.floor((x % TWO_PI) / (TWO_PI / bins)).astype(int), bins - 1)


def check_bin_times(
    scan: ld19.Scan, ls: ld19.LaserScan, direction: str, wrapped_bins: set[int], edge: float | None = None
) -> None:
    """Every valid point's time is its bin's ``stamp + i * time_increment`` (+ scan_time for ``wrapped_bins``)
    within half a bin's time. A point exactly on the edge where the turn begins (the sensor's 0 degrees, the first
    point of a scan; robot angle ``edge``, default ``angle_min``) is both the start of the turn and the end of the
    one before: there one turn either way."""
    bins = len(ls.ranges)
    half = abs(ls.scan_time) / bins / 2
    idx = bin_of(scan.angle, ls.angle_min, direction, bins)
    for j in np.flatnonzero(scan.valid):
        i = int(idx[j])
        want = ls.stamp + i * ls.time_increment + (ls.scan_time if i in wrapped_bins else 0.0)
        error = abs(scan.time[j] - want)
        if scan.angle[j] == (ls.angle_min if edge is None else edge):
            error = min(error, abs(error - ls.scan_time))
        assert error <= half + 1e-9, (i, scan.time[j], want)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(("direction", "sign"), [("ccw", -1.0), ("cw", 1.0)])
@pytest.mark.parametrize("bins", [360, 720, 1000])
def test_vendor_layouts_give_every_bin_its_true_time(backend: str, direction: str, sign: float, bins: int) -> None:
    """angle_min = 0 (the sensor's 0 degrees): the vendor node's laser_scan_dir true (ccw) and false (cw) layouts."""
    batch = ld19.laserscans(DATA, bins=bins, angle_min=0.0, direction=direction, backend=backend)
    scans = [s for s in ld19.scans(DATA, backend=backend) if s.complete]
    assert len(batch) == len(scans) >= 3
    for scan, ls in zip(scans, batch, strict=True):
        assert ls.time_increment == pytest.approx(sign * 0.1 / bins, rel=1e-9)  # 3600 deg/s: 0.1 s a turn
        assert bins * abs(ls.time_increment) == pytest.approx(ls.scan_time, rel=1e-12)
        check_bin_times(scan, ls, direction, set())
        one = scan.to_laserscan(bins, 0.0, direction)
        assert (one.stamp, one.time_increment) == (ls.stamp, ls.time_increment)


@pytest.mark.parametrize("backend", BACKENDS)
def test_sensor_direction_is_acquisition_order(backend: str) -> None:
    """direction="cw": ray i+1 is clockwise of ray i (angle_increment < 0), its data measured later."""
    for scan in ld19.scans(DATA, backend=backend):
        ls = scan.to_laserscan(360, 0.0, "cw")
        assert ls.angle_increment == pytest.approx(-TWO_PI / 360) and ls.angle_max == pytest.approx(-TWO_PI * 359 / 360)
        order = bin_of(scan.angle[scan.valid], 0.0, "cw", 360)
        assert np.all(np.diff(order) >= 0)  # bins met in increasing order as time goes on
        assert ls.stamp == pytest.approx(scan.start_time + 0.5 / 3600, abs=1e-9)  # bin 0's centre, half a bin in


def test_default_layout_bins_past_the_sensors_zero_are_one_turn_later() -> None:
    """[-pi, pi) with the sensor's 0 ahead: bins 0..179 (behind, then the left side back to ahead) follow the
    formula; bins 180..359 (ahead, then the right side round to behind), swept at the end of the turn, were swept
    one scan_time after it (documented in LaserScan)."""
    for scan in ld19.scans(DATA):
        ls = scan.to_laserscan()
        assert ls.time_increment == pytest.approx(-0.1 / 360, rel=1e-9)
        check_bin_times(scan, ls, "ccw", set(range(180, 360)), edge=0.0)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("mirrored", [False, True])
@pytest.mark.parametrize("direction", ["ccw", "cw"])
def test_mounted_sensor_bins_from_its_zero(backend: str, mirrored: bool, direction: str) -> None:
    """yaw_offset 1 rad, upside down or not: with angle_min = the sensor's 0 every bin has its true time; mirrored
    sensors turn counter-clockwise in the robot frame, so their ccw bins run with the turn."""
    config = ld19.ScanConfig(yaw_offset=1.0, mirrored=mirrored)
    batch = ld19.laserscans(DATA, bins=360, angle_min=1.0, direction=direction, config=config, backend=backend)
    scans = [s for s in ld19.scans(DATA, config=config, backend=backend) if s.complete]
    with_turn = (direction == "ccw") == mirrored
    for scan, ls in zip(scans, batch, strict=True):
        assert scan.mirrored is mirrored
        assert math.copysign(1.0, ls.time_increment) == (1.0 if with_turn else -1.0)
        check_bin_times(scan, ls, direction, set())


def test_reprs_are_one_short_line_with_shape_angles_stamp_and_counts() -> None:
    scan = ld19.scans(DATA)[0]
    ls, batch = scan.to_laserscan(720, 0.0, "cw"), ld19.laserscans(DATA, bins=720)
    for text in (repr(scan), repr(ls), repr(batch)):
        assert "\n" not in text and len(text) < 160, text
    assert repr(ls).startswith("<LaserScan 720 bins 0.0000..-6.2745 rad, ") and "time_increment 1.389e-04 s" in repr(ls)
    assert f"<Scan {len(scan)} points, " in repr(scan) and f"stamp {scan.stamp:.6f} s" in repr(scan)
    assert repr(batch).startswith(f"<LaserScans {len(batch)} scans x 720 bins -3.1416..3.1329 rad, stamps ")
