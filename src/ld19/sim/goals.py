"""The goal-seeking closed loop and its metrics: virtual LD19 bytes -> Stream -> LaserScan -> goto -> base.

Frames and units: world frame REP-103 (x m, y m, yaw rad CCW); the goal handed to the behaviour is in the robot
frame (x forward, y left, m), recomputed from the simulated pose at every scan, as a robot's odometry would give
it; simulated time in seconds from 0. The loop is :func:`ld19.sim.loop.run`'s (the same sensor, noise, decoder,
360-bin LaserScans and base), with a goal, and it ends when the behaviour says the goal is reached (or, for a goal
inside an obstacle, unreachable) or at the course's time limit.

Metrics of a run (:class:`GoalRun`): success (reached within the limit with no contact; for a goal inside an
obstacle: stopped and said so, no contact, within 0.3 m of the nearest safe point), the time against the
straight-line time at the robot's top speed, the path length, the least clearance (m between the footprint and
the nearest surface), and *oscillation*: the longest stretch (s) spent within one circle of 0.5 m radius
(:func:`ld19.sim.metrics.trapped_seconds`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Final

import numpy as np

import behaviours

from ..errors import LD19ValueError
from ..scan_config import ScanConfig
from ..stream import Stream
from . import courses
from .courses import Course
from .metrics import trapped_seconds
from .registry import robot_frame
from .robot import Robot, RobotConfig
from .sensor import VirtualLD19
from .sensor_config import SensorConfig

__all__ = ["CIRCLING", "GOTO", "NEAREST_TOLERANCE", "ROBOT", "GoalRun", "drive_to", "evaluate", "goal_params", "table"]

ROBOT: Final = RobotConfig(footprint_radius=0.2, max_linear=0.3)
"""The base of the goal courses: a 0.2 m footprint radius, 0.3 m/s top speed."""
NEAREST_TOLERANCE: Final = 0.3
"""m: a goal inside an obstacle is handled when the robot stops within this of the nearest safe point."""
CIRCLING: Final = 10.0
"""s: a run that stays longer than this inside one circle of 0.5 m radius is counted as circling (the table's
``circling_runs``; issue 27 asks for none)."""
GOTO: Final[Mapping[str, Callable[..., tuple[Any, Any]]]] = MappingProxyType(
    {"seed": behaviours.goto, "improved": behaviours.improved.goto}
)
"""The goal-seeking behaviours by family."""


def goal_params(family: str = "improved", robot: RobotConfig = ROBOT) -> Any:
    """The parameters the courses are driven with: ``family``'s, sized to ``robot`` (its footprint radius, m, and
    top speed, m/s)."""
    if family == "improved":
        return behaviours.improved.Params(
            footprint_radius=robot.footprint_radius,
            margin=0.02,
            speed=robot.max_linear,
            max_speed=robot.max_linear,
        )
    if family == "seed":
        return behaviours.Params(speed=robot.max_linear)
    raise LD19ValueError(f"unknown family {family!r}: expected one of {', '.join(GOTO)}")


@dataclass(frozen=True, slots=True)
class GoalRun:
    """What one run on a course did (see the module docstring); times in s, lengths in m."""

    course: str
    family: str
    reached: bool
    unreachable: bool
    contacts: int
    seconds: float
    straight_seconds: float
    path_m: float
    min_clearance_m: float
    oscillation_s: float
    final_distance_m: float
    success: bool

    @property
    def time_ratio(self) -> float:
        """The run's time over the straight-line time (inf when it did not reach the goal)."""
        return self.seconds / self.straight_seconds if self.reached else math.inf


def drive_to(
    course: Course,
    *,
    family: str = "improved",
    params: Any = None,
    robot: RobotConfig = ROBOT,
    seed: int = 0,
    sensor: SensorConfig | None = None,
    step: float = 0.05,
    policy: Callable[..., tuple[Any, Any]] | None = None,
) -> GoalRun:
    """Drive ``family``'s goto (:data:`GOTO`; or ``policy``, a step ``(scan, state, *, now, goal, params)`` of that
    family, such as a registry entry's) on ``course`` from its start until it reports the goal reached (or
    unreachable) or the time limit; ``seed`` seeds the sensor's noise; ``step`` is the loop's period (s)."""
    policy = GOTO[family] if policy is None else policy
    params = goal_params(family, robot) if params is None else params
    world = course.world.copy()
    base = Robot(world, course.start, robot)
    cfg = dataclasses.replace(SensorConfig() if sensor is None else sensor, seed=seed, keep_truth=False)
    lidar = VirtualLD19(world, base.pose, mount=robot.mount, config=cfg)
    stream = Stream(lidar.model, ScanConfig(yaw_offset=robot.mount[2]))
    path, clearance, state, t = [base.pose[:2]], math.inf, None, 0.0
    done = False
    while t < course.seconds and not done:
        t += step
        data = lidar.advance(step, to_pose=base.step(step))
        path.append(base.pose[:2])
        clearance = min(clearance, world.clearance(*base.pose[:2]) - robot.footprint_radius)
        for scan in stream.feed(data):
            twist, state = policy(scan.to_laserscan(), state, now=t, goal=_local(course.goal, base.pose), params=params)
            base.command(float(twist.linear_x), float(twist.angular_z))
            done = bool(state.reached or getattr(state, "unreachable", False))
    return _measure(course, family, state, base, np.array(path), t, clearance, step)


_local = robot_frame
"""The world-frame goal (x, y m) in the frame of a robot at a pose (x forward, y left, m):
:func:`ld19.sim.registry.robot_frame`."""


def _measure(
    course: Course, family: str, state: Any, base: Robot, path: np.ndarray, t: float, clearance: float, step: float
) -> GoalRun:
    """The :class:`GoalRun` of a finished run."""
    reached = bool(state is not None and state.reached)
    unreachable = bool(getattr(state, "unreachable", False))
    final = math.hypot(course.goal[0] - base.pose[0], course.goal[1] - base.pose[1])
    contacts = len(base.collisions)
    if course.inside:
        success = unreachable and contacts == 0 and final <= course.nearest + NEAREST_TOLERANCE
    else:
        success = reached and contacts == 0
    times = np.arange(len(path)) * step
    return GoalRun(
        course.name,
        course.family,
        reached,
        unreachable,
        contacts,
        t,
        course.straight / base.config.max_linear,
        base.distance,
        clearance,
        trapped_seconds(times.astype(np.float64), path.astype(np.float64)),
        final,
        success,
    )


def table(runs: Iterable[GoalRun]) -> list[dict[str, Any]]:
    """Per course family, then all together: runs, successes (%), contacts, median time ratio (reached runs),
    median path (m), least clearance (m), the worst oscillation (s) and how many runs circled (:data:`CIRCLING`)."""
    groups: dict[str, list[GoalRun]] = {}
    for r in runs:
        groups.setdefault(r.family, []).append(r)
    groups["all"] = [r for rs in list(groups.values()) for r in rs]
    out = []
    for name, rs in groups.items():
        ratios = [r.time_ratio for r in rs if r.reached]
        out.append(
            {
                "family": name,
                "runs": len(rs),
                "success_pct": round(100.0 * sum(r.success for r in rs) / len(rs), 1),
                "contacts": sum(r.contacts for r in rs),
                "median_time_ratio": round(float(np.median(ratios)), 2) if ratios else None,
                "median_path_m": round(float(np.median([r.path_m for r in rs])), 2),
                "min_clearance_m": round(min(r.min_clearance_m for r in rs), 3),
                "worst_oscillation_s": round(max(r.oscillation_s for r in rs), 1),
                "circling_runs": sum(r.oscillation_s > CIRCLING for r in rs),
            }
        )
    return out


def evaluate(
    chosen: Iterable[Course] | None = None,
    *,
    family: str = "improved",
    progress: Callable[[GoalRun], None] | None = None,
    policy: Callable[..., tuple[Any, Any]] | None = None,
    params: Any = None,
) -> tuple[list[GoalRun], list[dict[str, Any]]]:
    """Drive ``family``'s goto (or ``policy`` with ``params``, as :func:`drive_to`) on every course (``chosen``,
    default all of :func:`ld19.sim.courses.courses`), one after the other in this process, sensor seed 0;
    ``progress`` is called with each run. Returns the runs and their :func:`table` (times in s, lengths in m)."""
    runs = []
    for c in courses.courses() if chosen is None else chosen:
        run = drive_to(c, family=family, params=params, policy=policy)
        runs.append(run)
        if progress is not None:
            progress(run)
    return runs, table(runs)
