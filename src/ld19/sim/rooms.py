"""The seeded random rooms of the evaluation: furniture among four walls (:func:`random_room`), thin poles among it
(:func:`pole_room`), and the rule that no start lies in a pocket (:func:`reach`).

Frame and units as in :mod:`ld19.sim.world` (REP-103, metres, radians). Each call builds a fresh
:class:`~ld19.sim.world.World` from its seed alone: the same seed gives the same room.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np

from ..errors import LD19ValueError
from .world import World

__all__ = ["START_ATTEMPTS", "pole_room", "random_room", "reach"]

START_ATTEMPTS: Final = 50
"""Starts drawn in one random room's furniture before the room is drawn again (see :func:`random_room`)."""


def reach(world: World, x: float, y: float, radius: float, limit: float, step: float = 0.02) -> float:
    """How far (m, in a straight line, at most ``limit`` m) the centre of a disc of ``radius`` m can get from
    (``x``, ``y``) without the disc touching anything; 0 when it does not fit there.

    A flood fill from (``x``, ``y``) over the square grid of ``step`` m around it, within ``limit`` m, of the
    points whose :meth:`World.clearance` exceeds ``radius``, neighbour to neighbour (4-connected): exact up to the
    grid, which can pass a gap up to ``step`` narrower than ``2 * radius``.
    """
    if not (limit > 0 and step > 0):
        raise LD19ValueError(f"limit and step must be > 0 m, got {limit!r} and {step!r}")
    n = math.ceil(limit / step) + 1
    offsets = np.arange(-n, n + 1) * step
    gx, gy = np.meshgrid(offsets, offsets, indexing="ij")
    free = world.clearances(np.column_stack([gx.ravel() + x, gy.ravel() + y])).reshape(gx.shape) > radius
    far = np.hypot(gx, gy) >= limit
    seen = np.zeros_like(free)
    seen[n, n] = free[n, n]
    while seen.any():
        grown = seen.copy()
        grown[1:] |= seen[:-1]
        grown[:-1] |= seen[1:]
        grown[:, 1:] |= seen[:, :-1]
        grown[:, :-1] |= seen[:, 1:]
        grown &= free
        if (grown & far).any():
            return float(limit)
        if np.array_equal(grown, seen):
            break
        seen = grown
    return float(np.hypot(gx[seen], gy[seen]).max()) if seen.any() else 0.0


def random_room(
    seed: int,
    *,
    size: tuple[float, float] = (3.0, 10.0),
    n_boxes: tuple[int, int] = (2, 8),
    n_circles: tuple[int, int] = (1, 8),
    clearance: float = 0.5,
    escape: float = 2.0,
) -> World:
    """A seeded random rectangular room with boxes and circles, and a start pose with ``clearance`` m free around it
    from which a disc of radius ``clearance`` can get ``escape`` m away.

    Width and depth are drawn uniformly from ``size`` (m); the number of boxes and circles from the inclusive ranges
    ``n_boxes`` and ``n_circles``. Boxes are 0.2-1.2 m a side at random yaw; circles 0.02-0.3 m radius (thin legs
    included). Obstacles that would come within ``clearance`` m of the start are not placed, so
    ``world.is_free(*world.start_pose[:2], clearance)`` always holds. If the furniture then closes the start into a
    pocket, from which a disc of radius ``clearance`` cannot get ``escape`` m away (:func:`reach`), the start is
    drawn again (uniformly in the room, yaw too) until it is free by ``clearance``, outside every box and circle and
    not in such a pocket (the whole room is drawn again after :data:`START_ATTEMPTS` starts), so a robot is never
    evaluated in a pocket it cannot leave. The defaults: 0.5 m
    is the widest footprint the evaluation uses (0.45 m) with 5 cm to spare; 2 m is twice the diameter of its trap
    circle (:data:`ld19.sim.metrics.TRAP_RADIUS`). The same ``seed`` gives the same room.
    """
    rng = np.random.default_rng(np.random.SeedSequence([0x5EED, int(seed)]))
    lo, hi = size
    margin = clearance + 0.05
    for _room in range(100):
        width, depth = (float(v) for v in rng.uniform(lo, hi, 2))
        if width <= 2 * margin or depth <= 2 * margin:
            raise LD19ValueError("the room is too small for the requested clearance")
        w = World(name=f"random{seed}")
        w.add_rect_room(0.0, 0.0, width, depth, reflectivity=float(rng.uniform(0.5, 0.95)))
        sx = float(rng.uniform(margin, width - margin))
        sy = float(rng.uniform(margin, depth - margin))
        w.start_pose = (sx, sy, float(rng.uniform(-math.pi, math.pi)))
        boxes: list[tuple[float, float, float, float, float]] = []
        for _ in range(int(rng.integers(n_boxes[0], n_boxes[1] + 1))):
            bw, bd = (float(v) for v in rng.uniform(0.2, 1.2, 2))
            cx, cy = float(rng.uniform(0, width)), float(rng.uniform(0, depth))
            yaw = float(rng.uniform(0, math.pi))
            trial = World().add_box(cx, cy, bw, bd, yaw)
            if trial.clearance(sx, sy) > clearance and not _in_box((cx, cy, bw, bd, yaw), sx, sy):
                w.add_segments(trial.segments, float(rng.uniform(0.1, 0.95)))
                boxes.append((cx, cy, bw, bd, yaw))
        for _ in range(int(rng.integers(n_circles[0], n_circles[1] + 1))):
            r = float(rng.choice([rng.uniform(0.02, 0.04), rng.uniform(0.05, 0.3)]))
            cx, cy = float(rng.uniform(0, width)), float(rng.uniform(0, depth))
            if math.hypot(cx - sx, cy - sy) - r > clearance:
                w.add_circle(cx, cy, r, float(rng.uniform(0.1, 0.95)))
        for _start in range(START_ATTEMPTS):
            inside = any(_in_box(b, sx, sy) for b in boxes) or bool(
                np.any(np.hypot(w.circles[:, 0] - sx, w.circles[:, 1] - sy) < w.circles[:, 2])
            )
            if not inside and w.is_free(sx, sy, clearance) and reach(w, sx, sy, clearance, escape) >= escape:
                return w
            sx, sy = float(rng.uniform(margin, width - margin)), float(rng.uniform(margin, depth - margin))
            w.start_pose = (sx, sy, float(rng.uniform(-math.pi, math.pi)))
    raise LD19ValueError(f"random room {seed}: no start from which a {clearance:g} m disc can get {escape:g} m away")


def _in_box(box: tuple[float, float, float, float, float], x: float, y: float) -> bool:
    """Whether (``x``, ``y``) m lies inside the box (centre x, y, width, depth m, yaw rad) of :meth:`World.add_box`."""
    cx, cy, bw, bd, yaw = box
    px = math.cos(yaw) * (x - cx) + math.sin(yaw) * (y - cy)
    py = -math.sin(yaw) * (x - cx) + math.cos(yaw) * (y - cy)
    return abs(px) < bw / 2 and abs(py) < bd / 2


def pole_room(
    seed: int,
    *,
    n_poles: tuple[int, int] = (4, 12),
    pole_radius: tuple[float, float] = (0.015, 0.040),
    clearance: float = 0.5,
    escape: float = 2.0,
) -> World:
    """:func:`random_room` ``seed`` with thin poles among its furniture: a seeded number in the inclusive range
    ``n_poles`` of circles with radii drawn uniformly from ``pole_radius`` (m; 15-40 mm by default, chair and
    table legs, a coat stand), each placed at random inside the room, clear of the other obstacles by 2 cm and of
    the start by ``clearance`` m, and not where it would close the start into a pocket from which a disc of radius
    ``clearance`` cannot get ``escape`` m away (:func:`reach`; a position that would is drawn again). Thin poles
    return only a few rays per revolution, and a wide footprint passes them with little room. The same ``seed``
    gives the same room.
    """
    w = random_room(seed, clearance=clearance, escape=escape)
    w.name = f"poles{seed}"
    rng = np.random.default_rng(np.random.SeedSequence([0x901E, int(seed)]))
    x0, y0, x1, y1 = w.bounds()
    sx, sy, _ = w.start_pose
    for _ in range(int(rng.integers(n_poles[0], n_poles[1] + 1))):
        for _attempt in range(50):
            r = float(rng.uniform(*pole_radius))
            cx, cy = float(rng.uniform(x0 + r + 0.05, x1 - r - 0.05)), float(rng.uniform(y0 + r + 0.05, y1 - r - 0.05))
            if math.hypot(cx - sx, cy - sy) - r > clearance and w.is_free(cx, cy, r + 0.02):
                w.add_circle(cx, cy, r, float(rng.uniform(0.3, 0.9)))
                near = math.hypot(cx - sx, cy - sy) - r < escape + clearance + 0.1  # else outside reach's grid
                if not near or reach(w, sx, sy, clearance, escape) >= escape:
                    break
                w.circles, w.circle_reflectivity = w.circles[:-1], w.circle_reflectivity[:-1]
    return w
