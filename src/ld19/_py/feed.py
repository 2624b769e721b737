"""The pure-Python stream core, the twin of ``_bind/stream.c`` and ``_bind/feed.c``: one call's pass.

``ReferenceStream`` has the interface of ``ld19._native.NativeStream`` (see ``ld19.stream``, which builds both) and
gives identical scans, bit for bit, and identical counters on any input; the differential tests hold them to it.
A call decodes its bytes (``frames.PureCore``; packets given whole are checked one by one instead), pushes each
packet through the assembler (``assemble.Assembler``), samples the host clock once, and builds the call's
``Scan`` objects or ``LaserScans`` (``_bind/collect.c`` in C).
"""

from __future__ import annotations

import math
import operator
import struct
import threading
from typing import Any

import numpy as np

from ..errors import LD19TypeError
from ..protocol import PACKET_DTYPE, PACKET_LEN, WIRE_DTYPE, Plausibility
from ..scan import bin_timing
from .assemble import Assembler
from .clock import check_host_time
from .config import CoreConfig
from .frames import COUNTERS, PureCore, as_bytes, busy_error

__all__ = ["ReferenceStream"]

_HEADERS = struct.Struct("<2xHH36xHH1x")  # speed, start_angle, end_angle, timestamp of a 47-byte wire packet


def _wire_of(packets: np.ndarray) -> bytes:
    """The 47-byte wire layout (CRC bytes left 0: the assembler reads no CRC) of a ``PACKET_DTYPE`` array."""
    wire = np.zeros(len(packets), WIRE_DTYPE)
    for name in ("speed", "start_angle", "end_angle", "timestamp"):
        wire[name] = packets[name]
    wire["points"]["distance"] = packets["distance"]
    wire["points"]["intensity"] = packets["intensity"]
    return wire.tobytes()


class ReferenceStream(Assembler):
    """Decoder and scan assembler for one byte stream, in Python (the interface of ``_native.NativeStream``)."""

    def __init__(self, config: CoreConfig, scan_type: Any, laserscans_type: Any, empty_laserscans: Any) -> None:
        super().__init__(config)
        self._decoder = PureCore(config.max_speed, config.samples_per_second)
        self._rule = Plausibility(config.max_speed, config.samples_per_second)
        self._scan_type, self._laserscans_type, self._empty = scan_type, laserscans_type, empty_laserscans
        self._lock = threading.Lock()

    # -- the decoder's counters and frames are its own, read through (properties set below the class) ---------
    pending: bytes
    last_health: bytes | None
    last_info: bytes | None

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
        """Close the open scan (returned if incomplete scans are wanted) and start afresh; the host clock too."""
        if not self._lock.acquire(blocking=False):
            raise busy_error("flush()")
        try:
            offset = self._host.offset
            out: list[tuple[Any, ...]] = []
            self._flush(out)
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
