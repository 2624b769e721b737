"""The pure-Python backend of the streaming pipeline: the reference twin of ``_c/assemble.c`` and ``_bind/``.

``ReferenceStream`` has the interface of ``ld19._native.NativeStream`` (see ``ld19.stream``, which builds both) and
gives identical scans, bit for bit, and identical counters on any input; the differential tests hold them to it.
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
- per point (``ld19._points``): geometry and time, flags, the vendor's near filter, fixed bins;
- the host clock (``ld19._clock``): the windowed minimum of arrival-time samples.
"""

from __future__ import annotations

import math
import operator
import struct
import threading
from typing import Any, Final, NamedTuple

import numpy as np

from ._clock import HostClock, check_host_time
from ._points import bin_min, near_filter, packet_points, point_flags
from ._pure import COUNTERS, PureCore, as_bytes, busy_error
from .errors import LD19TypeError
from .filters import NEAR_FILTER
from .protocol import (
    ANGLE_MODULO,
    PACKET_DTYPE,
    PACKET_LEN,
    POINTS_PER_PACKET,
    TIMESTAMP_MODULO,
    WIRE_DTYPE,
    Plausibility,
)
from .scan import bin_timing

__all__ = ["CoreConfig", "ReferenceStream"]


class CoreConfig(NamedTuple):
    """What both stream cores are configured with (``ld_config`` and the bins in C), resolved and validated by
    ``ld19.stream``: the cores read each field by its name (``ld19._native.CONFIG_FIELDS`` lists what the C
    binding reads, in this order; a test holds the two lists equal)."""

    max_speed: int  #: the plausibility rule: fastest rotation, deg/s
    samples_per_second: int  #: points per second
    limit: int  #: points per scan at most (the runaway guard)
    max_gap_ms: float  #: device-time step that resets the scan, ms
    max_gap_units: float  #: angle jump that resets the scan, 0.01 degree
    mirrored: bool  #: the sensor is mounted upside down
    shift: float  #: ``(yaw_offset + pi) mod 2*pi``, rad
    masked_sectors: tuple[tuple[float, float], ...]  #: ``(start, width)`` pairs, rad
    range_min: float  #: m
    range_max: float  #: m
    body_radius: float  #: m
    min_intensity: int  #: 0..255
    near_filter: bool  #: apply the vendor's near filter
    include_incomplete: bool  #: return incomplete revolutions too
    tx_time: float  #: time one packet takes on the wire, s
    host_window: float  #: the host clock's window, s of device time
    bins: int  #: fixed bins per turn (LaserScans)
    angle_min: float  #: the first bin's start, rad (robot frame)
    sign: float  #: 1.0: counter-clockwise bins, -1.0: clockwise


_N: Final = POINTS_PER_PACKET
_WRAP, _RESET = True, False
_HEADERS = struct.Struct("<2xHH36xHH1x")  # speed, start_angle, end_angle, timestamp of a 47-byte wire packet


def _wire_of(packets: np.ndarray) -> bytes:
    """The 47-byte wire layout (CRC bytes left 0: the assembler reads no CRC) of a ``PACKET_DTYPE`` array."""
    wire = np.zeros(len(packets), WIRE_DTYPE)
    for name in ("speed", "start_angle", "end_angle", "timestamp"):
        wire[name] = packets[name]
    wire["points"]["distance"] = packets["distance"]
    wire["points"]["intensity"] = packets["intensity"]
    return wire.tobytes()


class ReferenceStream:
    """Decoder and scan assembler for one byte stream, in Python (the interface of ``_native.NativeStream``)."""

    def __init__(self, config: CoreConfig, scan_type: Any, laserscans_type: Any, empty_laserscans: Any) -> None:
        c = config
        self._decoder = PureCore(c.max_speed, c.samples_per_second)
        self._rule = Plausibility(c.max_speed, c.samples_per_second)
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
        self._scan_type, self._laserscans_type, self._empty = scan_type, laserscans_type, empty_laserscans
        self._bins, self._angle_min, self._sign = c.bins, c.angle_min, (-1.0 if c.sign < 0.0 else 1.0)
        self._host = HostClock(c.host_window)
        self._lock = threading.Lock()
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

    # -- the decoder's counters and frames are its own, read through (properties set below the class) ---------
    pending: bytes
    last_health: bytes | None
    last_info: bytes | None
    clock_offset = property(lambda self: self._host.offset)

    # -- entry points -------------------------------------------------------------------------------------------
    def feed(self, data: object, host_time: object = None) -> list[Any]:
        """Add bytes read from the sensor (any bytes-like object, any chunking) and return the complete revolutions
        they close, oldest first, as ``ld19.Scan`` (metres, radians in the robot frame, seconds). ``host_time``: the
        host clock (s) when the bytes arrived, or ``None``."""
        scans: list[Any] = self._call("feed()", data, host_time, bins=False, raw=True)
        return scans

    def feed_laserscans(self, data: object, host_time: object = None) -> Any:
        """As :meth:`feed`, but return the revolutions binned into the stream's fixed bins: one ``ld19.LaserScans``
        (ranges in metres, angles in radians, times in seconds)."""
        return self._call("feed_laserscans()", data, host_time, bins=True, raw=True)

    def push(self, packets: object, host_time: object = None) -> list[Any]:
        """Add decoded packets (a 1-D ``ld19.PACKET_DTYPE`` array, any chunking) and return the complete revolutions
        they close, as ``ld19.Scan`` (metres, radians, seconds); impossible packets are dropped and counted.
        ``host_time``: the host clock (s) when the packets arrived, or ``None``."""
        scans: list[Any] = self._call("push()", packets, host_time, bins=False, raw=False)
        return scans

    def push_laserscans(self, packets: object, host_time: object = None) -> Any:
        """As :meth:`push`, but return the revolutions binned: one ``ld19.LaserScans`` (metres, radians, seconds)."""
        return self._call("push_laserscans()", packets, host_time, bins=True, raw=False)

    def flush(self) -> list[Any]:
        if not self._lock.acquire(blocking=False):
            raise busy_error("flush()")
        try:
            offset = self._host.offset
            out: list[tuple[Any, ...]] = []
            self._close(_RESET, out, bins=False)
            self._clear()
            self._host.reset()
            return self._scans(out, offset)
        finally:
            self._lock.release()

    def _call(self, what: str, data: object, host_time: object, *, bins: bool, raw: bool) -> Any:
        if not raw and (not isinstance(data, np.ndarray) or data.dtype != PACKET_DTYPE or data.ndim != 1):
            raise LD19TypeError(
                "packets must be a 1-D numpy array of ld19.PACKET_DTYPE (from Decoder.feed / ld19.decode)"
            )
        host = check_host_time(host_time)
        chunk = as_bytes(data) if raw else b""
        if not self._lock.acquire(blocking=False):
            raise busy_error(what)
        try:
            # Bytes come through the decoder, which rejects implausible packets itself; packets given whole are
            # checked here, one by one.
            wire = self._decoder.decode_unlocked(chunk) if raw else _wire_of(data)  # type: ignore[arg-type]
            out: list[tuple[Any, ...]] = []
            before = self.assembled
            for k, head in enumerate(_HEADERS.iter_unpack(wire)):
                if raw or self._rule.accepts(*head):
                    self._push(head, wire[k * PACKET_LEN : (k + 1) * PACKET_LEN], out, bins)
                else:
                    self.packets_rejected += 1
            if host is not None and self.assembled > before:
                self._host.update(self._last_arrival(), host)
            return self._laserscans(out) if bins else self._scans(out, self._host.offset)
        finally:
            self._lock.release()

    # -- assembly -----------------------------------------------------------------------------------------------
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

    # -- results ------------------------------------------------------------------------------------------------
    def _scans(self, out: list[tuple[Any, ...]], offset: float | None) -> list[Any]:
        make, rmin, rmax = self._scan_type, self._rmin, self._rmax
        return [make(*row[:12], offset, rmin, rmax, self._mirrored) for row in out]

    def _laserscans(self, out: list[tuple[Any, ...]]) -> Any:
        if not out:
            return self._empty
        offset = self._host.offset
        timing = [bin_timing(row[8], row[4], self._mirrored, self._angle_min, self._bins, self._sign) for row in out]
        stamp = np.array(
            [row[2] + t[0] + (0.0 if offset is None else offset) for row, t in zip(out, timing, strict=True)]
        )
        inc = self._sign * (2 * math.pi / self._bins)
        return self._laserscans_type(
            stamp,
            self._angle_min,
            self._angle_min + (self._bins - 1) * inc,
            inc,
            np.array([t[1] for t in timing]),
            np.array([t[2] for t in timing]),
            self._rmin,
            self._rmax,
            np.stack([row[0] for row in out]),
            np.stack([row[1] for row in out]),
            np.array([row[6] for row in out], np.int64),
        )


# The decoder's counters and last frames are the decoder's own, read through (one property each).
for _name in (*COUNTERS, "pending", "last_health", "last_info"):
    setattr(ReferenceStream, _name, property(operator.attrgetter(f"_decoder.{_name}")))
del _name
