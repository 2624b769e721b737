"""The pure-Python decoder core: the reference implementation of the resynchronising frame scanner.

The rule both backends implement: at the current position, if a complete frame with a known type byte
(0x2C packet, 0xE0 health, 0x0F device info) and a good CRC starts here, take it and jump past it; if the bytes
here could still become such a frame once more data arrives, stop and keep them; otherwise skip one byte (and
count a CRC error when a complete candidate frame failed its CRC). Because every decision depends only on the
bytes of the candidate frame, the result is independent of how the stream is cut into chunks, and a damaged
packet costs exactly that packet.

A CRC-valid packet whose fields are impossible for the model (``ld19.protocol.Plausibility``) is slid over like a
CRC failure and counted in ``rejected``.

Small inputs (a serial read) go through a byte loop; large ones (a log) through an equivalent numpy search that
evaluates every candidate position at once and then applies the same greedy rule.
"""

from __future__ import annotations

import struct
import threading
from typing import Final

import numpy as np

from ..crc import crc8, crc8_rows
from ..errors import LD19StateError, LD19TypeError
from ..protocol import (
    FRAME_LENGTHS,
    HEADER,
    HEALTH_TYPE,
    PACKET_DTYPE,
    PACKET_LEN,
    WIRE_DTYPE,
    Plausibility,
)

_VECTOR_MIN = 8 * PACKET_LEN  # below this, the byte loop is faster than numpy's fixed costs
_HEADER_BYTE = bytes((HEADER,))
_HEAD = struct.Struct("<H H").unpack_from  # speed, start_angle at offset 2; end_angle, timestamp at offset 42


def as_bytes(data: object) -> bytes:
    """The bytes of a bytes-like object: a C-contiguous buffer whose items are bytes (format ``B``, ``b`` or ``c``).
    Anything else raises the ``TypeError`` both backends raise: a numpy object or float array is a buffer too,
    whose bytes are its pointers or numbers, not a byte stream."""
    if isinstance(data, bytes):
        return data
    try:
        view = memoryview(data)  # type: ignore[arg-type]
    except TypeError:
        view = None
    expected = "data must be bytes-like (bytes, bytearray, memoryview, a C-contiguous uint8 or int8 array)"
    if view is None or not view.c_contiguous:
        raise LD19TypeError(f"{expected}, got {type(data).__name__}")
    if view.itemsize != 1 or view.format.lstrip("@=<>!") not in ("B", "b", "c"):
        raise LD19TypeError(f"{expected}, got {type(data).__name__} of items of format {view.format!r}")
    return view.tobytes()


def busy_error(what: str) -> LD19StateError:
    """The error both backends raise when one decoder or stream is used by two threads at once."""
    return LD19StateError(
        f"{what} called while another call on the same object is running (one decoder or stream is for one byte "
        "stream: feed it from one thread at a time)"
    )


def plausible_wire(frame: bytes, rule: Plausibility, offset: int = 0) -> bool:
    """``rule.accepts`` on the header fields of the 47-byte wire packet at ``frame[offset:]``."""
    speed, start = _HEAD(frame, offset + 2)
    end, ts = _HEAD(frame, offset + 42)
    return bool(rule.accepts(speed, start, end, ts))


def packets_from_wire(frames: bytes | np.ndarray) -> np.ndarray:
    """Convert concatenated 47-byte wire packets (CRC already checked) to a ``PACKET_DTYPE`` array."""
    wire = np.frombuffer(frames, dtype=WIRE_DTYPE) if isinstance(frames, bytes) else frames.view(WIRE_DTYPE)
    wire = wire.reshape(-1)
    out = np.empty(len(wire), dtype=PACKET_DTYPE)
    out["speed"] = wire["speed"]
    out["start_angle"] = wire["start_angle"]
    out["end_angle"] = wire["end_angle"]
    out["timestamp"] = wire["timestamp"]
    out["distance"] = wire["points"]["distance"]
    out["intensity"] = wire["points"]["intensity"]
    return out


class Counters:
    """The decoder's counters (see ``ld19.DecoderStats``), as every decoder core holds them: ``PureCore``,
    ``_native.NativeCore`` and the stream cores (``ReferenceStream``, ``_native.NativeStream``)."""

    __slots__ = ()
    bytes_fed: int
    packets: int
    crc_errors: int
    rejected: int
    bytes_skipped: int
    health_frames: int
    info_frames: int


#: The names of :class:`Counters`, in the order of ``ld19.DecoderStats``.
COUNTERS: Final = tuple(Counters.__annotations__)


class PureCore(Counters):
    """Decoder state for one byte stream. See ``ld19.Decoder`` for the public interface."""

    __slots__ = ("_lock", "_pending", "_rule", "last_health", "last_info", *COUNTERS)

    def __init__(self, max_speed: int, samples_per_second: int) -> None:
        self._rule = Plausibility(max_speed, samples_per_second)
        self._lock = threading.Lock()
        self._pending = b""
        for name in COUNTERS:
            setattr(self, name, 0)
        self.last_health: bytes | None = None
        self.last_info: bytes | None = None

    @property
    def pending(self) -> bytes:
        """Bytes kept for the next call: at most one partial frame (< 47 bytes)."""
        return self._pending

    def feed(self, data: bytes | bytearray | memoryview) -> np.ndarray:
        return packets_from_wire(self.feed_wire(data))

    def feed_wire(self, data: bytes | bytearray | memoryview) -> bytes:
        """Like ``feed``, but return the accepted packets' 47-byte wire frames, concatenated."""
        chunk = as_bytes(data)
        if not self._lock.acquire(blocking=False):
            raise busy_error("feed()")
        try:
            return self.decode_unlocked(chunk)
        finally:
            self._lock.release()

    def decode_unlocked(self, chunk: bytes) -> bytes:
        """``feed_wire`` for a caller that already holds its own guard against concurrent use (a stream)."""
        self.bytes_fed += len(chunk)
        buf = self._pending + chunk if self._pending else chunk
        if len(buf) >= _VECTOR_MIN:
            return self._feed_vector(buf)
        return self._feed_loop(buf)

    def _take_other(self, frame: bytes) -> None:
        if frame[1] == HEALTH_TYPE:
            self.health_frames += 1
            self.last_health = frame
        else:
            self.info_frames += 1
            self.last_info = frame

    def _feed_loop(self, buf: bytes) -> bytes:
        n = len(buf)
        pos = 0
        frames: list[bytes] = []
        lengths = FRAME_LENGTHS
        while True:
            j = buf.find(_HEADER_BYTE, pos)
            if j < 0:
                self.bytes_skipped += n - pos
                pos = n
                break
            self.bytes_skipped += j - pos
            pos = j
            if j + 1 >= n:
                break  # a lone header byte at the end: wait for its type byte
            length = lengths.get(buf[j + 1])
            if length is None:
                self.bytes_skipped += 1
                pos = j + 1
                continue
            if j + length > n:
                break  # a candidate frame that is not complete yet
            frame = buf[j : j + length]
            if crc8(frame) != 0:
                self.crc_errors += 1
            elif length != PACKET_LEN:
                self._take_other(frame)
                pos = j + length
                continue
            elif plausible_wire(frame, self._rule):
                frames.append(frame)
                pos = j + length
                continue
            else:
                self.rejected += 1
            self.bytes_skipped += 1
            pos = j + 1
        self._pending = buf[pos:]
        self.packets += len(frames)
        return b"".join(frames)

    def _plausible_rows(self, windows: np.ndarray) -> np.ndarray:
        """``Plausibility.accepts`` on many 47-byte wire packets (rows of ``windows``) at once."""
        wire = np.ascontiguousarray(windows).view(WIRE_DTYPE).reshape(-1)
        fields = (wire[name].astype(np.int64) for name in ("speed", "start_angle", "end_angle", "timestamp"))
        ok: np.ndarray = self._rule.accepts(*fields)
        return ok

    def _candidates(self, arr: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every candidate frame of ``arr`` at once: ``(starts, lengths)`` of the good ones (sorted), the complete
        candidates not taken (CRC failures and implausible packets), the implausible ones alone, and the starts of
        candidates that are not complete yet (sorted)."""
        n = len(arr)
        is_header = arr[:-1] == HEADER
        second = arr[1:]
        starts, lengths, failed, implausible = [_NONE], [_NONE], [_NONE], [_NONE]
        incomplete = [np.array([n - 1])] if arr[-1] == HEADER else [_NONE]
        for type_byte, length in FRAME_LENGTHS.items():
            cand = np.flatnonzero(is_header & (second == type_byte))
            whole = cand[cand + length <= n]
            incomplete.append(cand[len(whole) :])
            if len(whole) == 0:
                continue
            windows = np.lib.stride_tricks.sliding_window_view(arr, length)[whole]
            good = crc8_rows(windows) == 0
            if length == PACKET_LEN:
                fine = np.zeros(len(whole), bool)
                fine[good] = self._plausible_rows(windows[good])
                implausible.append(whole[good & ~fine])
                good = fine
            starts.append(whole[good])
            lengths.append(np.full(int(good.sum()), length, dtype=np.int64))
            failed.append(whole[~good])
        valid, valid_len = np.concatenate(starts), np.concatenate(lengths)
        order = np.argsort(valid, kind="stable")
        tail = np.sort(np.concatenate(incomplete))
        return valid[order], valid_len[order], np.concatenate(failed), np.concatenate(implausible), tail

    def _feed_vector(self, buf: bytes) -> bytes:
        arr = np.frombuffer(buf, dtype=np.uint8)
        valid, valid_len, bad, implausible, tail = self._candidates(arr)
        valid, valid_len = _greedy(valid, valid_len)
        ends = valid + valid_len
        # The scan stops at the first incomplete candidate that no accepted frame covers.
        free = tail[~_covered(tail, valid, ends)]
        stop = int(free[0]) if len(free) else len(arr)
        before = valid < stop
        valid, valid_len, ends = valid[before], valid_len[before], ends[before]
        bad = bad[bad < stop]
        bad = bad[~_covered(bad, valid, ends)]
        rejected = int(np.isin(bad, implausible).sum())
        self.rejected += rejected
        self.crc_errors += len(bad) - rejected

        is_packet = valid_len == PACKET_LEN
        packet_starts = valid[is_packet]
        for s, length in zip(valid[~is_packet].tolist(), valid_len[~is_packet].tolist(), strict=True):
            self._take_other(buf[s : s + length])
        self.bytes_skipped += stop - int(valid_len.sum())
        self._pending = buf[stop:]
        self.packets += len(packet_starts)
        rows = np.lib.stride_tricks.sliding_window_view(arr, PACKET_LEN)[packet_starts]
        return np.ascontiguousarray(rows).tobytes()


_NONE: Final = np.empty(0, dtype=np.int64)


def _greedy(valid: np.ndarray, valid_len: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The frames the greedy scan takes of the good candidates at ``valid`` (sorted): each one that starts at or
    after the end of the last one taken."""
    ends = valid + valid_len
    if len(valid) < 2 or not np.any(valid[1:] < ends[:-1]):
        return valid, valid_len
    keep = np.zeros(len(valid), dtype=bool)
    pos = 0
    for k, (s, e) in enumerate(zip(valid.tolist(), ends.tolist(), strict=True)):
        if s >= pos:
            keep[k] = True
            pos = e
    return valid[keep], valid_len[keep]


def _covered(positions: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Which ``positions`` lie inside one of the taken frames ``[starts, ends)`` (sorted, not overlapping)."""
    if len(starts) == 0 or len(positions) == 0:
        return np.zeros(len(positions), bool)
    owner = np.searchsorted(starts, positions, side="right") - 1
    inside: np.ndarray = (owner >= 0) & (positions < ends[np.maximum(owner, 0)])
    return inside
