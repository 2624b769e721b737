"""The pure-Python decoder core: the reference implementation of the resynchronising frame scanner.

The rule both backends implement: at the current position, if a complete frame with a known type byte
(0x2C packet, 0xE0 health, 0x0F device info) and a good CRC starts here, take it and jump past it; if the bytes
here could still become such a frame once more data arrives, stop and keep them; otherwise skip one byte (and
count a CRC error when a complete candidate frame failed its CRC). Because every decision depends only on the
bytes of the candidate frame, the result is independent of how the stream is cut into chunks, and a damaged
packet costs exactly that packet.

Small inputs (a serial read) go through a byte loop; large ones (a log) through an equivalent numpy search that
evaluates every candidate position at once and then applies the same greedy rule.
"""

from __future__ import annotations

import crcmod
import numpy as np

from .protocol import (
    CRC_TABLE,
    DEVICE_INFO_LEN,
    DEVICE_INFO_TYPE,
    FRAME_LENGTHS,
    HEADER,
    HEALTH_LEN,
    HEALTH_TYPE,
    PACKET_DTYPE,
    PACKET_LEN,
    VER_LEN,
    WIRE_DTYPE,
)

# crcmod's C helper makes the per-frame CRC of the byte loop cheap (same parameters as protocol.crc8).
_crc8 = crcmod.mkCrcFun(0x14D, initCrc=0, rev=False, xorOut=0)

_TABLE = np.frombuffer(CRC_TABLE, dtype=np.uint8)
_VECTOR_MIN = 8 * PACKET_LEN  # below this, the byte loop is faster than numpy's fixed costs
_HEADER_BYTE = bytes((HEADER,))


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


def _crc_rows(block: np.ndarray) -> np.ndarray:
    """CRC-8 of each row of a 2-D uint8 array (all rows at once, one column per step)."""
    cols = np.ascontiguousarray(block.T)
    crc = np.zeros(block.shape[0], dtype=np.uint8)
    for col in cols:
        crc = _TABLE[crc ^ col]
    return crc


class PureCore:
    """Decoder state for one byte stream. See ``ld19.Decoder`` for the public interface."""

    __slots__ = (
        "_pending",
        "bytes_fed",
        "bytes_skipped",
        "crc_errors",
        "health_frames",
        "info_frames",
        "last_health",
        "last_info",
        "packets",
    )

    def __init__(self) -> None:
        self._pending = b""
        self.bytes_fed = 0
        self.packets = 0
        self.crc_errors = 0
        self.bytes_skipped = 0
        self.health_frames = 0
        self.info_frames = 0
        self.last_health: bytes | None = None
        self.last_info: bytes | None = None

    @property
    def pending(self) -> bytes:
        """Bytes kept for the next call: at most one partial frame (< 47 bytes)."""
        return self._pending

    def feed(self, data: bytes | bytearray | memoryview) -> np.ndarray:
        chunk = bytes(data)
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

    def _feed_loop(self, buf: bytes) -> np.ndarray:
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
            if _crc8(frame) == 0:
                if length == PACKET_LEN:
                    frames.append(frame)
                else:
                    self._take_other(frame)
                pos = j + length
            else:
                self.crc_errors += 1
                self.bytes_skipped += 1
                pos = j + 1
        self._pending = buf[pos:]
        self.packets += len(frames)
        return packets_from_wire(b"".join(frames))

    def _feed_vector(self, buf: bytes) -> np.ndarray:
        arr = np.frombuffer(buf, dtype=np.uint8)
        n = len(arr)
        is_header = arr[:-1] == HEADER
        second = arr[1:]
        starts: list[np.ndarray] = []
        lengths: list[np.ndarray] = []
        failed: list[np.ndarray] = []
        incomplete: list[np.ndarray] = []
        if arr[-1] == HEADER:
            incomplete.append(np.array([n - 1]))
        for type_byte, length in (
            (VER_LEN, PACKET_LEN),
            (HEALTH_TYPE, HEALTH_LEN),
            (DEVICE_INFO_TYPE, DEVICE_INFO_LEN),
        ):
            cand = np.flatnonzero(is_header & (second == type_byte))
            whole = cand[cand + length <= n]
            incomplete.append(cand[len(whole) :])
            if len(whole) == 0:
                continue
            windows = np.lib.stride_tricks.sliding_window_view(arr, length)[whole]
            good = _crc_rows(windows) == 0
            starts.append(whole[good])
            lengths.append(np.full(int(good.sum()), length, dtype=np.int64))
            failed.append(whole[~good])

        valid = np.concatenate(starts) if starts else np.empty(0, dtype=np.int64)
        valid_len = np.concatenate(lengths) if lengths else np.empty(0, dtype=np.int64)
        order = np.argsort(valid, kind="stable")
        valid, valid_len = valid[order], valid_len[order]
        ends = valid + valid_len
        if len(valid) > 1 and np.any(valid[1:] < ends[:-1]):
            keep = np.zeros(len(valid), dtype=bool)
            pos = 0
            for k, (s, e) in enumerate(zip(valid.tolist(), ends.tolist(), strict=True)):
                if s >= pos:
                    keep[k] = True
                    pos = e
            valid, valid_len, ends = valid[keep], valid_len[keep], ends[keep]

        # The scan stops at the first incomplete candidate that no accepted frame covers.
        stop = n
        tail = np.sort(np.concatenate(incomplete))
        if len(tail):
            owner = np.searchsorted(valid, tail, side="right") - 1
            covered = (owner >= 0) & (tail < ends[np.maximum(owner, 0)]) if len(valid) else np.zeros(len(tail), bool)
            free = tail[~covered]
            if len(free):
                stop = int(free[0])
                before = valid < stop
                valid, valid_len, ends = valid[before], valid_len[before], ends[before]

        bad = np.concatenate(failed) if failed else np.empty(0, dtype=np.int64)
        bad = bad[bad < stop]
        if len(bad) and len(valid):
            owner = np.searchsorted(valid, bad, side="right") - 1
            inside = (owner >= 0) & (bad < ends[np.maximum(owner, 0)])
            bad = bad[~inside]
        self.crc_errors += len(bad)

        is_packet = valid_len == PACKET_LEN
        packet_starts = valid[is_packet]
        for s, length in zip(valid[~is_packet].tolist(), valid_len[~is_packet].tolist(), strict=True):
            self._take_other(buf[s : s + length])
        self.bytes_skipped += stop - int(valid_len.sum())
        self._pending = buf[stop:]
        self.packets += len(packet_starts)
        rows = np.lib.stride_tricks.sliding_window_view(arr, PACKET_LEN)[packet_starts]
        return packets_from_wire(np.ascontiguousarray(rows))
