"""The seed-view adapter and the window helper: angle_min, direction, padding, float64."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from behaviours import Params, seed_view
from behaviours.window import valid, window


def test_seed_convention_scan_is_passed_through_as_float64() -> None:
    r = np.arange(1, 11, dtype=np.float32)
    v = seed_view(SimpleNamespace(ranges=r, angle_increment=np.float32(2 * math.pi / 9)))
    assert v.ranges.dtype == np.float64 and v.ranges.tolist() == list(range(1, 11)) and v.angle_min == 0.0
    assert seed_view(v).ranges.tolist() == v.ranges.tolist()


def test_ld19_fixed_bins_from_minus_pi_are_rotated_to_straight_ahead() -> None:
    n = 8
    inc = 2 * math.pi / n
    r = np.arange(n, dtype=float)  # input bin j at bearing -pi + j*inc: bin 4 is straight ahead
    v = seed_view(SimpleNamespace(ranges=r, angle_increment=inc, angle_min=-math.pi))
    assert v.ranges.tolist() == [4.0, 5.0, 6.0, 7.0, 0.0, 1.0, 2.0, 3.0]


def test_angle_min_rounds_to_the_nearest_bin() -> None:
    inc = 2 * math.pi / 8
    r = np.arange(8, dtype=float)
    v = seed_view(SimpleNamespace(ranges=r, angle_increment=inc, angle_min=-1.4 * inc))  # bin 1 is nearest 0
    assert v.ranges[0] == 1.0


def test_clockwise_scan_is_mirrored() -> None:
    inc = 2 * math.pi / 8
    r = np.arange(8, dtype=float)  # bin j at bearing -j*inc
    v = seed_view(SimpleNamespace(ranges=r, angle_increment=-inc))
    assert v.ranges.tolist() == [0.0, 7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0] and v.angle_increment == inc


def test_partial_scan_is_padded_with_nan() -> None:
    inc = 2 * math.pi / 8
    v = seed_view(SimpleNamespace(ranges=[1.0, 2.0, 3.0], angle_increment=inc, angle_min=-inc))
    assert v.ranges.size == 8
    assert v.ranges[0] == 2.0 and v.ranges[1] == 3.0 and v.ranges[7] == 1.0
    assert np.isnan(v.ranges[2:7]).all()


def test_bad_increments_raise() -> None:
    for inc in (0.0, math.nan, math.inf, 1e-9):
        with pytest.raises(ValueError, match="angle_increment"):
            seed_view(SimpleNamespace(ranges=[1.0], angle_increment=inc))
    with pytest.raises(ValueError, match="angle_min"):
        seed_view(SimpleNamespace(ranges=[1.0], angle_increment=0.1, angle_min=math.nan))


def test_valid_and_window() -> None:
    assert valid(np.array([0.0, np.nan, np.inf, -np.inf, 0.5, 2.0])).tolist() == [0.5, 2.0]
    r = np.arange(360, dtype=float)
    w = window(SimpleNamespace(ranges=r, angle_increment=math.radians(1)), Params())
    assert w.left.tolist() == list(range(45)) and w.right.tolist() == list(range(359, 314, -1))
    w = window(SimpleNamespace(ranges=r, angle_increment=math.radians(1)), Params(scan_angle=0.0))
    assert w.left.size == 0 and w.right.size == 0
