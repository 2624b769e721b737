"""Scan assembly in Python, the twin of ``_c/assemble.c``: packets in, closed revolutions out.

Every rule of scan assembly is written here once for Python (and once in ``_c/assemble.c`` for C):

- **wrap**: a revolution ends where the native angle passes 0: between packets (``start < previous end``) or inside
  one (``end < start``: the first point whose ``start + diff * i / 11`` reaches 36000 begins the next scan);
- **reset**: the first packet, a device-time step over ``max_gap_ms``, the clock going backwards (a step over 15 s
  modulo 30 s) or an angle jump over ``max_gap_units`` (0.01 degree; a step backwards is a jump of almost a turn)
  ends the scan and starts a fresh one; scans on either side of a reset are incomplete and no packets are counted
  lost across it;
- **lost packets**: the gap ``g`` from the previous packet's last point to this packet's first, over the previous
  packet's point step ``s`` (its span / 11, or ``speed / samples_per_second`` if it spans nothing), gives
  ``round((g / s - 1) / 12)`` missing packets, charged to the scan that holds the gap's midpoint;
- **runaway guard**: a scan never exceeds ``limit`` points; a point beyond it starts a fresh, incomplete scan;
- **complete**: a scan that begins and ends at a wrap;
- per point (``compute_points`` in C): :func:`packet_points`, point ``i`` of a packet lies at native
  ``start + diff * i / 11`` (0.01 deg, ``diff = (end - start) mod 36000``), at device time
  ``timestamp + diff * i / 11 / speed`` (``i / sps`` if the speed field is 0), and at robot-frame angle
  ``fold(shift -/+ radians(native)) - pi``; :func:`point_flags`, the bits of ``ld19.filters``;
- the vendor's near filter (``near.py``), fixed bins (``bins.py``) and the host clock (``clock.py``), each in the
  module named after its C file.

:class:`Assembler` holds one stream's open scan and counters (``ld_assembler``), configured by a
``config.CoreConfig``; ``feed.ReferenceStream`` joins it to the frame scanner.
"""

from __future__ import annotations

import math
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ..filters import BODY, LOW_INTENSITY, MASKED, NEAR_FILTER, NO_RETURN, OUT_OF_RANGE
from ..protocol import ANGLE_MODULO, PACKET_LEN, POINTS_PER_PACKET, TIMESTAMP_MODULO, WIRE_DTYPE
from .bins import bin_min
from .clock import HostClock
from .config import CoreConfig
from .near import near_filter

__all__ = ["Assembler", "packet_points", "point_flags"]

_N: Final = POINTS_PER_PACKET
_I: Final = np.arange(POINTS_PER_PACKET, dtype=np.float64)
_TWO_PI: Final = 2 * math.pi
_WRAP, _RESET = True, False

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


class Assembler:
    """Scan assembly for one stream (the twin of ``ld_assembler``): its open scan, its host clock, its counters.

    ``_push`` takes one packet (header fields and its 47 wire bytes), ``_close`` ends the open scan at a wrap or a
    reset, appending it to the call's results when it is to be returned.
    """

    def __init__(self, config: CoreConfig) -> None:
        c = config
        self._sps = c.samples_per_second
        self._limit, self._max_gap_ms, self._max_gap_units = c.limit, c.max_gap_ms, c.max_gap_units
        self._mirrored, self._shift, self._near, self._incomplete = (
            c.mirrored,
            c.shift,
            c.near_filter,
            c.include_incomplete,
        )
        self._rmin, self._rmax, self._body, self._min_int = c.range_min, c.range_max, c.body_radius, c.min_intensity
        self._tx_time = c.tx_time
        self._sectors = tuple((float(s), float(w)) for s, w in c.masked_sectors)
        self._bins, self._angle_min, self._sign = c.bins, c.angle_min, (-1.0 if c.sign < 0.0 else 1.0)
        self._host = HostClock(c.host_window)
        self.assembled = self.packets_rejected = self.lost_packets = 0
        self.scans = self.partial_scans = self.partial_dropped = self.points_returned = self.points_dropped = 0
        self._clear()

    def _clear(self) -> None:
        self._prev: tuple[int, int, int, int] | None = None  # start, end, timestamp, speed of the last packet
        self._t_ms = 0
        self._wire = bytearray()  # the open scan's packets, 47 bytes each
        self._t_list: list[int] = []  # their unwrapped device times (ms)
        self._first = 0  # the open scan's first point in its first packet
        self.pending_points = 0
        self._lost = 0
        self._open_wrap = False

    clock_offset = property(lambda self: self._host.offset)

    def _flush(self, out: list[tuple[Any, ...]]) -> None:
        """Close the open scan as incomplete (into ``out`` if incomplete scans are wanted), start afresh, and
        forget the host clock (``ld_flush``)."""
        self._close(_RESET, out, bins=False)
        self._clear()
        self._host.reset()

    def _push(self, head: tuple[int, int, int, int], frame: bytes, out: list[tuple[Any, ...]], bins: bool) -> None:
        speed, start, end, ts = head
        self.assembled += 1
        first = self._prev is None
        p_start, p_end, p_ts, p_speed = (start, start, ts, speed) if self._prev is None else self._prev
        if first:
            self._t_ms = ts
        step_ms = (ts - p_ts) % TIMESTAMP_MODULO
        backwards = step_ms > TIMESTAMP_MODULO // 2
        if backwards or first:
            step_ms = 0
        self._t_ms += step_ms
        gap = (start - p_end) % ANGLE_MODULO
        reset = backwards or step_ms > self._max_gap_ms or gap > self._max_gap_units or first
        cross = start < p_end and not reset
        p_diff = (p_end - p_start) % ANGLE_MODULO
        step = p_diff / 11.0 if p_diff > 0 else p_speed * 100.0 / self._sps
        lost = max(math.floor((gap / step - 1.0) / 12.0 + 0.5), 0) if not reset and step > 0.0 else 0
        lost_before = cross and p_end + gap / 2.0 < ANGLE_MODULO
        if lost_before:
            self._lost += lost
        if reset or cross:
            self._close(_WRAP if cross else _RESET, out, bins)
        self._wire += frame
        self._t_list.append(self._t_ms)
        self._prev = (start, end, ts, speed)
        if end >= start and self.pending_points + _N <= self._limit:  # no boundary inside this packet
            self.pending_points += _N
            if not lost_before:
                self._lost += lost
            return
        wrap_at = -(-(ANGLE_MODULO - start) * 11 // (end - start + ANGLE_MODULO)) if end < start else -1
        for i in range(_N):
            if i == wrap_at:
                self._close(_WRAP, out, bins)
            if self.pending_points == self._limit:
                self._close(_RESET, out, bins)
            self.pending_points += 1
            if i == 0 and not lost_before:
                self._lost += lost

    def _last_arrival(self) -> float:
        assert self._prev is not None
        start, end, _, speed = self._prev
        span = (end - start) % ANGLE_MODULO
        dt = span / (speed * 100.0) if speed > 0 else 11.0 / self._sps
        return self._t_ms / 1000.0 + dt + float(self._tx_time)

    def _close(self, kind: bool, out: list[tuple[Any, ...]], bins: bool) -> None:
        """End the open scan at a boundary of ``kind``; keep it in ``out`` if it is to be returned."""
        n = self.pending_points
        if n == 0:
            return  # only at a stream's first packet: nothing is open yet
        first, used = self._first, (self._first + n) // _N
        keep = used * PACKET_LEN
        npk = -(-(first + n) // _N)
        wire = np.frombuffer(bytes(self._wire[: npk * PACKET_LEN]), WIRE_DTYPE)
        t_ms = np.array(self._t_list[:npk], np.int64)
        complete = self._open_wrap and kind == _WRAP
        lost = self._lost
        self._wire = self._wire[keep:]
        del self._t_list[:used]
        self._first = (first + n) % _N
        self.pending_points = self._lost = 0
        self._open_wrap = kind == _WRAP
        if complete:
            self.scans += 1
        else:
            self.partial_scans += 1
        if not complete and not self._incomplete:
            self.partial_dropped += 1
            self.points_dropped += n
            return
        sl = slice(first, first + n)
        mean_speed = int(np.repeat(wire["speed"].astype(np.int64), _N)[sl].sum()) / n
        native, time, angle = (a[sl] for a in packet_points(wire, t_ms, self._sps, self._shift, self._mirrored))
        dist = np.ascontiguousarray(wire["points"]["distance"]).reshape(-1)[sl]
        inten = np.ascontiguousarray(wire["points"]["intensity"]).reshape(-1)[sl]
        flags, rng = point_flags(dist, inten, angle, (self._rmin, self._rmax, self._body, self._min_int), self._sectors)
        if self._near:
            gone = near_filter(native, dist, inten, 2.0 * mean_speed / self._sps)
            flags[gone] |= np.uint8(NEAR_FILTER)
            rng[gone] = np.nan
        self.points_returned += n
        self.lost_packets += lost
        info = (float(time[0]), float(time[-1] - time[0]), mean_speed / 360.0, complete, lost, n)
        if bins:
            out.append((*bin_min(angle, rng, inten, self._angle_min, self._bins, self._sign), *info, float(angle[0])))
        else:
            arrays = (angle, rng, inten, time, native, dist, flags)
            for a in arrays:
                a.flags.writeable = False
            out.append((*arrays, *info))
