"""The per-point rules of the pure-Python backend, the twins of ``ld_push``, ``near_filter`` and ``ld_bin`` in
``_c/assemble.c``: point geometry and time, flags, the vendor near filter and fixed bins.

- :func:`packet_points`: point ``i`` of a packet lies at native ``start + diff * i / 11`` (0.01 deg,
  ``diff = (end - start) mod 36000``), at device time ``timestamp + diff * i / 11 / speed`` (``i / sps`` if the
  speed field is 0), and at robot-frame angle ``fold(shift -/+ radians(native)) - pi``;
- :func:`point_flags` and :func:`near_filter`: the bits of ``ld19.filters``;
- :func:`bin_min`: each bin's minimum finite range and that point's intensity.
"""

from __future__ import annotations

import math
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from .filters import BODY, LOW_INTENSITY, MASKED, NO_RETURN, OUT_OF_RANGE
from .protocol import ANGLE_MODULO, POINTS_PER_PACKET

__all__ = ["bin_min", "near_filter", "packet_points", "point_flags"]

_I: Final = np.arange(POINTS_PER_PACKET, dtype=np.float64)
_TWO_PI: Final = 2 * math.pi

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]


def _fold_2pi(x: F64) -> F64:
    """``x`` (|x| < 6*pi) folded into [0, 2*pi) by adding, then subtracting 2*pi (``wrap_2pi`` in C)."""
    for _ in range(3):
        x = np.where(x < 0.0, x + _TWO_PI, x)
    for _ in range(3):
        x = np.where(x >= _TWO_PI, x - _TWO_PI, x)
    return x


def packet_points(
    wire: np.ndarray, t_ms: npt.NDArray[np.int64], sps: int, shift: float, mirrored: bool
) -> tuple[F64, F64, F64]:
    """Native angle (deg), device time (s) and robot-frame angle (rad, [-pi, pi)) of every point of ``wire``
    (``WIRE_DTYPE`` packets whose unwrapped device times are ``t_ms``), flattened in acquisition order."""
    s = wire["start_angle"].astype(np.float64)[:, None]
    diff = wire["end_angle"].astype(np.float64)[:, None] - s
    diff = np.where(diff < 0.0, diff + ANGLE_MODULO, diff)
    sp = wire["speed"].astype(np.float64)[:, None]
    with np.errstate(divide="ignore"):
        a_coef = np.where(sp > 0.0, 1.0 / (sp * 100.0), 0.0)
    b_coef = np.where(sp > 0.0, 0.0, 1.0 / sps)
    t0 = (t_ms / 1000.0)[:, None]
    off = diff * _I / 11.0
    ang = s + off
    ang = np.where(ang >= ANGLE_MODULO, ang - ANGLE_MODULO, ang)
    native = ang / 100.0
    th = shift + (1.0 if mirrored else -1.0) * (native * (math.pi / 180.0))
    th = np.where(th < 0.0, th + _TWO_PI, th)
    th = np.where(th >= _TWO_PI, th - _TWO_PI, th)
    time = t0 + off * a_coef + _I * b_coef
    return native.reshape(-1), time.reshape(-1), (th - math.pi).reshape(-1)


def point_flags(
    dist: npt.NDArray[np.uint16], inten: U8, angle: F64, cfg: tuple[Any, ...], sectors: tuple[tuple[float, float], ...]
) -> tuple[U8, F64]:
    """Flag bits of each point (near filter excluded) and its range in metres (NaN where any flag is set).

    ``cfg`` is ``(range_min, range_max, body_radius, min_intensity)`` (m, m, m, 0..255); ``sectors`` holds
    ``(start, width)`` pairs in radians.
    """
    rmin, rmax, body, min_int = cfg
    r = dist.astype(np.float64) * 0.001
    none = dist == 0
    some = ~none
    flags = none.astype(np.uint8) * np.uint8(NO_RETURN)
    flags |= (((r < rmin) | (r > rmax)) & some).astype(np.uint8) * np.uint8(OUT_OF_RANGE)
    flags |= ((r < body) & some).astype(np.uint8) * np.uint8(BODY)
    flags |= (inten.astype(np.int64) < min_int).astype(np.uint8) * np.uint8(LOW_INTENSITY)
    for start, width in sectors:
        flags |= (_fold_2pi(angle - start) <= width).astype(np.uint8) * np.uint8(MASKED)
    return flags, np.where(flags == 0, r, np.nan)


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
