"""The closed loop: virtual LD19 bytes -> Stream -> LaserScan -> behaviour -> base -> motion.

Frames and units: world frame REP-103 (x m, y m, yaw rad CCW); target bearings in the sensor's frame (rad, + =
left); simulated time in seconds from 0 (the sensor's power-on). Each step of ``step`` s the base drives with the
command it was last given while the sensor measures along that motion; the bytes go through the real decoder and
assembler, and every complete scan is binned (``Scan.to_laserscan()``, 360 bins) and handed to the behaviour with
``now`` = the step's end. The twist it returns becomes the base's command until the next scan (when the behaviour
publishes nothing its returned twist is the command already running), so the latency is up to one step plus the
scan's own duration, as on a robot.

Nothing is shared between runs: the world is copied, and every random draw comes from ``seed``.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..scan import Scan
from ..scan_config import ScanConfig
from ..stream import Stream
from ..validation import real
from .registry import BehaviourEntry, goal_point, resolve, robot_frame
from .robot import Collision, Robot, RobotConfig
from .sensor import VirtualLD19
from .sensor_config import SensorConfig
from .world import Pose, Target, World

__all__ = ["Progress", "RunResult", "TargetMotion", "run"]

#: ``progress(done_s, total_s, label)``: simulated seconds done, of the total, and what is running.
Progress = Callable[[float, float, str], None]

F64 = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class TargetMotion:
    """A circular target (a leg, a box) starting at (``x``, ``y``) m, world frame, moving at (``vx``, ``vy``) m/s
    from ``start`` s until ``stop`` s; ``radius`` m and ``reflectivity`` in [0, 1] as for :class:`~ld19.sim.Target`.
    """

    x: float
    y: float
    radius: float = 0.1
    reflectivity: float = 0.6
    vx: float = 0.0
    vy: float = 0.0
    start: float = 0.0
    stop: float = math.inf

    @classmethod
    def relative(
        cls, pose: Pose, gap: float, bearing: float, *, radius: float = 0.1, reflectivity: float = 0.6
    ) -> TargetMotion:
        """A still target whose nearest surface is ``gap`` m from ``pose`` at ``bearing`` rad (CCW, 0 = ahead)."""
        x, y, yaw = pose
        d = gap + radius
        return cls(x + d * math.cos(yaw + bearing), y + d * math.sin(yaw + bearing), radius, reflectivity)

    def position(self, t: float) -> tuple[float, float]:
        """The centre (x, y) in m at simulated time ``t`` s."""
        moving = min(max(t, self.start), self.stop) - self.start
        return (self.x + self.vx * moving, self.y + self.vy * moving)


@dataclass(frozen=True, slots=True)
class RunResult:
    """What a closed-loop run did (built once, at its end; frozen). Arrays have one row per step boundary
    (``len(times)``), world frame, SI units.

    ``path`` (N, 3) poses (x m, y m, yaw rad); ``commands`` (N, 2) the command in force (linear_x m/s, angular_z
    rad/s) from each boundary on; ``target_distance`` / ``target_bearing`` (N,) the target's nearest surface from
    the sensor (m) and its centre's bearing in the sensor frame (rad, + = left), ``None`` without a target;
    ``collisions`` each contact's start; ``last_scan_xy`` (M, 2) the last complete scan's valid points (world frame).
    ``goal`` (x, y m, world frame) the goal of a behaviour that takes one (else ``None``); ``state`` the behaviour's
    state after the last scan.
    """

    behaviour: str
    world: World
    seconds: float
    seed: int
    step: float
    robot: RobotConfig
    params: Any
    times: F64
    path: F64
    commands: F64
    collisions: list[Collision]
    contact_time: float
    distance: float
    scans: int
    published: int
    packets: int
    crc_errors: int
    lost_packets: int
    last_scan_xy: F64
    wall_time: float
    target: TargetMotion | None = None
    target_xy: F64 | None = None
    target_distance: F64 | None = None
    target_bearing: F64 | None = None
    goal: tuple[float, float] | None = None
    state: Any = None

    @property
    def collision_count(self) -> int:
        """Number of contacts (each counted once when it starts)."""
        return len(self.collisions)

    @property
    def first_collision_time(self) -> float | None:
        """Simulated time (s) of the first contact, ``None`` if the footprint never touched anything."""
        return self.collisions[0].time if self.collisions else None

    @property
    def collision_xy(self) -> F64:
        """(K, 2) robot centres (m, world frame) at the start of each contact."""
        return np.array([(c.x, c.y) for c in self.collisions], dtype=np.float64).reshape(-1, 2)

    @property
    def speedup(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.seconds / self.wall_time if self.wall_time > 0 else math.inf

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary (no per-step arrays): counts, distances (m), times (s), final pose and target."""
        out: dict[str, Any] = {
            "behaviour": self.behaviour,
            "room": self.world.name,
            "seconds": self.seconds,
            "seed": self.seed,
            "step_s": self.step,
            "footprint_radius_m": self.robot.footprint_radius,
            "scans": self.scans,
            "published": self.published,
            "packets": self.packets,
            "crc_errors": self.crc_errors,
            "lost_packets": self.lost_packets,
            "collisions": self.collision_count,
            "first_collision_s": self.first_collision_time,
            "contact_time_s": round(self.contact_time, 3),
            "collision_xy": [[round(c.x, 3), round(c.y, 3)] for c in self.collisions],
            "distance_m": round(self.distance, 3),
            "final_pose": [round(float(v), 4) for v in self.path[-1]],
            "wall_time_s": round(self.wall_time, 3),
        }
        if self.target_distance is not None and self.target_bearing is not None and self.target_xy is not None:
            out["target_xy_final"] = [round(float(v), 4) for v in self.target_xy[-1]]
            out["target_distance_final_m"] = round(float(self.target_distance[-1]), 4)
            out["target_bearing_final_deg"] = round(math.degrees(float(self.target_bearing[-1])), 2)
        if self.goal is not None:
            out["goal_xy"] = [round(v, 4) for v in self.goal]
            x, y = self.path[-1, :2]
            out["goal_distance_final_m"] = round(math.hypot(self.goal[0] - x, self.goal[1] - y), 4)
            out["goal_reached"] = bool(getattr(self.state, "reached", False))
            out["goal_unreachable"] = bool(getattr(self.state, "unreachable", False))
        return out


def run(
    world: World,
    behaviour: str | BehaviourEntry = "avoid",
    *,
    seconds: float = 60.0,
    seed: int = 0,
    params: Any = None,
    family: str | None = None,
    robot: RobotConfig | None = None,
    target: TargetMotion | None = None,
    start_pose: Pose | None = None,
    sensor: SensorConfig | None = None,
    step: float = 0.05,
    progress: Progress | None = None,
    goal: tuple[float, float] | None = None,
) -> RunResult:
    """Run ``behaviour`` in closed loop for ``seconds`` of simulated time.

    ``behaviour`` is a name of the registry (:func:`ld19.sim.registry.resolve`: "avoid", "follow", "guard", "goto",
    or a plug-in's) or a :class:`~ld19.sim.registry.BehaviourEntry`; ``family`` picks the family (``None``: the name's
    first, the seed family for the library's). ``world`` is copied (never modified); ``target`` adds a moving circle
    to the copy; ``start_pose`` (x m, y m, yaw rad) defaults to ``world.start_pose``. ``params`` are the
    behaviour's (default: its defaults; another class raises :class:`~ld19.errors.LD19TypeError`), ``robot`` the
    base's kinematics and lidar mount, ``step`` the loop's period (s; the base integrates at ``robot.dt`` within
    it). ``sensor`` (a :class:`~ld19.sim.SensorConfig`, default ``SensorConfig()``: the LD19 at 10 Hz) is the
    lidar's model, rate (Hz), noise (m) and link faults; ``seed`` seeds its noise (it replaces ``sensor.seed``, so
    that one seed names the run). ``progress`` is called about once a simulated second. ``goal`` (x, y m, world
    frame) is the goal of an entry that takes one (goto; required for it, refused for the others): it is handed to
    the behaviour in the robot frame from the pose at each scan, and the run ends early once the state says
    ``reached`` or ``unreachable``.
    """
    entry = resolve(behaviour, family)
    goal = None if goal is None else goal_point(goal)
    entry.needs(goal)
    real("seconds", seconds, 0, 1e9, "simulated seconds", lo_open=True)
    real("step", step, 0, 3600, "seconds", lo_open=True)
    wall0 = _time.perf_counter()
    params = entry.checked(params)
    robot_cfg = RobotConfig() if robot is None else robot
    world = world.copy()
    tgt = None
    if target is not None:
        tgt = world.add_target(*target.position(0.0), radius=target.radius, reflectivity=target.reflectivity)
    base = Robot(world, world.start_pose if start_pose is None else start_pose, robot_cfg)
    sensor_cfg = dataclasses.replace(SensorConfig() if sensor is None else sensor, seed=seed, keep_truth=False)
    lidar = VirtualLD19(world, base.pose, mount=robot_cfg.mount, config=sensor_cfg)
    stream = Stream(lidar.model, ScanConfig(yaw_offset=robot_cfg.mount[2]))

    def act(scan: Scan, now: float, state: Any) -> tuple[tuple[float, float], Any]:
        here = None if goal is None else robot_frame(goal, base.pose)
        twist, state = entry.step(scan.to_laserscan(), state, now, params, here)
        return (float(twist.linear_x), float(twist.angular_z)), state

    n_steps = max(1, round(seconds / step))
    trace = _drive(
        base, lidar, stream, (act, entry.initial_state, entry.done), _Moving(target, tgt), n_steps, step, progress,
        entry.name,
    )  # fmt: skip
    run_of = {"behaviour": entry.name, "world": world, "seed": seed, "step": step, "params": params, "target": target}
    run_of |= {"goal": goal, "state": trace.state}
    return _result(run_of, robot_cfg, trace, base, stream, wall0)


def _result(
    run_of: dict[str, Any], robot: RobotConfig, trace: _Trace, base: Robot, stream: Stream, wall0: float
) -> RunResult:
    """The :class:`RunResult` of a run described by ``run_of`` (the :func:`run` arguments it keeps), built once:
    the target's geometry, the last scan in the world frame, the counters and the wall time since ``wall0``."""
    target: TargetMotion | None = run_of["target"]
    distance, bearing = (None, None)
    if trace.target_xy is not None and target is not None:
        distance, bearing = target_geometry(trace.path, trace.target_xy, target.radius, robot)
    last = trace.last_scan
    stats = stream.stats
    return RunResult(
        **run_of,
        seconds=float(trace.times[-1]),
        robot=robot,
        times=trace.times,
        path=trace.path,
        commands=trace.commands,
        collisions=list(base.collisions),
        contact_time=base.contact_time,
        distance=base.distance,
        scans=trace.scans,
        published=trace.published,
        packets=stats.packets,
        crc_errors=stats.crc_errors,
        lost_packets=stats.lost_packets,
        last_scan_xy=np.empty((0, 2)) if last is None else scan_to_world(last, trace.times, trace.path, robot),
        wall_time=_time.perf_counter() - wall0,
        target_xy=trace.target_xy,
        target_distance=distance,
        target_bearing=bearing,
    )


@dataclass(frozen=True, slots=True)
class _Moving:
    """The run's moving target: its motion and the circle that moves with it in the world copy (or neither)."""

    motion: TargetMotion | None
    circle: Target | None

    def move(self, t: float) -> None:
        if self.motion is not None and self.circle is not None:
            self.circle.move(*self.motion.position(t))

    def xy(self) -> tuple[float, float]:
        return (0.0, 0.0) if self.circle is None else (self.circle.x, self.circle.y)


@dataclass(frozen=True, slots=True)
class _Trace:
    """What :func:`_drive` recorded: one row per step boundary (see :class:`RunResult`)."""

    times: F64
    path: F64
    commands: F64
    target_xy: F64 | None
    scans: int
    published: int
    last_scan: Scan | None
    state: Any = None


_Act = Callable[[Scan, float, Any], tuple[tuple[float, float], Any]]


def _drive(
    base: Robot,
    sensor: VirtualLD19,
    stream: Stream,
    act: tuple[_Act, Any, Callable[[Any], bool]],
    target: _Moving,
    n_steps: int,
    step: float,
    progress: Progress | None,
    label: str,
) -> _Trace:
    """Step the loop ``n_steps`` times of ``step`` s: move the target, drive the base, measure along the motion,
    and give each complete scan to ``act[0]`` (``now`` = the step's end, s; the state first ``act[1]``), whose
    command drives the base; it ends sooner, at the step's end, once ``act[2](state)`` is true (then ``progress``
    is told it is done: its end as the total)."""
    times = np.arange(n_steps + 1, dtype=np.float64) * step
    path = np.empty((n_steps + 1, 3))
    commands = np.zeros((n_steps + 1, 2))
    target_xy = np.empty((n_steps + 1, 2)) if target.circle is not None else None
    path[0] = base.pose
    if target_xy is not None:
        target_xy[0] = target.xy()
    scans = published = 0
    last_scan: Scan | None = None
    report_every = max(1, round(1.0 / step))
    (act_on, state, done), cmd = act, (0.0, 0.0)
    k = 0
    while k < n_steps and not (k and done(state)):
        k += 1
        t_end = float(times[k])
        target.move(float(times[k - 1]))
        data = sensor.advance(step, to_pose=base.step(step))
        for scan in stream.feed(data):
            scans += 1
            cmd, state = act_on(scan, t_end, state)
            published += bool(getattr(state, "published", True))
            base.command(*cmd)
            last_scan = scan
        path[k] = base.pose
        commands[k] = cmd
        if target_xy is not None:
            target_xy[k] = target.xy()
        if progress is not None and (k % report_every == 0 or k == n_steps):
            progress(t_end, float(times[-1]), label)
    if progress is not None and k < n_steps:  # ended early: done, at its own end
        progress(float(times[k]), float(times[k]), label)
    end = k + 1
    xy = None if target_xy is None else target_xy[:end]
    return _Trace(times[:end], path[:end], commands[:end], xy, scans, published, last_scan, state)


def target_geometry(path: F64, target_xy: F64, radius: float, robot: RobotConfig) -> tuple[F64, F64]:
    """Per row: the target's nearest surface from the sensor (m) and its centre's bearing (rad, sensor frame)."""
    mx, my, myaw = robot.mount
    c, s = np.cos(path[:, 2]), np.sin(path[:, 2])
    sx = path[:, 0] + c * mx - s * my
    sy = path[:, 1] + s * mx + c * my
    dx, dy = target_xy[:, 0] - sx, target_xy[:, 1] - sy
    bearing = (np.arctan2(dy, dx) - path[:, 2] - myaw + math.pi) % (2 * math.pi) - math.pi
    return np.hypot(dx, dy) - radius, bearing


def scan_to_world(scan: Scan, times: F64, path: F64, robot: RobotConfig) -> F64:
    """A scan's valid points (M, 2) in the world frame (m), each placed from the robot pose at its own time.

    ``times`` (s) and ``path`` (poses) are the run's step boundaries; poses in between are interpolated, so the
    points register with the room even while the robot turns (the scan itself is skewed by the motion, as real
    scans are; only its drawing is corrected). ``scan.time`` is the sensor's clock, which starts at 0 with the run.
    """
    ok = scan.valid
    t = scan.time[ok]
    x = np.interp(t, times, path[:, 0])
    y = np.interp(t, times, path[:, 1])
    yaw = np.interp(t, times, np.unwrap(path[:, 2]))
    mx, my, _ = robot.mount
    c, s = np.cos(yaw), np.sin(yaw)
    local = scan.xy(valid_only=True)  # relative to the sensor, on the robot's axes
    px, py = local[:, 0] + mx, local[:, 1] + my
    return np.stack([x + c * px - s * py, y + s * px + c * py], axis=1)
