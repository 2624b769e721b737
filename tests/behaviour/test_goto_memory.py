"""Improved goto's memory: the dead-reckoned yaw, the robot placed at the goal, the spot it is held in, the costs
of the spots it was trapped in, and goto marking a spot it is held in."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from behaviours import improved
from behaviours.improved import goto_memory as memory
from behaviours.improved.goto import ESCAPE_MAX


def test_the_yaw_follows_the_command_within_the_rate_limit() -> None:
    # From rest, a command of 2 rad/s at 8 rad/s^2: 0.25 s to reach it (0.25 rad turned), then 2 rad/s.
    yaw, rate = memory.turned(0.0, 0.0, 1.0, 1.5, 2.0, 8.0)
    assert rate == pytest.approx(2.0)
    assert yaw == pytest.approx(0.25 + 2.0 * 0.25)
    # A reversal slows down at the same limit: from 2 to -2 rad/s takes 0.5 s, the yaw turning back after 0.25 s.
    yaw, rate = memory.turned(0.0, 2.0, 0.0, 0.25, -2.0, 8.0)
    assert rate == pytest.approx(0.0) and yaw == pytest.approx(0.25)
    assert memory.turned(0.3, 1.0, None, 5.0, 2.0, 8.0) == (0.3, 1.0)  # the first call: nothing turned yet


def test_the_robot_is_placed_in_the_goals_frame() -> None:
    # The goal 2 m ahead: the robot 2 m behind it along the frame's x axis (yaw 0) or its y axis (yaw pi/2).
    assert memory.place(0.0, 2.0, 0.0) == pytest.approx((-2.0, 0.0))
    assert memory.place(math.pi / 2, 2.0, 0.0) == pytest.approx((0.0, -2.0))
    # Seen from a robot turned by pi/2, a goal 1 m to its right is at +x of the ground frame.
    assert memory.place(math.pi / 2, 0.0, -1.0) == pytest.approx((-1.0, 0.0))


def test_a_spot_holds_the_robot_until_it_leaves_and_traps_it_after_hold_seconds() -> None:
    spot, trapped = memory.held(None, 1.0, 1.0, 0.0)
    assert spot == (1.0, 1.0, 0.0) and not trapped
    spot, trapped = memory.held(spot, 1.0 + memory.SPOT * 0.9, 1.0, memory.HOLD)
    assert spot == (1.0, 1.0, 0.0) and not trapped  # still in it, not yet too long
    again, trapped = memory.held(spot, 1.1, 1.0, memory.HOLD + 0.1)
    assert trapped and again == (1.1, 1.0, memory.HOLD + 0.1)  # begins again where it was trapped
    moved, trapped = memory.held(spot, 1.0 + memory.SPOT * 1.1, 1.0, memory.HOLD + 0.1)
    assert not trapped and moved == (1.0 + memory.SPOT * 1.1, 1.0, memory.HOLD + 0.1)


def test_a_trapped_spot_costs_the_headings_that_lead_back_to_it() -> None:
    # The goal 3 m ahead, a trap marked 1 m ahead (2 m short of the goal, yaw 0): points on it cost the most.
    px, py = np.array([1.0, 1.0 + memory.TRAP_REACH / 2, 1.0, 2.5]), np.array([0.0, 0.0, memory.TRAP_REACH, 0.0])
    cost = memory.trap_cost(((-2.0, 0.0),), 0.0, 3.0, 0.0, px, py)
    assert cost is not None
    assert cost == pytest.approx([memory.TRAP_COST, memory.TRAP_COST / 2, 0.0, 0.0])
    assert memory.trap_cost((), 0.0, 3.0, 0.0, px, py) is None
    # The same trap seen from a robot turned by pi/2 (the goal now 3 m to its right): 1 m to its right.
    cost = memory.trap_cost(((-2.0, 0.0),), math.pi / 2, 0.0, -3.0, np.array([0.0]), np.array([-1.0]))
    assert cost == pytest.approx([memory.TRAP_COST])


def enclosed() -> SimpleNamespace:
    """A 360-bin LaserScan from -pi of a robot shut in a ring 0.3 m round it (the same scan however it turns)."""
    return SimpleNamespace(
        ranges=np.full(360, 0.3), angle_increment=2 * math.pi / 360, angle_min=-math.pi, scan_time=0.1
    )


def shut_in(seconds: float) -> list[improved.GotoState]:
    """goto's states, every 0.1 s for ``seconds`` s, shut in :func:`enclosed`, the goal 3 m away on the ground: in
    the robot frame it turns back as the robot turns (a base turning as its commands say: the test's base is the
    model of the first test)."""
    params, state, out = improved.Params(footprint_radius=0.2, margin=0.02), None, []
    for k in range(round(seconds / 0.1)):
        yaw = 0.0
        if state is not None:
            yaw, _ = memory.turned(state.yaw, state.turn, state.time, 0.1 * k, state.command.angular_z, 8.0)
        goal = (3.0 * math.cos(-yaw), 3.0 * math.sin(-yaw))
        _, state = improved.goto(enclosed(), state, now=0.1 * k, goal=goal, params=params)
        out.append(state)
    return out


def test_goto_held_in_one_spot_marks_it_and_escapes_for_a_while() -> None:
    states = shut_in(memory.HOLD + ESCAPE_MAX + 1.0)
    first = next(k for k, s in enumerate(states) if s.traps)
    assert memory.HOLD < 0.1 * first <= memory.HOLD + 0.2
    assert len(states[first].traps) == 1 and states[first].traps[0] == pytest.approx((-3.0, 0.0), abs=1e-9)
    assert states[first].mode == "escape" and states[first].since == pytest.approx(0.1 * first)
    # Shut in, it cannot get ESCAPE_OUT away: escaping ends after ESCAPE_MAX s, and it seeks again.
    modes, escaping = [s.mode for s in states[first:]], round(ESCAPE_MAX / 0.1)
    assert modes[:escaping] == ["escape"] * escaping
    assert modes[-1] != "escape"
    assert len(states[-1].traps) == 1


def test_the_traps_are_bounded() -> None:
    states = shut_in((memory.HOLD + 0.2) * (memory.TRAPS + 3))
    assert len(states[-1].traps) == memory.TRAPS
