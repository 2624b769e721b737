"""A 2-D world of line segments and circles for the virtual lidar, with the built-in rooms (the random ones:
:mod:`ld19.sim.rooms`).

Frame: the REP-103 world frame, x forward/east, y left/north, angles counter-clockwise in radians; lengths in metres.
A world holds static geometry (walls, boxes, pillars: numpy arrays) and dynamic :class:`Target` circles that can be
moved between simulation steps (a "person" for follow/guard behaviours). Every primitive has a reflectivity in
[0, 1] (0.7 is the datasheet's reference target; white paper is about 0.9).

Nothing here is shared: :func:`room` (and :func:`ld19.sim.rooms.random_room`) build a fresh :class:`World` on every
call.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Final

import numpy as np

from ..errors import LD19ValueError

__all__ = [
    "ROOMS",
    "Pose",
    "Target",
    "World",
    "circular_room",
    "room",
]

#: A robot pose in the world frame: (x m, y m, yaw rad CCW from +x).
Pose = tuple[float, float, float]

DEFAULT_REFLECTIVITY: Final = 0.8


@dataclass(eq=False, slots=True)
class Target:
    """A dynamic circle (centre ``x``, ``y`` in m, ``radius`` in m) that can be moved between steps."""

    x: float
    y: float
    radius: float = 0.2
    reflectivity: float = 0.6
    name: str = "target"

    def move(self, x: float, y: float) -> None:
        """Place the target's centre at (``x``, ``y``) metres, world frame."""
        self.x = float(x)
        self.y = float(y)


def _as_rows(values: object, width: int, what: str) -> np.ndarray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.size == 0:
        return np.empty((0, width), dtype=np.float64)
    arr = arr.reshape(-1, width)
    if not np.all(np.isfinite(arr)):
        raise LD19ValueError(f"{what} must be finite")
    return arr


@dataclass(eq=False)
class World:
    """Static segments and circles plus dynamic targets, in metres (world frame, see the module docstring).

    ``segments`` is an (N, 4) array of ``x0, y0, x1, y1``; ``circles`` an (M, 3) array of ``cx, cy, r``;
    ``segment_reflectivity`` and ``circle_reflectivity`` hold one value in [0, 1] per primitive. ``start_pose``
    is a collision-free pose (x m, y m, yaw rad) for a robot, ``name`` a label.
    """

    segments: np.ndarray = field(default_factory=lambda: np.empty((0, 4)))
    circles: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    segment_reflectivity: np.ndarray = field(default_factory=lambda: np.empty(0))
    circle_reflectivity: np.ndarray = field(default_factory=lambda: np.empty(0))
    start_pose: Pose = (0.0, 0.0, 0.0)
    name: str = "world"
    targets: list[Target] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.segments = _as_rows(self.segments, 4, "segments")
        self.circles = _as_rows(self.circles, 3, "circles")
        self.segment_reflectivity = self._reflectivity(self.segment_reflectivity, len(self.segments))
        self.circle_reflectivity = self._reflectivity(self.circle_reflectivity, len(self.circles))
        if np.any(self.circles[:, 2] <= 0):
            raise LD19ValueError("circle radii must be positive")

    @staticmethod
    def _reflectivity(values: object, n: int) -> np.ndarray:
        arr = np.asarray(values, dtype=np.float64).reshape(-1)
        if arr.size == 0 and n:
            arr = np.full(n, DEFAULT_REFLECTIVITY)
        elif arr.size == 1 and n != 1:
            arr = np.full(n, float(arr[0]))
        if arr.size != n:
            raise LD19ValueError(f"expected {n} reflectivity values, got {arr.size}")
        if np.any((arr < 0) | (arr > 1)):
            raise LD19ValueError("reflectivity must be within [0, 1]")
        return arr

    # -- building -------------------------------------------------------------------------------------------------
    def add_segments(self, segments: object, reflectivity: float = DEFAULT_REFLECTIVITY) -> World:
        """Append segments (rows ``x0, y0, x1, y1`` in m); returns ``self`` for chaining."""
        rows = _as_rows(segments, 4, "segments")
        self.segments = np.vstack([self.segments, rows])
        self.segment_reflectivity = np.concatenate([self.segment_reflectivity, np.full(len(rows), reflectivity)])
        self._reflectivity(self.segment_reflectivity, len(self.segments))
        return self

    def add_polygon(self, points: object, *, closed: bool = True, reflectivity: float = DEFAULT_REFLECTIVITY) -> World:
        """Append the edges of a polyline through ``points`` ((K, 2) m), closed back to the first point by default."""
        pts = _as_rows(points, 2, "points")
        ends = np.roll(pts, -1, axis=0) if closed else pts[1:]
        starts = pts if closed else pts[:-1]
        return self.add_segments(np.hstack([starts, ends]), reflectivity)

    def add_box(
        self,
        cx: float,
        cy: float,
        width: float,
        depth: float,
        yaw: float = 0.0,
        reflectivity: float = DEFAULT_REFLECTIVITY,
    ) -> World:
        """Append a rectangle centred at (``cx``, ``cy``) m, ``width`` along its x axis, rotated by ``yaw`` rad."""
        c, s = math.cos(yaw), math.sin(yaw)
        hw, hd = width / 2, depth / 2
        corners = [
            (cx + c * px - s * py, cy + s * px + c * py) for px, py in ((hw, hd), (-hw, hd), (-hw, -hd), (hw, -hd))
        ]
        return self.add_polygon(corners, reflectivity=reflectivity)

    def add_rect_room(
        self, x0: float, y0: float, x1: float, y1: float, reflectivity: float = DEFAULT_REFLECTIVITY
    ) -> World:
        """Append the four walls of the axis-aligned room with corners (``x0``, ``y0``) and (``x1``, ``y1``) m."""
        return self.add_polygon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], reflectivity=reflectivity)

    def add_circle(self, cx: float, cy: float, radius: float, reflectivity: float = DEFAULT_REFLECTIVITY) -> World:
        """Append a static circle (pillar, table leg, or a round room seen from inside), metres."""
        if radius <= 0:
            raise LD19ValueError("radius must be positive")
        self.circles = np.vstack([self.circles, [[cx, cy, radius]]])
        self.circle_reflectivity = np.concatenate([self.circle_reflectivity, [reflectivity]])
        self._reflectivity(self.circle_reflectivity, len(self.circles))
        return self

    def add_target(
        self, x: float, y: float, radius: float = 0.2, reflectivity: float = 0.6, name: str = "target"
    ) -> Target:
        """Add and return a dynamic circular :class:`Target`; move it with ``target.move(x, y)`` between steps."""
        if radius <= 0:
            raise LD19ValueError("radius must be positive")
        target = Target(float(x), float(y), float(radius), float(reflectivity), name)
        self.targets.append(target)
        return target

    def remove_target(self, target: Target) -> None:
        """Remove a target previously returned by :meth:`add_target`."""
        self.targets.remove(target)

    # -- queries --------------------------------------------------------------------------------------------------
    def all_circles(self) -> tuple[np.ndarray, np.ndarray]:
        """Static circles followed by the targets at their current positions: ((M, 3) m, (M,) reflectivity)."""
        if not self.targets:
            return self.circles, self.circle_reflectivity
        dyn = np.array([(t.x, t.y, t.radius) for t in self.targets], dtype=np.float64)
        refl = np.array([t.reflectivity for t in self.targets], dtype=np.float64)
        return np.vstack([self.circles, dyn]), np.concatenate([self.circle_reflectivity, refl])

    def clearance(self, x: float, y: float) -> float:
        """Distance in m from the point (``x``, ``y``) to the nearest surface (segments, circles, targets)."""
        return float(self.clearances(np.array([[x, y]], dtype=np.float64))[0])

    def clearances(self, points: np.ndarray) -> np.ndarray:
        """:meth:`clearance` of each row of ``points`` ((K, 2) m): (K,) m, ``inf`` in a world with nothing in it."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        best = np.full(len(pts), np.inf)
        x, y = pts[:, 0], pts[:, 1]
        # one segment at a time over all points: arrays of K that stay in cache (a (K, segments, 2) block does not,
        # and cost reach() three times as long); the same operations in the same order, so the same bits
        for x0, y0, x1, y1 in self.segments.tolist():
            ex, ey = x1 - x0, y1 - y0
            ee = ex * ex + ey * ey
            rx, ry = x - x0, y - y0
            t = np.clip((rx * ex + ry * ey) / (ee if ee > 0 else 1.0), 0.0, 1.0)
            np.minimum(best, np.hypot(rx - t * ex, ry - t * ey), out=best)
        circles, _ = self.all_circles()
        if len(circles):
            d = np.abs(
                np.hypot(circles[None, :, 0] - pts[:, :1], circles[None, :, 1] - pts[:, 1:]) - circles[None, :, 2]
            )
            best = np.minimum(best, d.min(axis=1))
        return best

    def is_free(self, x: float, y: float, radius: float) -> bool:
        """Whether a disc of ``radius`` m centred at (``x``, ``y``) touches no surface (clearance > radius).

        For a point inside a round room or a box this only checks distance to the boundary, not which side it is.
        """
        return self.clearance(x, y) > radius

    def bounds(self) -> tuple[float, float, float, float]:
        """Axis-aligned bounding box (xmin, ymin, xmax, ymax) in m of the static geometry."""
        xs = [self.segments[:, 0], self.segments[:, 2]]
        ys = [self.segments[:, 1], self.segments[:, 3]]
        if len(self.circles):
            xs += [self.circles[:, 0] - self.circles[:, 2], self.circles[:, 0] + self.circles[:, 2]]
            ys += [self.circles[:, 1] - self.circles[:, 2], self.circles[:, 1] + self.circles[:, 2]]
        x = np.concatenate(xs)
        y = np.concatenate(ys)
        if x.size == 0:
            return (0.0, 0.0, 0.0, 0.0)
        return (float(x.min()), float(y.min()), float(x.max()), float(y.max()))

    def copy(self) -> World:
        """An independent copy (arrays and targets copied)."""
        return World(
            self.segments.copy(),
            self.circles.copy(),
            self.segment_reflectivity.copy(),
            self.circle_reflectivity.copy(),
            self.start_pose,
            self.name,
            [Target(t.x, t.y, t.radius, t.reflectivity, t.name) for t in self.targets],
        )


# -- built-in rooms ---------------------------------------------------------------------------------------------------
def _default() -> World:
    """A 5 x 4 m room (x -2.5..2.5, y -2..2) with two boxes and a round pillar; start at the origin facing +x."""
    w = World(name="default")
    w.add_rect_room(-2.5, -2.0, 2.5, 2.0)
    w.add_box(1.6, 1.2, 0.6, 0.4, reflectivity=0.5)
    w.add_box(-1.4, -1.2, 0.5, 0.5, yaw=0.4, reflectivity=0.9)
    w.add_circle(1.2, -1.0, 0.15, reflectivity=0.7)
    return w


def _corridor() -> World:
    """A 20 m long, 1.6 m wide corridor along +x (x -1..19, y -0.8..0.8) with two door recesses; start at x=0."""
    w = World(name="corridor")
    w.add_segments([(-1.0, -0.8, -1.0, 0.8), (19.0, -0.8, 19.0, 0.8)])
    # left wall (y=+0.8) with a 1 m recess at x 5..6; right wall (y=-0.8) with one at x 11..12
    w.add_polygon([(-1.0, 0.8), (5.0, 0.8), (5.0, 1.3), (6.0, 1.3), (6.0, 0.8), (19.0, 0.8)], closed=False)
    w.add_polygon([(-1.0, -0.8), (11.0, -0.8), (11.0, -1.3), (12.0, -1.3), (12.0, -0.8), (19.0, -0.8)], closed=False)
    return w


def _table_legs() -> World:
    """A 4 x 4 m room with a 1.2 x 0.8 m table (four 2.5 cm legs) ahead and two chairs (1.5 cm legs).

    Thin legs are hit by only a few rays per revolution (a 2.5 cm leg at 2 m subtends 1.4 deg, about two
    LD19 samples at 10 Hz): avoidance that thins the scan can clip them.
    """
    w = World(name="table_legs")
    w.add_rect_room(-1.0, -2.0, 3.0, 2.0)
    for sx in (-1, 1):
        for sy in (-1, 1):
            w.add_circle(1.5 + 0.6 * sx, 0.4 * sy, 0.025, reflectivity=0.4)
    for cx, cy in ((1.5, 1.05), (1.5, -1.05)):
        for sx in (-1, 1):
            for sy in (-1, 1):
                w.add_circle(cx + 0.2 * sx, cy + 0.2 * sy, 0.015, reflectivity=0.4)
    return w


def _open() -> World:
    """A 20 x 20 m empty hall centred on the origin: walls at 10 m, corners beyond the 12 m range."""
    w = World(name="open")
    w.add_rect_room(-10.0, -10.0, 10.0, 10.0)
    return w


#: Built-in room factories by name; call :func:`room` to get a fresh :class:`World`.
ROOMS: Final[MappingProxyType[str, Callable[[], World]]] = MappingProxyType(
    {"default": _default, "corridor": _corridor, "table_legs": _table_legs, "open": _open}
)


def room(name: str = "default") -> World:
    """A fresh copy of the built-in room ``name`` (one of :data:`ROOMS`): walls and obstacles in metres, in the
    world frame (x, y; counter-clockwise positive angles, REP-103)."""
    try:
        return ROOMS[name]()
    except KeyError:
        raise LD19ValueError(f"unknown room {name!r}: expected one of {', '.join(ROOMS)}") from None


def circular_room(radius: float, center: tuple[float, float] = (0.0, 0.0), reflectivity: float = 0.9) -> World:
    """A round room of ``radius`` m centred at ``center``: from the centre every ray returns exactly ``radius``."""
    w = World(name=f"circle{radius:g}", start_pose=(center[0], center[1], 0.0))
    w.add_circle(center[0], center[1], radius, reflectivity)
    return w
