"""Improved goto's detours: what getting round an obstacle that blocks a heading costs, judged from the free-travel
histogram alone.

Frames and units: the robot frame REP-103 (x forward, y left, rad CCW), headings dividing the whole circle evenly
from -pi (as :data:`behaviours.improved.goto.HEADINGS`); m, rad. Pure functions of arrays; constant tables only.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

from .. import kernels

__all__ = ["DEPTH", "SPAN", "detours"]

F64 = npt.NDArray[np.float64]

DEPTH: Final = 0.5
"""m: a heading gets past an obstacle that blocks another when its free travel is this much longer."""
SPAN: Final = 30
"""Headings to each side (90 degrees of 120 headings) within which a way past a blocking obstacle is looked for."""

_COUNT = 120
_STEPS = np.array([k for j in range(1, SPAN + 1) for k in (j, -j)])  # nearest first, each side in turn
_AROUND = (np.arange(_COUNT)[:, None] + _STEPS[None, :]) % _COUNT
_SIDEWAYS = np.sin(np.minimum(np.abs(_STEPS) * 2.0 * math.pi / _COUNT, math.pi / 2))
_ROWS = np.arange(_COUNT)


def detours(free: F64, along: F64, horizon: float) -> F64:
    """Per heading (120, from -pi), blocked short of its point nearest the goal (its free travel ``free``, m, less
    than ``along``, m, the goal's distance along it, both up to ``horizon`` m): the sideways way round what blocks
    it (m), its free travel times the sine of the angle to the nearest heading within :data:`SPAN` whose free
    travel is :data:`DEPTH` longer (1 when none is): a pole costs about its width and the clearance, a pocket
    between obstacles or the bottom of a U about its depth, a wall across the way the most. 0 for the headings
    not blocked so. ``behaviours._kernels.detours`` is the compiled twin (the same bits)."""
    native = kernels.KERNELS
    if native is not None:
        done: F64 = native.detours(free, along, horizon, DEPTH, _SIDEWAYS)
        return done
    capped = np.minimum(free, horizon)
    blocked = capped < np.minimum(along, horizon)
    past = capped[_AROUND] > capped[:, None] + DEPTH
    first = np.argmax(past, axis=1)
    side = np.where(past[_ROWS, first], _SIDEWAYS[first], 1.0)
    out: F64 = np.where(blocked, capped * side, 0.0)
    return out
