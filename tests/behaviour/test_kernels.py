"""The compiled kernels (``behaviours._kernels``) against their numpy twins: the same bits on adversarial input
(NaN, infinities, signed zeros, duplicates, huge and tiny values, empty and one-point scans), and the choice of
twin (``LD19_PURE_PYTHON``)."""

from __future__ import annotations

import importlib
import math
import os
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from behaviours import kernels
from behaviours.improved import geometry
from behaviours.inputs import _sort_wrapped, sorted_points
from support.twins import built

NATIVE = built()
REQUIRE_C = os.environ.get("LD19_REQUIRE_C", "") not in ("", "0")

# As tests/core/test_differential.py: without the extension these are skipped, each counted (-ra); CI builds it
# (LD19_REQUIRE_C=1, the test below) and fails on any skipped test (LD19_NO_SKIPS=1).
compiled = pytest.mark.skipif(NATIVE is None, reason="behaviours._kernels is not built: kernels not compared")
# The numpy twins overflow on huge coordinates (to inf, as the kernels do, without numpy's warning).
pytestmark = pytest.mark.filterwarnings(
    "ignore:overflow encountered:RuntimeWarning", "ignore:invalid value:RuntimeWarning"
)

SPECIAL = [0.0, -0.0, math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -5e-324, 1e-300, math.pi, -math.pi]
SPECIAL += [math.nextafter(math.pi, 0.0), math.nextafter(-math.pi, 0.0), 2 * math.pi, -2 * math.pi, 1.0, 1.0]
values = st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True), st.floats(-4.0, 4.0))
angles = st.one_of(st.sampled_from(SPECIAL), st.floats(-math.pi, math.pi), st.floats(-4.0, 4.0))
ranges = st.one_of(st.sampled_from(SPECIAL), st.floats(0.0, 12.0), st.floats(1e-300, 1e-290), values)


def same(a: object, b: object) -> bool:
    """The same bits: arrays of the same dtype, shape and bytes; lists and tuples item by item; floats by bits."""
    if a is None or b is None:
        return a is b
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float):
        return np.float64(a).tobytes() == np.float64(b).tobytes()
    return type(a) is type(b) and a == b


@st.composite
def point_scans(draw: st.DrawFn) -> SimpleNamespace:
    """A point scan of 0-60 points: a rotated sweep, rising or falling (an LD19's order), or any order; adversarial
    values mixed in, some points repeated, ``range_min`` / ``range_max`` anything."""
    n = draw(st.integers(0, 60))
    if draw(st.booleans()):
        a = np.roll(
            np.linspace(-math.pi, math.pi, n, endpoint=False) + draw(st.floats(0.0, 0.1)), draw(st.integers(0, 59))
        )
    else:
        a = np.array(draw(st.lists(angles, min_size=n, max_size=n)), dtype=np.float64)
    if draw(st.booleans()):  # clockwise, as an LD19 turns: falling bearings
        a = a[::-1].copy()
    r = np.array(draw(st.lists(ranges, min_size=n, max_size=n)), dtype=np.float64)
    for _ in range(draw(st.integers(0, 3)) if n > 1 else 0):  # duplicated points
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        a[i], r[i] = a[j], r[j]
    lo = draw(st.sampled_from([0.0, -1.0, 0.02, 1e-300, math.nan, math.inf]))
    hi = draw(st.sampled_from([math.inf, 12.0, 0.5, 0.0, math.nan, 1e308]))
    return SimpleNamespace(angle=a, range=r, range_min=lo, range_max=hi)


@compiled
@given(st.lists(angles, min_size=1, max_size=80))
def test_the_sort_is_numpys_stable_sort(values: list[float]) -> None:
    """The wrapped angles, their stable order (ties in the scan's order, NaN last) and the ends' verdict."""
    a = np.array(values, dtype=np.float64)
    assert NATIVE is not None
    assert same(NATIVE.sort_wrapped(a), _sort_wrapped(a))


@compiled
@given(point_scans())
def test_the_returns_are_the_masked_selection(scan: SimpleNamespace) -> None:
    """The cloud's returns from the same sorted points (either sort): the same angles and ranges."""
    assert NATIVE is not None
    try:
        p = sorted_points(scan)
    except ValueError:  # angles not finite: refused before any kernel
        return
    want = geometry._returns(p)
    got = NATIVE.returns(p.angle, p.order, p.range, p.range_min, p.range_max)
    assert same(got[0], want[0])
    assert same(got[1][0], want[1][0])
    assert got[1].shape == want[1].shape
    tables = np.cos(p.angle), np.sin(p.angle)  # given them (a LaserScan's Bearings): x and y too
    want = geometry._returns(p, geometry.Bearings((0.0, 1.0, p.angle.size), *tables))
    assert same(NATIVE.returns(p.angle, p.order, p.range, p.range_min, p.range_max, *tables), want)


@compiled
def test_the_returns_refuse_tables_not_one_per_angle() -> None:
    """cos and sin go together, one value per angle: else a ValueError or TypeError, not a read past the end."""
    assert NATIVE is not None
    a, r = np.zeros(3), np.ones(3)
    with pytest.raises(ValueError, match="one value per angle"):
        NATIVE.returns(a, None, r, 0.0, math.inf, np.zeros(2), np.zeros(3))
    with pytest.raises(TypeError, match="go together"):
        NATIVE.returns(a, None, r, 0.0, math.inf, np.zeros(3))


def rows_of(r: list[float], x: list[float], y: list[float]) -> np.ndarray:
    n = min(len(r), len(x), len(y))
    return np.array([r[:n], x[:n], y[:n]], dtype=np.float64)


gaps = st.one_of(st.sampled_from([0.05, 0.0, -0.1, math.nan, math.inf, 1e-300, 1e300]), st.floats(0.001, 3.0))


@compiled
@given(st.lists(values, min_size=1, max_size=40), st.lists(values, min_size=1), st.lists(values, min_size=1), gaps)
def test_the_runs_are_the_twins_or_left_to_it(r: list[float], x: list[float], y: list[float], gap: float) -> None:
    """On any rows: the kernel's figures are the twin's, or it declines (None) where the twin must decide."""
    assert NATIVE is not None
    rows = rows_of(r, x, y)
    got = NATIVE.runs(rows, gap)
    if got is None:
        return
    want = geometry._runs(rows, gap)
    assert same(list(got), [want.first, want.size, want.nearest, want.x0, want.x1, want.y0, want.y1])


@compiled
@given(point_scans(), gaps)
def test_the_cloud_and_runs_are_the_same_bits_either_way(scan: SimpleNamespace, gap: float) -> None:
    """The cloud and its runs of a scan, with the kernels and with the twins: the same bits (the runs declined
    only where a value is not finite or a distance at the gap's edge)."""
    assert NATIVE is not None
    with pytest.MonkeyPatch.context() as m:
        try:
            m.setattr(kernels, "KERNELS", None)
            want_c = geometry.cloud(scan)
            want = geometry.runs(want_c, gap)
        except ValueError:
            return
        m.setattr(kernels, "KERNELS", NATIVE)
        got_c = geometry.cloud(scan)
        got = geometry.runs(got_c, gap)
    assert same(list(got_c), list(want_c))
    assert same(list(got), list(want))


@compiled
@pytest.mark.parametrize("step", [1, -1])
def test_a_revolution_is_sorted_by_the_kernel(step: int) -> None:
    """A 450-point revolution that starts anywhere, either sense of rotation, with runs of equal bearings and a
    falling stretch that ends in a tie: the kernel's sort applies and is numpy's."""
    a = np.roll(np.linspace(-math.pi, math.pi, 450, endpoint=False) + 0.003, 123)[::step].copy()
    a[10:14] = a[10]
    a[200:203] = [0.5, 0.4, 0.4]
    assert NATIVE is not None
    got = NATIVE.sort_wrapped(a)
    assert got is not None
    assert same(got, _sort_wrapped(a))


@compiled
def test_the_runs_decline_at_the_gaps_edge_and_give_a_zero_as_plus_zero() -> None:
    """A step whose squared length is the gap's to within 1e-12: None (the twin decides). A coordinate of zero, of
    either sign, is taken (a LaserScan's bin straight ahead has y == 0): every zero figure is +0.0, as the twin's."""
    assert NATIVE is not None
    rows = np.array([[1.0, 1.0, 1.0], [1.0, 1.05, 2.0], [0.5, 0.5, 0.5]])
    gap = math.hypot(0.05000000000000004, 0.0)
    assert NATIVE.runs(rows, gap) is None
    assert NATIVE.runs(rows, 0.2) is not None
    rows[2] = [-0.0, 0.0, -0.0]
    for gap in (0.2, 0.06):  # one run of three, then runs of two and one
        got = NATIVE.runs(rows, gap)
        assert got is not None
        twin = geometry._runs(rows, gap)
        assert same(list(got), [twin.first, twin.size, twin.nearest, twin.x0, twin.x1, twin.y0, twin.y1])
        assert [math.copysign(1.0, v) for v in got[5] + got[6]] == [1.0] * (2 * len(got[0]))


@compiled
@given(
    st.lists(angles.filter(math.isfinite), min_size=0, max_size=80),
    st.lists(ranges.filter(math.isfinite), min_size=80, max_size=80),
)
def test_polar_is_numpys_trig_where_it_is_taken(a: list[float], r: list[float]) -> None:
    """Where the cloud takes the kernel's x and y (``POLAR``: libm's cos and sin agree with numpy's on the probe,
    as on this machine), they are numpy's ``range * cos``, ``range * sin``, to the bit, on any finite angle and
    range (the cloud's: a scan's angles are refused unless finite, its returns are finite)."""
    assert NATIVE is not None
    angle = np.array(a, dtype=np.float64)
    rows = np.empty((3, angle.size))
    rows[0] = r[: angle.size]
    NATIVE.polar(angle, rows)
    with np.errstate(invalid="ignore"):
        want = np.stack((rows[0] * np.cos(angle), rows[0] * np.sin(angle)))
    assert same(rows[1:].copy(), want) or not kernels.POLAR


def test_the_probe_refuses_trig_that_is_not_numpys() -> None:
    """``polar_agrees``: False without kernels, and for a polar one bit off numpy's on a single probe angle."""

    def numpys(angle: np.ndarray, rows: np.ndarray) -> None:
        rows[1], rows[2] = rows[0] * np.cos(angle), rows[0] * np.sin(angle)

    def off(angle: np.ndarray, rows: np.ndarray) -> None:
        numpys(angle, rows)
        rows[1, 7] = np.nextafter(rows[1, 7], math.inf)

    assert not kernels.polar_agrees(None)
    assert kernels.polar_agrees(SimpleNamespace(polar=numpys))  # type: ignore[arg-type]
    assert not kernels.polar_agrees(SimpleNamespace(polar=off))  # type: ignore[arg-type]


@compiled
def test_polar_refuses_rows_it_cannot_fill() -> None:
    """rows a writable C-contiguous (3, n) float64 array and one angle per column: else a ValueError."""
    assert NATIVE is not None
    for rows, a in (
        (np.empty((2, 3)), np.zeros(3)),
        (np.empty((3, 3)).T, np.zeros(3)),
        (np.empty((3, 3)), np.zeros(2)),
    ):
        with pytest.raises(ValueError):
            NATIVE.polar(a, rows)
    frozen = np.empty((3, 3))
    frozen.flags.writeable = False
    with pytest.raises(ValueError):
        NATIVE.polar(np.zeros(3), frozen)


@compiled
@given(st.one_of(values, st.floats(-20.0, 20.0)), st.integers(1, 400))
def test_the_offsets_are_the_twins(heading: float, m: int) -> None:
    """avoid's offsets of ``m`` headings round the circle from a heading (rad; any, NaN and infinities too):
    the same bits with the kernel and with the twin (numpy's remainder)."""
    assert NATIVE is not None
    avoid = importlib.import_module("behaviours.improved.avoid")
    headings = -math.pi + np.arange(m) * (2.0 * math.pi / m)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(avoid, "HEADINGS", headings)
        patch.setattr(kernels, "KERNELS", None)
        with np.errstate(invalid="ignore"):
            want = avoid._off(heading)
        patch.setattr(kernels, "KERNELS", NATIVE)
        got = avoid._off(heading)
    assert same(got, want)


def test_the_kernels_are_built_where_c_is_required() -> None:
    """CI sets LD19_REQUIRE_C=1: then the kernels must have compiled (and be used unless LD19_PURE_PYTHON=1)."""
    if REQUIRE_C:
        assert NATIVE is not None, "LD19_REQUIRE_C=1 but behaviours._kernels did not import: it is not built"
    assert kernels.load({"LD19_PURE_PYTHON": "1"}) is None
    assert kernels.load({"LD19_PURE_PYTHON": "0"}) is NATIVE
    assert kernels.load({}) is NATIVE


@compiled
@given(point_scans(), st.sampled_from([0.0, 1e-9, 0.05, 0.3, 2.0, 1e200]), st.sampled_from([1, 7, 120, 360]))
def test_free_travel_around_is_the_same_bits_either_way(scan: SimpleNamespace, width: float, m: int) -> None:
    """The free travel around of two disc widths over ``m`` headings, with the kernel and with the twin."""
    assert NATIVE is not None
    headings = -math.pi + np.arange(m) * (2.0 * math.pi / m)
    try:
        c = geometry.cloud(scan)
    except ValueError:
        return
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(kernels, "KERNELS", None)
        want = geometry.free_travel_around(c, headings, width + 0.01, width)
        patch.setattr(kernels, "KERNELS", NATIVE)
        got = geometry.free_travel_around(c, headings, width + 0.01, width)
    assert same(got, want)


@compiled
def test_around_declines_beyond_its_bound_and_takes_a_point_where_the_twin_does() -> None:
    """A coordinate or a width not finite or beyond 1e150 m, or more than 8 widths: None (the twin's). Else one
    point 1 m ahead stops a disc of 0.1 m at 1 - sqrt(0.01) m on the heading straight ahead, as the twin has it."""
    assert NATIVE is not None
    m = 6
    h = -math.pi + np.arange(m) * (2.0 * math.pi / m)
    cs, sn = np.cos(h), np.sin(h)
    one = np.ones(1)
    for x in (1e151, math.nan, -math.inf):
        assert NATIVE.around(np.array([x]), np.zeros(1), np.zeros(1), one, cs, sn, (0.1,), 1e-3) is None
    for w in (1e151, math.nan, math.inf):
        assert NATIVE.around(one, np.zeros(1), np.zeros(1), one, cs, sn, (0.1, w), 1e-3) is None
    assert NATIVE.around(one, np.zeros(1), np.zeros(1), one, cs, sn, (0.1,) * 9, 1e-3) is None
    got = NATIVE.around(one, np.zeros(1), np.zeros(1), one, cs, sn, (0.1,), 1e-3)
    assert got is not None and got.shape == (1, m)
    assert got[0, 3] == 1.0 - math.sqrt(0.1 * 0.1) and np.all(np.delete(got[0], 3) == math.inf)
    c = geometry.Cloud(np.zeros(1), one, one, np.zeros(1), 0.0)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(kernels, "KERNELS", None)
        assert same(list(got), geometry.free_travel_around(c, h, 0.1))
    with pytest.raises(ValueError, match="no width"):
        NATIVE.around(one, np.zeros(1), np.zeros(1), one, cs, sn, (), 1e-3)


@compiled
@given(
    st.lists(st.tuples(values, values), max_size=40),
    st.one_of(st.sampled_from([0.0, -0.3, math.nan, math.inf, 1e200]), st.floats(0.01, 2.0)),
    st.lists(st.integers(-40, 39), max_size=6),
)
def test_the_travels_ahead_are_the_same_bits_either_way(
    xy: list[tuple[float, float]], w: float, out: list[int]
) -> None:
    """Both free travels ahead (among all, among all but some positions, a negative one from the end) of any
    points: the same bits with the kernel and with the twin, and the same IndexError for a position outside."""
    assert NATIVE is not None
    x = np.array([p[0] for p in xy], dtype=np.float64)
    y = np.array([p[1] for p in xy], dtype=np.float64)
    c = geometry.Cloud(np.zeros(x.size), np.ones(x.size), x, y, 0.0)
    without = np.array(out, dtype=np.intp)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(kernels, "KERNELS", None)
        try:
            want: object = geometry.free_travel_ahead_of(c, w, without)
        except IndexError:
            want = IndexError
        patch.setattr(kernels, "KERNELS", NATIVE)
        try:
            got: object = geometry.free_travel_ahead_of(c, w, without)
        except IndexError:
            got = IndexError
    assert got is want if want is IndexError else same(got, want)


@compiled
@given(
    st.integers(0, 400),
    st.floats(-math.pi, -3.0),
    st.lists(st.integers(0, 399), max_size=30),
    st.lists(st.integers(0, 399), max_size=5),
    st.lists(angles, max_size=4),
)
def test_the_bin_width_is_the_same_bits_either_way(
    n: int, start: float, repeat: list[int], holes: list[int], extra: list[float]
) -> None:
    """The seed's bin width of sorted angles (rad): even spacing, repeated angles, holes, stray values (a NaN or an
    infinity too, not a scan's: then the twin's error): the same bits with the kernel and with the twin."""
    assert NATIVE is not None
    from behaviours.window import nominal_increment

    a = start + np.arange(n) * (2.0 * math.pi / max(n, 1))
    a = np.delete(a, [h for h in holes if h < n])
    a = np.sort(np.concatenate((a, a[[r for r in repeat if r < a.size]], extra)))
    outcomes: list[object] = []
    with pytest.MonkeyPatch.context() as patch:
        for native in (None, NATIVE):
            patch.setattr(kernels, "KERNELS", native)
            try:
                outcomes.append(nominal_increment(a))
            except (ValueError, ArithmeticError) as exc:  # the twin's, on a NaN, an infinity or angles 2 pi apart
                outcomes.append(type(exc))
    assert same(outcomes[1], outcomes[0])


@compiled
@given(
    st.lists(st.one_of(values, st.floats(0.0, 6.0)), min_size=120, max_size=120),
    st.lists(st.one_of(values, st.floats(-6.0, 6.0)), min_size=120, max_size=120),
    st.sampled_from([4.0, 0.5, math.inf]),
)
def test_the_detours_are_the_twins(free: list[float], along: list[float], horizon: float) -> None:
    """goto's detours over its 120 headings (free travels and the goal's distances along them, m; any, NaN and
    infinities too): the same bits with the kernel and with the twin."""
    assert NATIVE is not None
    gaps = importlib.import_module("behaviours.improved.goto_gaps")
    f, a = np.array(free), np.array(along)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(kernels, "KERNELS", None)
        with np.errstate(invalid="ignore"):
            want = gaps.detours(f, a, horizon)
        patch.setattr(kernels, "KERNELS", NATIVE)
        got = gaps.detours(f, a, horizon)
    assert same(got, want)


@compiled
def test_the_detours_kernel_refuses_mismatched_arrays() -> None:
    assert NATIVE is not None
    for free, along, sideways in ((np.zeros(4), np.zeros(3), np.zeros(2)), (np.zeros(4), np.zeros(4), np.zeros(3))):
        with pytest.raises(ValueError):
            NATIVE.detours(free, along, 4.0, 0.5, sideways)
