"""behaviours.improved: its geometry, shaping and tracker, and each behaviour's commands, with numbers by hand.

Scans here are point scans (angle/range arrays) or LaserScans built in the test; the default parameters are
footprint 0.10 m + margin 0.05 m (clearance 0.15 m), speed 0.2 m/s, max_speed 0.35 m/s, max_turn_rate 2 rad/s,
linear_accel 1 m/s^2, angular_accel 8 rad/s^2, period 0.1 s (the first call's time step).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from behaviours import STOP, Twist
from behaviours.improved import AvoidState, Params, TargetState, avoid, follow, guard
from behaviours.improved.avoid import QUICK_LENGTH, TRAIL_LENGTH
from behaviours.improved.geometry import cloud, clusters, free_travel, ramp, shape

INC = math.radians(1.0)


def ring(points: dict[float, float], base: float = math.nan) -> SimpleNamespace:
    """A 360-bin LaserScan from -pi (bin j at -180 + j deg) with the given {degrees: range} and ``base`` elsewhere."""
    r = np.full(360, base)
    for deg, v in points.items():
        r[(round(deg) + 180) % 360] = v
    return SimpleNamespace(ranges=r, angle_increment=INC, angle_min=-math.pi, range_min=0.02, range_max=12.0)


def disc_points(bearing_deg: float, gap: float, radius: float = 0.1) -> dict[float, float]:
    """{degrees: range} of the 1-degree returns of a disc of ``radius`` whose nearest point is ``gap`` m away."""
    d = gap + radius
    half = math.degrees(math.asin(radius / d))
    out = {}
    for k in range(-int(half), int(half) + 1):
        a = math.radians(k)
        out[bearing_deg + k] = d * math.cos(a) - math.sqrt(radius**2 - (d * math.sin(a)) ** 2)
    return out


def disc(bearing_deg: float, gap: float) -> SimpleNamespace:
    return ring(disc_points(bearing_deg, gap))


def test_params_defaults_and_validation() -> None:
    p = Params()
    assert (p.threshold, p.footprint_radius, p.speed, p.max_speed) == (0.8, 0.10, 0.2, 0.35)
    assert p.clearance == pytest.approx(0.15, abs=1e-15)
    with pytest.raises(ValueError, match=r"^footprint_radius must be in \(0, 2\] m, got 0\.0$"):
        Params(footprint_radius=0.0)
    with pytest.raises(ValueError, match=r"^speed must be"):
        Params(speed=math.nan)
    with pytest.raises(TypeError, match=r"^threshold must be a real number, got str"):
        Params(threshold="1")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^max_speed must be >= speed"):
        Params(speed=0.5)


def test_free_travel_of_a_disc_by_hand() -> None:
    c = cloud(SimpleNamespace(angle=np.array([0.0, math.pi]), range=np.array([1.0, 0.05])))
    # the point at (1, 0): ahead, touched after 1 - 0.15 = 0.85 m; at 90 deg it is 1 m to the side: never
    # the point at (-0.05, 0): within 0.15 m but behind, so it blocks only going backwards: 0.05 - 0.15 = -0.1
    heads = np.array([0.0, math.pi / 2, math.pi])
    assert free_travel(c, heads, 0.15).tolist() == pytest.approx([0.85, math.inf, -0.1], abs=1e-12)
    # heading 30 deg: the point (1, 0) is s = cos 30 = 0.866 along, l = -0.5 across: clear of 0.15
    assert free_travel(c, np.array([math.radians(30)]), 0.15, np.array([True, False]))[0] == math.inf
    # heading 5 deg: s = 0.99619, l = -0.08716: touched at s - sqrt(0.15^2 - l^2) = 0.99619 - 0.12208 = 0.87411
    assert free_travel(c, np.array([math.radians(5)]), 0.15)[0] == pytest.approx(0.87411, abs=1e-5)


def test_ramp_and_shape() -> None:
    p = Params()
    assert (ramp(-0.1, p), ramp(0.0, p), ramp(0.125, p), ramp(1.0, p)) == (0.0, 0.0, 0.5, 1.0)
    # growing speeds are rate-limited: 1 m/s^2 and 8 rad/s^2 over 0.1 s
    assert shape(STOP, Twist(0.3, 1.5), 0.1, p) == pytest.approx(Twist(0.1, 0.8), abs=1e-12)
    # braking and stopping are passed at once; limits clamp first (0.35 m/s, 2 rad/s)
    assert shape(Twist(0.3, -1.5), Twist(0.05, 0.0), 0.1, p) == Twist(0.05, 0.0)
    assert shape(Twist(0.3, 1.9), Twist(9.0, 9.0), 0.1, p) == pytest.approx(Twist(0.35, 2.0), abs=1e-12)
    # a reversal starts again from 0
    assert shape(Twist(0.2, 0.5), Twist(-0.3, -1.0), 0.1, p) == pytest.approx(Twist(-0.1, -0.8), abs=1e-12)
    assert shape(STOP, Twist(math.nan, math.inf), 0.1, p) == pytest.approx(Twist(0.0, 0.8), abs=1e-12)  # NaN: 0


def test_clusters_cut_at_gaps_and_join_across_pi() -> None:
    scan = ring({178: 1.0, 179: 1.0, -180: 1.0, -179: 1.0, 10: 2.0, 11: 2.0, 12: 2.0})
    ks = clusters(cloud(scan), gap=0.1)
    assert len(ks) == 2
    behind = next(k for k in ks if k.x < 0)
    assert (
        behind.members.size == 4 and behind.nearest == 1.0 and abs(math.atan2(behind.y, behind.x)) > math.radians(178)
    )
    front = next(k for k in ks if k.x > 0)
    assert front.members.size == 3 and front.width == pytest.approx(2 * 2.0 * math.sin(INC), abs=1e-12)


def test_avoid_drives_on_when_clear_and_turns_away_from_a_near_obstacle() -> None:
    open_room = ring({}, base=5.0)
    twist, st = avoid(open_room, None, now=1.0)
    assert twist == pytest.approx(Twist(0.1, 0.0), abs=1e-12)  # 0.2 m/s wanted, 1 m/s^2 x 0.1 s allowed
    assert st.time == 1.0 and st.heading == 0.0
    twist, _ = avoid(open_room, st, now=1.1)
    assert twist == pytest.approx(Twist(0.2, 0.0), abs=1e-12)
    blocked = ring({-2: 0.12, 0: 0.12, 2: 0.12}, base=5.0)  # something 0.12 m ahead: within 0.15 m
    twist, st = avoid(blocked, st, now=1.2)
    assert twist.linear_x == 0.0 and twist.angular_z != 0.0


def test_avoid_chooses_the_open_side() -> None:
    wall = {float(d): 0.5 / math.cos(math.radians(d)) for d in range(-60, 61)}  # a wall 0.5 m ahead
    wall |= {float(d): 0.4 for d in range(-150, -60)}  # and something 0.4 m away on the right
    twist, st = avoid(ring(wall, base=4.0), None, now=0.0)
    assert st.heading > math.radians(60) and twist.angular_z == pytest.approx(0.8, abs=1e-12)  # left, rate-limited


def test_avoid_stops_on_a_scan_without_returns_and_honours_range_min_max() -> None:
    nothing = ring({}, base=math.nan)
    assert avoid(nothing, None, now=0.0)[0] == STOP
    close = ring({0: 0.01, 1: 0.01, -1: 0.01}, base=15.0)  # below range_min and beyond range_max: no returns
    assert avoid(close, None, now=0.0)[0] == STOP


def test_follow_approaches_a_target_ahead_and_backs_off_when_too_close() -> None:
    # nearest 0.5 m: x = 2 (0.5 - 0.3) cos 0 = 0.4 -> 0.35 (max_speed) -> 0.1 (1 m/s^2 x 0.1 s)
    twist, st = follow(disc(0, 0.5), None, now=0.0)
    assert twist == pytest.approx(Twist(0.1, 0.0), abs=1e-9)
    assert st.track is not None and st.track.nearest == pytest.approx(0.5, abs=1e-12)
    # nearest 0.2 m: x = 2 (0.2 - 0.3) = -0.2 -> -0.1 (rate limit); nothing behind
    twist, _ = follow(disc(0, 0.2), None, now=0.0)
    assert twist == pytest.approx(Twist(-0.1, 0.0), abs=1e-9)
    # nothing within the 0.8 m threshold: no target, stop
    twist, st = follow(disc(0, 0.9), None, now=0.0)
    assert twist == STOP and st == TargetState(None, STOP, 0.0)


def test_follow_keeps_its_target_when_a_nearer_one_appears() -> None:
    _, st = follow(disc(30, 0.5), None, now=0.0)
    assert st.track is not None and math.degrees(st.track.bearing) == pytest.approx(30, abs=1.0)
    twist, st2 = follow(ring(disc_points(30, 0.5) | disc_points(-40, 0.3)), st, now=0.1)
    assert st2.track is not None and math.degrees(st2.track.bearing) > 20  # still the one at +30 deg
    assert twist.angular_z > 0  # turning toward it, not toward the nearer one at -40 deg


def test_guard_turns_toward_a_target_behind_without_moving() -> None:
    twist, _ = guard(disc(180, 0.3), None, now=0.0)
    # bearing pi wraps to -pi: |e| = pi, min(4 pi, sqrt(8 pi)) = 5.01 -> 2 rad/s -> 0.8 (8 rad/s^2 x 0.1 s)
    assert twist == pytest.approx(Twist(0.0, -0.8), abs=1e-9)
    twist, _ = guard(disc(20, 0.3), None, now=0.0)
    assert twist.linear_x == 0.0 and twist.angular_z == pytest.approx(0.8, abs=1e-9)  # 4 x 0.349 = 1.40 -> 0.8


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_improved_refuses_a_non_finite_clock(bad: float) -> None:
    for b in (avoid, follow, guard):
        with pytest.raises(ValueError, match=r"^now must be a finite number of seconds"):
            b(disc(0, 0.5), None, now=bad)  # type: ignore[operator]


def test_avoid_does_not_aim_at_a_gap_only_just_wider_than_the_robot() -> None:
    # two poles 1 m ahead, 0.165 m either side: the 0.15 m clearance would pass between them, but headings are
    # chosen with 0.03 m of slack (0.18 m), so it aims past them: the first heading clear of both by 0.18 m is
    # asin((0.18 + 0.165) / 1.0136) = 19.9 deg, i.e. 21 deg on the 3-degree grid
    gap = SimpleNamespace(angle=np.array([math.atan2(0.165, 1.0), math.atan2(-0.165, 1.0)]), range=np.full(2, 1.0136))
    _, st = avoid(gap, None, now=0.0)
    assert abs(math.degrees(st.heading)) == pytest.approx(21.0, abs=1e-9)


def test_avoid_keeps_a_trail_and_escapes_an_area_it_makes_no_progress_in() -> None:
    open_room = ring({}, base=5.0)
    st = None
    for k in range(13):  # one call every 0.1 s: a sample at 0.0 and one at 1.0 s (TRAIL_EVERY = 1 s)
        _, st = avoid(open_room, st, now=0.1 * k, params=Params(linear_accel=50.0))
    assert st is not None and len(st.trail) == 2 and st.sampled == pytest.approx(1.0)
    # driving at 0.2 m/s: the 0.0 s sample is now about 1.2 m * 0.2 behind (dead-reckoned from the commands)
    assert st.trail[0][0] == pytest.approx(-0.2 * 1.1, abs=0.03) and st.trail[1][0] == pytest.approx(-0.04, abs=0.01)
    assert st.escape is None
    # a full trail (TRAIL_LENGTH samples, 8 s) all at one point 0.3 m ahead: no progress, so it commits to the
    # heading whose end point (free travel 4.82 m, capped at the 2 m lookahead) is farthest from there: straight
    # back, -pi; then 2 - 0.25 pi = 1.21 there beats 2 - 0.25 * 177 deg - 1.0 * 3 deg = 1.18 next to it
    confined = AvoidState(trail=((0.3, 0.0),) * TRAIL_LENGTH, sampled=4.5)
    _, st = avoid(open_room, confined, now=5.0)
    assert st.escape == pytest.approx((-math.pi, 0.3, 0.0)) and st.heading == pytest.approx(-math.pi)
    assert st.trail == ((0.3, 0.0),)  # the trail starts again: another full window before the next escape
    # a trail 1.05 m wide is progress: no escape
    _, st = avoid(
        open_room, AvoidState(trail=((0.3, 0.0),) * (TRAIL_LENGTH - 1) + ((-0.75, 0.0),), sampled=4.5), now=5.0
    )
    assert st.escape is None and st.heading == 0.0
    # while escaping, only headings within 90 deg of the escape heading: a half ring 0.4 m behind (85-275 deg)
    # leaves each of them 0.4 - 0.18 = 0.22 m < brake_distance, so it picks again from the same centre (0.3, 0):
    # a heading of the front half, the widest one turned furthest from the centre
    wall = ring({d: 0.4 for d in range(85, 276)}, base=5.0)
    _, st = avoid(wall, AvoidState(escape=(-math.pi, 0.3, 0.0)), now=5.0)
    assert st.escape is not None and st.escape[1:] == (0.3, 0.0) and 45 < abs(math.degrees(st.escape[0])) < 85
    # the escape ends 1 m from that centre, and the trail starts again
    _, st = avoid(open_room, AvoidState(trail=((0.0, 0.0),) * 3, escape=(-math.pi, 1.0, 0.0), sampled=4.5), now=5.0)
    assert st.escape is None and len(st.trail) == 1


def test_avoid_commits_sooner_when_a_short_window_shows_little_net_displacement() -> None:
    open_room = ring({}, base=5.0)
    # the last QUICK_LENGTH samples (5 s) within 1 m and their first and last 0.5 m apart (0.1 m/s on average): no
    # progress, long before the full window; the centre is their centroid, (0.3 - 0.5 / 6, 0)
    back_and_forth = ((0.3, 0.0),) * (QUICK_LENGTH - 1) + ((-0.2, 0.0),)
    _, st = avoid(open_room, AvoidState(trail=back_and_forth, sampled=4.5), now=5.0)
    assert st.escape is not None and st.escape[1] == pytest.approx(0.3 - 0.5 / QUICK_LENGTH)
    # the same window with its ends 0.7 m apart (0.14 m/s, driving on slowly through clutter) is progress
    slow = ((0.5, 0.0),) * (QUICK_LENGTH - 1) + ((-0.2, 0.0),)
    _, st = avoid(open_room, AvoidState(trail=slow, sampled=4.5), now=5.0)
    assert st.escape is None
    # a window of fewer samples decides nothing
    _, st = avoid(open_room, AvoidState(trail=back_and_forth[1:], sampled=4.5), now=5.0)
    assert st.escape is None


def test_avoid_escapes_at_max_speed_and_cruises_at_speed() -> None:
    open_room, quick = ring({}, base=5.0), Params(linear_accel=50.0)
    twist, _ = avoid(open_room, AvoidState(escape=(0.0, -0.3, 0.0), time=0.0), now=0.1, params=quick)
    assert twist == Twist(quick.max_speed, 0.0)
    twist, _ = avoid(open_room, AvoidState(time=0.0), now=0.1, params=quick)
    assert twist == Twist(quick.speed, 0.0)


def test_avoid_drives_on_through_a_gap_it_has_chosen() -> None:
    # the two poles of the test above, 0.165 m either side 1 m ahead: standing, it aims past them (slack); driving on
    # at 0.2 m/s toward them, the heading it holds is judged without the slack (0.165 > 0.15 m): it keeps it
    gap = SimpleNamespace(angle=np.array([math.atan2(0.165, 1.0), math.atan2(-0.165, 1.0)]), range=np.full(2, 1.0136))
    twist, st = avoid(gap, AvoidState(command=Twist(0.2, 0.0), time=0.0), now=0.1)
    assert st.heading == 0.0 and twist == Twist(0.2, 0.0)
