"""avoid / follow / guard: one test per branch and per quirk of behaviours.md, numbers worked out by hand.

Scans here have N = 360 one-degree bins (index k at bearing +k deg) unless stated, so with the default
scan_angle of 90 deg the window is a = int(45 + 0.5) = 45 samples: left = ranges[0:45], right[k] = ranges[359-k].
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from behaviours import STOP, AvoidState, FollowState, Gains, GuardState, Params, PIDState, Twist, avoid, follow, guard
from behaviours.avoid import BOTH_BLOCKED, CLEAR, LEFT_BLOCKED, RIGHT_BLOCKED

INC = math.radians(1.0)
FAR = 5.0
W = 6 * 0.2  # default turn rate, rad/s
SLOW = 0.2 / 6  # forward speed while turning, m/s


def scan(points: dict[int, float], n: int = 360, inc: float = INC, base: float = FAR) -> SimpleNamespace:
    r = np.full(n, base)
    for k, v in points.items():
        r[k] = v
    return SimpleNamespace(ranges=r, angle_increment=inc)


# ----------------------------------------------------------------------------------------------- avoid


def test_avoid_clear_drives_straight_on() -> None:
    twist, st = avoid(scan({}), None, now=3.0)
    assert twist == Twist(0.2, 0.0) and type(twist.linear_x) is float
    assert st == AvoidState(CLEAR, -math.inf, Twist(0.2, 0.0), True)


def test_avoid_left_blocked_turns_right_for_a_45_degree_turn() -> None:
    twist, st = avoid(scan({10: 0.5}), None, now=3.0)
    assert twist == Twist(SLOW, -W)
    assert st.last_act == LEFT_BLOCKED and st.published
    assert st.turn_until == 3.0 + (math.pi / 2) / W / 2  # "90 degrees" at w for half the time: 45 degrees
    assert (st.turn_until - 3.0) * W == pytest.approx(math.radians(45), abs=1e-12)


def test_avoid_right_blocked_turns_left() -> None:
    twist, st = avoid(scan({350: 0.5}), None, now=3.0)
    assert twist == Twist(SLOW, W)
    assert st.last_act == RIGHT_BLOCKED and st.turn_until == 3.0 + (math.pi / 2) / W / 2


def test_avoid_both_blocked_turns_left_for_a_90_degree_turn() -> None:
    twist, st = avoid(scan({10: 0.5, 350: 0.4}), AvoidState(last_act=RIGHT_BLOCKED), now=3.0)
    assert twist == Twist(SLOW, W)
    assert st.last_act == BOTH_BLOCKED and st.turn_until == 3.0 + math.pi / W / 2
    assert (st.turn_until - 3.0) * W == pytest.approx(math.radians(90), abs=1e-12)


@pytest.mark.parametrize(("last", "z"), [(CLEAR, -W), (LEFT_BLOCKED, -W), (RIGHT_BLOCKED, W), (BOTH_BLOCKED, W)])
def test_avoid_left_blocked_turn_direction_memory(last: int, z: float) -> None:
    twist, st = avoid(scan({10: 0.5}), AvoidState(last_act=last), now=0.0)
    assert twist == Twist(SLOW, z) and st.last_act == LEFT_BLOCKED


@pytest.mark.parametrize(("last", "z"), [(CLEAR, W), (LEFT_BLOCKED, -W), (RIGHT_BLOCKED, W), (BOTH_BLOCKED, -W)])
def test_avoid_right_blocked_turn_direction_memory(last: int, z: float) -> None:
    twist, st = avoid(scan({350: 0.5}), AvoidState(last_act=last), now=0.0)
    assert twist == Twist(SLOW, z) and st.last_act == RIGHT_BLOCKED


def test_avoid_ignores_scans_while_a_timed_turn_is_in_progress() -> None:
    _, st = avoid(scan({10: 0.5}), None, now=0.0)
    until = (math.pi / 2) / W / 2
    twist, st2 = avoid(scan({350: 0.3}), st, now=until - 1e-9)  # an obstacle on the right: ignored
    assert twist == Twist(SLOW, -W)  # still executing the turn
    assert st2 == AvoidState(LEFT_BLOCKED, until, Twist(SLOW, -W), False)
    twist, st3 = avoid(scan({}), st2, now=until)  # now >= turn_until: acts again
    assert twist == Twist(0.2, 0.0) and st3.last_act == CLEAR and st3.published


def test_avoid_threshold_is_inclusive_and_window_edges() -> None:
    assert avoid(scan({5: 0.6}), None, now=0.0)[0] == Twist(SLOW, -W)  # dl == threshold is blocked
    assert avoid(scan({5: 0.6000001}), None, now=0.0)[0] == Twist(0.2, 0.0)
    assert avoid(scan({44: 0.3}), None, now=0.0)[1].last_act == LEFT_BLOCKED  # left[44], last in window
    assert avoid(scan({45: 0.3}), None, now=0.0)[1].last_act == CLEAR  # left[45], outside
    assert avoid(scan({359 - 44: 0.3}), None, now=0.0)[1].last_act == RIGHT_BLOCKED  # right[44]
    assert avoid(scan({359 - 45: 0.3}), None, now=0.0)[1].last_act == CLEAR


def test_avoid_too_little_valid_data_keeps_the_last_command() -> None:
    r = np.full(360, np.nan)
    r[3], r[4] = 0.0, np.inf  # neither is valid
    r[5] = 0.5  # one valid value on the left is too little ("more than one" needed)
    r[350], r[351] = 2.0, 2.0
    thin = SimpleNamespace(ranges=r, angle_increment=INC)
    twist, st = avoid(thin, None, now=0.0)
    assert twist == STOP and st == AvoidState(published=False)
    _, moving = avoid(scan({}), None, now=1.0)
    twist, st = avoid(thin, moving, now=2.0)
    assert twist == Twist(0.2, 0.0) and st == AvoidState(CLEAR, -math.inf, Twist(0.2, 0.0), False)


def test_avoid_nan_zero_inf_are_not_obstacles() -> None:
    twist, st = avoid(scan({1: 0.0, 2: math.nan, 3: math.inf, 4: -math.inf, 358: 0.0}), None, now=0.0)
    assert twist == Twist(0.2, 0.0) and st.last_act == CLEAR


def test_avoid_turn_durations_scale_with_speed() -> None:
    p = Params(speed=0.5)
    twist, st = avoid(scan({10: 0.5}), None, now=1.0, params=p)
    assert twist == Twist(0.5 / 6, -3.0) and st.turn_until == 1.0 + (math.pi / 2) / 3.0 / 2


# ---------------------------------------------------------------------------------------------- follow


def test_follow_turns_toward_and_approaches_a_target_on_the_left() -> None:
    twist, st = follow(scan({20: 0.5}), None, now=2.0)
    b = -math.pi / 4 + INC * (45 + 20)  # sweep index of left[20] is a + 20
    assert b == pytest.approx(math.radians(20), abs=1e-15)
    assert twist.angular_z == pytest.approx(1.6 * b, abs=1e-15)  # first update: P only
    assert twist.linear_x == 0.2  # 1.7 * (0.5 - 0.3) = 0.34, clamped to speed
    assert st.yaw.last_time == 2.0 and st.dist.p_term == pytest.approx(0.34, abs=1e-15)
    assert st.command == twist and st.published


def test_follow_right_half_bearing_is_biased_by_one_increment() -> None:
    # The vendor driver's scan: N = 361 bins, inc = 2*pi/(N-1); bin 360 repeats bin 0, so ranges[350] is at -10 deg.
    twist, _ = follow(scan({350: 0.5}, n=361), None, now=0.0)
    # right[k] = ranges[360 - k], k = 10; sweep index a-1-k = 34; bearing -45 + 34 = -11 deg, one increment too far
    assert twist.angular_z == pytest.approx(1.6 * math.radians(-11), abs=1e-12)
    twist, _ = follow(scan({10: 0.5}, n=361), None, now=0.0)  # left half: exact
    assert twist.angular_z == pytest.approx(1.6 * math.radians(10), abs=1e-12)


def test_follow_yaw_deadband_of_5_degrees() -> None:
    twist, st = follow(scan({4: 0.5}), None, now=0.0)
    assert twist.angular_z == 0.0 and st.yaw == PIDState(last_time=0.0)  # entered at 0.0: cleared, clock kept
    twist, _ = follow(scan({6: 0.5}), None, now=0.0)
    assert twist.angular_z == pytest.approx(1.6 * math.radians(6), abs=1e-15)


def test_follow_distance_band_is_around_0_2_but_the_target_is_threshold_over_2() -> None:
    # 0.21 m is inside the 0.2 +- 0.02 band: no linear command although the PID target is 0.3 m.
    twist, st = follow(scan({0: 0.21}), None, now=0.0)
    assert twist == Twist(0.0, 0.0) and st.dist == PIDState(last_time=0.0)
    # 0.25 m is outside the band: feedback 0.3 - 0.25 = 0.05, error -0.05, x = 1.7 * -0.05 = -0.085 (backs off)
    twist, _ = follow(scan({0: 0.25}), None, now=0.0)
    assert twist.linear_x == pytest.approx(-0.085, abs=1e-15) and twist.angular_z == 0.0
    # 0.35 m: error 0.05, x = 0.085 forward
    twist, _ = follow(scan({0: 0.35}), None, now=0.0)
    assert twist.linear_x == pytest.approx(0.085, abs=1e-15)
    # at exactly threshold/2 = 0.3 the PID runs (outside the band) with output 0
    twist, st = follow(scan({0: 0.3}), None, now=0.0)
    assert twist.linear_x == 0.0 and st.dist.last_time == 0.0


def test_follow_zeroes_small_commands() -> None:
    # 0.32 m: x = 1.7 * 0.02 = 0.034 < 0.05 -> 0
    twist, st = follow(scan({0: 0.32}), None, now=0.0)
    assert twist.linear_x == 0.0 and st.dist.output == pytest.approx(0.034, abs=1e-15)
    # yaw gain 0.05 at 6 deg: z = 0.05 * 0.1047 = 0.00524 < 0.008 -> 0
    twist, st = follow(scan({6: 0.5}), None, now=0.0, params=Params(yaw_gains=Gains(0.05, 0.0, 0.0)))
    assert twist.angular_z == 0.0 and st.yaw.output == pytest.approx(0.05 * math.radians(6), abs=1e-15)
    # gain 0.08 at 6 deg: 0.00838 stays
    twist, _ = follow(scan({6: 0.5}), None, now=0.0, params=Params(yaw_gains=Gains(0.08, 0.0, 0.0)))
    assert twist.angular_z == pytest.approx(0.08 * math.radians(6), abs=1e-15)


def test_follow_clamps() -> None:
    # speed 0.1: |z| <= 0.6; target at 40 deg gives 1.6 * 0.698 = 1.117 -> 0.6
    twist, _ = follow(scan({40: 0.5}), None, now=0.0, params=Params(speed=0.1))
    assert twist == Twist(0.1, 0.6000000000000001)  # 6 * 0.1 in floating point
    # at -40 deg: sweep index 45 - 1 - 40 = 4 -> bearing -41 deg; -1.145 -> -0.6; x 1.7*0.2 = 0.34 -> 0.1
    twist, _ = follow(scan({319: 0.5}), None, now=0.0, params=Params(speed=0.1))
    assert twist == Twist(0.1, -0.6000000000000001)
    # threshold 1.5: target 0.75, dist 0.1: error -0.65, 1.7 * -0.65 = -1.105 -> -0.2 (backs off at full speed)
    twist, _ = follow(scan({0: 0.1}), None, now=0.0, params=Params(threshold=1.5))
    assert twist == Twist(-0.2, 0.0)


def test_follow_nothing_within_threshold_stops_and_clears_keeping_last_time() -> None:
    _, st = follow(scan({20: 0.5}), None, now=1.0)
    twist, st2 = follow(scan({20: 0.6}), st, now=2.0)  # dist < threshold is strict
    assert twist == Twist(0.0, 0.0) and st2.published
    assert st2.yaw == PIDState(last_time=1.0) and st2.dist == PIDState(last_time=1.0)


def test_follow_derivative_after_a_clear_spans_the_time_since_the_last_update() -> None:
    _, st = follow(scan({20: 0.5}), None, now=1.0)
    _, st = follow(scan({}), st, now=1.25)  # nothing within the threshold: cleared, last_time stays 1.0
    twist, st = follow(scan({20: 0.5}), st, now=1.5)
    b = math.radians(20)
    # error = b, last_error 0, dt = 1.5 - 1.0: z = 1.6 b + 0.16 b / 0.5 = 1.92 b
    assert twist.angular_z == pytest.approx(1.6 * b + 0.16 * b / 0.5, abs=1e-12)
    assert st.dist.d_term == pytest.approx(0.2 / 0.5, abs=1e-12)


def test_follow_derivative_on_consecutive_updates() -> None:
    _, st = follow(scan({20: 0.5}), None, now=0.0)
    twist, _ = follow(scan({10: 0.5}), st, now=0.1)
    b0, b1 = math.radians(20), math.radians(10)
    assert twist.angular_z == pytest.approx(1.6 * b1 + 0.16 * (b1 - b0) / 0.1, abs=1e-12)


def test_follow_nearest_is_the_first_index_of_the_minimum() -> None:
    twist, _ = follow(scan({20: 0.5, 30: 0.5}), None, now=0.0)
    assert twist.angular_z == pytest.approx(1.6 * math.radians(20), abs=1e-12)
    twist, _ = follow(scan({340: 0.5, 20: 0.5}), None, now=0.0)  # the right half comes first in the sweep
    # right[19] = ranges[340]: sweep index 44 - 19 = 25, bearing -45 + 25 = -20 deg
    assert twist.angular_z == pytest.approx(1.6 * math.radians(-20), abs=1e-12)


def test_follow_no_valid_data_publishes_nothing() -> None:
    empty = SimpleNamespace(ranges=np.zeros(360), angle_increment=INC)
    twist, st = follow(empty, None, now=0.0)
    assert twist == STOP and st == FollowState(PIDState(last_time=0.0), PIDState(last_time=0.0))
    _, st = follow(scan({20: 0.5}), None, now=0.0)
    twist, st2 = follow(empty, st, now=1.0)
    assert twist == st.command and not st2.published and st2.yaw == st.yaw
    # one valid value is enough for follow
    one = SimpleNamespace(ranges=np.where(np.arange(360) == 20, 0.5, np.nan), angle_increment=INC)
    assert follow(one, None, now=0.0)[1].published


# ----------------------------------------------------------------------------------------------- guard


def test_guard_faces_the_nearest_point_without_moving() -> None:
    twist, st = guard(scan({20: 0.5}), None, now=0.0)
    assert twist == Twist(0.0, 1.6 * (-math.pi / 4 + INC * 65))
    assert st.published and st.yaw.last_time == 0.0


def test_guard_deadband_and_nothing_within_threshold_stop() -> None:
    _, st = guard(scan({20: 0.5}), None, now=0.0)
    twist, st2 = guard(scan({4: 0.5}), st, now=1.0)
    assert twist == Twist(0.0, 0.0) and st2.yaw == PIDState(last_time=0.0) and st2.published
    twist, st3 = guard(scan({}), st, now=1.0)
    assert twist == Twist(0.0, 0.0) and st3.yaw == PIDState(last_time=0.0)


def test_guard_clamp_and_zeroing() -> None:
    twist, _ = guard(scan({40: 0.5}), None, now=0.0, params=Params(speed=0.1))
    assert twist == Twist(0.0, 0.6000000000000001)
    twist, _ = guard(scan({6: 0.5}), None, now=0.0, params=Params(yaw_gains=Gains(0.05, 0.0, 0.0)))
    assert twist == Twist(0.0, 0.0)


def test_guard_needs_more_than_one_valid_value() -> None:
    one = SimpleNamespace(ranges=np.where(np.arange(360) == 20, 0.5, 0.0), angle_increment=INC)
    twist, st = guard(one, None, now=0.0)
    assert twist == STOP and st == GuardState(PIDState(last_time=0.0))
    two = SimpleNamespace(ranges=np.where(np.isin(np.arange(360), (20, 21)), 0.5, 0.0), angle_increment=INC)
    twist, st = guard(two, None, now=0.0)
    assert twist.angular_z == pytest.approx(1.6 * math.radians(20), abs=1e-12) and st.published
    _, kept = guard(one, st, now=1.0)
    assert kept == GuardState(st.yaw, st.command, False)
