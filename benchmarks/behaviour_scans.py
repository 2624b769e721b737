"""The scans the behaviour benchmarks run on, and a plain-numpy restatement of the original node's callback.

A sinusoidal room (radius ``1.2 + 0.3 sin(5 theta)`` m around the sensor, as 360 wall segments) with a 4 cm post
0.47 m away to the front left, so that every behaviour has something to do: the seed's avoid sees the left blocked,
follow and guard have a target within their thresholds. :func:`revolution` is the bytes of one turn of a virtual
LD19 or STL-27L in it (450 or 2160 points at 10 Hz); :func:`ld19_scan` the ``ld19.Scan`` they make, and
:func:`laserscan` a 2000-beam LaserScan of the STL-27L's turn.

:class:`OriginalNode` restates the seed robot's ``lidar_controller`` callback (``../shared/seed/lidar-lesson.txt``,
modes 1-3) in plain numpy over a Python list of ranges, as its callback receives them, with its PID; it reads the
wall clock as the node does. It is the yardstick of ``behaviour_speed.py``: measured in the same process, on the
same scan, the ratio holds on a noisy machine.
"""

from __future__ import annotations

import math
import time
from functools import lru_cache
from typing import Any

import numpy as np

import ld19
from ld19.sim import VirtualLD19, World

MAX_SCAN_ANGLE = 240  # degrees: the node's usable field of view


def world() -> World:
    """The sinusoidal room with its post (metres, world frame; the sensor at the origin facing +x)."""
    theta = np.linspace(0.0, 2 * math.pi, 361)
    r = 1.2 + 0.3 * np.sin(5 * theta)
    x, y = r * np.cos(theta), r * np.sin(theta)
    segments = np.column_stack([x[:-1], y[:-1], x[1:], y[1:]])
    return World(segments=segments, circles=np.array([[0.45, 0.2, 0.04]]), start_pose=(0.0, 0.0, 0.0))


@lru_cache(maxsize=4)
def revolution(model: str) -> bytes:
    """The bytes of one complete turn (10 Hz) of a virtual ``model``, after 0.3 s of warm-up (the stream then
    closes exactly one scan when they are fed to a :class:`ld19.Stream` that has seen the warm-up)."""
    return _stream_parts(model)[1]


@lru_cache(maxsize=4)
def _stream_parts(model: str) -> tuple[bytes, bytes]:
    sensor = VirtualLD19(world(), model=model, seed=1)
    warm = sensor.advance(0.3)
    return warm, sensor.advance(0.1)


@lru_cache(maxsize=4)
def turns(model: str, count: int) -> tuple[bytes, list[bytes]]:
    """0.3 s of warm-up bytes of a virtual ``model`` at 10 Hz, then the bytes of each of ``count`` turns after it
    (0.1 s each), the sensor held still in the room."""
    sensor = VirtualLD19(world(), model=model, seed=1)
    warm = sensor.advance(0.3)
    return warm, [sensor.advance(0.1) for _ in range(count)]


def primed_stream(model: str) -> ld19.Stream:
    """A :class:`ld19.Stream` that has been fed the warm-up, so the next :func:`revolution` closes one scan."""
    stream = ld19.Stream(model)
    stream.feed(_stream_parts(model)[0])
    return stream


@lru_cache(maxsize=4)
def ld19_scan(model: str = "LD19") -> ld19.Scan:
    """One complete ``ld19.Scan`` of the room (450 points for the LD19, 2160 for the STL-27L)."""
    scans = primed_stream(model).feed(revolution(model))
    if len(scans) != 1:
        raise RuntimeError(f"expected one scan from a revolution, got {len(scans)}")
    return scans[0]


@lru_cache(maxsize=1)
def laserscan(bins: int = 2000) -> ld19.LaserScan:
    """The STL-27L's turn as a LaserScan of ``bins`` beams (``angle_min = -pi``, counter-clockwise)."""
    return ld19_scan("STL-27L").to_laserscan(bins=bins)


class _PID:
    """The seed's ``pid.PID`` (a textbook PID on the wall clock), as the original node uses it."""

    def __init__(self, p: float, i: float, d: float) -> None:
        self.kp, self.ki, self.kd = p, i, d
        self.clear()
        self.last_time = time.time()

    def clear(self) -> None:
        self.p_term = self.i_term = self.d_term = 0.0
        self.last_error = 0.0
        self.int_error = 0.0
        self.windup_guard = 20.0
        self.output = 0.0

    def update(self, feedback: float) -> None:
        error = 0.0 - feedback
        now = time.time()
        dt = now - self.last_time
        if dt >= 0:
            self.p_term = self.kp * error
            self.i_term += error * dt
            self.i_term = min(max(self.i_term, -self.windup_guard), self.windup_guard)
            self.d_term = (error - self.last_error) / dt if dt > 0 else 0.0
            self.last_time = now
            self.last_error = error
            self.output = self.p_term + self.ki * self.i_term + self.kd * self.d_term


def _set_range(x: float, lo: float, hi: float) -> float:
    return lo if not x >= lo else hi if x > hi else x


class OriginalNode:
    """The original node's state and scan callback for one mode (1 avoid, 2 follow, 3 guard); ``published`` holds
    the last ``(linear_x, angular_z)`` it published (m/s, rad/s), ``None`` before any."""

    def __init__(self, mode: int) -> None:
        self.running_mode = mode
        self.threshold = 0.6
        self.scan_angle = math.radians(90)
        self.speed = 0.2
        self.last_act = 0
        self.timestamp = 0.0
        self.pid_yaw = _PID(1.6, 0, 0.16)
        self.pid_dist = _PID(1.7, 0, 0.16)
        self.published: tuple[float, float] | None = None

    def callback(self, ranges_list: list[float], angle_increment: float) -> None:
        """The node's ``lidar_callback`` on a scan of ``ranges_list`` (m) at ``angle_increment`` (rad)."""
        ranges = np.array(ranges_list)
        max_index = int(math.radians(MAX_SCAN_ANGLE / 2.0) / angle_increment)
        left_ranges = ranges[:max_index]
        right_ranges = ranges[::-1][:max_index]
        angle = self.scan_angle / 2
        angle_index = int(angle / angle_increment + 0.50)
        left_range, right_range = np.array(left_ranges[:angle_index]), np.array(right_ranges[:angle_index])
        if self.running_mode == 1 and self.timestamp <= time.time():
            self._avoid(left_range, right_range)
        elif self.running_mode in (2, 3):
            self._track(np.append(right_range[::-1], left_range), angle, angle_increment)

    def _avoid(self, left_range: Any, right_range: Any) -> None:
        left = left_range[left_range.nonzero()]
        right = right_range[right_range.nonzero()]
        left, right = left[np.isfinite(left)], right[np.isfinite(right)]
        if len(left) > 1 and len(right) > 1:
            dl, dr = left.min(), right.min()
            w = self.speed * 6.0
            if dl <= self.threshold and dr > self.threshold:
                z = -w if self.last_act in (0, 1) else w
                self.last_act, turn = 1, math.radians(90)
            elif dl <= self.threshold and dr <= self.threshold:
                z, self.last_act, turn = w, 3, math.radians(180)
            elif dl > self.threshold and dr <= self.threshold:
                z = w if self.last_act in (0, 2) else -w
                self.last_act, turn = 2, math.radians(90)
            else:
                self.last_act, self.published = 0, (self.speed, 0.0)
                return
            self.published = (self.speed / 6, z)
            self.timestamp = time.time() + (turn / w / 2)

    def _track(self, ranges: Any, angle: float, angle_increment: float) -> None:
        nonzero = ranges.nonzero()
        dist_ = ranges[nonzero][np.isfinite(ranges[nonzero])]
        if len(dist_) > (0 if self.running_mode == 2 else 1):
            dist = dist_.min()
            min_index = list(ranges).index(dist)
            angle = -angle + angle_increment * min_index
            x = z = 0.0
            if dist < self.threshold and abs(math.degrees(angle)) > 5:
                self.pid_yaw.update(-angle)
                z = _set_range(self.pid_yaw.output, -self.speed * 6.0, self.speed * 6.0)
            else:
                self.pid_yaw.clear()
            if self.running_mode == 2:
                if dist < self.threshold and abs(0.2 - dist) > 0.02:
                    self.pid_dist.update(self.threshold / 2 - dist)
                    x = _set_range(self.pid_dist.output, -self.speed, self.speed)
                else:
                    self.pid_dist.clear()
                if abs(x) < 0.05:
                    x = 0.0
            if abs(z) < 0.008:
                z = 0.0
            self.published = (x, z)
