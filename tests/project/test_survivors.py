"""Tests written for the mutants that survived ``tests/mutate.py`` (docs/testing.md, "Mutation testing of the
project"): each names the mutation it kills, and passes on the unmutated code."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ld19
from ld19.filters import MASKED
from ld19.validation import real
from support.scan_synth import full_scan


def test_an_open_end_rejects_only_the_end() -> None:
    # validation.real: ``(lo_open and v == lo)`` or ``(hi_open and v == hi)`` with ``!=`` rejected all but the end
    assert real("x", 0.5, 0, 1, lo_open=True, hi_open=True) == 0.5
    assert real("x", 0.0, 0, 1) == 0.0 and real("x", 1.0, 0, 1) == 1.0
    for value, end in ((0.0, "lo_open"), (1.0, "hi_open")):
        with pytest.raises(ld19.LD19ValueError, match=r"x=.* is out of range: expected [\[(]0, 1[\])] \(m\)$"):
            real("x", value, 0, 1, "m", **{end: True})
    with pytest.raises(ld19.LD19ValueError, match=r"expected \[0, 1\] \(m\)$"):  # a closed end: a square bracket
        real("x", 2.0, 0, 1, "m")


def test_range_max_alone_must_exceed_the_widest_range_min() -> None:
    # scan_config: range_max's lower bound 0 -> -1 let a negative range_max reach the comparison instead; the bound
    # is open (range_max > 0), so 0 itself is refused by it too
    with pytest.raises(ld19.LD19ValueError, match=r"range_max=-0.5 is out of range: expected \(0, 1000\] \(m\)"):
        ld19.ScanConfig(range_max=-0.5)
    with pytest.raises(ld19.LD19ValueError, match=r"range_max=0.0 is out of range: expected \(0, 1000\] \(m\)"):
        ld19.ScanConfig(range_max=0.0)
    with pytest.raises(ld19.LD19ValueError, match=r"range_max=0.5 must be greater than range_min=1.0"):
        ld19.ScanConfig(range_min=1.0, range_max=0.5)
    assert ld19.ScanConfig(range_max=0.01).range_max == 0.01


def test_a_masked_sector_wider_than_two_over_pi() -> None:
    # scan_config._sectors: ``(e - s) % (2 * math.pi)`` -> ``% (2 / math.pi)`` cut every width above 0.64 rad
    for start, end in ((-1.0, 1.0), (1.0, 0.5)):  # 2 rad, and all but 0.5 rad (wrapping across +-pi)
        scan = full_scan(masked_sectors=[(start, end)])
        inside = (scan.angle - start) % (2 * math.pi) <= (end - start) % (2 * math.pi)
        assert inside.sum() > 100
        np.testing.assert_array_equal((scan.flags & MASKED) != 0, inside)


def test_a_resolved_config_cannot_be_changed() -> None:
    # scan_config.ResolvedConfig ``frozen=True`` -> ``False``: the values both backends receive stay as checked.
    # (``slots=True`` -> ``False`` on the same line is equivalent: a frozen instance refuses every new attribute.)
    resolved = ld19.ScanConfig().resolve(ld19.get_model("LD19"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        resolved.max_gap_ms = 1.0  # type: ignore[misc]


def test_every_value_of_the_behaviours_is_frozen() -> None:
    # behaviours (follow.FollowState and the like) ``frozen=True`` -> ``False``: a pure policy's state and parameters
    # are values; a caller keeping an old state must find it unchanged. Walks the package, so a new class is held too.
    import importlib
    import pkgutil

    import behaviours

    found = []
    for info in pkgutil.walk_packages(behaviours.__path__, "behaviours."):
        for value in vars(importlib.import_module(info.name)).values():
            if isinstance(value, type) and dataclasses.is_dataclass(value) and value.__module__ == info.name:
                found.append(value)
                instance = value() if all(_has_default(f) for f in dataclasses.fields(value)) else None
                if instance is not None:
                    name = dataclasses.fields(value)[0].name
                    with pytest.raises(dataclasses.FrozenInstanceError):
                        setattr(instance, name, getattr(instance, name))
                assert value.__dataclass_params__.frozen, value  # type: ignore[attr-defined]
    assert len(found) >= 8  # the states and parameters of both families


def _has_default(field: dataclasses.Field[object]) -> bool:
    return field.default is not dataclasses.MISSING or field.default_factory is not dataclasses.MISSING


def test_the_scan_options_upper_bounds_and_open_ends() -> None:
    # scan_config: max_gap_time's bound 15.0 -> 16.0, max_gap_angle's 2 * pi -> 1 * pi, host_window's lower end
    # made closed (lo_open True -> False): each at, just inside and just outside the limit
    edges = {"max_gap_time": (15.0, 15.0 + 1e-9), "max_gap_angle": (2 * math.pi, 2 * math.pi + 1e-9)}
    for name, (at, outside) in edges.items():
        assert getattr(ld19.ScanConfig(**{name: at}), name) == at
        assert getattr(ld19.ScanConfig(**{name: at * 0.75}), name) == at * 0.75
        with pytest.raises(ld19.LD19ValueError, match=rf"{name}=.* is out of range: expected \(0, {at:g}\]"):
            ld19.ScanConfig(**{name: outside})
    assert ld19.ScanConfig(host_window=1e-9).host_window == 1e-9
    with pytest.raises(ld19.LD19ValueError, match=r"host_window=0 is out of range: expected \(0, 86400\]"):
        ld19.ScanConfig(host_window=0)


def test_improved_ego_motion_follows_the_arc() -> None:
    # improved.geometry.ego: ``turn / 2`` -> ``turn * 2`` took the chord along the whole turn and more
    from behaviours.improved.geometry import ego
    from behaviours.twist import Twist

    for turn in (0.2, math.pi / 2):  # 1 m/s on a circle of radius 1 m, for turn seconds: the arc's end is (0, 0)
        end = (math.sin(turn), 1 - math.cos(turn))
        x, y = ego(*end, Twist(1.0, 1.0), turn)
        assert math.hypot(x, y) < 0.08 * turn**2  # the chord taken as long as the arc: off by about turn**3 / 24 m


#: improved.Params' limits as its documentation gives them, written here (not read from the code under test):
#: field -> (lowest, highest, lowest included); the highest is always included
IMPROVED_LIMITS = {
    "threshold": (0.1, 5.0, True),
    "footprint_radius": (0.0, 2.0, False),
    "margin": (0.0, 1.0, True),
    "speed": (0.0, 5.0, False),
    "max_speed": (0.0, 5.0, False),
    "max_turn_rate": (0.0, 20.0, False),
    "linear_accel": (0.0, 50.0, False),
    "angular_accel": (0.0, 200.0, False),
    "lookahead": (0.0, 20.0, False),
    "brake_distance": (0.0, 5.0, False),
    "turn_cost": (0.0, 10.0, True),
    "hold_cost": (0.0, 10.0, True),
    "escape_cost": (0.0, 10.0, True),
    "follow_distance": (0.0, 5.0, False),
    "target_max_width": (0.0, 5.0, False),
    "cluster_gap": (0.0, 1.0, False),
    "track_gate": (0.0, 5.0, False),
    "track_timeout": (0.0, 10.0, True),
    "heading_gain": (0.0, 50.0, False),
    "distance_gain": (0.0, 50.0, False),
    "latency": (0.0, 1.0, True),
    "period": (0.0, 1.0, False),
    "goal_tolerance": (0.0, 5.0, False),
}


def test_improved_params_at_and_beyond_each_limit() -> None:
    # improved.params: bounds moved by one (max_turn_rate's 0.0 -> -1.0, target_max_width's 5.0 -> 4.0, ...):
    # every field at each end it includes, and just beyond each end; a new field must be added to the table
    from behaviours.improved import Params

    assert set(IMPROVED_LIMITS) == {f.name for f in dataclasses.fields(Params)}
    for name, (lo, hi, closed) in IMPROVED_LIMITS.items():
        extra = {"max_speed": hi} if name == "speed" else {}
        assert getattr(Params(**{name: hi}, **extra), name) == hi
        if closed:
            assert getattr(Params(**{name: lo}), name) == lo
        for value in (math.nextafter(hi, math.inf), math.nextafter(lo, -math.inf) if closed else lo):
            with pytest.raises(ValueError, match=rf"^{name} must be in "):
                Params(**{name: value}, **extra)


def test_improved_face_predicts_the_bearing_after_the_latency() -> None:
    # improved.track.face: ``orbit_rate - command.angular_z`` -> ``+``: the turn already commanded must be taken off
    from behaviours.improved import Params
    from behaviours.improved.track import Track, face
    from behaviours.twist import Twist

    ahead = Track(x=1.0, y=0.0, vx=0.0, vy=0.0, nearest=1.0, seen=0.0)  # a still target straight ahead
    assert face(ahead, Twist(0.0, 0.0), Params()) == 0.0
    # turning left at 1 rad/s, it will be 0.12 rad to the right after the latency: turn back right, and vice versa
    assert face(ahead, Twist(0.0, 1.0), Params()) < 0.0 < face(ahead, Twist(0.0, -1.0), Params())


def _slow_turn(speed: int) -> bytes:
    """Two turns of packets at ``speed`` deg/s (0 or 1: a stopped or barely turning motor), each spanning the 2 deg
    the plausibility rule allows at such speeds, 3 ms apart."""
    return b"".join(
        ld19.encode_packet(
            speed=speed,
            start_angle=(200 * k) % 36000,
            end_angle=(200 * k + 200) % 36000,
            timestamp=3 * k,
            distances=[1000] * 12,
            intensities=[200] * 12,
        )
        for k in range(360)
    )


def test_points_of_a_stopped_or_barely_turning_motor() -> None:
    # _points.packet_points: ``sp > 0.0`` -> ``sp > 1.0`` and the zero-speed coefficient 0.0 -> 1.0 changed the point
    # times of packets with speed 0 or 1 deg/s; the C backend is the independent restatement
    for speed in (0, 1):
        data = _slow_turn(speed)
        c, pure = (list(ld19.scans(data, backend=b, include_incomplete=True)) for b in ("c", "python"))  # type: ignore[arg-type]
        assert len(c) == len(pure) >= 1
        for one, other in zip(c, pure, strict=True):
            np.testing.assert_array_equal(one.time, other.time)
            np.testing.assert_array_equal(one.angle, other.angle)
    still = next(iter(ld19.scans(_slow_turn(0), backend="python", include_incomplete=True)))
    steps = np.diff(still.time.reshape(-1, 12), axis=1)  # speed 0: the points of a packet 1/4500 s apart
    np.testing.assert_allclose(steps, 1 / 4500, rtol=1e-9)


def test_lost_packets_after_a_packet_of_zero_span() -> None:
    # _reference: ``p_diff > 0`` -> ``p_diff > -1`` took a zero-span packet's step as 0 and counted no lost packet
    # after it; the angular step then comes from the speed. The C backend is the independent restatement.
    frames = [
        ld19.encode_packet(
            speed=3600,  # 80 units (0.8 deg) per point at 4500 samples/s: 960 per packet
            start_angle=(960 * k) % 36000,
            end_angle=(960 * k) % 36000,  # a span of zero
            timestamp=3 * k,
            distances=[1000] * 12,
            intensities=[200] * 12,
        )
        for k in range(120)
        if k not in (30, 31, 70)
    ]
    counts = []
    for backend in ("c", "python"):
        stream = ld19.Stream(backend=backend, config=ld19.ScanConfig(include_incomplete=True))  # type: ignore[arg-type]
        scans = stream.feed(b"".join(frames))
        counts.append((stream.stats.lost_packets, [s.lost_packets for s in scans]))
    assert counts[0] == counts[1] and counts[0][0] > 0


def test_seed_view_turns_a_scan_that_starts_behind() -> None:
    # behaviours.window.seed_view, line 141: ``offset % m == 0`` -> ``!=`` left a scan starting at -pi unturned
    from types import SimpleNamespace

    from behaviours.window import seed_view

    behind = SimpleNamespace(angle_min=-math.pi, angle_increment=2 * math.pi / 360, ranges=np.arange(360.0))
    view = seed_view(behind)
    assert view.ranges[0] == 180.0 and view.ranges[90] == 270.0 and view.ranges[270] == 90.0  # ahead, left, right
    ahead = SimpleNamespace(angle_min=0.0, angle_increment=2 * math.pi / 360, ranges=np.arange(360.0))
    np.testing.assert_array_equal(seed_view(ahead).ranges, np.arange(360.0))
    # ``m == n`` -> ``!=``: half a turn of rays is padded to the whole circle, the missing half no return
    half = SimpleNamespace(angle_min=0.0, angle_increment=2 * math.pi / 360, ranges=np.arange(180.0))
    padded = seed_view(half).ranges
    assert len(padded) == 360 and np.array_equal(padded[:180], np.arange(180.0)) and np.isnan(padded[180:]).all()


def test_a_batch_of_laserscans_ends_one_increment_before_the_turn() -> None:
    # _reference: the batch's ``angle_max = angle_min + (bins - 1) * inc`` with ``bins - 2``
    from support.scan_synth import synth_packets

    data = b"".join(synth_packets(400))
    for backend in ("c", "python"):
        for bins, direction in ((360, "ccw"), (720, "cw")):
            batch = ld19.laserscans(data, bins=bins, direction=direction, backend=backend)  # type: ignore[arg-type]
            turn = 2 * math.pi if direction == "ccw" else -2 * math.pi
            assert batch.angle_increment == pytest.approx(turn / bins, rel=1e-12)
            assert batch.angle_max == pytest.approx(-math.pi + turn * (bins - 1) / bins, rel=1e-12)


def test_the_runs_twin_cuts_where_the_gaps_are() -> None:
    # improved.geometry._runs (the numpy twin of the runs kernel, which the improved tests no longer reach now that
    # the kernel takes zeros), line 369: ``cuts + 1`` or ``cuts[:-1] + 1`` -> ``- 1`` put the bounds a point early,
    # ``cuts[-1] == n - 1`` -> ``!=`` joined the wrong runs; line 366: a slice's 1 -> 2 measured the wrong steps
    from behaviours.improved.geometry import _runs

    # a cut after the last point (x: 1.05 -> 0 closes the turn): runs [2, 3] then [0, 1]
    after_last = _runs(np.array([[1.0, 2.0, 3.0, 4.0], [0.0, 0.05, 1.0, 1.05], [0.0] * 4]), 0.1)
    assert (after_last.first, after_last.size) == ([2, 0], [2, 2])
    assert (after_last.x0, after_last.x1, after_last.nearest) == ([1.0, 0.0], [1.05, 0.05], [3.0, 1.0])
    # no cut after the last (0.05 -> 0 is within the gap): the last point runs on into the first, runs [1, 2], [3, 0]
    wraps = _runs(np.array([[1.0, 2.0, 3.0, 4.0], [0.0, 1.0, 1.05, 0.05], [0.0] * 4]), 0.1)
    assert (wraps.first, wraps.size) == ([1, 3], [2, 2])
    assert (wraps.x0, wraps.x1, wraps.nearest) == ([1.0, 0.0], [1.05, 0.05], [2.0, 1.0])


def test_the_seed_bin_width_of_one_angle_and_of_two() -> None:
    # behaviours.window.nominal_increment, line 236: ``angle.size < 2`` -> ``<= 2`` gave two angles the whole
    # circle; line 237: the whole circle 2 pi -> 3 pi for one angle
    from behaviours.window import nominal_increment

    assert nominal_increment(np.array([0.3])) == 2 * math.pi
    assert nominal_increment(np.array([])) == 2 * math.pi
    assert nominal_increment(np.array([-math.pi / 2, math.pi / 2])) == math.pi  # half a turn apart: two bins


def test_the_median_of_an_even_count_is_the_mean_of_the_middle_two() -> None:
    # behaviours.window._median, line 269: ``part[n // 2 - 1]`` -> ``part[n // 2 + 1]``
    from behaviours.window import _median

    assert _median(np.array([4.0, 1.0, 3.0, 2.0])) == 2.5
    assert _median(np.array([0.2, 0.1])) == (0.1 + 0.2) / 2.0
    assert _median(np.array([5.0, 1.0, 3.0])) == 3.0


def test_seed_view_of_an_empty_laserscan_is_empty() -> None:
    # behaviours.window.seed_view, line 141: ``n == 0`` -> ``n == -1`` turned no ray into a whole turn of them
    from types import SimpleNamespace

    from behaviours.window import seed_view

    empty = SimpleNamespace(angle_min=0.5, angle_increment=2 * math.pi / 360, ranges=np.array([]))
    assert seed_view(empty).ranges.size == 0


def test_improved_goto_at_its_goal_stops_with_no_heading() -> None:
    # behaviours.improved.goto, line 171: the state of a reached goal held heading 0.0 -> 1.0 rad
    from types import SimpleNamespace

    from behaviours.improved import goto

    scan = SimpleNamespace(angle_min=-math.pi, angle_increment=2 * math.pi / 360, ranges=np.full(360, 3.0))
    twist, state = goto(scan, None, now=1.0, goal=(0.01, 0.0))
    assert twist == (0.0, 0.0) and state.reached and state.heading == 0.0


def test_improved_goto_a_goal_deep_behind_a_wall_is_not_inside_it() -> None:
    # behaviours.improved.goto._inside, line 63: GOAL_DEPTH 0.4 -> 1.4 m took a goal 0.6 m behind a wall's
    # clearance for one inside the wall
    from types import SimpleNamespace

    from behaviours.improved import Params
    from behaviours.improved.geometry import cloud
    from behaviours.improved.goto import _inside

    p = Params()
    a = np.linspace(-math.pi, math.pi, 720, endpoint=False)
    wall = np.where(np.abs(a) < 1.2, 0.6 / np.cos(np.clip(a, -1.2, 1.2)), np.inf)  # a wall at x = 0.6 m ahead
    c = cloud(SimpleNamespace(angle=a, range=wall))
    for depth, inside in ((0.2, True), (0.6, False)):  # beyond the clearance, the goal straight ahead
        d = 0.6 + p.clearance + depth
        assert _inside(c, d, 0.0, d, 0.0, p) is inside


def test_improved_goto_a_heading_open_just_to_the_goal_counts_as_open() -> None:
    # behaviours.improved.goto._side: `free >= min(HORIZON, d)` -> `>` took a heading whose free travel reaches the
    # goal exactly for a closed one, and went round on the seeking heading's side instead
    from behaviours.improved.goto import HEADINGS, _side

    d, b = 2.0, 0.0
    free = np.full(HEADINGS.size, 1.0)
    free[np.argmin(np.abs(HEADINGS - 0.3))] = d  # open to the goal exactly, on its left
    assert _side(free, d, b, seeking=-0.5) == 1
    free[:] = 1.0
    assert _side(free, d, b, seeking=-0.5) == -1  # nothing open: the seeking heading's side


def test_improved_goto_a_heading_exactly_dead_end_nearer_is_a_dead_end() -> None:
    # behaviours.improved.goto._dead_end: `value < d - DEAD_END` -> `<=` took a heading that leads exactly DEAD_END
    # nearer for a way on (the rule: more than DEAD_END nearer)
    from behaviours.improved.goto import DEAD_END, MOVING, _dead_end

    d = 1.0
    free = np.array([MOVING * 2, MOVING * 2])
    assert _dead_end(free, np.array([d, d - DEAD_END]), d)
    assert not _dead_end(free, np.array([d, np.nextafter(d - DEAD_END, 0.0)]), d)
    assert _dead_end(np.array([MOVING, MOVING]), np.array([0.0, 0.0]), d)  # no heading with free travel
