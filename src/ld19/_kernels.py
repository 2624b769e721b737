"""numba kernels for the loops that are natural as loops: fixed-bin LaserScan minimum and the near filter.

Imported lazily (``ld19.scan`` imports this module on first use), so ``import ld19`` never imports numba. The
kernels are compiled with ``cache=True``: the first call in a fresh environment compiles them (about a second),
later processes load the cached machine code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["bin_min", "near_filter"]


@njit(cache=True, nogil=True)
def bin_min(angle, rng, intensity, angle_min, bins):  # type: ignore[no-untyped-def]
    """Per bin of ``[angle_min, angle_min + 2*pi)`` (``bins`` equal bins), the minimum finite ``rng`` and the
    intensity of that same point (first point wins ties). Empty bins hold NaN. Returns float32 arrays."""
    ranges = np.full(bins, np.nan, np.float32)
    intens = np.full(bins, np.nan, np.float32)
    best = np.full(bins, np.inf)
    two_pi = 2.0 * math.pi
    inc = two_pi / bins
    for j in range(angle.shape[0]):
        r = rng[j]
        if not math.isfinite(r):  # NaN (filtered) ranges never enter a bin
            continue
        x = (angle[j] - angle_min) % two_pi
        b = int(x / inc)  # bin k covers [angle_min + k*inc, angle_min + (k+1)*inc)
        if b >= bins:
            b = bins - 1
        if r < best[b]:
            best[b] = r
            ranges[b] = r
            intens[b] = intensity[j]
    return ranges, intens


@njit(cache=True, nogil=True)
def _splits(gap, d_prev, d_next, gap_max):  # type: ignore[no-untyped-def]
    return gap > gap_max or abs(float(d_next) - float(d_prev)) > 0.03 * float(d_prev)


@njit(cache=True, nogil=True)
def near_filter(angle_deg, dist, intensity, gap_max):  # type: ignore[no-untyped-def]
    """The LD06/LD19 vendor noise filter on one revolution; returns a bool array, True = point removed.

    Points at 5000 mm or more are untouched. The others (distance 0 included), in angle order, form groups: a new
    group starts when the angle gap exceeds ``gap_max`` degrees or the distance changes by more than 3 % of the
    previous point's. The last and first groups merge across 0/360 when neither condition separates them there.
    Groups of more than 15 points stay; groups of 1-2 points go unless their integer mean intensity is at least 220;
    other groups go when their integer mean intensity is 15 or less.
    """
    n = angle_deg.shape[0]
    removed = np.zeros(n, np.bool_)
    order = np.argsort(angle_deg, kind="mergesort")
    idx = np.empty(n, np.int64)
    m = 0
    for k in range(n):
        j = order[k]
        if dist[j] < 5000:
            idx[m] = j
            m += 1
    if m == 0:
        return removed
    group = np.zeros(m, np.int64)
    g = 0
    for k in range(1, m):
        a = idx[k - 1]
        b = idx[k]
        if _splits(angle_deg[b] - angle_deg[a], dist[a], dist[b], gap_max):
            g += 1
        group[k] = g
    if g > 0:
        a = idx[m - 1]
        b = idx[0]
        if not _splits(angle_deg[b] + 360.0 - angle_deg[a], dist[a], dist[b], gap_max):
            for k in range(m):
                if group[k] == g:
                    group[k] = 0
    count = np.zeros(g + 1, np.int64)
    total = np.zeros(g + 1, np.int64)
    for k in range(m):
        count[group[k]] += 1
        total[group[k]] += intensity[idx[k]]
    for k in range(m):
        c = count[group[k]]
        mean = total[group[k]] // c
        if c > 15:
            continue
        if (c <= 2 and mean < 220) or (c > 2 and mean <= 15):
            removed[idx[k]] = True
    return removed
