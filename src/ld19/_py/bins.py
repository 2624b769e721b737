"""Fixed bins of one turn in Python, the twin of ``ld_bin`` in ``_c/bins.c`` (``ld19.scan.bin_timing`` is the
twin of its ``ld_bin_timing``): each bin's minimum finite range and that point's intensity."""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

__all__ = ["bin_min"]

_TWO_PI: Final = 2 * math.pi

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]


def bin_min(
    angle: F64, rng: F64, inten: U8, angle_min: float, bins: int, sign: float = 1.0
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """Fixed-bin minimum of one scan: ``bins`` equal bins of one turn from ``angle_min`` (rad), counter-clockwise
    (``sign = 1``) or clockwise (``sign = -1``); each holds the minimum finite range and the intensity of that
    point (the first point wins ties), NaN when empty."""
    ranges = np.full(bins, np.nan, np.float32)
    intens = np.full(bins, np.nan, np.float32)
    ok = np.flatnonzero(np.isfinite(rng))
    x = (angle[ok] - angle_min) * sign
    out = (x < 0.0) | (x >= _TWO_PI)
    x[out] = np.mod(x[out], _TWO_PI)
    b = np.minimum((x / (_TWO_PI / bins)).astype(np.int64), bins - 1)
    r = rng[ok]
    order = np.lexsort((ok, r, b))
    first = order[np.concatenate(([True], b[order][1:] != b[order][:-1]))] if len(order) else order
    ranges[b[first]] = r[first].astype(np.float32)
    intens[b[first]] = inten[ok[first]].astype(np.float32)
    return ranges, intens
