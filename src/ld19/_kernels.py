"""numba kernels for the loops that are natural as loops: fixed-bin LaserScan minimum and the near filter.

Imported lazily (``ld19.scan`` imports this module on first use), so ``import ld19`` never imports numba. The
kernels are compiled with ``cache=True``: the first call in a fresh environment compiles them (about a second),
later processes load the cached machine code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["bin_min_many", "bin_points", "near_filter", "point_times", "points", "segment"]


@njit(inline="always")
def _bin(angle, angle_min, inc, bins):  # type: ignore[no-untyped-def]
    """Bin of ``angle`` (rad): bin k covers [angle_min + k*inc, angle_min + (k+1)*inc) of one turn."""
    x = angle - angle_min
    if x < 0.0 or x >= 2.0 * math.pi:  # only when angle_min is not -pi (Scan angles lie in [-pi, pi))
        x %= 2.0 * math.pi
    return min(int(x / inc), bins - 1)


@njit(cache=True, nogil=True, error_model="numpy")
def bin_min_many(angle, rng, intensity, starts, lengths, angle_min, bins):  # type: ignore[no-untyped-def]
    """Fixed-bin LaserScan minimum of many scans at once; scan ``s`` is ``[starts[s], starts[s] + lengths[s])``
    of the point arrays. Per bin of ``[angle_min, angle_min + 2*pi)`` (``bins`` equal bins): the minimum finite
    range and the intensity of that same point (first point wins ties); empty bins hold NaN. Returns ``(n, bins)``
    float32 ranges and intensities."""
    n = starts.shape[0]
    ranges = np.full((n, bins), np.nan, np.float32)
    intens = np.full((n, bins), np.nan, np.float32)
    best = np.empty(bins)
    inc = 2.0 * math.pi / bins
    for s in range(n):
        best[:] = np.inf
        for j in range(starts[s], starts[s] + lengths[s]):
            r = rng[j]
            if not math.isfinite(r):  # NaN (filtered) ranges never enter a bin
                continue
            b = _bin(angle[j], angle_min, inc, bins)
            if r < best[b]:
                best[b] = r
                ranges[s, b] = r
                intens[s, b] = intensity[j]
    return ranges, intens


@njit(cache=True, nogil=True, error_model="numpy")
def _splits(gap, d_prev, d_next, gap_max):  # type: ignore[no-untyped-def]
    return gap > gap_max or abs(float(d_next) - float(d_prev)) > 0.03 * float(d_prev)


@njit(cache=True, nogil=True, error_model="numpy")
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


@njit(cache=True, nogil=True, error_model="numpy")
def segment(  # type: ignore[no-untyped-def]
    start, end, ts, speed, prev, has_prev, skip, limit, final, sps, max_gap_ms, max_gap_units
):
    """The rules of ``ld19.revolutions`` as one sequential pass (its numpy functions are the reference).

    ``start``/``end``/``ts``/``speed``: int64 packet headers; ``prev``: int64[5] (start, end, ts, speed, t_ms) of the
    packet before, valid when ``has_prev``. Returns ``(t_ms, pos, kind, lost_pos, lost_count)``: unwrapped ms per
    packet, scan-start point positions after ``skip`` with ``kind`` True for a wrap (False: reset), and the point
    positions (>= ``skip``) that lost packets are charged to.
    """
    n = start.shape[0]
    n_points = n * 12
    t_ms = np.empty(n, np.int64)
    cap = 2 * n + n_points // limit + 4
    pos = np.empty(cap, np.int64)
    kind = np.empty(cap, np.bool_)
    lost_pos = np.empty(n, np.int64)
    lost_cnt = np.empty(n, np.int64)
    m = 0
    nl = 0
    seg = skip
    if has_prev:
        p_start, p_end, p_ts, p_speed, t = prev[0], prev[1], prev[2], prev[3], prev[4]
    else:
        p_start, p_end, p_ts, p_speed, t = start[0], start[0], ts[0], speed[0], ts[0]
    for k in range(n):
        s, e = start[k], end[k]
        step_ms = (ts[k] - p_ts) % 30000
        backwards = step_ms > 15000
        if backwards or (k == 0 and not has_prev):
            step_ms = 0
        t += step_ms
        t_ms[k] = t
        gap = (s - p_end) % 36000
        reset = backwards or step_ms > max_gap_ms or gap > max_gap_units or (k == 0 and not has_prev)
        cross = (s < p_end) and not reset
        p_diff = (p_end - p_start) % 36000
        step = p_diff / 11.0 if p_diff > 0 else p_speed * 100.0 / sps
        if not reset and step > 0:
            lost = math.floor((gap / step - 1.0) / 12.0 + 0.5)
            if lost > 0:
                target = 12 * k
                if cross and p_end + gap / 2.0 < 36000:
                    target -= 1
                if target >= skip:
                    lost_pos[nl] = target
                    lost_cnt[nl] = lost
                    nl += 1
        boundary_at = -1
        if reset or cross:
            boundary_at = 12 * k
        for rep in range(2):
            if rep == 1:
                boundary_at = -1
                if e < s:
                    diff = (e - s) % 36000
                    need = (36000 - s) * 11
                    boundary_at = 12 * k + (need + diff - 1) // diff
                is_wrap = True
            else:
                is_wrap = cross and not reset
            if boundary_at > skip:
                while boundary_at - seg > limit:
                    seg += limit
                    pos[m] = seg
                    kind[m] = False
                    m += 1
                pos[m] = boundary_at
                kind[m] = is_wrap
                m += 1
                seg = boundary_at
        p_start, p_end, p_ts, p_speed = s, e, ts[k], speed[k]
    while n_points - seg > limit:
        seg += limit
        pos[m] = seg
        kind[m] = False
        m += 1
    if final and n_points > skip:
        pos[m] = n_points
        kind[m] = False
        m += 1
    return t_ms, pos[:m], kind[:m], lost_pos[:nl], lost_cnt[:nl]


@njit(cache=True, nogil=True, error_model="numpy")
def _wrap_2pi(x):  # type: ignore[no-untyped-def]
    """``x`` folded into [0, 2*pi) for |x| < 6*pi without a float modulo (the kernels' hot path)."""
    two_pi = 2.0 * math.pi
    while x < 0.0:
        x += two_pi
    while x >= two_pi:
        x -= two_pi
    return x


@njit(inline="always")
def _span(start, end, k):  # type: ignore[no-untyped-def]
    """Packet ``k``'s start and span ``diff`` (0.01 deg; the span modulo 36000)."""
    s = float(start[k])
    diff = float(end[k]) - s
    if diff < 0.0:
        diff += 36000.0
    return s, diff


@njit(inline="always")
def _packet(start, end, speed, t_ms, k, per_sample):  # type: ignore[no-untyped-def]
    """Per-packet constants: start and span (:func:`_span`), the time coefficients (time = t0 + off * a + i * b
    covers a turning sensor and a zero speed field alike) and t0 (s)."""
    s, diff = _span(start, end, k)
    sp = float(speed[k])
    a_coef = 1.0 / (sp * 100.0) if sp > 0 else 0.0
    b_coef = 0.0 if sp > 0 else per_sample
    return s, diff, a_coef, b_coef, t_ms[k] / 1000.0


@njit(inline="always")
def _geometry(s, diff, a_coef, b_coef, t0, i, shift, sign):  # type: ignore[no-untyped-def]
    """Native angle (deg), time (s) and robot-frame angle (rad, [-pi, pi)) of point ``i`` of a packet.

    Branch-free (selects, no jumps) so that the loops calling it vectorise.
    """
    off = diff * i / 11.0  # exact when it lands on 36000 - start: the wrap agrees with ``segment``
    a = s + off
    a = a - 36000.0 if a >= 36000.0 else a
    nd = a / 100.0
    th = shift + sign * (nd * (math.pi / 180.0))  # in (-2*pi, 4*pi)
    th = th + 2.0 * math.pi if th < 0.0 else th
    th = th - 2.0 * math.pi if th >= 2.0 * math.pi else th
    return nd, t0 + off * a_coef + i * b_coef, th - math.pi


@njit(inline="always")
def _flag(d, intensity, angle, rmin, rmax, body, min_int, sectors):  # type: ignore[no-untyped-def]
    """The ``ld19.filters`` flag bits of one point (distance ``d`` in mm, robot-frame ``angle`` in rad)."""
    r = d * 0.001
    f = 0
    if d == 0:
        f = 1
    else:
        if r < rmin or r > rmax:
            f |= 2
        if r < body:
            f |= 16
    if intensity < min_int:
        f |= 8
    for q in range(sectors.shape[0]):
        if _wrap_2pi(angle - sectors[q, 0]) <= sectors[q, 1]:
            f |= 4
    return f


@njit(cache=True, nogil=True, error_model="numpy")
def points(  # type: ignore[no-untyped-def]
    start, end, speed, t_ms, dist, inten, first, stop, sps, mirrored, shift, sectors, rmin, rmax, body, min_int
):
    """Per-point arrays for the flattened points ``first:stop`` of a run, in one pass.

    Same formulas as the numpy reference in ``ld19.filters`` (``packet_geometry``, ``robot_angles`` with
    ``shift = (yaw_offset + pi) mod 2*pi``, ``point_flags``); returns ``(native_deg, time, angle, range, flags)``.
    ``dist``/``inten`` are the run's flattened per-point arrays; ``sectors`` is a float64 ``(k, 2)`` array of
    (start, width) in radians.
    """
    n = stop - first
    native = np.empty(n)
    time = np.empty(n)
    angle = np.empty(n)
    rng = np.empty(n)
    flags = np.empty(n, np.uint8)
    sign = 1.0 if mirrored else -1.0
    per_sample = 1.0 / sps
    for k in range(first // 12, (stop + 11) // 12):
        s, diff, a_coef, b_coef, t0 = _packet(start, end, speed, t_ms, k, per_sample)
        base = 12 * k
        for i in range(max(first - base, 0), min(stop - base, 12)):
            j = base + i - first
            native[j], time[j], angle[j] = _geometry(s, diff, a_coef, b_coef, t0, i, shift, sign)
    for j in range(n):
        g = j + first
        f = _flag(dist[g], inten[g], angle[j], rmin, rmax, body, min_int, sectors)
        flags[j] = f
        rng[j] = dist[g] * 0.001 if f == 0 else np.nan
    return native, time, angle, rng, flags


@njit(cache=True, nogil=True, error_model="numpy")
def point_times(start, end, speed, t_ms, idx, sps):  # type: ignore[no-untyped-def]
    """Device times (s) of the flattened points ``idx`` only, by the formula of :func:`points`."""
    out = np.empty(idx.shape[0])
    per_sample = 1.0 / sps
    for m in range(idx.shape[0]):
        k = idx[m] // 12
        s, diff, a_coef, b_coef, t0 = _packet(start, end, speed, t_ms, k, per_sample)
        out[m] = _geometry(s, diff, a_coef, b_coef, t0, idx[m] - 12 * k, 0.0, 1.0)[1]
    return out


@njit(cache=True, nogil=True, error_model="numpy")
def bin_points(  # type: ignore[no-untyped-def]
    start, end, dist, inten, mirrored, shift, sectors, rmin, rmax, body, min_int, lo, hi, angle_min, bins
):
    """Fixed-bin LaserScans straight from packets, without per-point arrays: for scan ``s`` (flattened points
    ``lo[s]:hi[s]``), what :func:`points` followed by :func:`bin_min_many` gives, bit for bit."""
    n = lo.shape[0]
    ranges = np.full((n, bins), np.nan, np.float32)
    intens = np.full((n, bins), np.nan, np.float32)
    best = np.empty(bins)
    inc = 2.0 * math.pi / bins
    sign = 1.0 if mirrored else -1.0
    angles = np.empty(12)
    for sc in range(n):
        best[:] = np.inf
        for k in range(lo[sc] // 12, (hi[sc] + 11) // 12):
            s, diff = _span(start, end, k)
            base = 12 * k
            i0, i1 = max(lo[sc] - base, 0), min(hi[sc] - base, 12)
            for i in range(i0, i1):  # the packet's angles first: a branch-free loop that vectorises
                angles[i] = _geometry(s, diff, 0.0, 0.0, 0.0, i, shift, sign)[2]
            for i in range(i0, i1):
                g = base + i
                angle = angles[i]
                if _flag(dist[g], inten[g], angle, rmin, rmax, body, min_int, sectors) != 0:
                    continue
                r = dist[g] * 0.001
                b = _bin(angle, angle_min, inc, bins)
                if r < best[b]:
                    best[b] = r
                    ranges[sc, b] = r
                    intens[sc, b] = inten[g]
    return ranges, intens
