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

from . import kernels
from .checks import increment, one_d, one_d_numbers
from .inputs import angle_min, is_point_scan, sorted_points
from .params import Params

__all__ = [
    "LaserScanLike",
    "Nearest",
    "PointScanLike",
    "ScanLike",
    "SeedScan",
    "Sweep",
    "Window",
    "halves",
    "nearest",
    "nearest_of",
    "seed_view",
    "sweep",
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
    in rad, ranges in m. The same window as :func:`sweep`'s, laid out in full.
    """
    sw = sweep(scan, params)
    values = sw.ranges
    if sw.angle is None:
        bearing = sw.offset + sw.angle_increment * np.arange(values.size, dtype=np.float64)
    else:
        bearing = sw.angle + sw.offset
    return Window(values[sw.split :], values[: sw.split][::-1], values, bearing, sw.angle_increment)


class Sweep(NamedTuple):
    """The seed's window as its behaviours read it: ``ranges`` (m, float64) is the sweep ``reverse(right) + left``
    of :class:`Window` (so ``right`` is ``ranges[:split]`` reversed, ``left`` is ``ranges[split:]``); the bearing
    (rad, + = left) of entry ``i`` is ``offset + angle_increment * i`` for a LaserScan (``angle`` None) and
    ``angle[i] + offset`` for a point scan (``angle``: the entries' true angles, rad)."""

    ranges: npt.NDArray[np.float64]
    split: int
    angle: npt.NDArray[np.float64] | None
    offset: float
    angle_increment: float

    def bearing(self, i: int) -> float:
        """The seed's bearing (rad, + = left) of sweep entry ``i``: the value :class:`Window` holds for it."""
        if self.angle is None:
            return float(self.offset + self.angle_increment * float(i))
        return float(self.angle[i] + self.offset)


def sweep(scan: ScanLike, params: Params) -> Sweep:
    """The window of :func:`window` as one array (:class:`Sweep`: ranges in m, angles in rad), computed from only
    the samples it holds.

    A LaserScan covering the whole circle counter-clockwise (ld19's, the seed's own) is read straight from its
    ``ranges``: the sweep is the ``2a`` samples around the one nearest straight ahead, a cyclic slice, converted
    to float64 alone (exactly), without the seed view's copy and rotation of the whole array. Any other LaserScan
    goes through :func:`seed_view`; a point scan is windowed by angle (the module docstring).
    """
    if is_point_scan(scan):
        return _point_sweep(scan, params)
    inc = increment(scan.angle_increment)  # type: ignore[union-attr]
    start = angle_min(scan)
    ranges = one_d_numbers("ranges", scan.ranges)  # type: ignore[union-attr]
    step, n = abs(inc), ranges.size
    half, a = int(params.half_angle / step), int((params.scan_angle / 2.0) / step + 0.5)
    k = min(half, a, n)
    if n and inc > 0 and round(2.0 * math.pi / step) <= n and 2 * k <= n:  # the view is the array, rotated
        first = (n - k - round(start / step)) % n  # view bin n - k, i.e. right[k - 1]
        end = first + 2 * k
        if end <= n:
            values = np.array(ranges[first:end], dtype=np.float64)
        else:
            values = np.concatenate((ranges[first:], ranges[: end - n]), dtype=np.float64)
        return Sweep(values, k, None, -params.scan_angle / 2.0, step)
    view = seed_view(cast(LaserScanLike, scan)).ranges
    left, right = view[:half][:a], view[::-1][:half][:a]
    return Sweep(np.concatenate((right[::-1], left)), right.size, None, -params.scan_angle / 2.0, step)


def nominal_increment(angle: npt.NDArray[np.float64]) -> float:
    """The seed's bin width for points at ``angle`` (rad, wrapped, sorted in increasing order): ``2*pi /
    round(2*pi / g)`` (see the module).

    The distinct angles' gaps are the non-zero steps of the sorted angles (and the one across pi). When none
    exceeds 1.5 times the smallest, none is a hole and ``g`` is their mean: they add up to the whole circle (to
    a few rounding errors of 2 pi each), so ``round(2*pi / g)`` is their count, got here without building them
    (up to 2**20 of them, where those errors are still far below a half). Otherwise the holes are found with
    the median of one partition: the same values as ``np.unique`` and ``np.median``, without their sorts.
    """
    if angle.size < 2:
        return 2.0 * math.pi
    native = kernels.KERNELS
    count = 0 if native is None else native.bin_count(angle, _MAX_BINS)
    if count:  # the kernel's count of the first case below (-1: a single distinct angle)
        return 2.0 * math.pi / max(count, 1)
    steps = angle[1:] - angle[:-1]
    top = float(np.maximum.reduce(steps))
    if top == 0.0:  # a single distinct angle
        return 2.0 * math.pi
    across = (float(angle[0]) + 2.0 * math.pi) - float(angle[-1])
    least = float(np.minimum.reduce(steps))
    repeats = least == 0.0
    if repeats:
        least = float(np.min(steps, where=steps > 0.0, initial=np.inf))
    if max(top, across) <= 1.5 * min(least, across):
        count = (int(np.count_nonzero(steps)) if repeats else steps.size) + 1
        if count <= _MAX_BINS:
            return 2.0 * math.pi / count
    moved = steps != 0.0
    gaps = np.concatenate((steps if moved.all() else steps[moved], [across]))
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


def _point_sweep(scan: object, params: Params) -> Sweep:
    p = sorted_points(scan, point_scan=True)
    angle, order = p.angle, np.arange(p.angle.size) if p.order is None else p.order
    inc = nominal_increment(angle)
    n = min(int(params.half_angle / inc), int((params.scan_angle / 2.0) / inc + 0.5))
    # The halves are runs of the sorted angles: the right half is -n - 1/2 <= k < -1/2, the left -1/2 <= k < n - 1/2.
    r0, l0, l1 = (angle / inc).searchsorted(np.array((-n - 0.5, -0.5, n - 0.5))).tolist()
    return Sweep(p.range[order[r0:l1]], l0 - r0, angle[r0:l1], n * inc - params.scan_angle / 2.0, inc)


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


def nearest_of(sw: Sweep, least: int = 1) -> tuple[float, float] | None:
    """:func:`nearest` of the :class:`Sweep` ``sw``: ``(dist, bearing)`` (m, rad) of its nearest valid reading
    (the first on ties), or None when it holds fewer than ``least`` (1 or 2) valid readings."""
    r = sw.ranges
    if r.size == 0:
        return None
    found = float(np.fmin.reduce(r))  # the least reading that is not NaN
    if 0.0 < found < math.inf:  # then no reading is <= 0, and every valid one is >= found: its first is argmin's
        idx = int((r == found).argmax())
        if least > 1 and np.count_nonzero(r < math.inf) < least:
            return None
        return found, sw.bearing(idx)
    dist = np.where(r > 0.0, r, np.inf)  # inf exactly where a reading is not valid (NaN compares false)
    idx = int(dist.argmin())
    found = float(dist[idx])
    if found == math.inf or (least > 1 and np.count_nonzero(dist < math.inf) < least):
        return None
    return found, sw.bearing(idx)


def halves(sw: Sweep) -> tuple[int, float, int, float]:
    """``(count, nearest)`` of the valid readings of each half of the :class:`Sweep` ``sw``, left then right: the
    sizes and minima (m; inf when empty) of ``valid(window.left)`` and ``valid(window.right)``.

    The minima of the readings that are not NaN come first, in one reduction: when both are positive and finite
    no reading is <= 0, so they are the valid ones' minima and the valid ones are those below inf."""
    r, k = sw.ranges, sw.split
    if k == 0 or k == r.size:  # a half is empty: both its figures are known
        side = valid(r)
        figures = (side.size, float(side.min()) if side.size else math.inf)
        return (*figures, 0, math.inf) if k == 0 else (0, math.inf, *figures)
    right, left = np.fmin.reduceat(r, (0, k)).tolist()
    if not (0.0 < left < math.inf and 0.0 < right < math.inf):
        dist = np.where(r > 0.0, r, np.inf)
        right, left = np.minimum.reduceat(dist, (0, k)).tolist()
        r = dist
    ok = r < math.inf
    return int(np.count_nonzero(ok[k:])), left, int(np.count_nonzero(ok[:k])), right
