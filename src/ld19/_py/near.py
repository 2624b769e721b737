"""The LD06/LD19 vendor's near-range noise filter in Python, the twin of ``_c/near.c``."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["near_filter"]

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]


def near_filter(native: F64, dist: npt.NDArray[np.uint16], inten: U8, gap_max: float) -> npt.NDArray[np.bool_]:
    """The LD06/LD19 vendor noise filter on one scan; True = point removed.

    Points at 5000 mm or more are untouched. The others (distance 0 included), in angle order (stable), form groups:
    a new group starts when the angle gap exceeds ``gap_max`` degrees or the distance changes by more than 3 % of
    the previous point's. The last and first groups merge across 0/360 when neither condition separates them there.
    Groups of more than 15 points stay; groups of 1-2 points go unless their integer mean intensity is at least 220;
    other groups go when their integer mean intensity is 15 or less.
    """
    removed = np.zeros(len(native), np.bool_)
    order = np.argsort(native, kind="stable")
    idx = order[dist[order] < 5000]
    if len(idx) == 0:
        return removed

    def splits(gap: F64, d_prev: F64, d_next: F64) -> npt.NDArray[np.bool_]:
        out: npt.NDArray[np.bool_] = (gap > gap_max) | (np.abs(d_next - d_prev) > 0.03 * d_prev)
        return out

    d = dist[idx].astype(np.float64)
    ang = native[idx]
    group = np.concatenate(([0], np.cumsum(splits(ang[1:] - ang[:-1], d[:-1], d[1:]))))
    g = int(group[-1])
    if g > 0 and not splits(np.array([ang[0] + 360.0 - ang[-1]]), d[-1:], d[:1])[0]:
        group[group == g] = 0
    count = np.bincount(group, minlength=g + 1)
    total = np.zeros(g + 1, np.int64)
    np.add.at(total, group, inten[idx].astype(np.int64))
    c = count[group]
    mean = total[group] // c
    gone = (c <= 15) & (((c <= 2) & (mean < 220)) | ((c > 2) & (mean <= 15)))
    removed[idx[gone]] = True
    return removed
