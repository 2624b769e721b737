"""The evaluation's metrics on made-up paths, with numbers worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ld19.sim.metrics import _overshoot, _settling, enclosing_radius, trapped_seconds


def test_enclosing_radius() -> None:
    assert enclosing_radius(np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float)) == pytest.approx(math.sqrt(0.5))
    assert enclosing_radius(np.array([[0, 0], [2, 0], [1, 0.1]], float)) == pytest.approx(1.0)  # the diameter wins
    assert enclosing_radius(np.array([[0, 0], [1, 0], [2, 0]], float)) == pytest.approx(1.0)  # collinear
    # an equilateral triangle of side 1: the circumradius 1/sqrt(3)
    tri = np.array([[0, 0], [1, 0], [0.5, math.sqrt(3) / 2]])
    assert enclosing_radius(tri) == pytest.approx(1 / math.sqrt(3))
    assert enclosing_radius(np.zeros((1, 2))) == 0.0


def test_trapped_seconds() -> None:
    t = np.arange(0, 20.0001, 0.05)
    # straight on at 0.2 m/s: 1.0 m (a 0.5 m circle's diameter) takes 5 s
    straight = np.stack([0.2 * t, np.zeros_like(t)], axis=1)
    assert trapped_seconds(t, straight) == pytest.approx(5.0)
    # shuttling 0.9 m back and forth along a line stays inside one 0.5 m circle all the time
    shuttle = np.stack([0.45 * np.sin(t), np.zeros_like(t)], axis=1)
    assert trapped_seconds(t, shuttle) == pytest.approx(20.0)
    # going round a 0.84 x 0.98 m box's corners every 0.25 s: two corners fit (0.84 or 0.98 m apart), three do not
    # (they span the diagonal, 1.29 m: radius 0.645 m), so the longest stretch is one step
    box = np.array([[0, 0], [0.84, 0], [0.84, 0.98], [0, 0.98]] * 5, float)
    assert trapped_seconds(np.arange(20) * 0.25, box) == pytest.approx(0.25)


def test_settling_and_overshoot() -> None:
    times = np.arange(6) * 1.0
    assert _settling(np.array([False, True, False, True, True, True]), times) == 3.0
    assert _settling(np.array([True, True, False]), times[:3]) is None
    b = np.radians([90.0, 40.0, 20.0, -4.0, -1.0, 0.5])  # first within 30 deg at 20 (left), then 4 deg past zero
    assert _overshoot(b) == pytest.approx(4.0)
    assert _overshoot(np.radians([-50.0, -10.0, 2.0, -1.0])) == pytest.approx(2.0)
    assert _overshoot(np.radians([90.0, 80.0])) == 0.0
