"""Scans as data: whole revolutions (:class:`Scan`) and their fixed-bin ``LaserScan`` forms.

Frames and units: ``Scan.angle`` is radians in the robot frame (REP-103: x forward, y left, counter-clockwise,
[-pi, pi)), after the mounting (``mirrored``, ``yaw_offset``); ``Scan.native_angle`` is the sensor's own degrees
(clockwise seen from above, 0 = sensor front, [0, 360)). Ranges are metres, times seconds. Device time is the
sensor's millisecond clock unwrapped; each packet's timestamp is taken as the time of its first point.

Scans are made by :class:`ld19.Stream` (bytes in: ``feed``; decoded packets in: ``push``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Final, Literal

import numpy as np
import numpy.typing as npt

from .decoder import BACKEND, NATIVE
from .validation import choice, integer, real

__all__ = ["DEFAULT_BINS", "DIRECTIONS", "Direction", "LaserScan", "LaserScans", "Scan", "bin_timing"]

#: Default fixed bins: 1 degree, the LD19's rated angular resolution. A 10 Hz LD19 measures 450 points per turn
#: (0.8 degree apart), so every 1-degree bin receives one or two points and none stays empty up to 12.5 Hz.
DEFAULT_BINS: Final = 360

#: The order of a LaserScan's bins: ``"ccw"`` (REP-103, counter-clockwise, ``angle_increment > 0``: ld19's default
#: and the vendor node's ``laser_scan_dir: true``) or ``"cw"`` (the sensor's own clockwise turn, ``angle_increment
#: < 0``: bins in acquisition order, as the vendor node's ``laser_scan_dir: false`` orders them).
Direction = Literal["ccw", "cw"]
#: Every :data:`Direction`, the default (``"ccw"``) first.
DIRECTIONS: Final[tuple[Direction, ...]] = ("ccw", "cw")
_TWO_PI: Final = 2 * math.pi

F64 = npt.NDArray[np.float64]
F32 = npt.NDArray[np.float32]


def _bin_min(
    angle: F64, rng: F64, intensity: npt.NDArray[np.uint8], angle_min: float, bins: int, sign: float
) -> tuple[F32, F32]:
    if BACKEND == "c":
        out: tuple[F32, F32] = NATIVE.bin_min(angle, rng, intensity, angle_min, bins, sign)  # type: ignore[union-attr]
        return out
    from ._py.bins import bin_min

    return bin_min(angle, rng, intensity, angle_min, bins, sign)


def check_bins(bins: int, angle_min: float, direction: str = "ccw") -> float:
    """Check ``bins`` (an integer 1..2**20), ``angle_min`` (rad, robot frame, within +-2*pi) and ``direction`` (one
    of :data:`DIRECTIONS`) by :mod:`ld19.validation`'s rule; return the direction's sign (+1.0 ccw, -1.0 cw)."""
    integer("bins", bins, 1, 1 << 20, "bins per turn")
    real("angle_min", angle_min, -_TWO_PI, _TWO_PI, "radians, robot frame")
    return 1.0 if choice("direction", direction, DIRECTIONS) == "ccw" else -1.0


def bin_timing(
    first_angle: float, frequency: float, mirrored: bool, angle_min: float, bins: int, sign: float
) -> tuple[float, float, float]:
    """``(delay, time_increment, scan_time)`` in seconds of a scan binned from ``angle_min`` in direction ``sign``.

    ``delay`` is how long after the scan's first point (robot-frame angle ``first_angle``, rad) the beam sweeps the
    centre of bin 0; ``time_increment`` is ``+-scan_time / bins``, negative when the bins run against the turn
    (the LD19 turns clockwise, so ``"ccw"`` bins run against it unless ``mirrored``). The C backend computes the same
    in ``ldb_build_laserscans`` (``_bind/collect.c``), operation for operation.
    """
    stime = 1.0 / frequency if frequency > 0 else 0.0
    sweep = 1.0 if mirrored else -1.0  # the robot-frame angle's change as the sensor turns
    centre = angle_min + sign * (_TWO_PI / bins * 0.5)
    delay = ((centre - first_angle) * sweep) % _TWO_PI / _TWO_PI * stime
    return delay, sweep * sign * stime / bins, stime


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class LaserScan:
    """A fixed-bin scan with the fields of ``sensor_msgs/LaserScan`` (SI units, robot frame).

    Ray ``i`` is at ``angle_min + i*angle_increment`` (rad). With ``"ccw"`` bins (the default, ``angle_increment =
    2*pi/bins``) bin ``i`` covers ``[angle_min + i*|inc|, angle_min + (i+1)*|inc|)``; with ``"cw"`` bins
    (``angle_increment = -2*pi/bins``, the sensor's own turn) it covers ``(angle_min - (i+1)*|inc|, angle_min -
    i*|inc|]``. Either way the bins tile one turn exactly once (no duplicated 0/360 bin). ``ranges`` holds each
    bin's minimum valid range (m) and ``intensities`` that same point's intensity; empty bins are NaN in both.

    Times, as ROS tools read them: ``stamp`` (s; host clock if known, else device clock) is when the beam swept the
    centre of bin 0, and bin ``i`` was swept at ``stamp + i*time_increment`` (s), within half a bin's time for every
    point in it. ``time_increment = -+scan_time/bins`` is negative when the bins run against the turn (``"ccw"``
    bins of a clockwise sensor). That holds for every bin when the scan begins at a bin edge, i.e. when
    ``angle_min`` is the sensor's 0 degrees (``yaw_offset``, e.g. ``angle_min=0`` unmounted: the vendor node's
    layouts); otherwise the bins beyond the sensor's 0 degrees, counted from bin 0, were swept one ``scan_time``
    after ``stamp + i*time_increment``. ``scan_time`` is one turn, ``1/frequency`` (s).
    """

    stamp: float
    angle_min: float
    angle_max: float
    angle_increment: float
    time_increment: float
    scan_time: float
    range_min: float
    range_max: float
    ranges: F32
    intensities: F32

    def __repr__(self) -> str:
        filled = int(np.count_nonzero(np.isfinite(self.ranges)))
        return (
            f"<LaserScan {len(self.ranges)} bins {self.angle_min:.4f}..{self.angle_max:.4f} rad, {filled} filled, "
            f"stamp {self.stamp:.6f} s, time_increment {self.time_increment:.3e} s, scan_time {self.scan_time:.4f} s>"
        )


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class Scan:
    """One revolution (or an incomplete part of one), as parallel read-only arrays in acquisition order.

    Per point: ``angle`` (rad, robot frame, CCW, [-pi, pi)), ``range`` (m; NaN when ``flags`` is non-zero),
    ``intensity`` (0..255), ``time`` (s, device clock), ``native_angle`` (degrees, sensor frame, clockwise,
    non-decreasing within a scan: where a packet ends at the angle the next one starts at, as real sensors'
    packets may, both points are kept, in acquisition order), ``distance_mm`` (raw, 0 = no return) and
    ``flags`` (bits of ``ld19.filters``: why a
    point is invalid). Per scan: ``start_time`` and ``duration`` (s, device clock, first to last point),
    ``frequency`` (Hz, the sensor's measured speed averaged over the scan / 360), ``complete`` (the scan runs from
    one crossing of 0 degrees to the next with no reset in between), ``lost_packets`` (packets missing inside it),
    ``clock_offset`` (host minus device time in s, ``None`` without host times), ``range_min``/``range_max`` (m),
    ``mirrored`` (the sensor was mounted upside down: it turns counter-clockwise in the robot frame).
    """

    angle: F64
    range: F64
    intensity: npt.NDArray[np.uint8]
    time: F64
    native_angle: F64
    distance_mm: npt.NDArray[np.uint16]
    flags: npt.NDArray[np.uint8]
    start_time: float
    duration: float
    frequency: float
    complete: bool
    lost_packets: int
    clock_offset: float | None
    range_min: float
    range_max: float
    mirrored: bool = False

    def __len__(self) -> int:
        return len(self.angle)

    def __repr__(self) -> str:
        return (
            f"<Scan {len(self.angle)} points, {int(np.count_nonzero(self.flags == 0))} valid, "
            f"{'complete' if self.complete else 'incomplete'}, {self.frequency:.2f} Hz, "
            f"stamp {self.stamp:.6f} s, lost {self.lost_packets}>"
        )

    @property
    def valid(self) -> npt.NDArray[np.bool_]:
        """True where the point has a usable range (``flags == 0``)."""
        valid: npt.NDArray[np.bool_] = self.flags == 0
        return valid

    @property
    def host_start_time(self) -> float | None:
        """Host-clock time (s) of the first point, or ``None`` when no ``host_time`` was ever given."""
        return None if self.clock_offset is None else self.start_time + self.clock_offset

    @property
    def stamp(self) -> float:
        """Time of the first point in seconds: host clock when known, device clock otherwise."""
        return self.start_time if self.clock_offset is None else self.start_time + self.clock_offset

    def host_times(self) -> F64 | None:
        """Per-point host-clock times (s), or ``None`` without host times."""
        return None if self.clock_offset is None else self.time + self.clock_offset

    def xy(self, valid_only: bool = False) -> F64:
        """Points as an ``(N, 2)`` array of x, y in metres in the robot frame (x forward, y left).

        Rows of invalid points are NaN (parallel to the other arrays) unless ``valid_only`` drops them.
        """
        out = np.empty((len(self.angle), 2))
        np.multiply(self.range, np.cos(self.angle), out=out[:, 0])
        np.multiply(self.range, np.sin(self.angle), out=out[:, 1])
        return out[self.flags == 0] if valid_only else out

    def to_laserscan(
        self, bins: int = DEFAULT_BINS, angle_min: float = -math.pi, direction: Direction = "ccw"
    ) -> LaserScan:
        """Bin the valid points into ``bins`` equal bins of one turn from ``angle_min`` (rad, robot frame).

        ``direction="ccw"`` (REP-103): ``angle_increment = 2*pi/bins``; ``"cw"``: ``-2*pi/bins``, the bins in the
        sensor's own order. ``angle_max = angle_min + (bins - 1) * angle_increment``; each bin holds its minimum
        range and the intensity of that point, NaN when empty; ``stamp`` and ``time_increment`` give each bin's time
        (see :class:`LaserScan`). The default of 360 one-degree bins matches the LD19's rated resolution and is
        filled by a 10 Hz LD19 (450 points a turn).
        """
        sign = check_bins(bins, angle_min, direction)
        ranges, intens = _bin_min(self.angle, self.range, self.intensity, float(angle_min), int(bins), sign)
        inc = sign * (2 * math.pi / bins)
        first = float(self.angle[0]) if len(self.angle) else float(angle_min)
        delay, tinc, stime = bin_timing(first, self.frequency, self.mirrored, float(angle_min), int(bins), sign)
        start = self.start_time + delay
        return LaserScan(
            stamp=start if self.clock_offset is None else start + self.clock_offset,
            angle_min=float(angle_min),
            angle_max=float(angle_min) + (bins - 1) * inc,
            angle_increment=inc,
            time_increment=tinc,
            scan_time=stime,
            range_min=self.range_min,
            range_max=self.range_max,
            ranges=ranges,
            intensities=intens,
        )


@dataclass(frozen=True, slots=True, eq=False, repr=False)
class LaserScans:
    """Many fixed-bin scans as 2-D arrays, one row per scan (see :class:`LaserScan` for the meaning of fields).

    ``ranges`` and ``intensities`` are ``(n, bins)`` float32; ``stamp``, ``time_increment`` and ``scan_time`` are
    ``(n,)`` float64 seconds; the angle fields and range limits are shared; ``lost_packets`` is ``(n,)`` int64,
    the packets missing inside each scan (``Scan.lost_packets``), ``None`` where not known. ``scans[i]`` is row
    ``i`` as a :class:`LaserScan` (its arrays are views of the rows); iterating yields them in order.
    """

    stamp: F64
    angle_min: float
    angle_max: float
    angle_increment: float
    time_increment: F64
    scan_time: F64
    range_min: float
    range_max: float
    ranges: npt.NDArray[np.float32]
    intensities: npt.NDArray[np.float32]
    lost_packets: npt.NDArray[np.int64] | None = None  #: packets missing inside each scan (None: not known)

    def __len__(self) -> int:
        return len(self.stamp)

    def __repr__(self) -> str:
        span = f", stamps {self.stamp[0]:.6f}..{self.stamp[-1]:.6f} s" if len(self.stamp) else ""
        angles = f"{self.angle_min:.4f}..{self.angle_max:.4f} rad"
        return f"<LaserScans {len(self.stamp)} scans x {self.ranges.shape[1]} bins {angles}{span}>"

    def __getitem__(self, i: int) -> LaserScan:
        return LaserScan(
            float(self.stamp[i]),
            self.angle_min,
            self.angle_max,
            self.angle_increment,
            float(self.time_increment[i]),
            float(self.scan_time[i]),
            self.range_min,
            self.range_max,
            self.ranges[i],
            self.intensities[i],
        )

    def __iter__(self) -> Iterator[LaserScan]:
        return (self[i] for i in range(len(self)))
