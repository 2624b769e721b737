"""Properties of goto (both families) over random scans, goals and call sequences: the twist within the limits,
no forward command into something closer than the clearance, a zero twist at the goal, typed errors for bad
goals."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

from hypothesis import given
from hypothesis import strategies as st

import behaviours
from behaviours import improved
from support.behaviour_inputs import blocked_ahead
from support.behaviour_inputs import scans as behaviour_scans

reading = st.one_of(
    st.floats(0.02, 6.0),
    st.floats(0.02, 0.6),
    st.sampled_from([0.0, -0.1, math.nan, math.inf]),
)
improved_params = st.builds(
    improved.Params,
    footprint_radius=st.floats(0.05, 0.4),
    margin=st.floats(0.0, 0.1),
    speed=st.just(0.2),
    max_speed=st.floats(0.2, 0.6),
    max_turn_rate=st.floats(0.5, 3.0),
    goal_tolerance=st.floats(0.05, 0.5),
)
seed_params = st.builds(behaviours.Params, speed=st.floats(0.05, 0.5), goal_tolerance=st.floats(0.05, 0.5))
goals = st.tuples(st.floats(-8.0, 8.0), st.floats(-8.0, 8.0))


def scans() -> st.SearchStrategy[SimpleNamespace]:
    """A LaserScan or a point scan of ``reading``s, 8 to 120 of them (:func:`support.behaviour_inputs.scans`)."""
    return behaviour_scans(reading, max_n=120)


@st.composite
def runs(draw: st.DrawFn) -> list[tuple[SimpleNamespace, float, tuple[float, float]]]:
    """A few calls: each a scan, a time (not always increasing) and a goal."""
    k = draw(st.integers(1, 6))
    return [(draw(scans()), draw(st.floats(-5.0, 5.0)), draw(goals)) for _ in range(k)]


@given(runs(), improved_params)
def test_improved_twists_are_within_the_limits_and_never_into_the_clearance(
    calls: list[tuple[Any, float, tuple[float, float]]], p: improved.Params
) -> None:
    state = None
    for scan, now, goal in calls:
        twist, state = improved.goto(scan, state, now=now, goal=goal, params=p)
        assert type(twist.linear_x) is float and type(twist.angular_z) is float
        assert 0.0 <= twist.linear_x <= p.max_speed
        assert abs(twist.angular_z) <= p.max_turn_rate
        if blocked_ahead(scan, p.clearance):
            assert twist.linear_x == 0.0


@given(runs(), seed_params)
def test_seed_twists_are_within_the_limits(calls: list[tuple[Any, float, tuple[float, float]]], p: Any) -> None:
    state = None
    for scan, now, goal in calls:
        twist, state = behaviours.goto(scan, state, now=now, goal=goal, params=p)
        assert math.isfinite(twist.linear_x) and math.isfinite(twist.angular_z)
        assert 0.0 <= twist.linear_x <= p.speed
        assert abs(twist.angular_z) <= p.turn_rate


@given(runs(), improved_params, seed_params, st.floats(0.0, 0.999), st.floats(-math.pi, math.pi))
def test_at_the_goal_the_twist_is_zero(
    calls: list[tuple[Any, float, tuple[float, float]]], p: Any, q: Any, frac: float, bearing: float
) -> None:
    for fn, params in ((improved.goto, p), (behaviours.goto, q)):
        state = None
        for scan, now, goal in calls:  # whatever came before
            _, state = fn(scan, state, now=now, goal=goal, params=params)
        at = (frac * params.goal_tolerance * math.cos(bearing), frac * params.goal_tolerance * math.sin(bearing))
        twist, state = fn(calls[-1][0], state, now=calls[-1][1] + 0.1, goal=at, params=params)
        assert twist == behaviours.STOP and state.reached


bad_goals = st.one_of(
    st.none(),
    st.text(max_size=4),
    st.lists(st.one_of(st.floats(allow_nan=True), st.text(max_size=2), st.booleans()), max_size=4),
)


@given(bad_goals, scans())
def test_a_goal_is_two_finite_numbers_or_a_typed_error(goal: Any, scan: Any) -> None:
    good = isinstance(goal, list) and len(goal) == 2 and all(isinstance(v, float) and math.isfinite(v) for v in goal)
    for fn, params in ((improved.goto, improved.Params()), (behaviours.goto, behaviours.Params())):
        try:
            fn(scan, None, now=0.0, goal=goal, params=params)
        except (TypeError, ValueError) as e:
            assert not good and str(e).startswith("goal")
        else:
            assert good
