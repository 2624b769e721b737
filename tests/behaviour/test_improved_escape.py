"""improved.avoid in closed loop where its earlier version stayed trapped: thin-pole room 12 with a 0.45 m
footprint, where it kept trying a gap and giving it up for 17.75 s inside one 0.5 m circle."""

from __future__ import annotations

import pytest

from behaviours.improved import Params
from ld19.sim import pole_room
from ld19.sim.loop import run
from ld19.sim.metrics import trapped_seconds
from ld19.sim.robot import RobotConfig


@pytest.mark.slow
def test_improved_avoid_leaves_the_pocket_of_pole_room_12() -> None:
    robot = RobotConfig(footprint_radius=0.45)
    res = run(pole_room(12), "avoid", family="improved", params=Params(footprint_radius=0.45), robot=robot, seconds=60)
    assert res.collision_count == 0
    assert trapped_seconds(res.times, res.path[:, :2]) <= 15.0
    assert res.distance > 0.85 * 0.2 * 60  # and it keeps moving: over 85 % of speed x time
