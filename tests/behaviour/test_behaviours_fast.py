"""The fast behaviour code against the slow references it replaced (``tests/support/behaviour_oracle.py``): the same
values to the bit, on random clouds and scans, and a cost linear in the number of ranges (counted, not timed)."""

from __future__ import annotations

import importlib
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from behaviours import Params, Twist, kernels, seed_view
from behaviours.improved import Params as ImprovedParams
from behaviours.inputs import points, wrap
from behaviours.window import halves, nearest, nearest_of, nominal_increment, sweep, window
from support import behaviour_oracle as oracle

pytestmark = pytest.mark.usefixtures("twin")  # each test with the compiled kernels and with their numpy twins

geometry = importlib.import_module("behaviours.improved.geometry")
avoid_module = importlib.import_module("behaviours.improved.avoid")
track_module = importlib.import_module("behaviours.improved.track")
HEADINGS = avoid_module.HEADINGS


@st.composite
def clouds(draw: st.DrawFn) -> object:
    """A cloud of 0-300 returns at any bearing, from 1 mm to 12 m, some in tight groups, some repeated."""
    n = draw(st.integers(0, 300))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-math.pi, math.pi, n)
    scale = draw(st.sampled_from([0.05, 0.3, 1.0, 12.0]))
    r = rng.uniform(0.001, scale, n)
    if n and draw(st.booleans()):
        r[: n // 3] = draw(st.floats(0.001, 0.6))  # a ring of equal ranges, some inside any disc
    scan = SimpleNamespace(angle=angle, range=r)
    return geometry.cloud(scan)


widths = st.floats(0.01, 1.5)


@given(clouds(), widths, widths)
def test_free_travel_around_is_the_dense_computation(c: object, w1: float, w2: float) -> None:
    wide, tight = geometry.free_travel_around(c, HEADINGS, w1, w2)
    assert np.array_equal(wide, oracle.free_travel(c.x, c.y, HEADINGS, w1))
    assert np.array_equal(tight, oracle.free_travel(c.x, c.y, HEADINGS, w2))


def test_free_travel_around_in_chunks_is_the_dense_computation() -> None:
    """A cloud of several chunks of points (their pairs computed a chunk at a time): the same values."""
    rng = np.random.default_rng(7)
    n = 2 * geometry._CHUNK + 123
    angle = rng.uniform(-math.pi, math.pi, n)
    r = rng.uniform(0.05, 4.0, n)
    c = geometry.cloud(SimpleNamespace(angle=angle, range=r))
    wide, tight = geometry.free_travel_around(c, HEADINGS, 0.21, 0.15)
    assert np.array_equal(wide, oracle.free_travel(c.x, c.y, HEADINGS, 0.21))
    assert np.array_equal(tight, oracle.free_travel(c.x, c.y, HEADINGS, 0.15))


@given(clouds(), widths, st.integers(0, 2**32 - 1))
def test_free_travel_along_one_heading_is_the_dense_computation(c: object, w: float, seed: int) -> None:
    assert geometry.free_travel_ahead(c, w) == oracle.free_travel(c.x, c.y, np.zeros(1), w)[0]
    rng = np.random.default_rng(seed)
    grown = w * rng.uniform(0.5, 2.0, c.x.size)
    assert geometry.free_travel_ahead(c, grown) == oracle.free_travel(c.x, c.y, np.zeros(1), grown)[0]
    keep = rng.random(c.x.size) < 0.7
    want = oracle.free_travel(c.x[keep], c.y[keep], np.zeros(1), w)[0]
    assert geometry.free_travel_ahead(c, w, keep) == want
    every = oracle.free_travel(c.x, c.y, np.zeros(1), w)[0]
    assert geometry.free_travel_ahead_of(c, w, np.flatnonzero(~keep)) == (every, want)
    ahead_behind = np.array([0.0, math.pi])
    cs, sn = np.cos(ahead_behind)[1], np.sin(ahead_behind)[1]
    behind = geometry.free_travel_along(c, float(cs), float(sn), w)
    assert behind == oracle.free_travel(c.x, c.y, ahead_behind, w)[1]


@given(clouds(), st.sampled_from([0.001, 0.01, 0.05, 0.1, 0.5, 20.0]))
def test_clusters_are_the_run_by_run_computation(c: object, gap: float) -> None:
    got = [(k.x, k.y, k.nearest, k.width, k.members.tolist()) for k in geometry.clusters(c, gap)]
    assert got == oracle.clusters(c.x, c.y, c.range, gap)


@st.composite
def point_scans(draw: st.DrawFn) -> SimpleNamespace:
    """Points on the bins of a turn of 90-2000 bins, jittered, some bins missing (holes), some repeated."""
    m = draw(st.integers(90, 2000))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    keep = rng.random(m) >= draw(st.sampled_from([0.0, 0.05, 0.5]))
    angle = (np.arange(m)[keep] + rng.normal(0.0, draw(st.sampled_from([0.0, 0.01, 0.2])), keep.sum())) * 2 * math.pi
    angle = angle / m + draw(st.floats(-math.pi, math.pi))
    if draw(st.booleans()):
        angle = np.concatenate([angle, angle[: angle.size // 4]])  # repeated angles
    if draw(st.booleans()):
        angle = angle[::-1]  # a clockwise turn, as an LD19 gives it
    r = rng.uniform(0.05, 3.0, angle.size)
    r[rng.random(angle.size) < 0.1] = np.nan
    return SimpleNamespace(angle=angle, range=r)


@given(point_scans(), st.floats(0.0, math.pi / 2), st.floats(0.1, math.pi))
def test_the_point_window_is_the_masked_computation(scan: SimpleNamespace, scan_angle: float, half: float) -> None:
    p = Params(scan_angle=scan_angle, half_angle=half)
    got = window(scan, p)
    want = oracle.point_window(wrap(np.asarray(scan.angle, dtype=float)), scan.range, half, scan_angle)
    for a, b in zip(got[:4], want[:4], strict=True):
        assert np.array_equal(a, b, equal_nan=True)
    assert got.angle_increment == want[4]
    angle = np.sort(points(scan).angle)
    assert nominal_increment(angle) == oracle.nominal_increment(angle)


def test_wrap_is_the_modulo_whatever_the_angles() -> None:
    rng = np.random.default_rng(1)
    for a in (rng.uniform(-math.pi, math.pi, 500), rng.uniform(-20, 20, 500), np.array([-math.pi, math.pi, 0.0])):
        assert np.array_equal(wrap(a), (a + math.pi) % (2.0 * math.pi) - math.pi)


def test_free_travel_pairs_grow_linearly_with_the_points(monkeypatch: pytest.MonkeyPatch) -> None:
    """The pairs computed per point are bounded by the headings a disc can reach, not by the whole circle: ten
    times the points in the same room costs ten times the pairs (the values whose square roots are taken), and
    far fewer than points x headings; a room with returns near the origin too (paired with many headings)."""
    sizes: list[int] = []
    sqrt = np.sqrt

    def counting_sqrt(a: object, *args: object, **kwargs: object) -> object:
        out = sqrt(a, *args, **kwargs)
        sizes.append(out.size)
        return out

    monkeypatch.setattr(geometry.np, "sqrt", counting_sqrt)
    monkeypatch.setattr(kernels, "KERNELS", None)  # the twin's square roots (the kernel takes the same pairs)
    for near in (False, True):
        pairs = []
        for n in (1_000, 10_000):
            angle = np.linspace(-math.pi, math.pi, n, endpoint=False)
            r = 1.5 + 0.3 * np.sin(5 * angle)
            if near:
                r[: n // 10] = 0.2  # a tenth of the points within a few widths of the origin
            c = geometry.cloud(SimpleNamespace(angle=angle, range=r))
            sizes.clear()
            geometry.free_travel_around(c, HEADINGS, 0.18)
            pairs.append(sum(sizes))
        assert pairs[1] <= 10.5 * pairs[0]
        assert pairs[1] < 0.15 * 10_000 * HEADINGS.size


@st.composite
def laser_scans(draw: st.DrawFn) -> SimpleNamespace:
    """LaserScans of 1-800 bins of any width (a full circle or less or more), either direction, any angle_min,
    float32 or float64, with invalid readings of every kind (NaN, 0, negative, inf)."""
    n = draw(st.integers(1, 800))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    bins = draw(st.sampled_from([n, n, n + 1, max(1, n - 3), 2 * n, 90]))
    inc = 2 * math.pi / bins * draw(st.sampled_from([1.0, -1.0]))
    r = rng.uniform(0.05, 3.0, n)
    bad = rng.random(n) < draw(st.sampled_from([0.0, 0.1, 0.9]))
    r[bad] = rng.choice([np.nan, 0.0, -0.4, np.inf, -np.inf], int(bad.sum()))
    dtype = draw(st.sampled_from([np.float32, np.float64]))
    return SimpleNamespace(ranges=r.astype(dtype), angle_increment=inc, angle_min=draw(st.floats(-7.0, 7.0)))


@given(laser_scans(), st.floats(0.0, math.pi / 2), st.floats(0.1, math.pi))
def test_the_laser_window_is_the_seed_views_slices(scan: SimpleNamespace, scan_angle: float, half: float) -> None:
    p = Params(scan_angle=scan_angle, half_angle=half)
    view = seed_view(scan)
    got = window(scan, p)
    want = oracle.laser_window(view.ranges, view.angle_increment, half, scan_angle)
    for a, b in zip(got[:4], want, strict=True):
        assert a.dtype == np.float64 and np.array_equal(a, b, equal_nan=True)
    assert got.angle_increment == view.angle_increment


@given(st.one_of(laser_scans(), point_scans()), st.floats(0.0, math.pi / 2), st.floats(0.1, math.pi))
def test_the_sweeps_figures_are_the_windows(scan: SimpleNamespace, scan_angle: float, half: float) -> None:
    """What avoid reads of a window (each half's valid count and least reading) and what follow and guard read
    (the nearest valid reading, with one or at least two) are those of :func:`window` by its plain definition."""
    p = Params(scan_angle=scan_angle, half_angle=half)
    win, sw = window(scan, p), sweep(scan, p)
    assert halves(sw) == (*oracle.valid_figures(win.left), *oracle.valid_figures(win.right))
    near = nearest(win, p)
    for least in (1, 2):
        want = None if near is None or near.valid_count < least else (near.dist, near.bearing)
        assert nearest_of(sw, least) == want


@given(
    st.one_of(laser_scans(), point_scans()),
    st.sampled_from([-1.0, 0.0, 0.2, math.nan]),
    st.sampled_from([2.5, 0.1, -1.0, math.inf, math.nan]),
)
def test_the_cloud_is_the_returns_sorted(scan: SimpleNamespace, range_min: float, range_max: float) -> None:
    """The improved family's cloud: the usable returns of either shape, sorted by angle, with their x and y."""
    scan.range_min, scan.range_max = range_min, range_max
    p = points(scan)
    got = geometry.cloud(scan)
    want = oracle.cloud(p.angle, p.range, p.range_min, p.range_max)
    for a, b in zip(got[:4], want, strict=True):
        assert np.array_equal(a, b)


@given(laser_scans(), laser_scans(), st.integers(0, 2**32 - 1))
def test_a_laserscans_bearings_are_taken_for_its_geometry_alone(
    scan: SimpleNamespace, other: SimpleNamespace, seed: int
) -> None:
    """The cloud of a LaserScan given the last one's :class:`Bearings` is the returns sorted, the same bits,
    whether the last was of the same geometry (its cosines and sines taken) or of another (computed again)."""
    again = SimpleNamespace(
        ranges=np.random.default_rng(seed).permutation(scan.ranges),
        angle_increment=scan.angle_increment,
        angle_min=scan.angle_min,
    )
    first = geometry.cloud(scan)
    assert first.bearings is not None
    p = points(again)
    want = oracle.cloud(p.angle, p.range, p.range_min, p.range_max)
    for last in (first.bearings, geometry.cloud(other).bearings, None):
        got = geometry.cloud(again, last)
        for a, b in zip(got[:4], want, strict=True):
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes()
    assert geometry.cloud(again, first.bearings).bearings is first.bearings
    assert geometry.cloud(SimpleNamespace(angle=p.angle, range=p.range), first.bearings).bearings is None


@given(clouds(), st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.floats(-0.35, 0.35), st.floats(-2.0, 2.0))
def test_the_gate_skips_only_runs_beyond_it(c: object, tx: float, ty: float, vx: float, wz: float) -> None:
    """The tracker's gate, which computes the means of the runs whose box is near the track only, finds the
    candidates that measuring every one of them finds."""
    params = ImprovedParams(cluster_gap=0.05, target_max_width=1.0, track_gate=0.3)
    found = geometry.runs(c, params.cluster_gap)
    candidates = [i for i, w in enumerate(found.width) if w <= params.target_max_width]
    track = track_module.Track(tx, ty, 0.0, 0.0, 0.5, 0.0)
    command = Twist(vx, wz)
    want = []
    for j, i in enumerate(candidates):
        k = found.cluster(c, i)
        mx, my = oracle.ego(k.x, k.y, (vx, wz), params.latency)
        gap = math.hypot(mx - track.x, my - track.y)
        if gap <= params.track_gate:
            want.append((gap, j, i, mx, my))
    assert track_module._gated(c, found, candidates, track, geometry.motion(command, params.latency), params) == want


def test_a_cut_is_decided_as_hypot_decides_it_even_at_the_gap() -> None:
    """Steps whose length is the gap to the last bit, or one bit either side, cut as ``np.hypot(dx, dy) > gap``."""
    rng = np.random.default_rng(3)
    dx, dy = rng.uniform(-0.1, 0.1, 2000), rng.uniform(-0.1, 0.1, 2000)
    for gap in np.hypot(dx[:50], dy[:50]):
        for g in (np.nextafter(gap, 0.0), gap, np.nextafter(gap, 1.0)):
            assert np.array_equal(geometry._beyond(dx, dy, float(g)), np.hypot(dx, dy) > g)


@given(st.integers(0, 8), st.integers(0, 2**32 - 1), st.sampled_from([0.1, 0.3, 0.6, 1.0]))
def test_the_progress_monitor_is_the_pairwise_computation(size: int, seed: int, spread: float) -> None:
    """avoid's monitor (pair by pair, from the squares) says what the pairwise distance matrix says, including
    trails whose widest pair is the limit to the last bit."""
    rng = np.random.default_rng(seed)
    trail = tuple((float(x), float(y)) for x, y in rng.uniform(-spread, spread, (size, 2)))
    if size >= 2 and rng.random() < 0.5:  # a pair exactly 2 * CONFINED apart
        limit = 2 * avoid_module.CONFINED
        x, y = trail[0]
        trail = ((x, y), (x + limit, y), *trail[2:])
    q, full = avoid_module.QUICK_LENGTH, avoid_module.TRAIL_LENGTH
    want = oracle.confined(trail, q, full, avoid_module.CONFINED, avoid_module.QUICK_NET)
    assert avoid_module._confined(trail) == want


def test_the_offsets_from_a_heading_are_the_modulo() -> None:
    for heading in (0.0, 0.3, -3.0, math.pi, -math.pi, 7.5):
        want = np.abs((HEADINGS - heading + math.pi) % (2 * math.pi) - math.pi)
        assert np.array_equal(avoid_module._off(heading), want)


def walking_target_scan(rng: np.random.Generator, t: float, shape: str) -> SimpleNamespace:
    """A scan at ``t`` s of a 0.12 m disc walking a circle of 0.7 m around the robot beside a still post, in a
    round room of 3 m, with range noise and dropped returns: an LD19-like point scan (clockwise, jittered
    bearings) or a 720-bin LaserScan from -pi."""
    if shape == "points":
        a = np.pi - np.arange(450) * (2 * np.pi / 450) - rng.uniform(0.0, 0.01)
    else:
        a = -np.pi + np.arange(720) * (2 * np.pi / 720)
    r = np.full(a.size, 3.0)
    for (cx, cy), radius in (((0.7 * math.cos(0.4 * t), 0.7 * math.sin(0.4 * t)), 0.12), ((0.0, 0.9), 0.05)):
        d, b = math.hypot(cx, cy), math.atan2(cy, cx)
        off = a - b
        lat, ahead = d * np.sin(off), d * np.cos(off)
        hit = (np.abs(lat) < radius) & (ahead > 0)
        r = np.where(hit, np.minimum(r, ahead - np.sqrt(np.maximum(radius**2 - lat**2, 0.0))), r)
    r = r + rng.normal(0.0, 0.004, a.size)
    r[rng.random(a.size) < 0.03] = np.nan
    if shape == "points":
        return SimpleNamespace(angle=a, range=r)
    return SimpleNamespace(ranges=r, angle_increment=2 * np.pi / 720, angle_min=-np.pi)


@given(st.integers(0, 2**32 - 1), st.sampled_from(["points", "laser"]))
def test_the_tracker_is_the_one_with_a_track_per_measurement(seed: int, shape: str) -> None:
    """Follow's and guard's tracker over 30 scans of a target walking past a post, the robot's commands and the
    steps between scans at random (a repeated clock too): each step's track and target are those of the tracker
    it replaced (``oracle.track_step``, a ``Track`` per measurement), to the bit."""
    rng = np.random.default_rng(seed)
    params = ImprovedParams()
    state, now, seen = None, 0.0, 0
    for _ in range(30):
        now += float(rng.choice([0.1, 0.1, 0.05, 0.3, 0.0, 2.0]))
        prev, obs = track_module.observe(walking_target_scan(rng, now, shape), state, now, params)
        last = None if prev.track is None else tuple(prev.track)
        found = geometry.runs(obs.cloud, params.cluster_gap)
        want, members = oracle.track_step(obs.cloud, found, last, tuple(prev.command), obs.dt, now, params)
        got = None if obs.track is None else tuple(obs.track)
        assert (got is None) == (want is None)
        assert got is None or np.array(got).tobytes() == np.array(want).tobytes()
        assert obs.target.tolist() == members
        seen += len(members) > 0
        state = track_module.TargetState(obs.track, Twist(rng.uniform(-0.3, 0.5), rng.uniform(-1.5, 1.5)), now)
    assert seen > 0  # the target was measured, not only coasted on


def test_a_runs_mean_is_each_rows_own_sum_whatever_its_length() -> None:
    """A run's mean from one reduction over the cloud's rows (``Runs.mean``) is, to the bit, each coordinate's
    slice summed alone (numpy's pairwise sum, whose blocks change at 8 and 128 values), for runs of 1 to 700
    points anywhere in the cloud, and for a run that wraps past the last point."""
    rng = np.random.default_rng(7)
    rows = rng.normal(0.0, 3.0, (3, 1000)) * rng.choice([1e-6, 1.0, 1e6], (3, 1000))
    c = geometry.Cloud(np.zeros(1000), rows[0], rows[1], rows[2], 0.0, rows)
    for size in [*range(1, 300), 383, 512, 513, 700]:
        first = int(rng.integers(0, 1000 - size + 1))
        found = geometry.Runs([first], [size], [1.0], [0.0], [0.0], [0.0], [0.0], [0.0])
        want = (
            float(np.add.reduce(rows[1, first : first + size])) / size,
            float(np.add.reduce(rows[2, first : first + size])) / size,
        )
        assert np.array(found.mean(c, 0)).tobytes() == np.array(want).tobytes()
    wrap = geometry.Runs([990], [30], [1.0], [0.0], [0.0], [0.0], [0.0], [0.0])
    x, y = np.concatenate((rows[1, 990:], rows[1, :20])), np.concatenate((rows[2, 990:], rows[2, :20]))
    assert wrap.mean(c, 0) == (float(np.add.reduce(x)) / 30, float(np.add.reduce(y)) / 30)
