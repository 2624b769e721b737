"""Improved obstacle avoidance: a footprint-aware free-travel histogram over the whole field of view (VFH+-style).

Frames and units: robot frame REP-103 (x forward, y left, rad CCW); m, m/s, rad/s, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import kernels
from ..checks import state as checked_state
from ..inputs import check_now
from ..twist import STOP, Twist
from .geometry import (
    Bearings,
    cloud,
    ego,
    ego_all,
    free_travel_ahead,
    free_travel_around,
    ramp,
    shape,
    step_time,
    wrap_angle,
)
from .params import Params, checked_params

__all__ = ["HEADINGS", "AvoidState", "avoid"]

HEADINGS = np.linspace(-math.pi, math.pi, 120, endpoint=False)
"""The candidate headings (rad, robot frame): every 3 degrees around the whole circle."""

TRAIL_EVERY = 1.0
"""s between the samples of avoid's trail (where the robot has been, dead-reckoned from its own commands)."""
TRAIL_LENGTH = 8
"""samples kept in the trail: the last 8 s, the progress monitor's long window."""
QUICK_LENGTH = 6
"""samples (the last 5 s) of the progress monitor's short window, which also asks for little net displacement."""
QUICK_NET = 0.6
"""m: the short window means no progress when also its first and last samples are at most this far apart (driving
on at ``speed`` covers 1 m in it)."""
CONFINED = 0.5
"""m: a full trail (or a short window, see :data:`QUICK_NET`) no wider than twice this (its samples at most
``2 * CONFINED`` apart) means no progress."""
ESCAPE_DISTANCE = 1.0
"""m: an escape ends when the robot is this far from the centre of the area it was confined to."""
ESCAPE_CONE = math.radians(90.0)
"""rad: while escaping, only headings within this of the escape heading are chosen."""

SLACK = 0.03
"""m: headings are chosen for a disc this much wider than the one the drive check uses (three times the LD19's
range noise), so that a gap the noise makes passable in one scan and not in the next is not chosen at all."""
HOLD_BAND = math.radians(6.0)
"""rad: while the robot drives on (at least half ``speed``), the headings within this of the last choice (carried
into the new frame) are judged without :data:`SLACK`, so a gap being driven through is not given up when a side
comes within the slack."""

_DEFAULT = Params()
_TURN = np.abs(HEADINGS)
_TURN.flags.writeable = False  # a constant: |each heading| (rad), the turn it asks for


def _constant(values: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``values`` made read-only: a module's constant array."""
    values.flags.writeable = False
    return values


_TABLE = _constant(np.cos(HEADINGS)), _constant(np.sin(HEADINGS))  # the headings' cosines, sines (free_travel_around)


@dataclass(frozen=True, slots=True)
class AvoidState:
    """Avoid's memory; ``AvoidState()`` (or ``None``) is the state on entering.

    Attributes:
        heading: the heading chosen by the last call (rad, robot frame at ``time``).
        command: the last command returned (what the base is executing).
        time: ``now`` of the last call (s), ``None`` before the first.
        trail: where the robot was at the last :data:`TRAIL_LENGTH` samples, every :data:`TRAIL_EVERY` s
            (x, y in m, robot frame at ``time``; dead-reckoned from the commands), oldest first.
        sampled: ``now`` of the trail's newest sample (s), ``None`` before the first.
        escape: while escaping, ``(heading, x, y)``: the committed escape heading (rad) and the centre of the area
            being left (m), robot frame at ``time``; ``None`` otherwise.
        bearings: the last LaserScan's :class:`~behaviours.improved.geometry.Bearings` (a cache: the next scan of
            the same geometry takes its cosines and sines; not compared, nothing the behaviour decides hangs on it).
    """

    heading: float = 0.0
    command: Twist = STOP
    time: float | None = None
    trail: tuple[tuple[float, float], ...] = ()
    sampled: float | None = None
    escape: tuple[float, float, float] | None = None
    bearings: Bearings | None = field(default=None, compare=False, repr=False)


def avoid(
    scan: Any, state: AvoidState | None = None, *, now: float, params: Params = _DEFAULT
) -> tuple[Twist, AvoidState]:
    """One step of avoidance: return ``(twist, new_state)``; pure, reads no clock.

    Algorithm (a vector-field-histogram in the spirit of VFH+, with the histogram holding free travel rather than
    obstacle density, and a progress monitor with an escape mode): for every candidate heading (:data:`HEADINGS`,
    the whole 360 degrees) the free travel is how far a disc of radius ``footprint_radius + margin + SLACK`` can
    move straight along it before touching a return (without :data:`SLACK` within :data:`HOLD_BAND` of the last
    choice while driving on: hysteresis, as VFH+'s two thresholds). The chosen heading maximises ``min(free,
    lookahead) - turn_cost * |heading| - hold_cost * |heading - held|`` among the headings with more free travel
    than ``brake_distance`` (so that it can drive on at full speed), else among those with any, else among all;
    the held heading is the previous choice carried over to this frame using the last angular command.

    Progress monitor: the robot's trail (a sample every :data:`TRAIL_EVERY` s, dead-reckoned from its commands)
    covers the last :data:`TRAIL_LENGTH` s; when no two of its samples are more than ``2 * CONFINED`` apart, or
    sooner when no two of its last :data:`QUICK_LENGTH` (5 s) are and the first and last of those lie within
    :data:`QUICK_NET` (under 60 % of ``speed`` on average, which driving on never is), the robot has made no
    progress (a pocket, a dead end, a gap it keeps trying and giving up) and it commits to an escape: the
    heading, among those with free travel beyond ``brake_distance`` (else any), whose end point (at its free
    travel, at most ``lookahead``) lies farthest from the trail's centroid, i.e. the widest opening away from
    where it has been, often the way it came. While escaping, the held heading is the escape heading, weighted by
    ``escape_cost`` per rad instead of ``hold_cost``, and only headings within :data:`ESCAPE_CONE` of it are
    chosen; a new escape heading is chosen when none of them has more free travel than ``brake_distance``. The
    escape ends, and the trail starts again (so the monitor needs another window before it commits again), once
    the robot is :data:`ESCAPE_DISTANCE` from that centroid.

    The command turns toward the chosen heading (``heading_gain * heading``) and drives at ``cruise * ramp(free
    travel straight ahead) * max(0, cos heading)``, ``cruise`` being ``speed``, or ``max_speed`` while escaping
    (the way out is known to be open, and leaving at the limit shortens the time spent in the trap); for the
    travel straight ahead each return's radius is grown by ``range * |last angular_z| * scan_time``, the most the
    scan's own skew can have moved it while the robot turned; the command is then limited and rate-limited
    (:func:`behaviours.improved.geometry.shape`).

    Guarantees: ``0 <= linear_x <= speed``, except while escaping (the returned state's ``escape`` is not
    ``None``), when ``0 <= linear_x <= max_speed``; ``|angular_z| <= max_turn_rate``; no forward
    command when a return lies within ``footprint_radius + margin`` straight ahead (free travel <= 0); turning on
    the spot, which a circular footprint can always do, is how it leaves a dead end. A scan with no usable return
    (none finite, positive and within its ``range_min``/``range_max``) stops the robot. ``now`` must be finite (s).
    The state is frozen and bounded (:data:`TRAIL_LENGTH` samples).
    """
    now = check_now(now)
    params = checked_params(params)
    st = checked_state(state, AvoidState)
    dt = step_time(st.time, now, params)
    c = cloud(scan, st.bearings)
    trail, sampled = _trail(st, now, dt)
    escape = _carried(st.escape, st.command, dt)
    if c.x.size == 0:
        twist = shape(st.command, STOP, dt, params)
        return twist, AvoidState(0.0, twist, now, trail, sampled, escape, c.bearings)
    wide, tight = free_travel_around(c, HEADINGS, params.clearance + SLACK, params.clearance, table=_TABLE)
    if escape is not None and math.hypot(escape[1], escape[2]) >= ESCAPE_DISTANCE:
        escape, trail = None, trail[-1:]
    if escape is None and _confined(trail):
        escape = _escape(wide, np.array(trail).mean(axis=0), params)
        trail = trail[-1:]
    if escape is not None and not ((_off(escape[0]) <= ESCAPE_CONE) & (wide > params.brake_distance)).any():
        escape = _escape(wide, np.array(escape[1:]), params)
    last = wrap_angle(st.heading - st.command.angular_z * dt)
    off_last = _off(last)
    passing = st.command.linear_x >= params.speed / 2  # driving on: a gap is being passed
    free = np.where(off_last <= HOLD_BAND, tight, wide) if passing else wide
    if escape is None:
        score = np.minimum(free, params.lookahead) - params.turn_cost * _TURN - params.hold_cost * off_last
    else:
        off_escape = _off(escape[0])
        score = np.minimum(free, params.lookahead) - params.turn_cost * _TURN - params.escape_cost * off_escape
        score = np.where(off_escape <= ESCAPE_CONE, score, -np.inf)
    for least in (params.brake_distance, 0.0):  # full speed after turning if possible, else any travel at all
        allowed = free > least
        if (allowed if escape is None else allowed & np.isfinite(score)).any():  # scores are finite but escaping
            score = np.where(allowed, score, -np.inf)
            break
    goal = float(HEADINGS[int(score.argmax())])
    skewed = st.command.angular_z != 0.0 and c.scan_time != 0.0  # else each range x 0 is 0: the same widths
    grown = params.clearance + c.range * abs(st.command.angular_z) * c.scan_time if skewed else params.clearance
    ahead = free_travel_ahead(c, grown)
    cruise = params.speed if escape is None else params.max_speed  # an escape leaves at the limit
    want = Twist(cruise * ramp(ahead, params) * max(0.0, math.cos(goal)), params.heading_gain * goal)
    twist = shape(st.command, want, dt, params)
    return twist, AvoidState(goal, twist, now, trail, sampled, escape, c.bearings)


def _off(heading: float) -> npt.NDArray[np.float64]:
    """|each of :data:`HEADINGS` - ``heading``| (rad), the short way round (``behaviours._kernels.offsets`` is the
    compiled twin)."""
    native = kernels.KERNELS
    if native is not None:
        done: npt.NDArray[np.float64] = native.offsets(HEADINGS, heading)
        return done
    out: npt.NDArray[np.float64] = np.subtract(HEADINGS, heading)  # the same operations, in one array
    out += math.pi
    np.remainder(out, 2 * math.pi, out=out)
    out -= math.pi
    return np.abs(out, out=out)


def _trail(st: AvoidState, now: float, dt: float) -> tuple[tuple[tuple[float, float], ...], float | None]:
    """The trail carried into this call's frame, with a new sample at the robot (0, 0) when one is due."""
    trail = ego_all(st.trail, st.command, dt)
    if st.sampled is not None and 0.0 <= now - st.sampled < TRAIL_EVERY:
        return trail, st.sampled
    return (*trail, (0.0, 0.0))[-TRAIL_LENGTH:], now


def _carried(escape: tuple[float, float, float] | None, command: Twist, dt: float) -> tuple[float, float, float] | None:
    """The escape (heading, centre) of the last call carried into this call's frame."""
    if escape is None:
        return None
    return (wrap_angle(escape[0] - command.angular_z * dt), *ego(escape[1], escape[2], command, dt))


def _confined(trail: tuple[tuple[float, float], ...]) -> bool:
    """Whether the trail shows no progress: full and no two samples more than ``2 * CONFINED`` apart (so it fits in
    no circle larger than about :data:`CONFINED`), or its last :data:`QUICK_LENGTH` samples so and their first and
    last at most :data:`QUICK_NET` apart."""
    if len(trail) < QUICK_LENGTH:
        return False
    quick = trail[-QUICK_LENGTH:]
    (x0, y0), (x1, y1) = quick[0], quick[-1]
    if _narrow(quick, 2 * CONFINED) and _within(x1 - x0, y1 - y0, QUICK_NET):
        return True
    return len(trail) >= TRAIL_LENGTH and _narrow(trail, 2 * CONFINED)


def _narrow(pts: tuple[tuple[float, float], ...], limit: float) -> bool:
    """Whether no two of the points ``pts`` (x, y in m) are more than ``limit`` m apart, as ``np.hypot`` measures
    them (stopping at the first pair that is)."""
    for i, (xi, yi) in enumerate(pts):
        for xj, yj in pts[i + 1 :]:
            if not _within(xj - xi, yj - yi, limit):
                return False
    return True


def _within(dx: float, dy: float, limit: float) -> bool:
    """``np.hypot(dx, dy) <= limit`` (m): the square decides unless within 1e-12 of ``limit^2`` (a few roundings
    of it are far less), where ``np.hypot`` does."""
    square, bound = dx * dx + dy * dy, limit * limit
    if abs(square - bound) > 1e-12 * bound:
        return square < bound
    return float(np.hypot(dx, dy)) <= limit


def _escape(
    free: npt.NDArray[np.float64], centre: npt.NDArray[np.float64], params: Params
) -> tuple[float, float, float]:
    """The escape from the area around ``centre`` (x, y m): the heading among those with free travel beyond
    ``brake_distance`` (else any, else all) whose end point, ``min(free, lookahead)`` along it, is farthest from
    ``centre``; returned with the centre."""
    reach = np.minimum(free, params.lookahead)
    far = np.hypot(reach * np.cos(HEADINGS) - centre[0], reach * np.sin(HEADINGS) - centre[1])
    for least in (params.brake_distance, 0.0):
        if np.any(free > least):
            far = np.where(free > least, far, -np.inf)
            break
    return float(HEADINGS[int(np.argmax(far))]), float(centre[0]), float(centre[1])
