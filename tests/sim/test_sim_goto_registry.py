"""goto in the behaviour registry: an entry with ``goal`` in both families, the goal required exactly for it, and
the closed loops (:func:`ld19.sim.run`, ``DrivenLD19``) handing it a world goal in the robot frame at each scan
and ending (or standing) when it says the goal is reached."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import behaviours
from behaviours import improved
from ld19.errors import LD19TypeError, LD19ValueError
from ld19.sim import room, run
from ld19.sim.drive import DrivenLD19
from ld19.sim.registry import BehaviourEntry, goal_point, resolve, robot_frame


def test_goto_is_an_entry_with_a_goal_in_both_families() -> None:
    seed, better = resolve("goto", "seed"), resolve("goto", "improved")
    assert (seed.policy, seed.params, seed.state, seed.goal) == (
        behaviours.goto,
        behaviours.Params,
        behaviours.GotoState,
        True,
    )
    assert (better.policy, better.params, better.state, better.goal) == (
        improved.goto,
        improved.Params,
        improved.GotoState,
        True,
    )
    assert resolve("goto") is seed  # a name's first entry is the seed family's
    assert not any(
        resolve(name, family).goal for name in ("avoid", "follow", "guard") for family in ("seed", "improved")
    )
    assert seed.window is not None and better.window is None  # the seed's avoid window; the improved has none


def test_a_goal_is_required_exactly_by_an_entry_that_steers_to_one() -> None:
    scan = SimpleNamespace(ranges=np.full(360, 2.0), angle_increment=2 * math.pi / 360, angle_min=-math.pi)
    goto, avoid = resolve("goto", "improved"), resolve("avoid", "improved")
    with pytest.raises(LD19ValueError, match=r"^behaviour 'goto' steers to a goal"):
        goto.step(scan, None, 0.0, goto.defaults())
    with pytest.raises(LD19ValueError, match=r"^behaviour 'avoid' takes no goal"):
        avoid.step(scan, None, 0.0, avoid.defaults(), (1.0, 0.0))
    twist, state = goto.step(scan, None, 0.0, goto.defaults(), (1.0, 0.0))
    assert isinstance(state, improved.GotoState) and twist.linear_x >= 0
    with pytest.raises(LD19TypeError, match=r"^goal must be a bool"):
        BehaviourEntry("g", "mine", improved.goto, improved.Params, goal=1)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("goal", "error", "message"),
    [
        ("1,2", LD19TypeError, r"^goal must be two real numbers"),
        ((1.0,), LD19TypeError, r"^goal must be two real numbers \(x, y in m\), got 1"),
        ((1.0, math.nan), LD19ValueError, r"^goal\[1\]=nan must be a finite number \(m\)"),
        ((True, 1.0), LD19TypeError, r"^goal\[0\] must be a real number"),
    ],
)
def test_a_goal_is_two_finite_numbers(goal: object, error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        goal_point(goal)
    with pytest.raises(error, match=message):
        run(room("default"), "goto", goal=goal, seconds=0.1)  # type: ignore[arg-type]


def test_the_robot_frame_of_a_world_point() -> None:
    assert robot_frame((1.0, 2.0), (1.0, 1.0, math.pi / 2)) == pytest.approx((1.0, 0.0))  # ahead of a robot facing +y
    assert robot_frame((0.0, 1.0), (1.0, 1.0, math.pi / 2)) == pytest.approx((0.0, 1.0))  # on its left
    assert goal_point([np.float32(1.5), 2]) == (1.5, 2.0)


def test_run_without_a_goal_for_goto_or_with_one_for_avoid_is_refused() -> None:
    with pytest.raises(LD19ValueError, match="steers to a goal"):
        run(room("default"), "goto", seconds=0.1)
    with pytest.raises(LD19ValueError, match="takes no goal"):
        run(room("default"), "avoid", goal=(1.0, 0.0), seconds=0.1)


@pytest.mark.parametrize("family", ["seed", "improved"])
def test_run_drives_goto_to_a_world_goal_and_ends_there(family: str) -> None:
    goal = (1.5, 0.5)  # m, world frame of the default room: clear of its box and pillar
    told: list[tuple[float, float, str]] = []
    r = run(room("default"), "goto", family=family, goal=goal, seconds=60.0, progress=lambda *a: told.append(a))
    end = r.path[-1]
    assert told[-1] == (r.seconds, r.seconds, "goto")  # a progress bar is told it is done at the early end
    assert r.state.reached and r.collision_count == 0
    assert math.hypot(goal[0] - end[0], goal[1] - end[1]) <= r.params.goal_tolerance + 0.05
    assert r.seconds < 30.0 and len(r.times) == len(r.path) == len(r.commands)  # ended early, arrays cut together
    summary = r.summary()
    assert summary["goal_xy"] == [1.5, 0.5] and summary["goal_reached"] and not summary["goal_unreachable"]


def test_run_turns_goto_round_to_a_goal_behind() -> None:
    r = run(room("default"), "goto", family="improved", goal=(-1.5, -0.5), seconds=60.0)
    assert r.state.reached and r.collision_count == 0 and r.path[-1, 0] < -1.2


def test_an_emulated_robot_drives_to_its_goal_and_stands() -> None:
    sensor = DrivenLD19(room("default"), "goto", goal=(1.2, -0.4), seed=1, keep_truth=False)
    while not getattr(sensor.state, "reached", False):
        assert sensor.time < 40.0, "goto did not reach its goal within 40 simulated s"
        sensor.advance(0.1)
    x, y, _ = sensor.robot_pose
    assert math.hypot(1.2 - x, -0.4 - y) <= 0.2
    for _ in range(10):  # reached: the base stands
        sensor.advance(0.1)
    assert sensor.robot_pose[:2] == pytest.approx((x, y), abs=0.03)
    with pytest.raises(LD19ValueError, match="steers to a goal"):
        DrivenLD19(room("default"), "goto")
