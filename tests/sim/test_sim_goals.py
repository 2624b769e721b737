"""The goal courses (seeded, passable, laid out as documented), the goal loop's frame and metrics table, and two
short closed-loop runs of the improved goto: to a goal in the open, and to one inside a pillar."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ld19.errors import LD19ValueError
from ld19.sim import World, courses, goals


def test_a_course_is_its_family_and_seed_alone() -> None:
    a, b, c = courses.course("poles", 3), courses.course("poles", 3), courses.course("poles", 4)
    assert np.array_equal(a.world.circles, b.world.circles) and a.goal == b.goal and a.start == b.start
    assert not np.array_equal(a.world.circles, c.world.circles)
    assert courses.course("office", 2).world.segments.tolist() == courses.course("office", 2).world.segments.tolist()


def test_there_are_at_least_a_hundred_courses_in_six_families() -> None:
    assert sum(courses.FAMILIES.values()) >= 100
    assert set(courses.FAMILIES) == {"poles", "office", "utrap", "forest", "behind", "inside"}
    with pytest.raises(LD19ValueError, match="unknown course family"):
        courses.course("maze", 0)


def test_the_pole_field_is_poles_on_the_grid_in_the_corridor() -> None:
    c = courses.course("poles", 0)
    x, y, r = c.world.circles.T
    assert np.all(r == 0.075)
    assert np.allclose((x - 1.575) / 0.15, np.round((x - 1.575) / 0.15))
    assert np.allclose((y + 2.175) / 0.15, np.round((y + 2.175) / 0.15))
    assert y.min() > -2.25 and y.max() < 2.25 and x.min() > 1.5 and x.max() < 8.5
    assert c.start == (0.0, 0.0, 0.0) and c.goal == (10.0, 0.0) and c.straight == 10.0
    assert len(c.world.circles) > 20
    assert c.seconds == 30.0 + 4.0 * 10.0 / 0.3


def test_passable_finds_the_gap_a_disc_fits_through() -> None:
    w = World().add_rect_room(0.0, -2.0, 6.0, 2.0).add_segments([(3.0, -2.0, 3.0, -0.25), (3.0, 0.25, 3.0, 2.0)])
    assert courses.passable(w, (1.0, 0.0), (5.0, 0.0), 0.2)  # a 0.5 m doorway
    assert not courses.passable(w, (1.0, 0.0), (5.0, 0.0), 0.3)
    assert not courses.passable(w, (1.0, 0.0), (3.0, 0.1), 0.2)  # the goal on the wall


def test_every_reachable_course_is_passable_and_the_inside_goals_are_in_obstacles() -> None:
    for family in ("office", "utrap", "behind"):
        c = courses.course(family, 1)
        assert courses.passable(c.world, c.start[:2], c.goal, courses.PASS_RADIUS), c.name
    c = courses.course("inside", 1)
    assert c.inside and c.world.clearance(*c.goal) > 0.2 and not courses.passable(c.world, c.start[:2], c.goal, 0.2)


def test_the_goal_is_handed_over_in_the_robot_frame() -> None:
    x, y = goals._local((1.0, 2.0), (1.0, 1.0, math.pi / 2))  # 1 m to the north of a robot facing north
    assert (round(x, 12), round(y, 12)) == (1.0, 0.0)
    x, y = goals._local((0.0, 0.0), (1.0, 0.0, 0.0))  # behind
    assert (x, y) == (-1.0, 0.0)


def run(family: str, course: str, success: bool, seconds: float, contacts: int = 0) -> goals.GoalRun:
    return goals.GoalRun(course, family, success, False, contacts, seconds, 10.0, 3.0, 0.05, 4.0, 0.1, success)


def test_the_table_per_family_and_all() -> None:
    a_runs = [run("a", "a-0", True, 12.0), run("a", "a-1", True, 20.0), run("a", "a-2", False, 50.0, contacts=2)]
    rows = goals.table([*a_runs, run("b", "b-0", True, 30.0)])
    assert [r["family"] for r in rows] == ["a", "b", "all"]
    a, b, both = rows
    assert (a["runs"], a["success_pct"], a["contacts"], a["median_time_ratio"]) == (3, 66.7, 2, 1.6)
    assert (b["runs"], b["success_pct"], b["median_time_ratio"]) == (1, 100.0, 3.0)
    assert (both["runs"], both["success_pct"], both["contacts"], both["median_time_ratio"]) == (4, 75.0, 2, 2.0)
    assert both["worst_oscillation_s"] == 4.0 and both["min_clearance_m"] == 0.05 and both["circling_runs"] == 0
    circling = dataclasses.replace(run("a", "a-3", True, 30.0), oscillation_s=goals.CIRCLING + 0.5)
    edge = dataclasses.replace(run("a", "a-4", True, 30.0), oscillation_s=goals.CIRCLING)  # not more than the bound
    assert goals.table([circling, edge, *a_runs])[0]["circling_runs"] == 1


def _hall(name: str) -> World:
    w = World(name=name)
    return w.add_rect_room(0.0, 0.0, 6.0, 4.0)


def test_improved_goto_reaches_a_goal_in_the_open() -> None:
    c = courses.Course("open", "open", 0, _hall("open"), (1.0, 2.0, math.pi / 2), (4.0, 2.0), 30.0)
    r = goals.drive_to(c)
    assert r.reached and r.success and r.contacts == 0
    assert r.final_distance_m <= 0.15 and r.time_ratio < 1.5 and r.min_clearance_m > 0.3


def test_improved_goto_stops_at_a_pillar_round_its_goal_and_says_so() -> None:
    w = _hall("pillar").add_circle(4.0, 2.0, 0.3)
    c = courses.Course("pillar", "inside", 0, w, (1.0, 2.0, 0.0), (4.0, 2.0), 30.0, inside=True, nearest=0.53)
    r = goals.drive_to(c)
    assert r.unreachable and not r.reached and r.contacts == 0 and r.success
    assert 0.5 <= r.final_distance_m <= 0.53 + goals.NEAREST_TOLERANCE
