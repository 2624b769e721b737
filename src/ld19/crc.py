"""The CRC-8 every LD19 frame ends with: one frame (:func:`crc8`) or many frames at once (:func:`crc8_rows`).

Pure functions over bytes; the C core computes the same CRC in ``_c/frames.c``.
"""

from __future__ import annotations

from typing import Final

import crcmod
import numpy as np

__all__ = ["CRC_POLY", "CRC_TABLE", "crc8", "crc8_rows"]

#: The CRC-8 polynomial of every frame: x^8 + x^6 + x^3 + x^2 + 1 (width 8, init 0, no reflection, xorout 0).
CRC_POLY: Final = 0x4D


def _make_crc_table(poly: int) -> bytes:
    table = bytearray(256)
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ poly) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table[byte] = crc
    return bytes(table)


#: CRC-8 table of :data:`CRC_POLY`: ``CRC_TABLE[crc ^ byte]`` is the CRC after one more byte (immutable).
CRC_TABLE: Final = _make_crc_table(CRC_POLY)
_TABLE: Final = np.frombuffer(CRC_TABLE, dtype=np.uint8)
# crcmod's C routine for the same CRC: a 47-byte frame in a fraction of a microsecond.
_CRC8: Final = crcmod.mkCrcFun(0x100 | CRC_POLY, initCrc=0, rev=False, xorOut=0)
_FEW_ROWS: Final = 64  # below this many rows the per-row C routine beats 46 vectorised column steps


def crc8(data: bytes | bytearray | memoryview) -> int:
    """CRC-8 of ``data`` as the LD19 computes it (:data:`CRC_POLY`, init 0). A whole good frame has CRC 0."""
    return int(_CRC8(data))


def crc8_rows(rows: np.ndarray) -> np.ndarray:
    """:func:`crc8` of each row of a 2-D uint8 array, as a uint8 array (unitless checksums, one per row).

    Many rows: one table look-up per column for all rows at once; few rows: the C routine per row, which avoids
    numpy's per-call overhead.
    """
    block = np.asarray(rows, dtype=np.uint8)
    if block.shape[0] < _FEW_ROWS:
        return np.fromiter((_CRC8(row.tobytes()) for row in block), dtype=np.uint8, count=block.shape[0])
    crc = np.zeros(block.shape[0], dtype=np.uint8)
    for column in np.ascontiguousarray(block.T):
        crc = _TABLE[crc ^ column]
    return crc
