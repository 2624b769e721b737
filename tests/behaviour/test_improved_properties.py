"""Properties of behaviours.improved over random scans and call sequences: velocity limits, no forward command into
something within the footprint plus the margin, purity, float32 and NaN-laden scans, range_min/range_max."""

from __future__ import annotations

import math
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from behaviours import Twist
from behaviours.improved import Params, avoid, follow, guard
from support.behaviour_inputs import blocked_ahead
from support.behaviour_inputs import scans as behaviour_scans

Behaviour = Callable[..., tuple[Twist, Any]]
BEHAVIOURS: list[Behaviour] = [avoid, follow, guard]

reading = st.one_of(
    st.floats(0.02, 6.0),
    st.floats(0.02, 1.0),
    st.sampled_from([0.0, -0.1, -5.0, math.nan, math.inf, -math.inf]),
)
params = st.builds(
    Params,
    footprint_radius=st.floats(0.05, 0.5),
    margin=st.floats(0.0, 0.1),
    speed=st.floats(0.05, 0.3),
    max_speed=st.floats(0.3, 0.6),
    max_turn_rate=st.floats(0.5, 3.0),
)


def scans(n: int | None = None) -> st.SearchStrategy[SimpleNamespace]:
    """A LaserScan or a point scan of ``reading``s (:func:`support.behaviour_inputs.scans`)."""
    return behaviour_scans(reading, n)


@st.composite
def runs(draw: st.DrawFn) -> tuple[list[SimpleNamespace], list[float]]:
    n = draw(st.integers(8, 120))
    k = draw(st.integers(1, 6))
    ss = [draw(scans(n)) for _ in range(k)]
    times = draw(st.lists(st.floats(-5.0, 5.0), min_size=k, max_size=k))  # not monotonic on purpose
    return ss, times


def drive(b: Behaviour, ss: list[Any], times: list[float], p: Params) -> list[tuple[Twist, Any]]:
    out, state = [], None
    for s, t in zip(ss, times, strict=True):
        twist, state = b(s, state, now=t, params=p)
        out.append((twist, state))
    return out


@pytest.mark.slow
@given(runs(), params)
def test_commands_are_finite_floats_within_the_limits(run: tuple[list[Any], list[float]], p: Params) -> None:
    for b in BEHAVIOURS:
        for twist, state in drive(b, *run, p):
            assert type(twist.linear_x) is float and type(twist.angular_z) is float
            assert abs(twist.linear_x) <= p.max_speed and abs(twist.angular_z) <= p.max_turn_rate
            if b is guard:
                assert twist.linear_x == 0.0
            if b is avoid:  # its promise: at most speed, at most max_speed while escaping
                assert 0.0 <= twist.linear_x <= (p.speed if state.escape is None else p.max_speed)


@given(runs(), params, st.floats(0.0, 1.0), st.floats(-1.0, 1.0))
def test_no_forward_command_into_something_within_the_clearance(
    run: tuple[list[Any], list[float]], p: Params, depth: float, side: float
) -> None:
    ss, times = run
    # put one return within the clearance ahead into the last scan
    last = ss[-1]
    x = p.clearance * (0.05 + 0.9 * depth)
    y = side * math.sqrt(max(p.clearance**2 - x * x, 0.0)) * 0.9
    if hasattr(last, "ranges"):
        r = np.asarray(last.ranges, dtype=float).copy()
        r[r.size // 2] = min(math.hypot(x, 0.0), p.clearance * 0.95)  # the bin straight ahead (bearing 0)
        ss[-1] = SimpleNamespace(ranges=r, angle_increment=last.angle_increment, angle_min=-math.pi, scan_time=0.1)
    else:
        ss[-1] = SimpleNamespace(
            angle=np.append(last.angle, math.atan2(y, x)), range=np.append(last.range, math.hypot(x, y))
        )
    assert blocked_ahead(ss[-1], p.clearance)
    for b in (avoid, follow):
        twist, _ = drive(b, ss, times, p)[-1]
        assert twist.linear_x <= 0.0


@pytest.mark.slow
@given(runs(), params, st.floats(-10, 10))
def test_pure_same_inputs_same_outputs_and_inputs_untouched(
    run: tuple[list[Any], list[float]], p: Params, t: float
) -> None:
    ss, times = run
    copies = [{k: np.array(v, copy=True) if isinstance(v, np.ndarray) else v for k, v in vars(s).items()} for s in ss]
    for b in BEHAVIOURS:
        for (_, state), s in zip(drive(b, ss, times, p), ss, strict=True):
            assert b(s, state, now=t, params=p) == b(s, state, now=t, params=p)
    for s, c in zip(ss, copies, strict=True):
        for k, v in c.items():
            np.testing.assert_array_equal(getattr(s, k), v)


def _with_ranges(s: Any, r: np.ndarray) -> SimpleNamespace:
    if hasattr(s, "ranges"):
        return SimpleNamespace(ranges=r, angle_increment=s.angle_increment, angle_min=s.angle_min, scan_time=0.1)
    return SimpleNamespace(angle=s.angle, range=r)


def _ranges(s: Any) -> np.ndarray:
    return np.asarray(s.ranges if hasattr(s, "ranges") else s.range)


@given(runs(), params)
def test_float32_input_gives_the_float64_result(run: tuple[list[Any], list[float]], p: Params) -> None:
    ss, times = run
    as64 = [_with_ranges(s, _ranges(s).astype(np.float32).astype(np.float64)) for s in ss]
    as32 = [_with_ranges(s, _ranges(s).astype(np.float32)) for s in ss]
    for b in BEHAVIOURS:
        assert drive(b, as64, times, p) == drive(b, as32, times, p)


@pytest.mark.slow
@given(runs(), params, st.data())
def test_invalid_readings_of_every_kind_are_the_same_no_return(
    run: tuple[list[Any], list[float]], p: Params, data: Any
) -> None:
    ss, times = run
    kinds = [math.nan, 0.0, -0.3, math.inf, -math.inf, 0.01, 50.0]  # the last two: below range_min, above range_max
    a, b_ = [], []
    for s in ss:
        r = _ranges(s).astype(float)
        bad = ~(np.isfinite(r) & (r > 0))
        r1, r2 = r.copy(), r.copy()
        r1[bad] = math.nan
        r2[bad] = [data.draw(st.sampled_from(kinds)) for _ in range(int(bad.sum()))]
        for out, rr in ((a, r1), (b_, r2)):
            ns = _with_ranges(s, rr)
            ns.range_min, ns.range_max = 0.02, 12.0
            out.append(ns)
    for b in BEHAVIOURS:
        assert drive(b, a, times, p) == drive(b, b_, times, p)
