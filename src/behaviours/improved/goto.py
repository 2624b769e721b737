"""Improved go-to-goal: a bug algorithm over a footprint-aware free-travel histogram, with boundary following.

Frames and units: robot frame REP-103 (x forward, y left, rad CCW; the goal too); m, m/s, rad/s, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Final, Literal

import numpy as np
import numpy.typing as npt

from ..checks import point
from ..checks import state as checked_state
from ..inputs import check_now
from ..twist import STOP, Twist
from .geometry import (
    Cloud,
    cloud,
    free_travel_ahead,
    free_travel_along,
    free_travel_around,
    ramp,
    shape,
    step_time,
    wrap_angle,
)
from .goto_gaps import detours
from .goto_memory import TRAPS, Spot, Traps, held, place, trap_cost, turned
from .params import Params, checked_params

__all__ = ["HEADINGS", "GotoState", "goto"]

F64 = npt.NDArray[np.float64]

HEADINGS: Final = np.linspace(-math.pi, math.pi, 120, endpoint=False)
"""The candidate headings (rad, robot frame): every 3 degrees around the whole circle."""
_COS, _SIN, _ABS = np.cos(HEADINGS), np.sin(HEADINGS), np.abs(HEADINGS)

HORIZON: Final = 4.0
"""m: the path estimates look this far along each heading (a third of the LD19's range)."""
STALL: Final = 3.0
"""s: seeking turns to boundary following when it has not come :data:`PROGRESS` nearer the goal for this long (a
local minimum: a dead end, a U-trap, a wall across the way, a gap it keeps trying and giving up)."""
DEAD_END: Final = 0.05
"""m: when no heading with free travel leads this much nearer the goal (a dead end), seeking turns to boundary
following at once."""
PROGRESS: Final = 0.25
"""m: how much nearer the goal counts as progress."""
FOLLOW_MAX: Final = 15.0
"""s: boundary following that has not ended by then gives up; the next one goes round the other way."""
FOLLOW_AWAY: Final = 2.5
"""m: boundary following that takes the robot this much farther from the goal than it was before gives up too
(in a field of obstacles the boundary it follows can lead back the way it came)."""
LEAVE: Final = 0.3
"""m: boundary following ends when the robot is this much nearer the goal than it was before it began
(``GotoState.best``)."""
HUG: Final = 0.35
"""m: boundary following takes the first heading, from the wanted one round away from the obstacle, with this
much free travel."""
WALL_WINDOW: Final = math.radians(60.0)
"""rad: boundary following keeps to the obstacle it follows: the nearest return within this of the last one's
bearing (the side of the robot is no guide while it turns on the spot)."""
HUG_GAP: Final = 0.1
"""m: boundary following keeps the nearest return this far beyond ``clearance``."""
HUG_GAIN: Final = 3.0
"""rad per m of distance error: how far boundary following turns from the tangent (at most 45 degrees)."""
GOAL_DEPTH: Final = 0.4
"""m: a goal hidden behind returns (every return toward it nearer than it) that lie within ``clearance`` plus this
of it is taken to be inside an obstacle."""
INSIDE_RANGE: Final = 1.5
"""m: a goal is only judged inside an obstacle from this near (farther, a scan taken while turning is skewed
by more than the judgement's margins)."""
HOLE: Final = math.radians(3.0)
"""rad: the returns hiding a goal must leave no wider hole in its disc's angle (a missing return is no wall)."""
STOP_NEAR: Final = 0.05
"""m: a goal inside an obstacle is given up (the robot stops, ``unreachable``) once the free travel toward it is
at most this: the robot is at the safe point nearest the goal along its approach."""

MOVING: Final = 0.1
"""m: a heading with no more free travel than this is not driven along (seeking turns to the freest one)."""
ESCAPE_LOOK: Final = 1.5
"""m: escaping, the robot drives along the heading nearest straight on (``turn_cost`` per rad) among the freest,
free travel counted up to this."""
ESCAPE_MAX: Final = 5.0
"""s: escaping ends when the robot has left the spot it was trapped in, or after this long."""

Mode = Literal["seek", "follow", "escape"]

_DEFAULT = Params()


@dataclass(frozen=True, slots=True)
class GotoState:
    """Goto's memory; ``GotoState()`` (or ``None``) is the state on entering.

    Attributes
    ----------
    heading
        the heading chosen by the last call (rad, robot frame at ``time``).
    command
        the last command returned (what the base is executing).
    time
        ``now`` of the last call (s), ``None`` before the first.
    mode
        ``"seek"`` (toward the goal through the best gap), ``"follow"`` (round an obstacle's boundary) or
        ``"escape"`` (out of a spot it was trapped in, along the freest way).
    side
        the way boundary following goes round, ``+1`` counter-clockwise (the obstacle on the right), ``-1``
        clockwise; when not following, the next one's (after one that gave up), or 0: the way seeking turns.
    best
        while following, the least distance to the goal in the stretch without progress that began it (m;
        the hit point of Bug2).
    closest
        the least distance to the goal since the last progress (m).
    since
        ``now`` of the last progress (s; see :data:`PROGRESS`), or when following began.
    wall
        while following, the bearing of the return followed at the last call (rad, robot frame at ``time``).
    distance
        the goal's distance at the last call (m).
    reached
        the goal was within ``goal_tolerance`` at the last call (the twist was zero).
    unreachable
        the goal is inside an obstacle and the robot stopped at the safe point nearest it.
    yaw
        the base's turn since the first call (rad; the commands' turn rates over time): with the goal it places
        the robot in a frame fixed to the ground at the goal (:mod:`~behaviours.improved.goto_memory`).
    turn
        the base's turn rate at the last call (rad/s): it follows the commands within ``angular_accel``.
    spot
        where (x, y m in that frame) and when (s) the robot came to the spot it is held in, ``None`` before.
    traps
        the spots it was trapped in (x, y m in that frame), at most :data:`~behaviours.improved.goto_memory.TRAPS`,
        the most recent last.
    """

    heading: float = 0.0
    command: Twist = STOP
    time: float | None = None
    mode: Mode = "seek"
    side: int = 0
    best: float = math.inf
    closest: float = math.inf
    since: float | None = None
    wall: float | None = None
    distance: float = math.inf
    reached: bool = False
    unreachable: bool = False
    yaw: float = 0.0
    turn: float = 0.0
    spot: Spot | None = None
    traps: Traps = ()


def goto(
    scan: Any, state: GotoState | None = None, *, now: float, goal: Any, params: Params | None = None
) -> tuple[Twist, GotoState]:
    """One step toward ``goal`` (x, y m, robot frame at this scan): return ``(twist, new_state)``; pure.

    Algorithm (a bug algorithm over a free-travel histogram): for every heading of :data:`HEADINGS` the free
    travel of a disc of radius ``clearance`` (``footprint_radius + margin``, exactly: a gap with a centimetre to
    spare is open) is computed as for improved avoid. Seeking, each heading is worth the distance from the goal of
    its free travel's point nearest the goal (at most :data:`HORIZON` along it), plus, when its free travel ends
    short of that point, the sideways detour round what blocks it (about a pole's width, a pocket's or a U's
    depth: :func:`~behaviours.improved.goto_gaps.detours`) and what the spots it was trapped in cost
    (:func:`~behaviours.improved.goto_memory.trap_cost`): the robot turns to the heading of least worth plus
    ``turn_cost * |h|`` and ``hold_cost`` per rad
    from the last choice. When no heading leads :data:`DEAD_END` nearer the goal, or it has not come
    :data:`PROGRESS` nearer for :data:`STALL` s (a local minimum: a dead end, a U-trap, a wall across the way), it
    follows the boundary, round the side nearer an open heading: along the tangent of the nearest return on that
    side at ``clearance + HUG_GAP``, or the first heading from there away from the obstacle with :data:`HUG` m of
    free travel. It seeks again once it is :data:`LEAVE` nearer the goal than it had been before (as Bug2 leaves
    an obstacle), or gives up after :data:`FOLLOW_MAX` s without progress or :data:`FOLLOW_AWAY` m farther (the
    next time round the other way).

    Memory (:mod:`~behaviours.improved.goto_memory`): the robot is placed in a frame fixed at the goal by the yaw
    its commands turned it; held within :data:`~behaviours.improved.goto_memory.SPOT` of one spot for
    :data:`~behaviours.improved.goto_memory.HOLD` s (a pocket it turns in, a gap it keeps trying), it marks the
    spot (at most :data:`~behaviours.improved.goto_memory.TRAPS`), gives up its way (a boundary following: the
    next goes round the other way) and escapes along the freest heading until it has left the spot, or for
    :data:`ESCAPE_MAX` s; then it seeks again, the marked spots costing the headings that lead back to them.

    Goal: within ``goal_tolerance`` the twist is zero and ``reached`` is set. A goal inside an obstacle (judged
    from :data:`INSIDE_RANGE` m: hidden behind returns within ``clearance + GOAL_DEPTH`` of it, or within
    ``clearance`` of one) is approached until the free travel toward it is :data:`STOP_NEAR` or less; then the
    twist is zero and ``unreachable`` set (a goal judged so at the end of a wall it could have gone round is given
    up too: the judgement is a reactive one).

    The command turns at ``heading_gain * h`` and drives at ``max_speed * ramp(f) * max(0, cos h)``, ``f`` the
    lesser of the free travel along ``h`` and straight ahead (a disc of ``clearance``; each return grown by the
    scan's skew for the latter, as improved avoid's), slowed to ``distance_gain * distance`` near the goal; then
    limited and rate-limited (:func:`~behaviours.improved.geometry.shape`).

    Guarantees: ``0 <= linear_x <= max_speed``, ``|angular_z| <= max_turn_rate``; no forward command when a return
    lies within ``clearance`` straight ahead; a zero twist at the goal. ``params`` ``None`` means the defaults;
    ``goal`` must be two finite numbers, ``now`` finite; the state is frozen and of bounded size.
    """
    now = check_now(now)
    params = _DEFAULT if params is None else checked_params(params)
    st = checked_state(state, GotoState)
    gx, gy = point("goal", goal)
    dt = step_time(st.time, now, params)
    d, b = math.hypot(gx, gy), math.atan2(gy, gx)
    memory, trapped = _remember(st, gx, gy, now, params.angular_accel)
    if d <= params.goal_tolerance:
        return STOP, GotoState(0.0, STOP, now, "seek", st.side, distance=d, reached=True, yaw=memory[0])
    c = cloud(scan)
    if c.x.size == 0:
        twist = shape(st.command, STOP, dt, params)
        return twist, _state(st, 0.0, twist, now, d, st.wall, memory)
    held_heading = wrap_angle(st.heading - st.command.angular_z * dt)
    free = free_travel_around(c, HEADINGS, params.clearance, table=(_COS, _SIN))[0]
    if _inside(c, gx, gy, d, b, params) and free_travel_along(c, gx / d, gy / d, params.clearance) <= STOP_NEAR:
        return STOP, _state(st, b, STOP, now, d, st.wall, memory, unreachable=True)
    off = np.abs(np.mod(HEADINGS - held_heading + math.pi, 2.0 * math.pi) - math.pi)  # from the held heading (rad)
    along = d * (_COS * math.cos(b) + _SIN * math.sin(b))  # the goal's distance along each heading (m)
    value, reach = _estimates(free, d, along)
    cost = trap_cost(memory[3], memory[0], gx, gy, reach * _COS, reach * _SIN)
    worth = value + detours(free, along, HORIZON)
    seeking = _seek(free, worth if cost is None else worth + cost, off, params)
    new = _mode(st, now, d, b, _side(free, d, b, seeking), _dead_end(free, value, d), memory[2], trapped)
    wall = None
    if new.mode == "seek":
        heading = seeking
    elif new.mode == "escape":
        heading = _escape(free, off, params)
    else:
        carried = None if st.wall is None or st.mode != "follow" else wrap_angle(st.wall - st.command.angular_z * dt)
        heading, wall = _hug(c, free, new.side, carried, params)
    twist = shape(st.command, _command(c, free, heading, d, st.command, params), dt, params)
    return twist, _state(new, heading, twist, now, d, wall, memory)


Memory = tuple[float, float, Spot, Traps]
"""What :class:`GotoState` keeps of the robot's way: its ``yaw``, ``turn``, ``spot`` and ``traps``."""


def _remember(st: GotoState, gx: float, gy: float, now: float, accel: float) -> tuple[Memory, bool]:
    """The yaw (rad), turn rate (rad/s; the base's, ``accel`` rad/s^2 its rate limit), spot and traps after this
    call at ``now`` (s), the goal at (``gx``, ``gy``) m, and whether the robot is trapped in its spot now
    (:func:`~behaviours.improved.goto_memory.held`; the spot is then marked)."""
    yaw, turn = turned(st.yaw, st.turn, st.time, now, st.command.angular_z, accel)
    x, y = place(yaw, gx, gy)
    spot, trapped = held(st.spot, x, y, now)
    traps = (*st.traps[1 - TRAPS :], (x, y)) if trapped else st.traps
    return (yaw, turn, spot, traps), trapped


def _state(
    st: GotoState,
    heading: float,
    command: Twist,
    now: float,
    d: float,
    wall: float | None,
    memory: Memory,
    unreachable: bool = False,
) -> GotoState:
    """``st`` with this call's heading (rad), command, time (s), distance (m), followed return's bearing (rad) and
    ``memory`` (not :func:`dataclasses.replace`, which costs more than the rest of the state's handling)."""
    return GotoState(
        heading, command, now, st.mode, st.side, st.best, st.closest, st.since, wall, d, False, unreachable, *memory
    )


def _estimates(free: F64, d: float, along: F64) -> tuple[F64, F64]:
    """Per heading: how far from the goal (m; ``d`` m away, ``along`` m along each heading) the robot would get
    along it, at the point of its free travel (at most :data:`HORIZON`) nearest the goal; and that point's
    distance along it (m)."""
    reach: F64 = np.minimum(np.minimum(free, HORIZON), np.maximum(along, 0.0))
    out: F64 = np.sqrt(np.maximum(d * d - 2.0 * reach * along + reach * reach, 0.0))
    return out, reach


def _dead_end(free: F64, value: F64, d: float) -> bool:
    """Whether no heading with more than :data:`MOVING` of free travel ``free`` (m) leads more than
    :data:`DEAD_END` nearer a goal ``d`` m away (``value``: :func:`_estimates`)."""
    return not np.any((free > MOVING) & (value < d - DEAD_END))


def _mode(st: GotoState, now: float, d: float, b: float, way: int, dead: bool, spot: Spot, trapped: bool) -> GotoState:
    """A state with this call's mode, side, best, closest and since (:class:`GotoState`; :func:`_state` fills in
    the rest), for a goal ``d`` m away at bearing ``b`` rad, ``way`` the side a boundary following begun now
    would take (:func:`_side`), ``dead`` whether no heading leads :data:`DEAD_END` nearer the goal, ``spot`` the
    robot's (:class:`GotoState`) and ``trapped`` whether it is trapped in it now: then it escapes (a boundary
    following given up, the next the other way) until it has left that spot (the spot began after the escape did)
    or for :data:`ESCAPE_MAX` s."""
    if trapped:
        side = -st.side if st.mode == "follow" else st.side
        return GotoState(mode="escape", side=side, best=min(st.best, d), closest=d, since=now)
    if st.mode == "escape":
        if st.since is not None and st.since <= now <= st.since + ESCAPE_MAX and spot[2] <= st.since:
            return GotoState(mode="escape", side=st.side, best=st.best, closest=min(st.closest, d), since=st.since)
        return GotoState(mode="seek", side=st.side, best=st.best, closest=d, since=now)
    since = now if st.since is None or d < st.closest - PROGRESS else st.since
    closest = d if since == now else st.closest
    if st.mode == "follow":
        if d < st.best - LEAVE:
            return GotoState(mode="seek", side=0, best=st.best, closest=d, since=now)
        if now - since > FOLLOW_MAX or now < since or d > st.best + FOLLOW_AWAY:  # the next goes the other way
            return GotoState(mode="seek", side=-st.side, best=st.best, closest=d, since=now)
        return GotoState(mode="follow", side=st.side, best=st.best, closest=closest, since=since)
    if dead or now - since > STALL or now < since:
        side = st.side or way
        return GotoState(mode="follow", side=side, best=min(st.closest, d), closest=d, since=now)
    return GotoState(mode="seek", side=st.side, best=st.best, closest=closest, since=since)


def _side(free: F64, d: float, b: float, seeking: float) -> int:
    """The way round an obstacle between the robot and a goal ``d`` m away at bearing ``b`` rad: +1
    (counter-clockwise, the obstacle on the right) when the nearest heading to the goal's left that is open (free
    travel of ``min(HORIZON, d)``) is nearer the goal's bearing than the nearest to its right, else -1; with no
    open heading, the side of the ``seeking`` heading (rad)."""
    rel = np.mod(HEADINGS - b + math.pi, 2.0 * math.pi) - math.pi
    open_ = free >= min(HORIZON, d)
    if not open_.any():
        return 1 if wrap_angle(seeking - b) >= 0 else -1
    left = float(np.min(np.where(open_ & (rel >= 0), rel, math.inf)))
    right = float(np.min(np.where(open_ & (rel <= 0), -rel, math.inf)))
    return 1 if left <= right else -1


def _seek(free: F64, value: F64, off: F64, params: Params) -> float:
    """The seeking heading (rad): the least path estimate plus ``turn_cost`` per rad of turn and ``hold_cost`` per
    rad ``off`` the held heading, among the headings with more than :data:`MOVING` of free travel; the freest
    heading when none has."""
    moving = free > MOVING
    if not moving.any():
        return float(HEADINGS[int(np.argmax(free))])
    score = value + params.turn_cost * _ABS + params.hold_cost * off
    return float(HEADINGS[int(np.argmin(np.where(moving, score, math.inf)))])


def _escape(free: F64, off: F64, params: Params) -> float:
    """The escaping heading (rad): the most free travel ``free`` (m, counted up to :data:`ESCAPE_LOOK`) less
    ``turn_cost`` per rad of turn and ``hold_cost`` per rad ``off`` the held heading."""
    score = np.minimum(free, ESCAPE_LOOK) - params.turn_cost * _ABS - params.hold_cost * off
    return float(HEADINGS[int(np.argmax(score))])


def _hug(c: Cloud, free: F64, side: int, wall: float | None, params: Params) -> tuple[float, float]:
    """Boundary following's heading (rad) and the bearing of the return it follows (rad), going round with the
    obstacle on the right (``side`` +1; mirrored for -1). The followed return is the nearest within
    :data:`WALL_WINDOW` of ``wall`` (the last one's bearing, carried into this frame), else the nearest on the
    right (anywhere when none is). The heading is along its tangent, turned toward it when it is farther than
    ``clearance + HUG_GAP`` and away when nearer (:data:`HUG_GAIN`); if that heading has less than :data:`HUG` m
    of free travel, the first heading counter-clockwise from it that has; the freest when none."""
    near = np.zeros(c.x.size, dtype=bool) if wall is None else np.abs(_wrap_all(c.angle - wall)) <= WALL_WINDOW
    if not near.any():
        near = c.angle * side <= 0.0
    k = int(np.argmin(np.where(near, c.range, np.inf))) if near.any() else int(np.argmin(c.range))
    error = min(max(HUG_GAIN * (float(c.range[k]) - params.clearance - HUG_GAP), -math.pi / 4), math.pi / 4)
    want = float(c.angle[k]) + side * (math.pi / 2 - error)
    order = np.where(free >= HUG, np.mod(side * (HEADINGS - want) + math.pi / 120, 2 * math.pi), math.inf)
    if not np.isfinite(order).any():
        return float(HEADINGS[int(np.argmax(free))]), float(c.angle[k])
    return float(HEADINGS[int(np.argmin(order))]), float(c.angle[k])


def _command(c: Cloud, free: F64, heading: float, d: float, last: Twist, params: Params) -> Twist:
    """The wanted twist: turn toward ``heading`` (rad), drive as far as its free travel (``free`` per heading, m)
    and the free travel straight ahead (each return grown by the scan's skew) allow, slowing near the goal."""
    grown = params.clearance + c.range * abs(last.angular_z) * c.scan_time
    k = round((heading + math.pi) / (2 * math.pi) * HEADINGS.size) % HEADINGS.size
    travel = min(float(free[k]), free_travel_ahead(c, grown))
    v = params.max_speed * ramp(travel, params) * max(0.0, math.cos(heading))
    return Twist(min(v, params.distance_gain * d), params.heading_gain * heading)


def _inside(c: Cloud, gx: float, gy: float, d: float, b: float, params: Params) -> bool:
    """Whether the goal (``gx``, ``gy``) m, ``d`` m away at bearing ``b`` rad, looks inside an obstacle: within
    ``clearance`` of a return, or hidden (every return within the goal disc's angle nearer than the goal, and
    some) behind returns within ``clearance + GOAL_DEPTH`` of it."""
    if d > INSIDE_RANGE:
        return False
    q = float(np.min(np.hypot(c.x - gx, c.y - gy)))
    if q < params.clearance:
        return True
    if q >= params.clearance + GOAL_DEPTH:
        return False
    spread = math.asin(min(1.0, params.clearance / d))
    rel = _wrap_all(c.angle - b)
    toward = np.abs(rel) <= spread
    if not toward.any() or not np.all(c.range[toward] < d):
        return False
    edges = np.concatenate(([-spread], np.sort(rel[toward]), [spread]))
    return bool(np.max(np.diff(edges)) <= HOLE)  # covered: no hole the goal could be seen through


def _wrap_all(a: F64) -> F64:
    """Angles ``a`` (rad) wrapped to ``[-pi, pi)``."""
    out: F64 = (a + math.pi) % (2.0 * math.pi) - math.pi
    return out
