"""A virtual LD19 on a robot that moves: the sensor of ``ld19 emulate --drive``.

:class:`DrivenLD19` is a :class:`~ld19.sim.VirtualLD19` whose :meth:`~DrivenLD19.advance` also moves the robot it sits
on, so the bytes it sends change as a real robot's sensor's do. The drive is either closed loop on a behaviour (a name
of the registry, :mod:`ld19.sim.registry`, or an entry: every complete scan the sensor sends goes through a
:class:`ld19.Stream` into the behaviour, whose twist drives a simulated base with its limits and collisions, as in
:func:`ld19.sim.loop.run`), or a scripted path (:class:`Path`: poses at times, followed exactly).

Units: world frame REP-103, x and y in metres, yaw in radians counter-clockwise; times are the sensor's seconds
since power-on.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path as FilePath
from typing import Any

from ..errors import LD19ValueError
from ..scan_config import ScanConfig
from ..stream import Stream
from .registry import BehaviourEntry, behaviour_registry, resolve
from .robot import Robot, RobotConfig
from .sensor import VirtualLD19
from .sensor_config import SensorConfig
from .world import Pose, World

__all__ = ["DrivenLD19", "Path", "drives", "parse_drive"]


def drives() -> tuple[str, ...]:
    """The closed-loop drives: the registry's behaviour names (``"path:FILE"`` is the scripted one; names only:
    unitless)."""
    return behaviour_registry().names


@dataclass(frozen=True, slots=True)
class Path:
    """Poses (x m, y m, yaw rad, world frame) at strictly increasing times (s), followed by linear interpolation
    (yaw the short way round); held at the first before it starts and at the last after it ends."""

    times: tuple[float, ...]
    poses: tuple[Pose, ...]

    @classmethod
    def read(cls, path: str | FilePath) -> Path:
        """A path file: one ``time_s x_m y_m yaw_rad`` line per pose (whitespace or commas); ``#`` starts a comment."""
        times: list[float] = []
        poses: list[Pose] = []
        for number, line in enumerate(FilePath(path).read_text().splitlines(), 1):
            fields = line.split("#", 1)[0].replace(",", " ").split()
            if not fields:
                continue
            try:
                t, x, y, yaw = (float(v) for v in fields)
            except ValueError:
                expected = "expected 'time_s x_m y_m yaw_rad'"
                raise LD19ValueError(f"{path}:{number}: {expected}, got {line.strip()!r}") from None
            if not all(math.isfinite(v) for v in (t, x, y, yaw)) or (times and t <= times[-1]):
                raise LD19ValueError(f"{path}:{number}: times must be finite and strictly increasing (s), got {t!r}")
            times.append(t)
            poses.append((x, y, yaw))
        if not times:
            raise LD19ValueError(f"{path}: no poses (lines of 'time_s x_m y_m yaw_rad')")
        return cls(tuple(times), tuple(poses))

    def at(self, t: float) -> Pose:
        """The pose at time ``t`` (s)."""
        k = bisect.bisect_right(self.times, t)
        if k == 0:
            return self.poses[0]
        if k == len(self.times):
            return self.poses[-1]
        t0, t1 = self.times[k - 1], self.times[k]
        (x0, y0, a0), (x1, y1, a1) = self.poses[k - 1], self.poses[k]
        f = (t - t0) / (t1 - t0)
        turn = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi
        return (x0 + f * (x1 - x0), y0 + f * (y1 - y0), a0 + f * turn)


def parse_drive(text: str) -> str | Path:
    """``--drive``: a behaviour's name, or ``path:FILE`` (read now, so a bad file is reported before starting; its
    :class:`Path` holds times in s and poses in m and rad)."""
    if text in drives():
        return text
    if text.startswith("path:"):
        return Path.read(text[5:])
    raise LD19ValueError(f"--drive {text!r}: expected one of {', '.join(drives())} or path:FILE")


class DrivenLD19(VirtualLD19):
    """A virtual LD19 on a moving robot in ``world``; ``drive`` is a behaviour (a name of the registry, the seed
    family's for the library's, or a :class:`~ld19.sim.registry.BehaviourEntry`) or a :class:`Path`.

    ``params`` are the behaviour's (default: its defaults; another class raises
    :class:`~ld19.errors.LD19TypeError`), ``robot`` (a
    :class:`~ld19.sim.RobotConfig`) the base's limits and the lidar's mount (m, m, rad; robot frame). ``config``
    (a :class:`~ld19.sim.SensorConfig`), or its fields as keywords, is the sensor's, as for
    :class:`~ld19.sim.VirtualLD19`. :attr:`robot_pose` is where the robot is now.
    """

    def __init__(
        self,
        world: World,
        drive: str | BehaviourEntry | Path,
        *,
        params: Any = None,
        robot: RobotConfig | None = None,
        config: SensorConfig | None = None,
        **options: Any,
    ) -> None:
        base = RobotConfig() if robot is None else robot
        start = drive.at(0.0) if isinstance(drive, Path) else world.start_pose
        super().__init__(world, start, mount=base.mount, config=config, **options)
        self.entry = None if isinstance(drive, Path) else resolve(drive)  #: the behaviour driving, if any
        self.drive: str | Path = drive if isinstance(drive, Path) else resolve(drive).name
        self.params = None if self.entry is None else self.entry.checked(params)
        self.base = Robot(world, start, base)
        self.stream = Stream(self.model, ScanConfig(yaw_offset=base.mount[2]))
        self._state: Any = None if self.entry is None else self.entry.initial_state
        self.scans_seen = 0  #: complete scans the behaviour has reacted to

    @property
    def robot_pose(self) -> Pose:
        """The robot's pose now: x m, y m, yaw rad (world frame)."""
        return self.pose

    def advance(self, dt: float | Fraction, *, to_pose: Pose | None = None) -> bytes:
        """Move the robot for ``dt`` s (along its drive, unless ``to_pose`` is given) while the sensor measures."""
        if to_pose is None:
            end = self.time + float(dt)
            to_pose = self.drive.at(end) if isinstance(self.drive, Path) else self.base.step(float(dt))
        data = super().advance(dt, to_pose=to_pose)
        if self.entry is not None:
            self._react(self.entry, data)
        return data

    def _react(self, entry: BehaviourEntry, data: bytes) -> None:
        """Feed the bytes sent to the robot's own Stream; each complete scan sets the base's next command."""
        for scan in self.stream.feed(data):
            twist, self._state = entry.step(scan.to_laserscan(), self._state, float(self.time), self.params)
            self.base.command(float(twist.linear_x), float(twist.angular_z))
            self.scans_seen += 1
