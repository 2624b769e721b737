"""Point scans (ld19's ``Scan``: angle/range arrays at true angles) go straight into the seed's behaviours."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from behaviours import Params, Twist, avoid, follow, guard
from behaviours.avoid import CLEAR, LEFT_BLOCKED, RIGHT_BLOCKED
from behaviours.window import nominal_increment, window
from ld19.sim import VirtualLD19, room
from ld19.sim.loop import TargetMotion


@dataclass(frozen=True)
class PointScan:
    """What ld19.Scan offers the behaviours: angle (rad, [-pi, pi)) and range (m) arrays, no angle_increment."""

    angle: np.ndarray
    range: np.ndarray
    range_min: float = 0.02
    range_max: float = 12.0


def on_bins(ranges: np.ndarray, order: np.ndarray) -> tuple[PointScan, SimpleNamespace]:
    """A point scan on the seed's bins (k * inc, inc = 2*pi/n) and the fixed-bin LaserScan holding the same ranges,
    from angle_min = -(n // 2) * inc (-pi for even n, ld19's default), the points listed in ``order``."""
    n = ranges.size
    inc = 2 * math.pi / n
    angle_min = -(n // 2) * inc
    angle = angle_min + inc * np.arange(n)
    laser = SimpleNamespace(ranges=ranges, angle_increment=inc, angle_min=angle_min)
    return PointScan(angle[order], ranges[order]), laser


def close(a: Twist, b: Twist) -> bool:
    return abs(a.linear_x - b.linear_x) <= 1e-9 and abs(a.angular_z - b.angular_z) <= 1e-9


reading = st.one_of(st.floats(0.05, 3.0), st.sampled_from([math.nan, 0.0, -0.2, math.inf]))


@given(
    st.integers(300, 500).flatmap(lambda n: st.lists(reading, min_size=n, max_size=n)),
    st.sampled_from(["sorted", "clockwise", "shuffled"]),
    st.floats(0.0, math.pi / 2),
    st.lists(st.floats(0.0, 0.3), min_size=1, max_size=4),
)
@pytest.mark.slow
def test_points_on_the_bins_give_the_laserscans_commands(
    ranges: list[float], order_kind: str, scan_angle: float, steps: list[float]
) -> None:
    r = np.array(ranges)
    n = r.size
    order = {
        "sorted": np.arange(n),
        "clockwise": np.arange(n)[::-1],
        "shuffled": np.random.default_rng(n).permutation(n),
    }
    pts, laser = on_bins(r, order[order_kind])
    p = Params(scan_angle=scan_angle)
    for b in (avoid, follow, guard):
        s1: Any = None
        s2: Any = None
        t = 0.0
        for dt in steps:
            t += dt
            t1, s1 = b(pts, s1, now=t, params=p)
            t2, s2 = b(laser, s2, now=t, params=p)
            assert close(t1, t2), (b.__name__, t1, t2)
            assert s1.published == s2.published


def test_bin_width_of_true_angles_is_the_median_gap_rounded_to_a_whole_circle() -> None:
    rng = np.random.default_rng(1)
    angle = -math.pi + 2 * math.pi / 450 * (np.arange(450) + 0.5 + rng.uniform(-0.2, 0.2, 450))  # uneven
    assert nominal_increment(np.sort(angle)) == 2 * math.pi / 450
    some = math.radians(1.0) * np.arange(10.0)  # ten consecutive one-degree bins of a partial scan
    assert nominal_increment(some) == 2 * math.pi / 360


def scan_of_450(points: dict[float, float]) -> PointScan:
    """450 points about 0.8 deg apart (jitter +-0.1 deg) at 5 m, each of ``points`` (deg: m) replacing the one
    nearest to it, in clockwise order."""
    rng = np.random.default_rng(2)
    deg = 0.8 * np.arange(450) - 179.6 + rng.uniform(-0.1, 0.1, 450)
    extra = np.array(list(points), dtype=float)
    deg = np.delete(deg, np.abs(deg[:, None] - extra[None, :]).argmin(axis=0))
    angles = np.concatenate([deg, extra])
    ranges = np.concatenate([np.full(deg.size, 5.0), list(points.values())])
    order = np.argsort(-angles)
    return PointScan(np.radians(angles[order]), ranges[order])


def test_window_by_angle_on_uneven_points() -> None:
    # inc = 0.8 deg; a = int(45 / 0.8 + 0.5) = 56 bins per side; the left half is -0.4 <= angle < 55.5 * 0.8 = 44.4 deg
    assert avoid(scan_of_450({44.3: 0.5}), None, now=0.0)[1].last_act == LEFT_BLOCKED
    assert avoid(scan_of_450({44.5: 0.5}), None, now=0.0)[1].last_act == CLEAR
    # the right half is -(56.5 * 0.8) = -45.2 <= angle < -0.4 deg
    assert avoid(scan_of_450({-45.1: 0.5}), None, now=0.0)[1].last_act == RIGHT_BLOCKED
    assert avoid(scan_of_450({-45.3: 0.5}), None, now=0.0)[1].last_act == CLEAR
    assert avoid(scan_of_450({-0.3: 0.5}), None, now=0.0)[1].last_act == LEFT_BLOCKED  # within half a bin of 0


def test_bearing_of_the_nearest_is_its_true_angle_plus_the_seeds_rounding() -> None:
    # residual = 56 * 0.8 - 45 = -0.2 deg: a point at 20.3 deg has the seed bearing 20.1 deg
    twist, _ = guard(scan_of_450({20.3: 0.5}), None, now=0.0)
    assert twist.angular_z == pytest.approx(1.6 * math.radians(20.1), abs=1e-9)
    twist, _ = follow(scan_of_450({-30.0: 0.5}), None, now=0.0)  # no one-increment bias on the right
    assert twist.angular_z == pytest.approx(1.6 * math.radians(-30.2), abs=1e-9)
    win = window(scan_of_450({-30.0: 0.5, 10.0: 0.7}), Params())
    assert np.all(np.diff(win.bearing) > 0)  # the sweep runs from the right edge to the left edge


def test_something_that_is_not_a_scan_gets_a_type_error_naming_what_is_missing() -> None:
    with pytest.raises(TypeError, match=r"missing ranges, angle_increment\), a point scan needs angle and range"):
        avoid(object(), None, now=0.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"\(missing angle_increment\).*\(missing angle\)"):
        follow(SimpleNamespace(ranges=[1.0], range=[1.0]), None, now=0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="parallel"):
        guard(PointScan(np.zeros(3), np.ones(2)), None, now=0.0)


def test_ld19_scans_from_the_virtual_ld19_drive_the_behaviours_directly() -> None:
    world = room("default")
    t = TargetMotion.relative(world.start_pose, 0.3, math.radians(20), radius=0.1)
    world.add_target(t.x, t.y, radius=0.1)
    data = VirtualLD19(world, world.start_pose, seed=0, noise_sigma_m=0.0, near_noise_sigma_m=0.0).advance(0.35)
    complete = [s for s in ld19.scans(data) if s.complete]
    assert complete and not hasattr(complete[0], "angle_increment")
    for s in complete:
        z_points = guard(s, None, now=0.0)[0].angular_z
        z_bins = guard(s.to_laserscan(), None, now=0.0)[0].angular_z
        # the target's centre is at 20 deg; whole-millimetre ranges tie within about 2 deg of it (the first, i.e.
        # rightmost, wins), and the 1-degree bins also floor the angle
        assert z_points == pytest.approx(1.6 * math.radians(20), abs=1.6 * math.radians(2.5))
        assert abs(z_points - z_bins) <= 1.6 * math.radians(2.5)
        assert follow(s, None, now=0.0)[0].linear_x == 0.0  # 0.3 m: inside follow's zeroing band around 0.3
        assert avoid(s, None, now=0.0)[1].last_act == LEFT_BLOCKED
