"""Issue 12's three exactness defects: the PID clock at entry, a non-finite clock, negative ranges.

Scans: N = 360 one-degree bins (index k at +k deg); the window is left = ranges[0:45], right[k] = ranges[359-k],
and right[k] sits at sweep index 44 - k, i.e. seed bearing -(k+1) deg.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from behaviours import STOP, AvoidState, FollowState, GuardState, PIDState, Twist, avoid, follow, guard, pid
from behaviours.avoid import CLEAR, LEFT_BLOCKED

pytestmark = pytest.mark.usefixtures("twin")  # each test with the compiled kernels and with their numpy twins

INC = math.radians(1.0)


def scan(points: dict[int, float], base: float = 5.0) -> SimpleNamespace:
    r = np.full(360, base)
    for k, v in points.items():
        r[k] = v
    return SimpleNamespace(ranges=r, angle_increment=INC)


def test_pid_start_is_a_cleared_controller_with_its_clock_running() -> None:
    s = pid.start(2.0)
    assert s == PIDState(last_time=2.0)
    s = pid.update(s, 0.1, now=2.5, gains=pid.Gains(1.6, 0.0, 0.16))
    # error -0.1, dt 0.5: D = -0.1 / 0.5 = -0.2; output = -0.16 - 0.032 = -0.192
    assert s.d_term == pytest.approx(-0.2, abs=1e-15) and s.output == pytest.approx(-0.192, abs=1e-15)


def test_guard_first_update_after_entry_has_the_derivative_of_the_entry_clock() -> None:
    _, st = guard(scan({}), None, now=0.0)  # entered at 0: nothing within 0.6 m, the yaw PID is cleared
    assert st.yaw == PIDState(last_time=0.0)
    twist, st = guard(scan({348: 0.5}), st, now=1.2)  # right[11]: bearing -12 deg, first real update
    b = -math.pi / 15  # -12 deg = -0.20944 rad; error = b (feedback -b), last_error 0, dt = 1.2 - 0
    # z = 1.6 b + 0.16 b / 1.2 = 1.7333 b = -0.363028 rad/s; without the entry clock it was 1.6 b = -0.335103
    assert twist.angular_z == pytest.approx(-0.363028, abs=1e-6)
    assert twist.angular_z / (1.6 * b) == pytest.approx((1.6 + 0.16 / 1.2) / 1.6, abs=1e-12)
    assert st.yaw.last_time == 1.2


def test_follow_first_update_after_entry_has_the_derivative_of_the_entry_clock() -> None:
    _, st = follow(scan({}), None, now=10.0)
    assert st == FollowState(PIDState(last_time=10.0), PIDState(last_time=10.0), Twist(0.0, 0.0), True)
    twist, st = follow(scan({20: 0.5}), st, now=10.5)
    b = math.radians(20)  # sweep index 45 + 20 = 65: bearing -45 + 65 = 20 deg
    # yaw: 1.6 b + 0.16 b / 0.5 = 1.92 b = 0.670206 rad/s; distance: error 0.5 - 0.3 = 0.2,
    # 1.7 * 0.2 + 0.16 * 0.2 / 0.5 = 0.404, clamped to 0.2 m/s
    assert twist.angular_z == pytest.approx(1.92 * b, abs=1e-12) and twist.angular_z == pytest.approx(0.670206, 1e-6)
    assert twist.linear_x == 0.2 and st.dist.output == pytest.approx(0.404, abs=1e-12)


def test_entry_and_first_update_at_the_same_time_have_no_derivative() -> None:
    twist, _ = guard(scan({20: 0.5}), None, now=7.0)
    assert twist.angular_z == pytest.approx(1.6 * math.radians(20), abs=1e-12)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_clock_is_refused_by_all_three(bad: float) -> None:
    _, a = avoid(scan({10: 0.5}), None, now=0.0)
    _, f = follow(scan({20: 0.5}), None, now=0.0)
    _, g = guard(scan({20: 0.5}), None, now=0.0)
    for behaviour, state in ((avoid, a), (follow, f), (guard, g)):
        for s in (None, state):
            with pytest.raises(ValueError, match=r"^now must be a finite number of seconds, got (nan|inf|-inf)$"):
                behaviour(scan({20: 0.5}), s, now=bad)  # type: ignore[operator]
    # the states are untouched and still work: guard keeps turning toward the target, then stops once it is gone
    assert guard(scan({}), g, now=1.0)[0] == Twist(0.0, 0.0)
    assert avoid(scan({}), a, now=10.0)[0] == Twist(0.2, 0.0)


def test_negative_ranges_are_no_return_in_all_three() -> None:
    minus = SimpleNamespace(ranges=np.full(360, -0.1), angle_increment=INC)
    # follow used to back off at -0.2 m/s here; now there is no valid reading: nothing is published
    twist, st = follow(minus, None, now=0.0)
    assert twist == STOP and not st.published
    twist, st = guard(minus, None, now=0.0)
    assert twist == STOP and st == GuardState(PIDState(last_time=0.0))
    twist, st = avoid(scan({3: -0.1, 4: -0.5, 350: -0.2}), None, now=0.0)
    assert twist == Twist(0.2, 0.0) and st.last_act == CLEAR
    # a real obstacle among negative readings still counts
    assert avoid(scan({3: -0.1, 10: 0.5}), None, now=0.0)[1].last_act == LEFT_BLOCKED
    # guard faces the real target at 20 deg, not the "nearer" negative reading at -10 deg
    twist, _ = guard(scan({349: -0.3, 20: 0.5}), None, now=0.0)
    assert twist.angular_z == pytest.approx(1.6 * math.radians(20), abs=1e-12)
    assert avoid(scan({}), AvoidState(), now=0.0)[0] == Twist(0.2, 0.0)
