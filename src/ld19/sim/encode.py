"""Vectorised packet encoding: many measurement packets at once, byte-identical to ``ld19.encode_packet``.

``crc8_rows`` (the CRC-8 of many frames at once) is ``ld19.crc.crc8_rows``, re-exported for the simulator.

Fields are in the wire's raw units (deg/s, 0.01 degree in the native clockwise frame, ms modulo 30000, mm,
intensity 0..255). Values are not range-checked here (the simulator produces valid ones); the scalar
``ld19.encode_packet`` is the checked reference.
"""

from __future__ import annotations

import numpy as np

from ..crc import crc8_rows
from ..protocol import HEADER, PACKET_LEN, POINTS_PER_PACKET, VER_LEN, WIRE_DTYPE

__all__ = ["crc8_rows", "encode_packets"]


def encode_packets(
    speed: np.ndarray,
    start_angle: np.ndarray,
    end_angle: np.ndarray,
    timestamp: np.ndarray,
    distance: np.ndarray,
    intensity: np.ndarray,
) -> np.ndarray:
    """Encode ``n`` packets into an (n, 47) uint8 array of wire bytes, CRC included.

    ``speed`` (deg/s), ``start_angle`` and ``end_angle`` (0.01 deg, clockwise as the sensor turns) and
    ``timestamp`` (ms, modulo 30000) have shape (n,); ``distance`` (mm) and ``intensity`` (unitless, 0..255)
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
