"""Both sides of every threshold of avoid / follow / guard (the seed robot's lidar_controller), worked out by hand.

Each edge is tested just inside and just outside, and where the comparison's strictness matters (``<`` against
``<=``) exactly on it, with numbers that are exact in binary floating point so that "exactly" means exactly.

Scans, as in test_behaviours.py: ``ranges[k]`` at bearing ``+k * inc`` (index 0 straight ahead, counter-clockwise),
everything else FAR (5 m, beyond every threshold). With N one-degree bins and the default 90 degree scan_angle the
window is ``a = int(45 + 0.5) = 45``: the sweep is ``reverse(right) + left``, so ``left[k] = ranges[k]`` has sweep
index ``45 + k`` and bearing ``+k`` degrees, ``right[k] = ranges[N-1-k]`` sweep index ``44 - k``, bearing
``-(k+1)`` degrees (the seed's formula on a fixed-bin scan).

PID clocks: every follow / guard call here gets an explicit state whose PIDs were last updated at ``NOW`` and is
made at ``now=NOW``, so ``dt = 0``: the derivative term is 0 and the integral does not move, and the commands are
``clamp(kp * error)`` only. This does not depend on what a *fresh* state's PID clock is (today ``last_time=None``;
it will become the first call's ``now``), which is not what these tests are about.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from behaviours import AvoidState, FollowState, Gains, GuardState, Params, PIDState, Twist, avoid, follow, guard
from behaviours.avoid import BOTH_BLOCKED, CLEAR, LEFT_BLOCKED, RIGHT_BLOCKED

NOW = 7.0
FAR = 5.0
W = 6 * 0.2  # the default turn rate and yaw clamp, rad/s
SLOW = 0.2 / 6  # avoid's forward speed while turning, m/s
DEFAULT = Params()


def scan(points: dict[int, float], n: int = 360, inc: float = math.radians(1.0)) -> SimpleNamespace:
    r = np.full(n, FAR)
    for k, v in points.items():
        r[k] = v
    return SimpleNamespace(ranges=r, angle_increment=inc)


def fine(points: dict[int, float]) -> SimpleNamespace:
    """3600 bins of 0.1 degree: a = int(450.5) = 450, left[k] at +k/10 deg, right[k] = ranges[3599-k] at -(k+1)/10."""
    return scan(points, n=3600, inc=math.radians(0.1))


# A scan on which every bearing is exact in binary: inc = 1/64 rad, N = round(2*pi*64) = 402 bins (the view is the
# array itself), scan_angle 1.5 rad, so a = int(0.75 * 64 + 0.5) = 48 and bearing = -0.75 + idx/64 exactly:
# left[k] = ranges[k] at +k/64 rad, right[k] = ranges[401-k] at -(k+1)/64 rad.
EXACT_INC = 1.0 / 64


def exact(points: dict[int, float]) -> SimpleNamespace:
    return scan(points, n=402, inc=EXACT_INC)


def follow_state() -> FollowState:
    return FollowState(yaw=PIDState(last_time=NOW), dist=PIDState(last_time=NOW))


def guard_state() -> GuardState:
    return GuardState(yaw=PIDState(last_time=NOW))


def run_follow(s: SimpleNamespace, params: Params = DEFAULT) -> tuple[Twist, FollowState]:
    return follow(s, follow_state(), now=NOW, params=params)


def run_guard(s: SimpleNamespace, params: Params = DEFAULT) -> tuple[Twist, GuardState]:
    return guard(s, guard_state(), now=NOW, params=params)


CLEARED = PIDState(last_time=NOW)  # a cleared PID keeps its clock


# --------------------------------------------------------------------------------- follow: the distance band


@pytest.mark.parametrize(
    ("dist", "x"),
    [
        # Target straight ahead (bearing 0: no yaw). Outside the band the distance PID gives
        # x = clamp(1.7 * (dist - 0.3), -0.2, 0.2) (error = -(threshold/2 - dist)).
        (0.175, -0.2),  # 1.7 * -0.125 = -0.2125, clamped
        (0.18, -0.2),  # float64: 0.2 - 0.18 = 0.020000000000000018 > 0.02, outside; 1.7 * -0.12 = -0.204, clamped
        (0.181, 0.0),  # |0.2 - 0.181| = 0.019: inside, no linear command
        (0.2, 0.0),
        (0.219, 0.0),
        (0.22, 0.0),  # float64: 0.2 - 0.22 = -0.01999999999999999, inside (the seed's own arithmetic)
        (0.225, -0.1275),  # |0.2 - 0.225| = 0.025 > 0.02: outside; 1.7 * -0.075
    ],
)
def test_follow_distance_band_edges(dist: float, x: float) -> None:
    twist, st = run_follow(scan({0: dist}))
    assert twist.linear_x == pytest.approx(x, abs=1e-12) and twist.angular_z == 0.0
    if x == 0.0:
        assert st.dist == CLEARED  # inside the band the distance PID is cleared, not updated with 0
    else:
        assert st.dist.last_time == NOW and st.dist.output == pytest.approx(1.7 * (dist - 0.3), abs=1e-12)


@pytest.mark.parametrize(
    ("dist", "x"),
    [
        # dist_setpoint 0.25, dist_band 0.125, both exact: the band's edges are 0.125 and 0.375 exactly.
        (0.124, -0.2),  # 1.7 * (0.124 - 0.3) = -0.2992, clamped
        (0.125, 0.0),  # |0.25 - 0.125| = 0.125, not > 0.125: inside
        (0.375, 0.0),  # likewise
        (0.376, 0.1292),  # 1.7 * 0.076
    ],
)
def test_follow_distance_band_is_strict_exactly_on_its_edges(dist: float, x: float) -> None:
    twist, _ = run_follow(scan({0: dist}), Params(dist_setpoint=0.25, dist_band=0.125))
    assert twist == (pytest.approx(x, abs=1e-12), 0.0)


@pytest.mark.parametrize(
    ("dist", "x"),
    [
        # threshold 1.0 (target 0.5), distance gains (0.2, 0, 0): x = 0.2 * (dist - 0.5), zeroed when |x| < 0.05.
        (0.75, 0.05),  # 0.2 * 0.25 = 0.05 exactly (0.2 / 4): not below 0.05, kept
        (0.7501, 0.05002),
        (0.7499, 0.0),  # 0.04998 < 0.05: zeroed
        (0.25, -0.05),  # 0.2 * -0.25 = -0.05 exactly: kept
        (0.2501, 0.0),  # -0.04998: zeroed
        (0.2499, -0.05002),
    ],
)
def test_follow_linear_zeroing_edges(dist: float, x: float) -> None:
    p = Params(threshold=1.0, dist_gains=Gains(0.2, 0.0, 0.0))
    twist, st = run_follow(scan({0: dist}), p)
    assert twist == (pytest.approx(x, abs=1e-12), 0.0)
    assert st.dist.output == pytest.approx(0.2 * (dist - 0.5), abs=1e-12)  # the PID ran; only the command is zeroed


# --------------------------------------------------------------------------------- follow / guard: the threshold


@pytest.mark.parametrize("behaviour", ["follow", "guard"])
def test_threshold_is_strict_for_follow_and_guard(behaviour: str) -> None:
    b = math.radians(10)  # left[10]
    if behaviour == "follow":
        twist, st = run_follow(scan({10: 0.6}))  # dist == threshold: nothing is within it, stop
        assert twist == Twist(0.0, 0.0) and st.yaw == CLEARED and st.dist == CLEARED and st.published
        twist, _ = run_follow(scan({10: 0.5999}))  # z = 1.6 * 10 deg; x = 1.7 * 0.2999, clamped to 0.2
        assert twist == (0.2, pytest.approx(1.6 * b, abs=1e-12))
    else:
        twist, st = run_guard(scan({10: 0.6}))
        assert twist == Twist(0.0, 0.0) and st.yaw == CLEARED and st.published
        twist, _ = run_guard(scan({10: 0.5999}))
        assert twist == (0.0, pytest.approx(1.6 * b, abs=1e-12))


def test_threshold_edge_moves_with_the_threshold() -> None:
    p = Params(threshold=1.0)
    assert run_follow(scan({10: 1.0}), p)[0] == Twist(0.0, 0.0)
    assert run_follow(scan({10: 0.9999}), p)[0].angular_z == pytest.approx(1.6 * math.radians(10), abs=1e-12)
    assert run_guard(scan({10: 1.0}), p)[0] == Twist(0.0, 0.0)
    assert run_guard(scan({10: 0.9999}), p)[0].angular_z == pytest.approx(1.6 * math.radians(10), abs=1e-12)


# --------------------------------------------------------------------------------- follow / guard: the yaw deadband


@pytest.mark.parametrize("behaviour", ["follow", "guard"])
@pytest.mark.parametrize(
    ("index", "degrees"),
    [
        (49, 4.9),  # left[49]: +4.9 deg, inside the 5 degree deadband
        (51, 5.1),  # +5.1 deg: turns
        (3599 - 48, -4.9),  # right[48]: -(48+1)/10 deg
        (3599 - 50, -5.1),  # right[50]: -5.1 deg
    ],
)
def test_yaw_deadband_of_5_degrees_on_both_sides(behaviour: str, index: int, degrees: float) -> None:
    # Target at 0.3 m: follow's distance PID runs (|0.2 - 0.3| > 0.02) with error 0, so x = 0 in every case.
    twist, st = run_follow(fine({index: 0.3})) if behaviour == "follow" else run_guard(fine({index: 0.3}))
    if abs(degrees) < 5:
        assert twist == Twist(0.0, 0.0) and st.yaw == CLEARED
    else:
        assert twist == (0.0, pytest.approx(1.6 * math.radians(degrees), abs=1e-12))
        assert st.yaw.last_time == NOW


@pytest.mark.parametrize("behaviour", ["follow", "guard"])
@pytest.mark.parametrize(
    ("index", "z"),
    [
        (8, 0.0),  # left[8]: bearing 8/64 = 0.125 rad = the deadband: not beyond it
        (9, 1.6 * 9 / 64),  # 0.140625 rad: turns, z = 0.225
        (401 - 7, 0.0),  # right[7]: -8/64
        (401 - 8, -1.6 * 9 / 64),
    ],
)
def test_yaw_deadband_is_strict_exactly_on_its_edge(behaviour: str, index: int, z: float) -> None:
    p = Params(scan_angle=1.5, yaw_deadband=0.125)
    twist, _ = run_follow(exact({index: 0.3}), p) if behaviour == "follow" else run_guard(exact({index: 0.3}), p)
    assert twist == (0.0, z)


# --------------------------------------------------------------------------------- follow / guard: the 0.008 zeroing


@pytest.mark.parametrize("behaviour", ["follow", "guard"])
@pytest.mark.parametrize(
    ("kp", "index", "z"),
    [
        # On the exact scan, bearings are k/64 rad (beyond the 5 degree deadband from k = 6); z = kp * bearing.
        (0.064, 8, 0.008),  # 0.064 * 0.125 = 0.008 exactly (0.064 / 8): not below 0.008, kept
        (0.064, 401 - 7, -0.008),  # right[7]: -0.125 rad
        (0.0641, 8, 0.0080125),
        (0.0639, 8, 0.0),  # 0.0079875 < 0.008: zeroed
        (0.0639, 401 - 7, 0.0),
        (0.0641, 401 - 7, -0.0080125),
        (0.064, 7, 0.0),  # 0.064 * 0.109375 = 0.007: zeroed
        (0.064, 9, 0.009),  # 0.064 * 0.140625
    ],
)
def test_yaw_zeroing_edges(behaviour: str, kp: float, index: int, z: float) -> None:
    p = Params(scan_angle=1.5, yaw_gains=Gains(kp, 0.0, 0.0))
    twist, st = run_follow(exact({index: 0.3}), p) if behaviour == "follow" else run_guard(exact({index: 0.3}), p)
    assert twist == (0.0, pytest.approx(z, abs=1e-15))
    bearing = index / 64 if index < 48 else -(402 - index) / 64
    assert st.yaw.output == pytest.approx(kp * bearing, abs=1e-15)  # the PID ran; only the command is zeroed


def test_exact_scan_bearings_are_what_the_comments_say() -> None:
    """The exact scan's geometry, checked once: a target beyond the deadband gives z = kp * bearing, unclamped."""
    p = Params(scan_angle=1.5, yaw_gains=Gains(1.0, 0.0, 0.0))
    for k in (6, 20, 47):
        assert run_guard(exact({k: 0.3}), p)[0] == (0.0, k / 64)
        assert run_guard(exact({401 - k: 0.3}), p)[0] == (0.0, -(k + 1) / 64)
    assert run_guard(exact({48: 0.3}), p)[0] == (0.0, 0.0)  # left[48] is outside the window: nothing within reach


# --------------------------------------------------------------------------------- avoid: the threshold, both sides


@pytest.mark.parametrize(
    ("left", "right", "act", "z"),
    [
        (0.6, FAR, LEFT_BLOCKED, -W),  # dl == threshold: blocked (<=)
        (0.6000001, FAR, CLEAR, 0.0),
        (FAR, 0.6, RIGHT_BLOCKED, W),  # dr == threshold: blocked
        (FAR, 0.6000001, CLEAR, 0.0),
        (0.6, 0.6, BOTH_BLOCKED, W),
        (0.6, 0.6000001, LEFT_BLOCKED, -W),  # dr just beyond: only the left counts
        (0.6000001, 0.6, RIGHT_BLOCKED, W),
        (0.5999, 0.5999, BOTH_BLOCKED, W),
    ],
)
def test_avoid_threshold_edges_on_both_sides(left: float, right: float, act: int, z: float) -> None:
    # left[20] = ranges[20]; right[20] = ranges[359 - 20]. From a fresh state (last action CLEAR).
    twist, st = avoid(scan({20: left, 339: right}), AvoidState(), now=NOW)
    assert st.last_act == act and st.published
    assert twist == (Twist(0.2, 0.0) if act == CLEAR else Twist(SLOW, z))
    if act == CLEAR:
        assert st.turn_until == -math.inf
    else:
        nominal = math.pi if act == BOTH_BLOCKED else math.pi / 2
        assert st.turn_until == NOW + nominal / W / 2


@pytest.mark.parametrize(("threshold", "blocked"), [(0.3, 0.3), (1.5, 1.5), (1.0, 1.0)])
def test_avoid_threshold_edge_moves_with_the_threshold(threshold: float, blocked: float) -> None:
    p = Params(threshold=threshold)
    assert avoid(scan({20: blocked}), None, now=NOW, params=p)[1].last_act == LEFT_BLOCKED
    assert avoid(scan({20: blocked + 1e-7}), None, now=NOW, params=p)[1].last_act == CLEAR
    assert avoid(scan({339: blocked}), None, now=NOW, params=p)[1].last_act == RIGHT_BLOCKED
    assert avoid(scan({339: blocked + 1e-7}), None, now=NOW, params=p)[1].last_act == CLEAR


def test_avoid_needs_more_than_one_valid_reading_on_each_side() -> None:
    def sides(n_left: int, n_right: int) -> SimpleNamespace:
        r = np.full(360, np.nan)
        r[:n_left] = 2.0  # left[0..n_left-1]
        r[360 - n_right :] = 2.0  # right[0..n_right-1]
        return SimpleNamespace(ranges=r, angle_increment=math.radians(1.0))

    for n_left, n_right in ((1, 2), (2, 1), (1, 45), (45, 1)):
        twist, st = avoid(sides(n_left, n_right), AvoidState(), now=NOW)
        assert twist == Twist(0.0, 0.0) and not st.published  # too little data: nothing published
    twist, st = avoid(sides(2, 2), AvoidState(), now=NOW)
    assert twist == Twist(0.2, 0.0) and st.published and st.last_act == CLEAR
