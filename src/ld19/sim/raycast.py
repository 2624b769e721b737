"""Ray casting against segments and circles: distance to the first hit and the cosine of the incidence angle.

Rays start at one origin (x, y) in metres, world frame, or at one origin each; ray ``k`` points along the world
angle ``angles[k]`` (radians, counter-clockwise from +x). For each ray the result is the distance in m to the first
surface (``inf`` if none), the cosine of the angle between the ray and the surface normal (1 = head-on, 0 = grazing;
0 when nothing is hit) and the index of the primitive hit (segments first, then circles; -1 when none).
A ray starting inside a circle hits its inner wall (a round room seen from its centre).

Two casters compute the same thing (``caster=``, a name apart from the decoder's ``backend`` c/python):
``"numba"`` (an ``@njit(cache=True)`` kernel, compiled on first use; numba is imported only then) and ``"numpy"``
(vectorised, chunked; the reference for tests).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any, Final, Literal, NamedTuple

import numpy as np

from ..errors import LD19ValueError
from ..validation import choice

__all__ = ["CASTERS", "Caster", "Hits", "cast_rays", "numba_kernel", "warm_up"]

#: Hits closer than this (m) to the origin are ignored, so a ray leaving a surface does not hit it again.
EPS: Final = 1e-9

#: The ray casters by name (see the module docstring).
Caster = Literal["numba", "numpy"]
#: Every :data:`Caster`, the default (``"numba"``) first.
CASTERS: Final = ("numba", "numpy")


class Hits(NamedTuple):
    """Result of :func:`cast_rays`, one entry per ray."""

    distance: np.ndarray  #: float64 m, inf when nothing is hit
    cos_incidence: np.ndarray  #: float64 in [0, 1], 0 when nothing is hit
    primitive: np.ndarray  #: int64 primitive index (segments, then circles), -1 when nothing is hit


def _kernel_source(
    oxs: np.ndarray, oys: np.ndarray, angles: np.ndarray, segs: np.ndarray, circles: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = angles.shape[0]
    dist = np.full(n, np.inf)
    cosi = np.zeros(n)
    idx = np.full(n, -1, dtype=np.int64)
    ns = segs.shape[0]
    nc = circles.shape[0]
    for k in range(n):
        ox = oxs[k]
        oy = oys[k]
        dx = np.cos(angles[k])
        dy = np.sin(angles[k])
        best = np.inf
        bc = 0.0
        bi = -1
        for j in range(ns):
            px = segs[j, 0] - ox
            py = segs[j, 1] - oy
            ex = segs[j, 2] - segs[j, 0]
            ey = segs[j, 3] - segs[j, 1]
            den = dx * ey - dy * ex
            if den == 0.0:
                continue
            t = (px * ey - py * ex) / den
            s = (px * dy - py * dx) / den
            if t > EPS and t < best and s >= 0.0 and s <= 1.0:
                best = t
                bc = abs(den) / np.sqrt(ex * ex + ey * ey)
                bi = j
        for j in range(nc):
            cx = ox - circles[j, 0]
            cy = oy - circles[j, 1]
            r = circles[j, 2]
            b = cx * dx + cy * dy
            disc = b * b - (cx * cx + cy * cy - r * r)
            if disc < 0.0:
                continue
            sq = np.sqrt(disc)
            t = -b - sq
            if t <= EPS:
                t = -b + sq
            if t > EPS and t < best:
                best = t
                hx = cx + t * dx
                hy = cy + t * dy
                bc = abs(hx * dx + hy * dy) / r
                bi = ns + j
        dist[k] = best
        cosi[k] = min(bc, 1.0)
        idx[k] = bi
    return dist, cosi, idx


@cache
def numba_kernel() -> Callable[..., Any]:
    """The numba-jitted ray-casting kernel, compiled (or loaded from numba's on-disk cache) on its first call.

    The kernel is built once per process (``functools.cache``): :func:`warm_up` forces the compilation. It takes
    what :func:`cast_rays` does (origins in m, angles in rad in the world frame) and returns the three arrays of
    :class:`Hits`.
    """
    import numba

    return numba.njit(cache=True, nogil=True, fastmath=False)(_kernel_source)


def warm_up() -> None:
    """Compile or load the numba kernel now (about 1.5 s the first time, 0.5 s from the cache), not mid-stream."""
    numba_kernel()(np.zeros(1), np.zeros(1), np.zeros(1), np.zeros((1, 4)), np.ones((1, 3)))


def _cast_numpy(
    oxs: np.ndarray, oys: np.ndarray, angles: np.ndarray, segs: np.ndarray, circles: np.ndarray, chunk: int = 4096
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = len(angles)
    dist = np.full(n, np.inf)
    cosi = np.zeros(n)
    idx = np.full(n, -1, dtype=np.int64)
    ns = len(segs)
    for a in range(0, n, chunk):
        ang = angles[a : a + chunk]
        ox = oxs[a : a + chunk, None]
        oy = oys[a : a + chunk, None]
        dx = np.cos(ang)[:, None]
        dy = np.sin(ang)[:, None]
        cands_t = []
        cands_c = []
        if ns:
            px = segs[:, 0] - ox
            py = segs[:, 1] - oy
            ex = segs[:, 2] - segs[:, 0]
            ey = segs[:, 3] - segs[:, 1]
            den = dx * ey - dy * ex
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (px * ey - py * ex) / den
                s = (px * dy - py * dx) / den
            ok = (den != 0) & (t > EPS) & (s >= 0) & (s <= 1)
            cands_t.append(np.where(ok, t, np.inf))
            cands_c.append(np.abs(den) / np.hypot(ex, ey))
        if len(circles):
            cx = ox - circles[:, 0]
            cy = oy - circles[:, 1]
            r = circles[:, 2]
            b = cx * dx + cy * dy
            disc = b * b - (cx * cx + cy * cy - r * r)
            sq = np.sqrt(np.maximum(disc, 0.0))
            t = np.where(-b - sq > EPS, -b - sq, -b + sq)
            ok = (disc >= 0) & (t > EPS)
            t = np.where(ok, t, np.inf)
            with np.errstate(invalid="ignore"):
                cc = np.abs((cx + t * dx) * dx + (cy + t * dy) * dy) / r
            cands_t.append(t)
            cands_c.append(cc)
        if not cands_t:
            continue
        tt = np.hstack(cands_t)
        cc_all = np.hstack([np.broadcast_to(c, (len(ang), c.shape[-1])) for c in cands_c])
        j = np.argmin(tt, axis=1)
        rows = np.arange(len(ang))
        best = tt[rows, j]
        hit = np.isfinite(best)
        dist[a : a + chunk] = best
        cosi[a : a + chunk] = np.where(hit, np.minimum(cc_all[rows, j], 1.0), 0.0)
        idx[a : a + chunk] = np.where(hit, j, -1)
    return dist, cosi, idx


def cast_rays(
    origin: tuple[float, float] | np.ndarray,
    angles: np.ndarray,
    segments: np.ndarray,
    circles: np.ndarray,
    *,
    caster: Caster = "numba",
) -> Hits:
    """Cast rays from ``origin`` (x, y m) along world ``angles`` (rad, CCW) against segments and circles.

    ``origin`` is one point for all rays, or an (N, 2) array with one origin per ray (a moving sensor).

    ``segments`` is (N, 4) ``x0, y0, x1, y1`` m and ``circles`` (M, 3) ``cx, cy, r`` m. See the module docstring
    for the result. ``caster="numba"`` uses the compiled kernel, ``"numpy"`` the vectorised reference.
    """
    ang = np.ascontiguousarray(angles, dtype=np.float64).reshape(-1)
    segs = np.ascontiguousarray(segments, dtype=np.float64).reshape(-1, 4)
    circ = np.ascontiguousarray(circles, dtype=np.float64).reshape(-1, 3)
    org = np.asarray(origin, dtype=np.float64)
    if org.shape == (2,):
        org = np.broadcast_to(org, (len(ang), 2))
    if org.shape != (len(ang), 2):
        raise LD19ValueError(f"origin must be (x, y) or an array of shape ({len(ang)}, 2), got shape {org.shape}")
    ox = np.ascontiguousarray(org[:, 0])
    oy = np.ascontiguousarray(org[:, 1])
    if choice("caster", caster, CASTERS) == "numba":
        d, c, i = numba_kernel()(ox, oy, ang, segs, circ)
    else:
        d, c, i = _cast_numpy(ox, oy, ang, segs, circ)
    return Hits(d, c, i)
