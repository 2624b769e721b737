"""Scan windows: the seed's view of a scan, validity, the left/right split and the window of ``a`` samples.

The seed robot's convention ("seed view"): ``ranges[k]`` (metres) lies at bearing ``+k * angle_increment``,
index 0 = straight ahead, bearings counter-clockwise (to the left) positive. Its node never reads ``angle_min``.

Any scan-like object works: it needs ``ranges`` (metres, any float dtype or a list) and ``angle_increment``
(radians), and may have ``angle_min`` (radians, default 0): a ROS ``sensor_msgs/LaserScan``, ld19's ``LaserScan``
(fixed bins over ``[angle_min, angle_min + 2*pi)``, ``angle_min = -pi`` by default) or a plain namespace.
Sample ``j`` of the input lies at bearing ``angle_min + j * angle_increment``.

:func:`seed_view` maps it to the seed's convention, keeping the index arithmetic of the seed unchanged:

* the view is a full circle of ``M = max(N, round(2*pi / |inc|))`` bins of width ``|inc|`` (float64);
* input sample ``j`` goes to bin ``(round(angle_min / |inc|) + j) mod M`` (``- j`` if ``inc < 0``, i.e. a clockwise
  scan), so bin ``k`` is the input sample nearest to bearing ``k * |inc|`` (the residual offset, at most half a
  bin, is ignored just as the seed ignores ``angle_min`` altogether);
* bins no sample falls in (a scan covering less than a full circle) are NaN, which is never an obstacle.

With ``angle_min = 0`` and ``inc > 0`` (the seed's own driver, the LD19 ROS node: ``inc = 2*pi/(N-1)``) the view is
the input array itself, so the behaviours do exactly what the seed robot does on it. The seed's right half
``ranges[M-1-k]`` then lies at bearing ``-(k+1) * inc`` on a fixed-bin scan (``M * inc = 2*pi``, ld19's LaserScan)
and at ``-k * inc`` on the vendor driver's scans (its last bin repeats bin 0); follow's bearing formula assumes
``-(k+1) * inc``, which is why its right-half bearings are one increment off on the vendor's scans, as on the robot.

Rotating a scan's array by ``m`` samples together with ``angle_min += m * inc`` gives the same view.

**Point scans** (ld19's ``Scan``: ``angle``/``range`` arrays at true, unevenly spaced angles, in any order; see
:mod:`behaviours.inputs`) are windowed by angle, never re-binned, as follows:

* the seed's bin width is ``inc = 2*pi / M`` with ``M = round(2*pi / g)``, ``g`` being the mean of the gaps
  between consecutive distinct angles once sorted (the wrap-around gap included) that are at most 1.5 times their
  median (larger ones are holes: missing points, a partial turn); for points lying on the bins of a LaserScan of
  ``M`` bins, all of them or not, this is exactly that LaserScan's ``angle_increment``;
* with ``n = min(a, half)`` (``a``, ``half`` as in :func:`window`) the left half is the points with
  ``-inc/2 <= angle < (n - 1/2) * inc`` (the seed's bins ``0 .. n-1``) and the right half those with
  ``-(n + 1/2) * inc <= angle < -inc/2`` (the bins ``-1 .. -n``, where ``right[k]`` of a fixed-bin LaserScan lies);
  each half is ordered by distance from straight ahead, as ``left[k]`` and ``right[k]`` are;
* the sweep is the window's points in increasing angle (``reverse(right) + left``) and a point's bearing is its
  true angle plus the seed's rounding residual ``n * inc - scan_angle / 2`` (at most half a bin), which is what
  ``-scan_angle/2 + inc * idx`` gives on the bins; ties of the nearest go to the smallest angle (the first index).

So on a point scan whose points lie exactly on the bins of a fixed-bin LaserScan the commands equal those on that
LaserScan (to the rounding of the angles, ~1e-15 rad). The vendor driver's one-increment bias of right-half
bearings is an artefact of its array layout; true angles do not have it.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol, cast

import numpy as np
import numpy.typing as npt

from .checks import increment, one_d
from .inputs import angle_min, is_point_scan, points
from .params import Params

__all__ = [
    "LaserScanLike",
    "Nearest",
    "PointScanLike",
    "ScanLike",
    "SeedScan",
    "Window",
    "nearest",
    "seed_view",
    "valid",
    "window",
]

_MAX_BINS = 1 << 20  # a full circle of more bins than this (|inc| < ~1.2e-3 deg) is refused as nonsensical


class LaserScanLike(Protocol):
    """A LaserScan-shaped scan. ``angle_min`` (rad) is optional and defaults to 0."""

    @property
    def ranges(self) -> npt.ArrayLike: ...

    @property
    def angle_increment(self) -> float: ...


class PointScanLike(Protocol):
    """A point-shaped scan (ld19's ``Scan``): parallel ``angle`` (rad) and ``range`` (m) arrays."""

    @property
    def angle(self) -> npt.ArrayLike: ...

    @property
    def range(self) -> npt.ArrayLike: ...


ScanLike = LaserScanLike | PointScanLike
"""What the behaviours read: either shape (see :mod:`behaviours.inputs`)."""


class SeedScan(NamedTuple):
    """A scan in the seed's convention: float64 ``ranges`` (m), index 0 straight ahead, counter-clockwise.

    It is itself scan-like (``angle_min`` = 0), so ``seed_view(seed_view(s))`` equals ``seed_view(s)``.
    """

    ranges: npt.NDArray[np.float64]
    angle_increment: float
    angle_min: float = 0.0


class Window(NamedTuple):
    """The seed's window: ``left[k]`` at bearing ``+k*inc``, ``right[k]`` = view ``ranges[M-1-k]`` (``k < a``).

    ``sweep`` is ``reverse(right) + left`` and ``bearing`` the seed's bearing (rad, + = left) of each sweep entry.
    """

    left: npt.NDArray[np.float64]
    right: npt.NDArray[np.float64]
    sweep: npt.NDArray[np.float64]
    bearing: npt.NDArray[np.float64]
    angle_increment: float


def seed_view(scan: LaserScanLike) -> SeedScan:
    """The scan re-indexed to the seed's convention (see the module docstring); always a new float64 array of
    ranges in m."""
    inc = increment(scan.angle_increment)
    start = angle_min(scan)
    ranges = np.array(one_d("ranges", scan.ranges), dtype=np.float64)
    step = abs(inc)
    n = ranges.size
    circle = round(2.0 * math.pi / step)
    if circle > _MAX_BINS and circle > n:
        raise ValueError(f"angle_increment must be at least 2*pi/{_MAX_BINS} rad in magnitude, got {inc!r}")
    m = max(n, circle)
    offset = round(start / step)
    if n == 0 or (m == n and inc > 0 and offset % m == 0):
        return SeedScan(ranges, step)
    if m == n and inc > 0:  # a full circle, rotated: bin (offset + j) mod m holds sample j
        return SeedScan(np.roll(ranges, offset), step)
    sign = 1 if inc > 0 else -1
    view = np.full(m, np.nan, dtype=np.float64)
    view[(offset + sign * np.arange(n)) % m] = ranges
    return SeedScan(view, step)


def valid(values: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The valid readings of ``values``, in order: positive and finite (NaN, 0, negative and +-inf are no return).

    The seed counts negative readings as valid; here they are no return (see ``behaviours`` on deviations).
    """
    out: npt.NDArray[np.float64] = values[(values > 0.0) & np.isfinite(values)]
    return out


def window(scan: ScanLike, params: Params) -> Window:
    """Split the seed view into halves and keep the first ``a`` samples of each, exactly as the seed does.

    ``half = int(params.half_angle / inc)``; ``left = ranges[:half]``; ``right = ranges[::-1][:half]``;
    ``a = int((params.scan_angle / 2) / inc + 0.5)``; the window is ``left[:a]``, ``right[:a]``. A point scan is
    windowed by angle instead (see the module docstring). Angles (``half_angle``, ``scan_angle``, ``inc``) are
    in rad, ranges in m.
    """
    if is_point_scan(scan):
        return _point_window(scan, params)
    view = seed_view(cast(LaserScanLike, scan))
    inc = view.angle_increment
    half = int(params.half_angle / inc)
    a = int((params.scan_angle / 2.0) / inc + 0.5)
    left = view.ranges[:half][:a]
    right = view.ranges[::-1][:half][:a]
    sweep = np.concatenate((right[::-1], left))
    bearing = -params.scan_angle / 2.0 + inc * np.arange(sweep.size, dtype=np.float64)
    return Window(left, right, sweep, bearing, inc)


def nominal_increment(angle: npt.NDArray[np.float64]) -> float:
    """The seed's bin width for points at ``angle`` (rad, wrapped, sorted in increasing order): ``2*pi /
    round(2*pi / g)`` (see the module).

    The distinct angles' gaps are the non-zero steps of the sorted angles, and their median is taken from one
    partition: the same values as ``np.unique`` and ``np.median``, without their sorts.
    """
    steps = angle[1:] - angle[:-1]
    moved = steps != 0.0
    if angle.size < 2 or not moved.any():
        return 2.0 * math.pi
    gaps = np.concatenate((steps if moved.all() else steps[moved], [(angle[0] + 2.0 * math.pi) - angle[-1]]))
    if gaps.max() > 1.5 * gaps.min():  # else every gap is within 1.5 times the median: none is a hole
        gaps = gaps[gaps <= 1.5 * _median(gaps)]  # holes (missing points, a partial turn) left out
    mean = float(gaps.sum()) / gaps.size  # np.mean's sum and division
    return 2.0 * math.pi / max(1, round(2.0 * math.pi / mean))


def _median(values: npt.NDArray[np.float64]) -> float:
    """The median of ``values`` (finite, not empty), as ``np.median`` gives it: the middle one, or the mean of
    the two middle ones."""
    n = values.size
    part = values.copy()
    part.partition(((n - 1) // 2, n // 2))
    return float(part[n // 2]) if n % 2 else float((part[n // 2 - 1] + part[n // 2]) / 2.0)


def _point_window(scan: object, params: Params) -> Window:
    p = points(scan, point_scan=True)
    order = np.argsort(p.angle, kind="stable")
    angle, ranges = p.angle[order], p.range[order]
    inc = nominal_increment(angle)
    n = min(int(params.half_angle / inc), int((params.scan_angle / 2.0) / inc + 0.5))
    # The halves are runs of the sorted angles: the right half is -n - 1/2 <= k < -1/2, the left -1/2 <= k < n - 1/2.
    r0, l0, l1 = (angle / inc).searchsorted(np.array((-n - 0.5, -0.5, n - 0.5))).tolist()
    bearing = angle[r0:l1] + (n * inc - params.scan_angle / 2.0)
    return Window(ranges[l0:l1], ranges[r0:l0][::-1], ranges[r0:l1], bearing, inc)


class Nearest(NamedTuple):
    """The nearest valid reading of follow / guard's sweep.

    Attributes:
        dist: its range (m).
        bearing: the seed's bearing for it, ``-scan_angle/2 + inc * idx`` (rad, + = left), ``idx`` being the first
            index of ``dist`` in the sweep ``reverse(right) + left`` (so right-half bearings assume
            ``right[k]`` lies at ``-(k+1)*inc``; see the module docstring).
        valid_count: how many valid readings the sweep holds (follow needs > 0, guard > 1).
    """

    dist: float
    bearing: float
    valid_count: int


def nearest(win: Window, params: Params) -> Nearest | None:
    """The nearest valid reading of the sweep ``reverse(win.right) + win.left`` (the first one on ties; its range
    in m, its bearing in rad, + = left), or None when the sweep has none. ``params`` is unused: the window already
    holds the bearings."""
    ok = (win.sweep > 0.0) & np.isfinite(win.sweep)  # valid(), as a mask
    count = int(np.count_nonzero(ok))
    if count == 0:
        return None
    idx = int(np.where(ok, win.sweep, np.inf).argmin())  # the first index of the minimum
    return Nearest(float(win.sweep[idx]), float(win.bearing[idx]), count)
