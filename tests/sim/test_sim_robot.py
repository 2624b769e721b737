"""Robot base: kinematics (straight line, turning circle, limits) and footprint collisions."""

from __future__ import annotations

import math

import pytest

from ld19.sim import World, room
from ld19.sim.robot import Collider, Robot, RobotConfig, body_displacement, compose


def _open_world() -> World:
    return World().add_rect_room(-50, -50, 50, 50)


def test_straight_line_reaches_speed_within_the_acceleration_limit() -> None:
    cfg = RobotConfig(max_linear_accel=1.0)
    bot = Robot(_open_world(), (0.0, 0.0, 0.0), cfg)
    bot.command(0.3, 0.0)
    bot.step(0.1)
    assert bot.velocity[0] == pytest.approx(0.1)  # 1 m/s^2 for 0.1 s
    bot.step(1.9)
    # 0.3 m/s after 0.3 s: 0.045 m while accelerating, then 1.7 s at 0.3 m/s
    assert bot.pose[0] == pytest.approx(0.045 + 0.3 * 1.7, abs=2e-3)
    assert bot.pose[1] == pytest.approx(0.0, abs=1e-12)
    assert bot.distance == pytest.approx(bot.pose[0])
    assert not bot.collisions


def test_turning_circle_radius_is_v_over_w() -> None:
    bot = Robot(_open_world(), (0.0, 0.0, 0.0), RobotConfig(max_linear_accel=100.0, max_angular_accel=1000.0))
    bot.command(0.2, 1.0)
    bot.step(0.05)
    centre = (bot.pose[0] - 0.2 * math.sin(bot.pose[2]), bot.pose[1] + 0.2 * math.cos(bot.pose[2]))
    for _ in range(20):
        bot.step(0.3)
        assert math.hypot(bot.pose[0] - centre[0], bot.pose[1] - centre[1]) == pytest.approx(0.2, abs=1e-6)
    assert centre[0] == pytest.approx(0.0, abs=2e-3)
    assert centre[1] == pytest.approx(0.2, abs=2e-3)


def test_exact_displacement_and_compose() -> None:
    bx, by, a = body_displacement(0.2, 0.0, 1.0, math.pi)
    assert (bx, by, a) == pytest.approx((0.0, 0.4, math.pi), abs=1e-12)  # half a circle of radius 0.2
    assert compose((1.0, 2.0, math.pi / 2), (0.1, 0.0, 0.0)) == pytest.approx((1.0, 2.1, math.pi / 2))


def test_commands_are_clamped_and_diff_drive_ignores_linear_y() -> None:
    bot = Robot(_open_world(), (0.0, 0.0, 0.0), RobotConfig(max_linear=0.35, max_angular=2.5))
    bot.command(5.0, -9.0, linear_y=1.0)
    bot.step(3.0)
    assert bot.velocity == pytest.approx((0.35, 0.0, -2.5))
    holo = Robot(_open_world(), (0.0, 0.0, 0.0), RobotConfig(drive="mecanum"))
    holo.command(0.0, 0.0, linear_y=0.2)
    holo.step(2.0)
    assert holo.pose[0] == pytest.approx(0.0, abs=1e-12)
    assert holo.pose[1] > 0.3


def test_config_validation() -> None:
    with pytest.raises(ValueError, match="footprint_radius"):
        RobotConfig(footprint_radius=0.0)
    with pytest.raises(ValueError, match="drive"):
        RobotConfig(drive="tank")  # type: ignore[arg-type]
    # the one rule: a wrong type is a TypeError, a wrong value a ValueError, both naming the field and its unit
    with pytest.raises(TypeError, match=r"max_linear must be a real number \(m/s\), got str"):
        RobotConfig(max_linear="fast")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"dt=inf is out of range: expected a finite number in \(0, inf\) \(s\)"):
        RobotConfig(dt=math.inf)
    with pytest.raises(TypeError, match="mount must be an"):
        RobotConfig(mount=(0.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"mount\[2\]=nan"):
        RobotConfig(mount=(0.0, 0.0, math.nan))


def test_driving_into_a_wall_stops_at_contact_and_counts_once() -> None:
    bot = Robot(room("default"), (0.0, 0.0, 0.0), RobotConfig(footprint_radius=0.1))
    bot.command(0.3, 0.0)
    bot.step(12.0)
    assert bot.pose[0] == pytest.approx(2.4, abs=1e-3)  # the wall at x = 2.5, the footprint's edge touching it
    assert bot.pose[0] <= 2.4
    assert len(bot.collisions) == 1
    hit = bot.collisions[0]
    assert (hit.contact_x, hit.contact_y) == pytest.approx((2.5, 0.0), abs=1e-3)
    assert 8.0 < hit.time < 8.3  # 2.4 m at 0.3 m/s after a 0.3 s ramp
    assert bot.contact_time > 3.5
    bot.command(-0.2, 0.0)  # backing away ends the contact; driving in again is a second one
    bot.step(1.0)
    assert not bot.in_contact
    bot.command(0.3, 0.0)
    bot.step(2.0)
    assert len(bot.collisions) == 2


def test_circle_contact_and_sliding_along_a_wall() -> None:
    world = World().add_rect_room(-5, -5, 5, 5).add_circle(1.0, 0.0, 0.2)
    bot = Robot(world, (0.0, 0.0, 0.0), RobotConfig(footprint_radius=0.1))
    bot.command(0.3, 0.0)
    bot.step(6.0)
    assert bot.pose[0] == pytest.approx(0.7, abs=1e-3)
    assert Collider(world).clearance(*bot.pose[:2]) == pytest.approx(0.1, abs=1e-3)
    assert len(bot.collisions) == 1
    slide = Robot(room("default"), (2.0, 0.0, 0.3), RobotConfig(footprint_radius=0.1))
    slide.command(0.3, 0.0)
    slide.step(8.0)
    assert slide.pose[0] <= 2.4 + 1e-9
    assert slide.pose[1] > 0.15  # kept moving along the wall instead of sticking where it hit


def test_a_target_moving_onto_the_robot_does_not_trap_it() -> None:
    world = _open_world()
    target = world.add_target(0.15, 0.0, radius=0.1)
    bot = Robot(world, (0.0, 0.0, 0.0), RobotConfig(footprint_radius=0.1))
    bot.command(-0.2, 0.0)
    bot.step(1.0)
    assert bot.pose[0] < -0.1
    assert math.hypot(target.x - bot.pose[0], target.y) > 0.2
