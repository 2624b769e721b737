"""Vectorised packet encoding: many measurement packets at once, byte-identical to ``ld19.encode_packet``.

Fields are in the wire's raw units (deg/s, 0.01 degree in the native clockwise frame, ms modulo 30000, mm,
intensity 0..255). Values are not range-checked here (the simulator produces valid ones); the scalar
``ld19.encode_packet`` is the checked reference.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

import numpy as np

from ..protocol import CRC_TABLE, HEADER, PACKET_LEN, POINTS_PER_PACKET, VER_LEN, WIRE_DTYPE

__all__ = ["crc8_rows", "encode_packets"]

_TABLE: Final = np.frombuffer(CRC_TABLE, dtype=np.uint8)
_FEW_ROWS: Final = 64  # below this many rows the per-row C CRC is faster than 46 vectorised column steps

try:
    import crcmod

    _crc8: Callable[[bytes], int] = crcmod.mkCrcFun(0x14D, initCrc=0, rev=False, xorOut=0)
except ImportError:  # pragma: no cover - crcmod-plus is a declared dependency
    from ..protocol import crc8 as _crc8


def crc8_rows(rows: np.ndarray) -> np.ndarray:
    """CRC-8 (poly 0x4D, init 0) of each row of a 2-D uint8 array.

    Many rows: one table look-up per column for all rows at once; few rows (a closed-loop step of a few packets):
    crcmod's C routine per row, which avoids numpy's per-call overhead.
    """
    block = np.asarray(rows, dtype=np.uint8)
    if block.shape[0] < _FEW_ROWS:
        return np.fromiter((_crc8(row.tobytes()) for row in block), dtype=np.uint8, count=block.shape[0])
    crc = np.zeros(block.shape[0], dtype=np.uint8)
    table = _TABLE
    for j in range(block.shape[1]):
        crc = table[crc ^ block[:, j]]
    return crc


def encode_packets(
    speed: np.ndarray,
    start_angle: np.ndarray,
    end_angle: np.ndarray,
    timestamp: np.ndarray,
    distance: np.ndarray,
    intensity: np.ndarray,
) -> np.ndarray:
    """Encode ``n`` packets into an (n, 47) uint8 array of wire bytes, CRC included.

    ``speed``, ``start_angle``, ``end_angle`` and ``timestamp`` have shape (n,); ``distance`` and ``intensity``
    (n, 12). ``encode_packets(...).tobytes()`` is the stream a sensor would send.
    """
    dist = np.asarray(distance).reshape(-1, POINTS_PER_PACKET)
    n = dist.shape[0]
    wire = np.empty(n, dtype=WIRE_DTYPE)
    wire["header"] = HEADER
    wire["ver_len"] = VER_LEN
    wire["speed"] = speed
    wire["start_angle"] = start_angle
    wire["points"]["distance"] = dist
    wire["points"]["intensity"] = np.asarray(intensity).reshape(-1, POINTS_PER_PACKET)
    wire["end_angle"] = end_angle
    wire["timestamp"] = timestamp
    raw = wire.view(np.uint8).reshape(n, PACKET_LEN)
    raw[:, PACKET_LEN - 1] = crc8_rows(raw[:, : PACKET_LEN - 1])
    return raw
