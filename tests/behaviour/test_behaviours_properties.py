"""Property tests of avoid / follow / guard: finiteness, clamps, invalid readings, mirroring, dtypes, purity,
angle_min rotation. Each drives a short closed sequence of calls, as a simulator would."""

from __future__ import annotations

import math
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from behaviours import AvoidState, Params, Twist, avoid, follow, guard
from behaviours.avoid import BOTH_BLOCKED
from ld19.testing import laserscans

Behaviour = Callable[..., tuple[Twist, Any]]
BEHAVIOURS: list[Behaviour] = [avoid, follow, guard]

reading = st.one_of(
    st.floats(0.02, 12.0),
    st.sampled_from([0.0, math.nan, math.inf, -math.inf]),
)
sizes = st.integers(8, 200)
params = st.builds(
    Params,
    threshold=st.floats(0.3, 1.5),
    scan_angle=st.floats(0.0, math.pi / 2),
    speed=st.floats(0.01, 2.0),
)


@st.composite
def scans(draw: st.DrawFn, n: int | None = None) -> SimpleNamespace:
    n = draw(sizes) if n is None else n
    r = draw(st.lists(reading, min_size=n, max_size=n))
    full = draw(st.booleans())  # fixed bins (2*pi/N) or the vendor driver's 2*pi/(N-1)
    return SimpleNamespace(ranges=np.array(r), angle_increment=2 * math.pi / (n if full else n - 1))


@st.composite
def runs(draw: st.DrawFn) -> tuple[list[SimpleNamespace], list[float]]:
    n = draw(sizes)
    k = draw(st.integers(1, 6))
    ss = [draw(scans(n)) for _ in range(k)]
    times = draw(st.lists(st.floats(-5.0, 5.0), min_size=k, max_size=k))  # not monotonic on purpose (dt < 0)
    return ss, times


def drive(b: Behaviour, ss: list[Any], times: list[float], p: Params) -> list[tuple[Twist, Any]]:
    out = []
    state = None
    for s, t in zip(ss, times, strict=True):
        twist, state = b(s, state, now=t, params=p)
        out.append((twist, state))
    return out


@given(runs(), params)
def test_outputs_are_finite_floats_within_the_clamps(run: tuple[list[Any], list[float]], p: Params) -> None:
    for b in BEHAVIOURS:
        for twist, _ in drive(b, *run, p):
            assert type(twist.linear_x) is float and type(twist.angular_z) is float
            assert math.isfinite(twist.linear_x) and math.isfinite(twist.angular_z)
            assert abs(twist.angular_z) <= 6 * p.speed
            assert abs(twist.linear_x) <= p.speed
            if b is guard:
                assert twist.linear_x == 0.0
            if b is avoid:
                assert twist.linear_x in (0.0, p.speed, p.speed / 6)
            if b is not avoid:
                assert twist.angular_z == 0.0 or abs(twist.angular_z) >= 0.008
            if b is follow:
                assert twist.linear_x == 0.0 or abs(twist.linear_x) >= 0.05


@given(runs(), params, st.data())
def test_nan_zero_and_inf_are_never_obstacles(run: tuple[list[Any], list[float]], p: Params, data: Any) -> None:
    ss, times = run
    spoiled = []
    for s in ss:
        r = s.ranges.copy()
        far = ~(np.isfinite(r) & (r != 0))
        r[far] = 100.0  # a valid reading far beyond any threshold
        bad = data.draw(st.sampled_from([0.0, math.nan, math.inf, -math.inf]))
        spoiled.append((SimpleNamespace(ranges=r, angle_increment=s.angle_increment), bad, far))
    clean = [sp[0] for sp in spoiled]
    dirty = []
    for s, bad, far in spoiled:
        r = s.ranges.copy()
        r[far] = bad
        dirty.append(SimpleNamespace(ranges=r, angle_increment=s.angle_increment))
    # Replacing far valid readings by invalid ones changes no decision, until a call has too little valid data
    # (then the dirty run publishes nothing and the two runs' memories part).
    for b in BEHAVIOURS:
        for (tc, sc), (td, sd) in zip(drive(b, clean, times, p), drive(b, dirty, times, p), strict=True):
            if not sd.published:
                break
            assert (tc, sc) == (td, sd)


@given(scans(), params, st.floats(-100, 100))
def test_mirroring_a_scan_without_memory_mirrors_the_turn(s: SimpleNamespace, p: Params, t: float) -> None:
    mirrored = SimpleNamespace(ranges=s.ranges[::-1].copy(), angle_increment=s.angle_increment)
    t1, s1 = avoid(s, None, now=t, params=p)
    t2, s2 = avoid(mirrored, None, now=t, params=p)
    assert s1.published == s2.published and t1.linear_x == t2.linear_x
    if s1.last_act == BOTH_BLOCKED:
        assert s2.last_act == BOTH_BLOCKED and t1 == t2  # both blocked always turns left
    else:
        assert t1.angular_z == -t2.angular_z
        assert {s1.last_act, s2.last_act} in ({0}, {1, 2})
        assert s1.turn_until == s2.turn_until


@given(runs(), params)
def test_float32_input_gives_the_float64_result(run: tuple[list[Any], list[float]], p: Params) -> None:
    ss, times = run
    as64 = [
        SimpleNamespace(ranges=s.ranges.astype(np.float32).astype(np.float64), angle_increment=s.angle_increment)
        for s in ss
    ]
    as32 = [SimpleNamespace(ranges=s.ranges.astype(np.float32), angle_increment=s.angle_increment) for s in ss]
    for b in BEHAVIOURS:
        for (ta, _), (tb, _) in zip(drive(b, as64, times, p), drive(b, as32, times, p), strict=True):
            assert abs(ta.linear_x - tb.linear_x) <= 1e-5 and abs(ta.angular_z - tb.angular_z) <= 1e-5


@given(runs(), params, st.floats(-10, 10))
def test_same_state_twice_gives_the_same_answer(run: tuple[list[Any], list[float]], p: Params, t: float) -> None:
    ss, times = run
    for b in BEHAVIOURS:
        for (_, state), s in zip(drive(b, ss, times, p), ss, strict=True):
            assert b(s, state, now=t, params=p) == b(s, state, now=t, params=p)


@given(runs(), params, st.integers(-1000, 1000), st.integers(-3, 3))
def test_rotating_array_and_angle_min_together_changes_nothing(
    run: tuple[list[Any], list[float]], p: Params, m: int, j0: int
) -> None:
    ss, times = run
    base = []
    rolled = []
    for s in ss:
        inc = 2 * math.pi / s.ranges.size  # a full circle of fixed bins
        base.append(SimpleNamespace(ranges=s.ranges, angle_increment=inc, angle_min=j0 * inc))
        # new[j] = old[j + m], so new bin j lies where old bin j + m did: angle_min + m*inc
        rolled.append(SimpleNamespace(ranges=np.roll(s.ranges, -m), angle_increment=inc, angle_min=(j0 + m) * inc))
    for b in BEHAVIOURS:
        assert drive(b, base, times, p) == drive(b, rolled, times, p)


def test_fresh_state_equals_explicit_default_state() -> None:
    s = SimpleNamespace(ranges=np.full(360, 0.5), angle_increment=math.radians(1))
    assert avoid(s, None, now=0.0) == avoid(s, AvoidState(), now=0.0)


@settings(max_examples=min(settings.default.max_examples, 30))
@given(laserscans(), params, st.floats(-10, 10))
def test_realistic_laserscans_of_every_convention(ls: Any, p: Params, t: float) -> None:
    # ld19.testing's revolutions of worlds and synthetic geometry, as ld19, seed or vendor LaserScans with NaN/0/inf
    for b in BEHAVIOURS:
        twist, _ = b(ls, None, now=t, params=p)
        assert math.isfinite(twist.linear_x) and math.isfinite(twist.angular_z)
        assert abs(twist.linear_x) <= p.speed and abs(twist.angular_z) <= 6 * p.speed
