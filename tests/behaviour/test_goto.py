"""goto in both families on hand-made scans: the goal reached, behind, inside an obstacle, and its bad inputs."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import behaviours
from behaviours import improved

N = 360


def ring(radius: float = 5.0, **blocks: tuple[float, float, float]) -> SimpleNamespace:
    """A 360-bin LaserScan from -pi of a round room of ``radius`` m, each ``blocks`` entry ``(bearing_deg,
    half_width_deg, range_m)`` a wall segment seen at that range."""
    r = np.full(N, radius)
    deg = np.degrees(-math.pi + 2 * math.pi * np.arange(N) / N)
    for bearing, half, dist in blocks.values():
        r[np.abs((deg - bearing + 180) % 360 - 180) <= half] = dist
    return SimpleNamespace(ranges=r, angle_increment=2 * math.pi / N, angle_min=-math.pi, scan_time=0.1)


def run(fn: Any, scan: Any, goal: Any, params: Any, steps: int = 5) -> tuple[behaviours.Twist, Any]:
    twist, state = behaviours.STOP, None
    for k in range(steps):
        twist, state = fn(scan, state, now=0.1 * k, goal=goal, params=params)
    return twist, state


FAMILIES = [(behaviours.goto, behaviours.Params()), (improved.goto, improved.Params())]


@pytest.mark.parametrize(("fn", "params"), FAMILIES)
def test_within_the_tolerance_the_twist_is_zero_and_reached(fn: Any, params: Any) -> None:
    twist, state = run(fn, ring(), (0.1, -0.05), params)
    assert twist == behaviours.STOP and type(twist.linear_x) is float and state.reached
    twist, state = run(fn, ring(), (params.goal_tolerance * 1.5, 0.0), params)
    assert twist.linear_x > 0 and not state.reached


@pytest.mark.parametrize(("fn", "params"), FAMILIES)
def test_a_goal_in_the_open_ahead_is_driven_to(fn: Any, params: Any) -> None:
    twist, _ = run(fn, ring(), (3.0, 0.0), params, steps=10)
    assert twist.linear_x > 0.5 * params.speed and abs(twist.angular_z) < 0.1


@pytest.mark.parametrize(("fn", "params"), FAMILIES)
@pytest.mark.parametrize("side", [1, -1])
def test_a_goal_behind_turns_toward_it_on_the_spot(fn: Any, params: Any, side: int) -> None:
    twist, _ = run(fn, ring(), (-2.0, side * 0.3), params)
    assert twist.linear_x == 0.0 and side * twist.angular_z > 0


def test_improved_goes_round_a_wall_across_the_way() -> None:
    twist, state = run(improved.goto, ring(wall=(0.0, 30.0, 0.6)), (3.0, 0.0), improved.Params(), steps=10)
    assert abs(twist.angular_z) > 0.5 or abs(state.heading) > math.radians(25)
    assert not state.reached and not state.unreachable


def test_improved_stops_before_a_goal_inside_an_obstacle_and_says_so() -> None:
    p = improved.Params(footprint_radius=0.2, margin=0.02)
    # a box face 0.24 m ahead across 40 degrees, the goal 0.3 m behind it
    twist, state = run(improved.goto, ring(box=(0.0, 40.0, 0.24)), (0.54, 0.0), p)
    assert twist == behaviours.STOP and state.unreachable and not state.reached
    # the same goal with the face 1 m away: still driving toward it
    twist, state = run(improved.goto, ring(box=(0.0, 15.0, 1.0)), (1.3, 0.0), p)
    assert twist.linear_x > 0 and not state.unreachable


def test_a_goal_beyond_a_thin_pole_is_not_inside_it() -> None:
    p = improved.Params(footprint_radius=0.2, margin=0.02)
    _, state = run(improved.goto, ring(pole=(0.0, 2.0, 0.6)), (1.0, 0.0), p)
    assert not state.unreachable


@pytest.mark.parametrize(("fn", "params"), FAMILIES)
@pytest.mark.parametrize(
    ("goal", "error", "field"),
    [
        (None, TypeError, "goal"),
        ("1,2", TypeError, "goal"),
        ((1.0,), TypeError, "goal"),
        ((1.0, 2.0, 3.0), TypeError, "goal"),
        ((1.0, "2"), TypeError, r"goal\[1\]"),
        ((True, 1.0), TypeError, r"goal\[0\]"),
        ((math.nan, 1.0), ValueError, "goal"),
        ((1.0, math.inf), ValueError, "goal"),
    ],
)
def test_a_bad_goal_is_a_typed_error_naming_it(fn: Any, params: Any, goal: Any, error: type, field: str) -> None:
    with pytest.raises(error, match=rf"^{field} must be"):
        fn(ring(), None, now=0.0, goal=goal, params=params)


@pytest.mark.parametrize(("fn", "params"), FAMILIES)
def test_bad_clock_state_and_params_are_typed_errors(fn: Any, params: Any) -> None:
    with pytest.raises(ValueError, match=r"^now must be"):
        fn(ring(), None, now=math.nan, goal=(1.0, 0.0), params=params)
    with pytest.raises(TypeError, match=r"^state must be"):
        fn(ring(), behaviours.AvoidState(), now=0.0, goal=(1.0, 0.0), params=params)
    other = improved.Params() if isinstance(params, behaviours.Params) else behaviours.Params()
    with pytest.raises(TypeError, match=r"^params must be"):
        fn(ring(), None, now=0.0, goal=(1.0, 0.0), params=other)


def test_improved_params_none_means_the_defaults() -> None:
    scan = ring(wall=(20.0, 10.0, 1.0))
    a = improved.goto(scan, None, now=0.0, goal=(2.0, 1.0))
    b = improved.goto(scan, None, now=0.0, goal=(2.0, 1.0), params=improved.Params())
    assert a == b


def test_the_states_are_frozen() -> None:
    for fn, params in FAMILIES:
        _, state = run(fn, ring(), (2.0, 0.0), params, steps=2)
        with pytest.raises(AttributeError):
            state.reached = True
