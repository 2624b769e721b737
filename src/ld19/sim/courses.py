"""Seeded go-to-goal courses: a world, a start, a goal and a time limit, in families that each test something.

Frame and units as in :mod:`ld19.sim.world` (REP-103 world frame, metres, radians, seconds). Every course is built
from its family and seed alone (the same seed gives the same course), and every reachable goal is checked
reachable for a disc of :data:`PASS_RADIUS` (:func:`passable`), so a failure is the behaviour's.

The families (:data:`FAMILIES`):

* ``poles``: a field of 0.075 m-radius poles on a 0.15 m grid inside a 4.5 m-wide corridor, the goal 10 m ahead
  (the layout of a well-known benchmark of constrained navigation: cells filled at random, then smoothed by a
  cellular automaton into clusters and walls);
* ``office``: two or three rooms in a row, joined by doorways 0.55-0.9 m wide, with furniture;
* ``utrap``: a U-shaped trap (a dead end 1.2-2.4 m wide and 1-2 m deep) open toward the start, the goal behind it;
* ``forest``: poles of 3-10 cm radius at random, 0.2-1.2 per square metre;
* ``behind``: one of :func:`~ld19.sim.rooms.random_room`'s rooms, the goal 1.5-4 m behind the start;
* ``inside``: the goal inside a pillar or a box (unreachable: the robot should stop at the nearest safe point).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Final

import numpy as np

from ..errors import LD19ValueError
from .rooms import random_room
from .world import Pose, World

__all__ = ["CELL", "FAMILIES", "PASS_RADIUS", "POLE_RADIUS", "Course", "course", "courses", "passable"]

CELL: Final = 0.15
"""m: the pole field's grid."""
POLE_RADIUS: Final = 0.075
"""m: the pole field's poles (one per filled cell)."""
PASS_RADIUS: Final = 0.23
"""m: every reachable goal is reachable by a disc of this radius (a 0.2 m footprint with 3 cm to spare)."""
TIME_FACTOR: Final = 4.0
"""A course's time limit is 30 s plus this many times the straight-line time at :data:`SPEED`."""
SPEED: Final = 0.3
"""m/s: the speed the time limits are computed for."""
DRAWS: Final = 50
"""Layouts drawn for one seed before giving up (each checked with :func:`passable`)."""


@dataclass(frozen=True, eq=False)
class Course:
    """One course: ``world`` (m), the robot's ``start`` pose (x m, y m, yaw rad), the ``goal`` (x, y m, world
    frame), the time limit ``seconds`` (s), and whether the goal is ``inside`` an obstacle (then the best a robot
    can do is stop at the safe point nearest it, ``nearest`` m from the goal for a disc of :data:`PASS_RADIUS`).
    """

    name: str
    family: str
    seed: int
    world: World
    start: Pose
    goal: tuple[float, float]
    seconds: float
    inside: bool = False
    nearest: float = 0.0

    @property
    def straight(self) -> float:
        """The start-to-goal distance (m)."""
        return math.hypot(self.goal[0] - self.start[0], self.goal[1] - self.start[1])


def _limit(distance: float) -> float:
    """The time limit (s) of a course whose goal is ``distance`` m from its start."""
    return 30.0 + TIME_FACTOR * distance / SPEED


def passable(world: World, start: tuple[float, float], goal: tuple[float, float], radius: float) -> bool:
    """Whether a disc of ``radius`` m can move from ``start`` to ``goal`` (x, y m) without touching anything: a
    flood fill over a 0.05 m grid of the world's bounds of the points whose clearance exceeds ``radius``
    (8-connected; exact up to the grid)."""
    step = 0.05
    x0, y0, x1, y1 = world.bounds()
    xs, ys = np.arange(x0, x1 + step, step), np.arange(y0, y1 + step, step)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    clear = np.concatenate([world.clearances(pts[k : k + 4096]) for k in range(0, len(pts), 4096)])
    free = clear.reshape(gx.shape) > radius

    def cell(p: tuple[float, float]) -> tuple[int, int]:
        return round((p[0] - x0) / step), round((p[1] - y0) / step)

    (si, sj), (ti, tj) = cell(start), cell(goal)
    if not (free[si, sj] and free[ti, tj]):
        return False
    seen = np.zeros_like(free)
    seen[si, sj] = True
    while not seen[ti, tj]:
        grown = seen.copy()
        grown[1:] |= grown[:-1].copy()
        grown[:-1] |= grown[1:].copy()
        grown[:, 1:] |= grown[:, :-1].copy()
        grown[:, :-1] |= grown[:, 1:].copy()
        grown &= free
        if np.array_equal(grown, seen):
            return False
        seen = grown
    return True


def _rng(family: str, seed: int, draw: int) -> np.random.Generator:
    """The random numbers of ``family``'s course ``seed``, layout ``draw``."""
    tag = sum(ord(ch) << (8 * k) for k, ch in enumerate(family))
    return np.random.default_rng(np.random.SeedSequence([0x60A1, tag, int(seed), draw]))


def _smoothed(rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """A random fill of cells (20-35 % at first) smoothed by 1-3 rounds of a cellular automaton (a cell is
    filled when at least 5 of its 8 neighbours are, emptied when at most 2 are): clusters, walls and gaps."""
    filled = rng.random(shape) < rng.uniform(0.20, 0.35)
    for _ in range(int(rng.integers(1, 4))):
        pad = np.pad(filled, 1).astype(np.int8)
        around = sum(
            pad[1 + di : 1 + di + shape[0], 1 + dj : 1 + dj + shape[1]]
            for di in (-1, 0, 1)
            for dj in (-1, 0, 1)
            if di or dj
        )
        filled = np.where(around >= 5, True, np.where(around <= 2, False, filled))
    return filled


def _poles(rng: np.random.Generator) -> World:
    """A pole-field corridor: walls at y = +-2.25 m from x = -1 to 12 m, poles on 0.15 m cells over x 1.5-8.5 m."""
    w = World(name="poles")
    w.add_rect_room(-1.0, -2.25, 12.0, 2.25)
    filled = _smoothed(rng, (47, 30))
    inner = np.pad(filled, 1, constant_values=True)
    solid = np.ones_like(filled)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            solid &= inner[1 + di : 1 + di + 47, 1 + dj : 1 + dj + 30]
    i, j = np.nonzero(filled & ~solid)  # a pole inside a cluster can neither be seen nor touched
    xs, ys = 1.5 + CELL / 2 + CELL * i, -2.25 + CELL / 2 + CELL * j
    w.circles = np.column_stack([xs, ys, np.full(xs.size, POLE_RADIUS)])
    w.circle_reflectivity = rng.uniform(0.4, 0.9, xs.size)
    return w


def poles(seed: int) -> Course:
    """The pole-field corridor ``seed``: start (0, 0) facing +x, goal (10, 0)."""
    for draw in range(DRAWS):
        w = _poles(_rng("poles", seed, draw))
        if passable(w, (0.0, 0.0), (10.0, 0.0), PASS_RADIUS):
            w.name = f"poles-{seed}"
            return Course(w.name, "poles", seed, w, (0.0, 0.0, 0.0), (10.0, 0.0), _limit(10.0))
    raise LD19ValueError(f"pole course {seed}: no passable layout in {DRAWS} draws")


def _free_spot(
    w: World, rng: np.random.Generator, box: tuple[float, float, float, float], clear: float
) -> tuple[float, float] | None:
    """A point (x, y m) drawn uniformly in ``box`` (x0, y0, x1, y1 m) at least ``clear`` m from every surface, or
    ``None`` after 50 draws."""
    for _ in range(50):
        x, y = float(rng.uniform(box[0], box[2])), float(rng.uniform(box[1], box[3]))
        if w.clearance(x, y) > clear:
            return (x, y)
    return None


def _office(rng: np.random.Generator) -> tuple[World, Pose, tuple[float, float]] | None:
    """Two or three rooms in a row along x, 3-4 m each and 3-5 m deep, the walls between them with one doorway
    0.55-0.9 m wide each, 1-3 boxes of furniture a room; the start in the first room, the goal in the last."""
    n, depth = int(rng.integers(2, 4)), float(rng.uniform(3.0, 5.0))
    widths = rng.uniform(3.0, 4.0, n)
    edges = np.concatenate(([0.0], np.cumsum(widths)))
    w = World(name="office")
    w.add_rect_room(0.0, 0.0, float(edges[-1]), depth)
    for x in edges[1:-1]:
        door = float(rng.uniform(0.55, 0.9))
        lo = float(rng.uniform(0.3, depth - 0.3 - door))
        w.add_segments([(x, 0.0, x, lo), (x, lo + door, x, depth)])
    for k in range(n):
        for _ in range(int(rng.integers(1, 4))):
            cx, cy = float(rng.uniform(edges[k] + 0.6, edges[k + 1] - 0.6)), float(rng.uniform(0.5, depth - 0.5))
            bw, bd = (float(v) for v in rng.uniform(0.3, 1.0, 2))
            w.add_box(cx, cy, bw, bd, yaw=float(rng.uniform(0, math.pi)))
    start = _free_spot(w, rng, (0.4, 0.4, edges[1] - 0.4, depth - 0.4), 0.5)
    goal = _free_spot(w, rng, (edges[-2] + 0.4, 0.4, edges[-1] - 0.4, depth - 0.4), 0.7)
    if start is None or goal is None:
        return None
    return w, (start[0], start[1], float(rng.uniform(-math.pi, math.pi))), goal


def _utrap(rng: np.random.Generator) -> tuple[World, Pose, tuple[float, float]] | None:
    """A 10 x 8 m hall with a U-shaped trap 1.2-2.4 m wide and 1-2 m deep, open toward the start, the goal 1.5-3
    m behind its bottom; a few poles about."""
    w = World(name="utrap")
    w.add_rect_room(0.0, 0.0, 10.0, 8.0)
    width, depth = float(rng.uniform(1.2, 2.4)), float(rng.uniform(1.0, 2.0))
    bx, cy = float(rng.uniform(4.0, 5.5)), float(rng.uniform(3.0, 5.0))
    top, bottom = cy + width / 2, cy - width / 2
    w.add_polygon([(bx - depth, top), (bx, top), (bx, bottom), (bx - depth, bottom)], closed=False)
    for _ in range(int(rng.integers(0, 5))):
        w.add_circle(float(rng.uniform(1.0, 9.0)), float(rng.uniform(0.5, 7.5)), float(rng.uniform(0.03, 0.1)))
    sy = cy + float(rng.uniform(-0.3, 0.3)) * width
    start = (float(rng.uniform(1.0, bx - depth - 1.0)), sy, 0.0)
    goal = (bx + float(rng.uniform(1.5, 3.0)), cy + float(rng.uniform(-0.5, 0.5)))
    if w.clearance(*start[:2]) <= 0.5 or w.clearance(*goal) <= 0.7:
        return None
    return w, start, goal


def _forest(rng: np.random.Generator) -> tuple[World, Pose, tuple[float, float]] | None:
    """A 12 x 6 m hall with poles of 3-10 cm radius, 0.2-1.2 per square metre over x 2-10 m; start (1, 3) facing
    +x, the goal at x = 11 m."""
    w = World(name="forest")
    w.add_rect_room(0.0, 0.0, 12.0, 6.0)
    count = int(rng.poisson(float(rng.uniform(0.2, 1.2)) * 8.0 * 6.0))
    xs, ys, rs = rng.uniform(2.0, 10.0, count), rng.uniform(0.0, 6.0, count), rng.uniform(0.03, 0.10, count)
    w.circles = np.column_stack([xs, ys, rs])
    w.circle_reflectivity = rng.uniform(0.3, 0.9, count)
    return w, (1.0, 3.0, 0.0), (11.0, float(rng.uniform(1.0, 5.0)))


def _behind(rng: np.random.Generator, seed: int) -> tuple[World, Pose, tuple[float, float]] | None:
    """One of :func:`~ld19.sim.rooms.random_room`'s rooms, the goal 1.5-4 m away within 45 degrees of straight
    behind the start."""
    w = random_room(seed + 1000 * int(rng.integers(0, 1000)))
    x, y, yaw = w.start_pose
    away, turn = float(rng.uniform(1.5, 4.0)), yaw + math.pi + float(rng.uniform(-math.pi / 4, math.pi / 4))
    goal = (x + away * math.cos(turn), y + away * math.sin(turn))
    x0, y0, x1, y1 = w.bounds()
    if not (x0 < goal[0] < x1 and y0 < goal[1] < y1) or w.clearance(*goal) <= 0.5:
        return None
    return w, w.start_pose, goal


def _inside(rng: np.random.Generator) -> tuple[World, Pose, tuple[float, float], float] | None:
    """An 8 x 6 m hall with a pillar (0.25-0.5 m radius) or a box (0.5-1 m a side) 3-5 m ahead of the start, the
    goal at its centre; also returns the distance from the goal to the nearest safe point (m)."""
    w = World(name="inside")
    w.add_rect_room(0.0, 0.0, 8.0, 6.0)
    gx, gy = float(rng.uniform(4.0, 6.0)), float(rng.uniform(2.0, 4.0))
    if rng.random() < 0.5:
        radius = float(rng.uniform(0.25, 0.5))
        w.add_circle(gx, gy, radius)
        nearest = radius + PASS_RADIUS
    else:
        side = float(rng.uniform(0.5, 1.0))
        w.add_box(gx, gy, side, side, yaw=float(rng.uniform(0, math.pi)))
        nearest = side / 2 + PASS_RADIUS
    return w, (1.0, float(rng.uniform(1.5, 4.5)), float(rng.uniform(-math.pi, math.pi))), (gx, gy), nearest


_Layout = Callable[[np.random.Generator, int], tuple[Any, ...] | None]

_LAYOUTS: Final[Mapping[str, _Layout]] = MappingProxyType(
    {
        "office": lambda rng, seed: _office(rng),
        "utrap": lambda rng, seed: _utrap(rng),
        "forest": lambda rng, seed: _forest(rng),
        "behind": _behind,
        "inside": lambda rng, seed: _inside(rng),
    }
)

FAMILIES: Final[Mapping[str, int]] = MappingProxyType(
    {"poles": 40, "office": 20, "utrap": 20, "forest": 20, "behind": 20, "inside": 10}
)
"""The course families (see the module docstring) and how many seeded courses each has in :func:`courses`."""


def course(family: str, seed: int) -> Course:
    """Course ``seed`` of ``family`` (one of :data:`FAMILIES`): world in m, poses in m and rad, the time limit
    in s; the same arguments give the same course."""
    if family == "poles":
        return poles(seed)
    if family not in _LAYOUTS:
        raise LD19ValueError(f"unknown course family {family!r}: expected one of {', '.join(FAMILIES)}")
    for draw in range(DRAWS):
        made = _LAYOUTS[family](_rng(family, seed, draw), seed)
        if made is None:
            continue
        w, start, goal, *rest = made
        inside = family == "inside"
        if inside or passable(w, start[:2], goal, PASS_RADIUS):
            w.name = f"{family}-{seed}"
            distance = math.hypot(goal[0] - start[0], goal[1] - start[1])
            return Course(w.name, family, seed, w, start, goal, _limit(distance), inside, *rest)
    raise LD19ValueError(f"{family} course {seed}: no passable layout in {DRAWS} draws")


def courses(families: Mapping[str, int] = FAMILIES) -> list[Course]:
    """Every course: seeds ``0 .. count - 1`` of each family of ``families`` (name -> count), in that order."""
    return [course(name, seed) for name, count in families.items() for seed in range(count)]
