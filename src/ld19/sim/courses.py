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
from typing import Final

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
"""A course's time limit is this many times the straight-line time at :data:`SPEED`, and at least 30 s."""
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
    return max(30.0, TIME_FACTOR * distance / SPEED)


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
        return int(round((p[0] - x0) / step)), int(round((p[1] - y0) / step))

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
