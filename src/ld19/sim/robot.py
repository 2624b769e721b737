"""A simulated mobile base: differential-drive or mecanum kinematics, limits, and footprint collisions.

Frames and units: poses are in the world frame (REP-103: x m, y m, yaw rad counter-clockwise from +x); velocities
in the robot frame (``linear_x`` forward m/s, ``linear_y`` left m/s, ``angular_z`` rad/s counter-clockwise).
Time is simulated (seconds); nothing reads a clock and nothing is shared between instances.

The base tracks its commanded velocity within acceleration limits, integrates the exact constant-twist motion over
fixed steps of ``RobotConfig.dt`` and never lets its circular footprint enter an obstacle: a move that would is cut
at the contact (bisection) and its remainder slides along the obstacle's surface (the part into it is lost, as
when wheels scrape along a wall; a head-on push stalls). Each new contact is counted once, with its time and
position (:class:`Collision`), and the time spent blocked is summed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import ClassVar, Final, Literal

import numpy as np

from ..errors import LD19TypeError, LD19ValueError
from ..validation import Bound, Checked, bounded, choice, real, whole
from .world import Pose, World

__all__ = ["ROBOT_BOUNDS", "Collider", "Collision", "Robot", "RobotConfig"]

Drive = Literal["diff", "mecanum"]
_DRIVES: Final = ("diff", "mecanum")
#: The limits of :class:`RobotConfig`'s numeric fields, each a finite number > 0 (m/s, rad/s, m/s^2, rad/s^2, m,
#: s): the one statement the check reads and tests/project/test_bounds.py tests at each end.
ROBOT_BOUNDS: Final[Mapping[str, Bound]] = MappingProxyType(
    {
        name: Bound(0, math.inf, unit, lo_open=True)
        for name, unit in (
            ("max_linear", "m/s"),
            ("max_angular", "rad/s"),
            ("max_linear_accel", "m/s^2"),
            ("max_angular_accel", "rad/s^2"),
            ("footprint_radius", "m"),
            ("dt", "s"),
        )
    }
)

_BISECT = 10  # bisection steps when a move is cut at the contact: 2**-10 of one step's displacement


@dataclass(frozen=True, slots=True)
class RobotConfig(Checked):
    """A base's kinematics and limits (defaults: a small 0.2 m wide robot like the seed's).

    Attributes
    ----------
    drive
        ``"diff"`` (unicycle: ``linear_y`` is ignored) or ``"mecanum"`` (holonomic).
    max_linear
        speed limit per axis (m/s), ``max_linear`` in (0, inf).
    max_angular
        yaw-rate limit (rad/s), ``max_angular`` in (0, inf).
    max_linear_accel
        acceleration limit per axis (m/s^2), ``max_linear_accel`` in (0, inf).
    max_angular_accel
        angular acceleration limit (rad/s^2), ``max_angular_accel`` in (0, inf).
    footprint_radius
        radius of the circular footprint (m), centred on the robot's origin, ``footprint_radius`` in (0, inf).
    mount
        the lidar's pose in the robot frame (x m forward, y m left, yaw rad), any iterable of three.
    dt
        integration step (s), ``dt`` in (0, inf).

    Each limit is finite (:data:`ROBOT_BOUNDS`, which the check reads).
    """

    #: The limits of the numeric fields (:data:`ROBOT_BOUNDS`).
    BOUNDS: ClassVar[Mapping[str, Bound]]

    drive: Drive = "diff"
    max_linear: float = 0.35
    max_angular: float = 2.5
    max_linear_accel: float = 1.0
    max_angular_accel: float = 8.0
    footprint_radius: float = 0.10
    mount: Pose = (0.0, 0.0, 0.0)
    dt: float = 0.01

    def __post_init__(self) -> None:
        choice("drive", self.drive, _DRIVES)
        bounded(ROBOT_BOUNDS, self)
        mount = whole("mount", self.mount, "an (x m, y m, yaw rad) triple")
        if len(mount) != 3:
            raise LD19TypeError(f"mount must be an (x m, y m, yaw rad) triple, got {self.mount!r}")
        pose = tuple(
            real(f"mount[{k}]", v, what=u) for k, (v, u) in enumerate(zip(mount, ("m", "m", "rad"), strict=True))
        )
        object.__setattr__(self, "mount", pose)  # materialised once: any iterable of three numbers


RobotConfig.BOUNDS = ROBOT_BOUNDS


@dataclass(frozen=True, slots=True)
class Collision:
    """The start of one contact, world frame: simulated ``time`` (s), the robot's centre (``x``, ``y``, m) and the
    touched surface point (``contact_x``, ``contact_y``, m)."""

    time: float
    x: float
    y: float
    contact_x: float
    contact_y: float


class Collider:
    """Distance and surface normal from a point to a world's segments, circles and (current) targets, metres."""

    def __init__(self, world: World) -> None:
        self.world = world
        seg = world.segments
        self._p0 = seg[:, :2].copy()
        self._e = seg[:, 2:] - seg[:, :2]
        ee = np.einsum("ij,ij->i", self._e, self._e)
        self._inv_ee = np.where(ee > 0, 1.0 / np.where(ee > 0, ee, 1.0), 0.0)

    def nearest(self, x: float, y: float) -> tuple[float, float, float]:
        """``(distance m, nx, ny)``: distance to the nearest surface and the unit normal pointing from it to (x, y).

        The normal is (1, 0) when the point lies exactly on the surface or the world is empty (distance inf).
        """
        best, bx, by = math.inf, 0.0, 0.0
        if len(self._p0):
            rx = x - self._p0[:, 0]
            ry = y - self._p0[:, 1]
            t = np.clip((rx * self._e[:, 0] + ry * self._e[:, 1]) * self._inv_ee, 0.0, 1.0)
            dx = rx - t * self._e[:, 0]
            dy = ry - t * self._e[:, 1]
            d2 = dx * dx + dy * dy
            k = int(np.argmin(d2))
            best, bx, by = math.sqrt(float(d2[k])), float(dx[k]), float(dy[k])
        circles, _ = self.world.all_circles()
        if len(circles):
            cx = x - circles[:, 0]
            cy = y - circles[:, 1]
            rc = np.hypot(cx, cy)
            d = np.abs(rc - circles[:, 2])
            k = int(np.argmin(d))
            if float(d[k]) < best:
                best = float(d[k])
                r = float(rc[k])
                scale = (r - float(circles[k, 2])) / r if r > 0 else 1.0  # outside: away from the centre
                bx, by = float(cx[k]) * scale, float(cy[k]) * scale
        norm = math.hypot(bx, by)
        if norm == 0.0:
            return best, 1.0, 0.0
        return best, bx / norm, by / norm

    def clearance(self, x: float, y: float) -> float:
        """Distance (m) from (x, y) to the nearest surface."""
        return self.nearest(x, y)[0]


@dataclass
class Robot:
    """A simulated base at ``pose`` (world frame) executing the last command given to :meth:`command`.

    ``velocity`` is the current robot-frame velocity (m/s, m/s, rad/s), ``time`` the simulated time (s),
    ``collisions`` the contacts so far (each counted once, when it starts), ``contact_time`` the time spent blocked
    (s), ``distance`` the path length driven (m) and ``in_contact`` whether the last step was blocked.
    """

    world: World
    pose: Pose
    config: RobotConfig = field(default_factory=RobotConfig)
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    time: float = 0.0
    distance: float = 0.0
    contact_time: float = 0.0
    in_contact: bool = False
    collisions: list[Collision] = field(default_factory=list)
    _cmd: tuple[float, float, float] = (0.0, 0.0, 0.0)
    _collider: Collider | None = None

    def __post_init__(self) -> None:
        self.pose = (float(self.pose[0]), float(self.pose[1]), float(self.pose[2]))
        self._collider = Collider(self.world)

    @property
    def collider(self) -> Collider:
        """The distance queries against this robot's world."""
        assert self._collider is not None
        return self._collider

    @property
    def sensor_pose(self) -> Pose:
        """The lidar's pose in the world frame (the robot pose composed with ``config.mount``): m, m, rad."""
        return compose(self.pose, self.config.mount)

    def command(self, linear_x: float, angular_z: float, linear_y: float = 0.0) -> None:
        """Set the velocity command (robot frame: m/s forward, rad/s CCW, m/s left), clamped to the limits.

        A differential drive ignores ``linear_y``. The command persists until the next call, as on a real base.
        """
        c = self.config
        vy = 0.0 if c.drive == "diff" else _clamp(float(linear_y), c.max_linear)
        self._cmd = (_clamp(float(linear_x), c.max_linear), vy, _clamp(float(angular_z), c.max_angular))

    def step(self, duration: float) -> Pose:
        """Advance simulated time by ``duration`` s in steps of ``config.dt`` (the last one shorter); the new pose."""
        if not (math.isfinite(duration) and duration >= 0):
            raise LD19ValueError(f"duration must be a finite number of seconds >= 0, got {duration!r}")
        n = math.ceil(duration / self.config.dt - 1e-9)
        for k in range(n):
            h = min(self.config.dt, duration - k * self.config.dt)
            if h > 0:
                self._step(h)
        return self.pose

    def _step(self, h: float) -> None:
        c = self.config
        vx, vy, w = self.velocity
        cx, cy, cw = self._cmd
        vx = _toward(vx, cx, c.max_linear_accel * h)
        vy = _toward(vy, cy, c.max_linear_accel * h)
        w = _toward(w, cw, c.max_angular_accel * h)
        x, y, yaw = self.pose
        bx, by, dyaw = body_displacement(vx, vy, w, h)
        cs, sn = math.cos(yaw), math.sin(yaw)
        dx, dy = cs * bx - sn * by, sn * bx + cs * by
        nx, ny, blocked = self._move(x, y, dx, dy)
        if blocked:
            self.contact_time += h
            if not self.in_contact:
                d, ux, uy = self.collider.nearest(nx, ny)
                self.collisions.append(Collision(self.time + h, nx, ny, nx - d * ux, ny - d * uy))
        self.in_contact = blocked
        self.velocity = (vx, vy, w)
        self.distance += math.hypot(nx - x, ny - y)
        self.pose = (nx, ny, _wrap(yaw + dyaw))
        self.time += h

    def _move(self, x: float, y: float, dx: float, dy: float) -> tuple[float, float, bool]:
        """The footprint's centre after trying to move by (dx, dy) m: cut at the contact, then slide; blocked?"""
        radius = self.config.footprint_radius
        col = self.collider
        start = col.clearance(x, y)

        def free(px: float, py: float) -> bool:
            d = col.clearance(px, py)
            return d >= radius or d >= start  # inside already (a target moved onto us): moving out is allowed

        if start - math.hypot(dx, dy) >= radius or free(x + dx, y + dy):  # distance is 1-Lipschitz: surely free
            return x + dx, y + dy, False
        lo, hi = 0.0, 1.0
        for _ in range(_BISECT):
            mid = 0.5 * (lo + hi)
            if free(x + mid * dx, y + mid * dy):
                lo = mid
            else:
                hi = mid
        px, py = x + lo * dx, y + lo * dy
        _, nx, ny = col.nearest(x + hi * dx, y + hi * dy)
        rx, ry = (1.0 - lo) * dx, (1.0 - lo) * dy
        into = rx * nx + ry * ny
        if into < 0:  # slide: drop the part of the remaining move that goes into the surface
            sx, sy = rx - into * nx, ry - into * ny
            if free(px + sx, py + sy):
                px, py = px + sx, py + sy
        return px, py, True


def body_displacement(vx: float, vy: float, w: float, h: float) -> tuple[float, float, float]:
    """Exact displacement (robot frame at the start: m, m; and yaw change rad) of a constant twist held ``h`` s."""
    a = w * h
    if abs(a) < 1e-9:
        return vx * h, vy * h, a
    s, c1 = math.sin(a) / w, (1.0 - math.cos(a)) / w
    return vx * s - vy * c1, vx * c1 + vy * s, a


def compose(pose: Pose, local: Pose) -> Pose:
    """``local`` (a pose in the frame of ``pose``) in the frame ``pose`` lives in: m, m, rad."""
    x, y, yaw = pose
    lx, ly, lyaw = local
    c, s = math.cos(yaw), math.sin(yaw)
    return (x + c * lx - s * ly, y + s * lx + c * ly, yaw + lyaw)


def _clamp(value: float, limit: float) -> float:
    if math.isnan(value):
        return 0.0
    return max(-limit, min(limit, value))


def _toward(value: float, target: float, max_change: float) -> float:
    return value + max(-max_change, min(max_change, target - value))


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
