"""Improved goto's detours round an obstacle that blocks a heading, on hand-made free-travel histograms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from behaviours.improved.goto_gaps import DEPTH, SPAN, detours

N = 120
STEP = 2 * math.pi / N


def test_a_pole_across_the_way_costs_its_half_width_and_the_open_headings_nothing() -> None:
    # The goal 5 m straight ahead (heading 60); headings 58-62 blocked 1 m out, the rest free 4 m (the horizon).
    free, along = np.full(N, 4.0), np.full(N, 5.0)
    free[58:63] = 1.0
    out = detours(free, along, 4.0)
    assert out[60] == pytest.approx(1.0 * math.sin(3 * STEP))  # three headings to the nearest way past
    assert out[58] == pytest.approx(1.0 * math.sin(1 * STEP)) and out[62] == pytest.approx(math.sin(STEP))
    assert np.all(out[:58] == 0.0) and np.all(out[63:] == 0.0)


def test_a_wall_with_no_way_past_within_the_span_costs_the_whole_free_travel() -> None:
    free, along = np.full(N, 0.8), np.full(N, 3.0)
    out = detours(free, along, 4.0)
    assert out == pytest.approx(np.full(N, 0.8))


def test_a_way_past_must_be_depth_longer_and_within_the_span() -> None:
    free, along = np.full(N, 1.0), np.full(N, 3.0)
    free[10] = 1.0 + DEPTH * 0.9  # not long enough to get past
    free[10 + SPAN + 1] = 4.0  # beyond the span of heading 10
    out = detours(free, along, 4.0)
    assert out[10] == pytest.approx(1.0 + DEPTH * 0.9)  # nothing past within the span: the whole free travel
    assert out[10 + SPAN] == pytest.approx(1.0 * math.sin(STEP))
    assert out[11] == pytest.approx(1.0 * math.sin(min(SPAN * STEP, math.pi / 2)))


def test_a_heading_that_reaches_its_nearest_point_is_not_blocked() -> None:
    # The goal behind a short free travel only counts when the goal lies farther along than the free travel.
    free, along = np.full(N, 1.0), np.full(N, 0.5)
    assert np.all(detours(free, along, 4.0) == 0.0)
    along[7] = 1.5
    out = detours(free, along, 4.0)
    assert out[7] == pytest.approx(1.0) and np.count_nonzero(out) == 1
