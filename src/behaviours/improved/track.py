"""A single-target tracker for follow and guard: nearest-cluster acquisition, gated association, an alpha-beta filter.

Frames and units: the robot frame at the state's ``time`` (REP-103, m, rad CCW); velocities in m/s on those axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ..checks import state as checked_state
from ..inputs import check_now
from ..twist import STOP, Twist
from .geometry import Bearings, Cloud, Motion, Runs, cloud, motion, runs, step_time, wrap_angle
from .params import Params, checked_params

__all__ = ["Observation", "TargetState", "Track", "face", "observe"]

ALPHA = 0.8
"""Alpha-beta filter: the share of a position innovation taken (the lidar is precise, the prediction less so)."""
BETA = 0.2
"""Alpha-beta filter: the share of an innovation, per step time, added to the velocity."""
MAX_TARGET_SPEED = 2.0
"""m/s: the velocity estimate is clamped to this (a person walking fast)."""
STILL_SPEED = 0.05
"""m/s: the feed-forward uses the velocity estimate scaled by ``v^2 / (v^2 + STILL_SPEED^2)``, so the noise of a
standing target's estimate (and the error of the robot's own motion model) does not turn the robot."""


class Track(NamedTuple):
    """The tracked target: centre estimate ``x``, ``y`` (m, the mean of its returns), velocity ``vx``, ``vy`` (m/s,
    its own motion over the ground on the robot's axes), ``nearest`` (m, range of its nearest return) and ``seen``
    (s, when it was last measured). Immutable (a named tuple: made twice a step, it costs a third of a frozen
    dataclass)."""

    x: float
    y: float
    vx: float
    vy: float
    nearest: float
    seen: float

    @property
    def bearing(self) -> float:
        """Bearing of the centre estimate (rad, + = left)."""
        return math.atan2(self.y, self.x)

    def _moving(self) -> tuple[float, float]:
        v2 = self.vx * self.vx + self.vy * self.vy
        keep = v2 / (v2 + STILL_SPEED * STILL_SPEED)
        return self.vx * keep, self.vy * keep

    @property
    def orbit_rate(self) -> float:
        """The rate (rad/s) at which the target's own motion (see :data:`STILL_SPEED`) turns its bearing."""
        vx, vy = self._moving()
        r2 = self.x * self.x + self.y * self.y
        return (self.x * vy - self.y * vx) / r2 if r2 > 0 else 0.0

    @property
    def radial_speed(self) -> float:
        """How fast (m/s) the target's own motion (see :data:`STILL_SPEED`) takes it away from the robot."""
        vx, vy = self._moving()
        r = math.hypot(self.x, self.y)
        return (self.x * vx + self.y * vy) / r if r > 0 else 0.0


@dataclass(frozen=True, slots=True)
class TargetState:
    """Follow's and guard's memory (the same type, so switching between them keeps the target); ``None`` or
    ``TargetState()`` is the state on entering.

    Attributes
    ----------
    track
        the tracked target, ``None`` while there is none.
    command
        the last command returned.
    time
        ``now`` of the last call (s), ``None`` before the first.
    bearings
        the last LaserScan's :class:`~behaviours.improved.geometry.Bearings` (a cache: the next scan of the same
        geometry takes its cosines and sines; not compared, nothing the behaviour decides hangs on it).
    """

    track: Track | None = None
    command: Twist = STOP
    time: float | None = None
    bearings: Bearings | None = field(default=None, compare=False, repr=False)


class Observation(NamedTuple):
    """One call's view: the cloud, the updated track (or None), the returns that are the target (indices into the
    cloud, empty when not seen this time), the time step (s) and the clock (s)."""

    cloud: Cloud
    track: Track | None
    target: npt.NDArray[np.intp]
    dt: float
    now: float


def _predict(t: Track, dt: float, command: Twist) -> Track:
    """``t`` moved on by ``dt`` s at its velocity, in the robot frame the command will have moved to."""
    moved = motion(command, dt)  # ego()'s, whose turn's cosine and sine turn the velocity too
    x, y = moved.ego(t.x + t.vx * dt, t.y + t.vy * dt)
    c, s = moved.cos, moved.sin
    offset = math.hypot(t.x, t.y) - t.nearest
    return Track(x, y, c * t.vx + s * t.vy, -s * t.vx + c * t.vy, math.hypot(x, y) - offset, t.seen)


def _update(t: Track, kx: float, ky: float, nearest: float, dt: float, now: float, age: float) -> Track:
    """``t`` updated with a cluster whose mean, carried over the robot's motion since it was seen ``age`` s ago, is
    ``kx``, ``ky`` (m; its nearest return at ``nearest`` m): the target's own motion over that age added, then the
    alpha-beta step."""
    kx, ky = kx + t.vx * age, ky + t.vy * age
    ix, iy = kx - t.x, ky - t.y
    vx, vy = (t.vx + BETA * ix / dt, t.vy + BETA * iy / dt) if dt > 0 else (t.vx, t.vy)
    speed = math.hypot(vx, vy)
    if speed > MAX_TARGET_SPEED:
        vx, vy = vx * MAX_TARGET_SPEED / speed, vy * MAX_TARGET_SPEED / speed
    return Track(t.x + ALPHA * ix, t.y + ALPHA * iy, vx, vy, nearest, now)


def observe(scan: Any, state: TargetState | None, now: float, params: Params) -> tuple[TargetState, Observation]:
    """Validate ``now``, then predict the track to this scan and update it.

    With no track, the target is acquired: the cluster (:func:`~behaviours.improved.geometry.clusters`, cut at
    ``cluster_gap``) no wider than ``target_max_width`` whose nearest return is nearest, if that is within
    ``threshold``, at any bearing. With a track, the target is the cluster of at most that width whose mean lies
    nearest the prediction, within ``track_gate``; none: the track coasts on its prediction and is dropped once
    unseen for more than ``track_timeout`` s. So the target is kept between scans, never swapped for whatever is
    nearest. Clusters are first carried over to this moment: the robot's motion (at its last command) and the
    target's (at its estimated velocity) during the returns' age, ``latency`` s, are taken out.

    Returns the previous state (``TargetState()`` for ``None``) and this call's :class:`Observation`.
    """
    now = check_now(now)
    params = checked_params(params)
    st = checked_state(state, TargetState)
    dt = step_time(st.time, now, params)
    c = cloud(scan, st.bearings)
    found = runs(c, params.cluster_gap)
    widest = params.target_max_width
    candidates = [i for i, w in enumerate(found.width) if w <= widest]
    moved = motion(st.command, params.latency)  # the robot's over the returns' age
    if st.track is None:
        near = [i for i in candidates if found.nearest[i] <= params.threshold]
        if not near:
            return st, Observation(c, None, _NONE, dt, now)
        best = min(near, key=found.nearest.__getitem__)
        kx, ky = moved.ego(*found.mean(c, best))
        track = Track(kx, ky, 0.0, 0.0, found.nearest[best], now)
        return st, Observation(c, track, found.members(c.x.size, best), dt, now)
    track = _predict(st.track, dt, st.command)
    gated = _gated(c, found, candidates, track, moved, params)
    if gated:
        _, _, best, kx, ky = min(gated)
        track = _update(track, kx, ky, found.nearest[best], dt, now, params.latency)
        return st, Observation(c, track, found.members(c.x.size, best), dt, now)
    if now - track.seen > params.track_timeout:
        return st, Observation(c, None, _NONE, dt, now)
    return st, Observation(c, track, _NONE, dt, now)


_NONE = np.empty(0, dtype=np.intp)
_NONE.flags.writeable = False  # a constant: no return is the target


def _gated(
    c: Cloud, found: Runs, candidates: list[int], track: Track, moved: Motion, params: Params
) -> list[tuple[float, int, int, float, float]]:
    """``(distance, j, run, x, y)`` of each candidate run ``candidates[j]`` whose mean, carried over the robot's
    motion ``moved`` during the returns' age (``x``, ``y`` in m), lies within ``track_gate`` (m, ``distance``) of the
    track.

    A run's mean lies in its bounding box, so a run whose box is further than the gate (and a micrometre, far
    beyond the rounding) from the track, carried back to the returns' time, is not one; the means of the others
    only are computed."""
    co, si = moved.cos, moved.sin
    qx = co * track.x - si * track.y + moved.ax  # the inverse of ego()
    qy = si * track.x + co * track.y + moved.ay
    reach = params.track_gate + 1e-6
    reach2, gate = reach * reach, params.track_gate
    x0, x1, y0, y1 = found.x0, found.x1, found.y0, found.y1
    gated = []
    for j, i in enumerate(candidates):
        dx = max(x0[i] - qx, 0.0, qx - x1[i])
        dy = max(y0[i] - qy, 0.0, qy - y1[i])
        if dx * dx + dy * dy > reach2:
            continue
        kx, ky = moved.ego(*found.mean(c, i))  # where the cluster is now
        gap = math.hypot(kx - track.x, ky - track.y)
        if gap <= gate:
            gated.append((gap, j, i, kx, ky))  # (gap, j) are unique: the rest is never compared
    return gated


def face(track: Track, command: Twist, params: Params) -> float:
    """The yaw rate (rad/s) that turns to face ``track`` without overshoot: the target's own orbit rate (feed
    forward) plus ``sign(e) * min(heading_gain * |e|, sqrt(angular_accel * |e|))``, ``e`` being its bearing
    predicted ``latency`` s ahead at the last command; the square root brakes at half the angular acceleration
    limit, so the turn stops on the target."""
    orbit = track.orbit_rate
    e = wrap_angle(track.bearing + (orbit - command.angular_z) * params.latency)
    mag = min(params.heading_gain * abs(e), math.sqrt(params.angular_accel * abs(e)))
    return orbit + math.copysign(mag, e)
