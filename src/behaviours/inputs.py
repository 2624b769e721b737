"""What every behaviour accepts: the clock ``now`` and a scan of either shape, recognised by duck typing.

Two shapes of scan are accepted, with no conversion step by the caller (``behaviours`` imports nothing from ld19):

* **LaserScan-shaped** (ld19's ``LaserScan``, ROS ``sensor_msgs/LaserScan``, a namespace): ``ranges`` (m) and
  ``angle_increment`` (rad), optionally ``angle_min`` (rad, default 0, the seed's convention): sample ``j`` lies at
  bearing ``angle_min + j * angle_increment``.
* **Point-shaped** (ld19's ``Scan``): parallel arrays ``angle`` (rad, robot frame, counter-clockwise; any order,
  any spacing; wrapped here to ``[-pi, pi)``) and ``range`` (m).

An object with ``ranges`` and ``angle_increment`` is read as a LaserScan even if it also has ``angle``/``range``.
Either may carry ``range_min`` / ``range_max`` (m); the improved family honours them, the seed family ignores them
as the seed robot does. Anything else raises :class:`TypeError` naming the attributes it lacks. Both families read
the fields by one rule (:mod:`behaviours.checks`): the arrays 1-D and of numbers (``ranges=None`` is a
``TypeError``), ``angle_increment`` a finite non-zero real number, ``angle_min`` a finite one.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from . import kernels
from .checks import finite_now, increment, one_d, real

__all__ = [
    "Points",
    "Sorted",
    "angle_min",
    "check_now",
    "is_point_scan",
    "points",
    "sorted_points",
    "usable",
    "usable_ranges",
]

F64 = npt.NDArray[np.float64]
_LASER = ("ranges", "angle_increment")
_POINTS = ("angle", "range")


def check_now(now: object) -> float:
    """``now`` as a float (s): :func:`behaviours.checks.finite_now`, the one rule of both families (a
    ``TypeError`` unless a real number, a ``ValueError`` naming it when NaN or infinite).

    A non-finite clock would become every PID's ``last_time`` and avoid's turn timer, after which no ``dt`` is ever
    ``>= 0`` again and the last command would stand forever; so it is refused before any state changes.
    """
    return finite_now(now)


def is_point_scan(scan: object) -> bool:
    """True for a point-shaped scan (``angle`` in rad and ``range`` in m), False for a LaserScan-shaped one
    (``angle_min``/``angle_increment`` in rad, ``ranges`` in m); else TypeError."""
    if hasattr(scan, "ranges") and hasattr(scan, "angle_increment"):  # _LASER, spelt out: called every step
        return False
    if hasattr(scan, "angle") and hasattr(scan, "range"):  # _POINTS
        return True
    missing_laser = [a for a in _LASER if not hasattr(scan, a)]
    missing_points = [a for a in _POINTS if not hasattr(scan, a)]
    raise TypeError(
        f"{type(scan).__name__} is not a scan: a LaserScan needs {' and '.join(_LASER)} "
        f"(missing {', '.join(missing_laser)}), a point scan needs {' and '.join(_POINTS)} "
        f"(missing {', '.join(missing_points)})"
    )


class Points(NamedTuple):
    """A scan as points: ``angle`` (rad, [-pi, pi), CCW, 0 = ahead), ``range`` (m, float64, invalid ones kept),
    and the scan's ``range_min`` / ``range_max`` (m; 0 and inf when the scan has none)."""

    angle: F64
    range: F64
    range_min: float
    range_max: float


def wrap(angle: F64) -> F64:
    """Angles (rad) wrapped to ``[-pi, pi)``: ``(angle + pi) % (2 pi) - pi``."""
    shifted = angle + math.pi
    if shifted.size and shifted.min() >= 0.0 and shifted.max() < 2.0 * math.pi:
        out: F64 = shifted - math.pi  # % leaves a value already in [0, 2 pi) as it is: the same bits, sooner
    else:
        out = shifted % (2.0 * math.pi) - math.pi
    return out


def points(scan: Any, point_scan: bool | None = None) -> Points:
    """Either shape of scan as :class:`Points` (angles in rad, CCW, 0 = ahead; ranges in m; float64, one entry
    per sample, in the scan's own order). ``point_scan``: what :func:`is_point_scan` says of it, if known."""
    if is_point_scan(scan) if point_scan is None else point_scan:
        angle, rng = one_d("angle", scan.angle), one_d("range", scan.range)
        if angle.shape != rng.shape:
            raise ValueError(f"angle and range must be parallel arrays, got {angle.size} and {rng.size} values")
    else:
        rng = one_d("ranges", scan.ranges)
        inc, start = increment(scan.angle_increment), angle_min(scan)
        angle = start + inc * np.arange(rng.size, dtype=np.float64)
    if not np.isfinite(angle).all():
        raise ValueError("scan angles must be finite")
    lo, hi = _range_limits(scan)
    return Points(wrap(angle), rng, lo, hi)


class Sorted(NamedTuple):
    """A scan's points in increasing angle: ``angle`` (rad, wrapped to ``[-pi, pi)``, sorted; ties in the scan's
    order), ``order`` (each one's position in the scan's arrays), ``range`` (m, float64, **in the scan's own
    order**: ``range[order]`` follows ``angle``; a caller takes only the part it needs; ``order`` is None when
    the scan's order is already the angles', a counter-clockwise LaserScan's) and the scan's
    ``range_min`` / ``range_max`` (m), as :class:`Points` has them. ``key`` is a LaserScan's ``(angle_min,
    angle_increment, bins)`` (rad, rad, count), which alone fix its angles and their order, None for a point scan."""

    angle: F64
    order: npt.NDArray[np.intp] | None
    range: F64
    range_min: float
    range_max: float
    key: tuple[float, float, int] | None = None


def sorted_points(scan: Any, point_scan: bool | None = None) -> Sorted:
    """:func:`points` with the points sorted by angle (a stable sort, so ties keep the scan's order): the same
    angles (rad) and ranges (m), checked by the same rule.

    A point scan whose wrapped angles all lie strictly inside ``(-pi, pi)`` (an ld19 ``Scan``) is wrapped and
    checked in one pass with the sort: ``angle + pi - pi`` is what :func:`wrap` gives when every ``angle + pi`` is
    in ``[0, 2 pi)``, and the sorted ends alone show that they are (the rounding is monotonic: ``angle + pi <= 0``
    would give a wrapped ``<= -pi``, ``>= 2 pi`` one ``>= pi``; a NaN sorts last), and that all are finite. A
    counter-clockwise LaserScan whose angles need no wrapping is in order already (``order`` None).
    """
    point_scan = is_point_scan(scan) if point_scan is None else point_scan
    key: tuple[float, float, int] | None = None
    if point_scan:
        angle, rng = one_d("angle", scan.angle), one_d("range", scan.range)
        if angle.shape == rng.shape and angle.size:
            native = kernels.KERNELS
            done = _sort_wrapped(angle) if native is None else native.sort_wrapped(angle)
            if done is not None:
                lo, hi = _range_limits(scan)
                return Sorted(done[0], done[1], rng, lo, hi)
    else:
        rng, inc, start = one_d("ranges", scan.ranges), increment(scan.angle_increment), angle_min(scan)
        key = (start, inc, rng.size)
        if inc > 0.0 and rng.size:  # counter-clockwise: the angles rise, so the ends bound them all
            shifted: F64 = start + inc * np.arange(rng.size, dtype=np.float64)
            shifted += math.pi
            if shifted[0] >= 0.0 and shifted[-1] < 2.0 * math.pi:  # wrap() adds nothing: already in order
                lo, hi = _range_limits(scan)
                return Sorted(np.subtract(shifted, math.pi, out=shifted), None, rng, lo, hi, key)
    p = points(scan, point_scan)
    order = p.angle.argsort(kind="stable")
    return Sorted(p.angle[order], order, p.range, p.range_min, p.range_max, key)


def _sort_wrapped(angle: F64) -> tuple[F64, npt.NDArray[np.intp]] | None:
    """A point scan's angles (rad, any order, at least one) as ``angle + pi - pi`` in increasing order and that
    order (a stable sort: ties in the scan's order, a NaN last), or None unless the sorted ends lie strictly inside
    ``(-pi, pi)`` (see :func:`sorted_points`). The numpy twin of ``behaviours._kernels.sort_wrapped``."""
    wrapped: F64 = np.add(angle, math.pi)
    np.subtract(wrapped, math.pi, out=wrapped)
    order = wrapped.argsort(kind="stable")
    first, last = float(wrapped[order[0]]), float(wrapped[order[-1]])
    if -math.pi < first and last < math.pi:
        return wrapped[order], order
    return None


def _range_limits(scan: object) -> tuple[float, float]:
    """The scan's ``range_min`` / ``range_max`` (m) as :class:`Points` has them (0 and inf when it has none)."""
    lo = real("range_min", getattr(scan, "range_min", 0.0))
    hi = real("range_max", getattr(scan, "range_max", math.inf))
    return lo if math.isfinite(lo) else 0.0, hi if not math.isnan(hi) else math.inf


def angle_min(scan: object) -> float:
    """A LaserScan's ``angle_min`` (rad; 0, the seed's convention, when it has none): a real number, finite."""
    start = real("angle_min", getattr(scan, "angle_min", 0.0))
    if not math.isfinite(start):
        raise ValueError(f"angle_min must be a finite number of radians, got {start!r}")
    return start


def usable(p: Points) -> npt.NDArray[np.bool_]:
    """Where a point is a return: its range (m) finite, > 0 and within ``[range_min, range_max]`` (m); a negative
    range is no return."""
    return usable_ranges(p.range, p.range_min, p.range_max)


def usable_ranges(r: F64, range_min: float, range_max: float) -> npt.NDArray[np.bool_]:
    """:func:`usable` of the ranges ``r`` (m) of a scan whose limits are ``range_min`` (finite) and ``range_max``
    (m, as :class:`Points` has them): in two comparisons, the larger of ``> 0`` and ``>= range_min`` (which also
    fails NaN) and the smaller of ``<= range_max`` and ``< inf``."""
    low = r >= range_min if range_min > 0.0 else r > 0.0
    ok: npt.NDArray[np.bool_] = np.logical_and(low, r <= range_max if range_max < math.inf else r < math.inf, out=low)
    return ok
