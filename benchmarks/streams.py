"""Synthetic LD19 byte streams for the benchmarks: a clean capture, a damaged one and random garbage.

``clean_stream()`` is 100 s of an LD19 at 10 Hz (37,500 packets, 1,762,500 bytes) seen from inside a rectangular
room of about 4 x 6 m: speed 3600 deg/s, 0.8 deg between consecutive points, device timestamps advancing by
about 2.67 ms per packet and wrapping at 30000 ms, intensities falling with distance.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ld19 import PACKET_LEN, POINTS_PER_PACKET, encode_packet

PACKETS: int = 37_500  # 100 s at 375 packets/s (4500 samples/s, 12 points per packet)
SPEED_DEG_S: int = 3600  # 10 Hz
STEP_CDEG: int = 80  # 0.8 degree between consecutive points (4500 samples/s at 10 Hz)
ROOM_M: tuple[float, float, float, float] = (-1.5, 2.5, -2.5, 3.5)  # x_min, x_max, y_min, y_max around the sensor


def _room_distance_mm(angle_cdeg: int) -> int:
    """Distance in mm from the sensor to the wall of the room at ``angle_cdeg`` (0.01 degree, clockwise)."""
    theta = math.radians(angle_cdeg / 100.0)
    dx, dy = math.cos(theta), -math.sin(theta)  # clockwise angles: y = -sin
    x_min, x_max, y_min, y_max = ROOM_M
    ts = []
    if dx > 1e-9:
        ts.append(x_max / dx)
    elif dx < -1e-9:
        ts.append(x_min / dx)
    if dy > 1e-9:
        ts.append(y_max / dy)
    elif dy < -1e-9:
        ts.append(y_min / dy)
    return round(min(ts) * 1000)


def _intensity(distance_mm: int) -> int:
    """A plausible return strength: about 230 at 0.5 m, falling with distance."""
    return max(10, min(255, round(240 - 20 * distance_mm / 1000)))


@lru_cache(maxsize=1)
def clean_stream(packets: int = PACKETS) -> bytes:
    """``packets`` good measurement packets back to back (bytes)."""
    out = bytearray()
    angle = 0  # 0.01 degree of the first point of the next packet
    time_ms = 0.0
    period_ms = 1000.0 / (SPEED_DEG_S * 100 / STEP_CDEG / POINTS_PER_PACKET)  # ~2.667 ms per packet
    for _ in range(packets):
        angles = [(angle + STEP_CDEG * i) % 36000 for i in range(POINTS_PER_PACKET)]
        dist = [_room_distance_mm(a) for a in angles]
        out += encode_packet(
            speed=SPEED_DEG_S,
            start_angle=angles[0],
            end_angle=angles[-1],
            timestamp=round(time_ms) % 30000,
            distances=dist,
            intensities=[_intensity(d) for d in dist],
        )
        angle = (angle + STEP_CDEG * POINTS_PER_PACKET) % 36000
        time_ms += period_ms
    return bytes(out)


@lru_cache(maxsize=1)
def damaged_stream(fraction: float = 0.01, seed: int = 1) -> bytes:
    """The clean stream with one random byte flipped (XOR with a random non-zero value) in ``fraction`` of packets."""
    buf = np.frombuffer(clean_stream(), dtype=np.uint8).copy()
    rng = np.random.default_rng(seed)
    n = len(buf) // PACKET_LEN
    hit = rng.choice(n, size=round(n * fraction), replace=False)
    where = hit * PACKET_LEN + rng.integers(0, PACKET_LEN, size=len(hit))
    buf[where] ^= rng.integers(1, 256, size=len(hit)).astype(np.uint8)
    return buf.tobytes()


@lru_cache(maxsize=1)
def garbage_stream(seed: int = 2) -> bytes:
    """Uniformly random bytes, as long as the clean stream."""
    return np.random.default_rng(seed).integers(0, 256, size=len(clean_stream()), dtype=np.uint8).tobytes()


STREAMS = {"clean": clean_stream, "damaged": damaged_stream, "garbage": garbage_stream}
