"""Per-point geometry and validity: native angles and times of packet points, the robot frame, the flag bits.

Frames: the sensor's native frame is left-handed (0 deg = sensor front, angles clockwise seen from above, 0..360
degrees). The robot frame is REP-103 (x forward, y left, angles counter-clockwise, radians in [-pi, pi)); a
normally mounted sensor maps native ``a`` to ``yaw_offset - a``, an upside-down (mirrored) one to ``yaw_offset + a``.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

from .protocol import POINTS_PER_PACKET
from .scan_config import ResolvedConfig

__all__ = [
    "BODY",
    "FLAG_NAMES",
    "LOW_INTENSITY",
    "MASKED",
    "NEAR_FILTER",
    "NO_RETURN",
    "OUT_OF_RANGE",
    "packet_geometry",
    "point_flags",
    "robot_angles",
]

#: Flag bits of ``Scan.flags`` (a point is valid when its flags are 0).
NO_RETURN: Final = 1  #: distance 0: the sensor saw nothing
OUT_OF_RANGE: Final = 2  #: outside [range_min, range_max]
MASKED: Final = 4  #: inside one of the masked sectors
LOW_INTENSITY: Final = 8  #: intensity below min_intensity
BODY: Final = 16  #: closer than body_radius (the robot itself)
NEAR_FILTER: Final = 32  #: removed by the vendor-equivalent near filter

FLAG_NAMES: Final = {
    NO_RETURN: "no_return",
    OUT_OF_RANGE: "out_of_range",
    MASKED: "masked",
    LOW_INTENSITY: "low_intensity",
    BODY: "body",
    NEAR_FILTER: "near_filter",
}

_I: Final = np.arange(POINTS_PER_PACKET, dtype=np.float64)
_TWO_PI: Final = 2 * math.pi

F64 = npt.NDArray[np.float64]


def packet_geometry(packets: np.ndarray, t_ms: npt.NDArray[np.int64], samples_per_second: int) -> tuple[F64, F64]:
    """Native angle (0.01 degree, [0, 36000)) and device time (s) of every point of ``packets``, flattened.

    Point ``i`` lies at ``start + diff * i / 11`` with ``diff = (end - start) mod 36000`` (exact float step, points
    on both packet ends). Its time is the packet timestamp (``t_ms``, taken as the first point's time) plus the time
    the sensor needs to turn by ``diff * i / 11`` at the packet's speed (``i / samples_per_second`` if speed is 0).
    """
    start = packets["start_angle"].astype(np.float64)
    end = packets["end_angle"].astype(np.float64)
    speed = packets["speed"].astype(np.float64)
    diff = (end - start) % 36000.0
    off = diff[:, None] * _I / (POINTS_PER_PACKET - 1)  # product first: exact where a point lands on 0 deg
    ang = start[:, None] + off
    ang[ang >= 36000.0] -= 36000.0
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(speed[:, None] > 0, off / (speed[:, None] * 100.0), _I / samples_per_second)
    t = t_ms[:, None] / 1000.0 + dt
    return ang.reshape(-1), t.reshape(-1)


def _fold_2pi(x: F64) -> F64:
    """``x`` (|x| < 6*pi) folded into [0, 2*pi) by adding, then subtracting 2*pi: the arithmetic of the kernels'
    ``_wrap_2pi``, so both agree to the last bit at sector edges (``%`` can return 2*pi itself for tiny negatives)."""
    for _ in range(3):
        x = np.where(x < 0.0, x + _TWO_PI, x)
    for _ in range(3):
        x = np.where(x >= _TWO_PI, x - _TWO_PI, x)
    return x


def robot_angles(native_deg: F64, mirrored: bool, yaw_offset: float) -> F64:
    """Robot-frame angles (rad, CCW, [-pi, pi)) of native angles in degrees (clockwise, 0 = sensor front).

    Computed as ``fold(shift -/+ radians(native)) - pi`` with ``shift = (yaw_offset + pi) mod 2*pi`` and ``fold``
    into [0, 2*pi) by adding or subtracting 2*pi (the formula of the numba kernel ``_kernels.points``).
    """
    shift = (yaw_offset + math.pi) % _TWO_PI
    rad = np.radians(native_deg)
    a = shift + rad if mirrored else shift - rad
    a[a < 0] += _TWO_PI
    a[a >= _TWO_PI] -= _TWO_PI
    a -= math.pi
    return a


def point_flags(
    distance_mm: npt.NDArray[np.uint16], intensity: npt.NDArray[np.uint8], angle: F64, cfg: ResolvedConfig
) -> tuple[npt.NDArray[np.uint8], F64]:
    """Flag bits of each point (near filter excluded) and the range in metres (NaN where any flag is set)."""
    r = distance_mm.astype(np.float64) * 0.001
    none = distance_mm == 0
    flags: npt.NDArray[np.uint8] = none.astype(np.uint8)  # NO_RETURN
    flags |= (((r < cfg.range_min) | (r > cfg.range_max)) & ~none).view(np.uint8) * np.uint8(OUT_OF_RANGE)
    if cfg.body_radius > 0:
        flags |= ((r < cfg.body_radius) & ~none).view(np.uint8) * np.uint8(BODY)
    if cfg.min_intensity > 0:
        flags |= (intensity < cfg.min_intensity).view(np.uint8) * np.uint8(LOW_INTENSITY)
    for start, width in cfg.masked_sectors:
        flags |= (_fold_2pi(angle - start) <= width).view(np.uint8) * np.uint8(MASKED)
    r[flags != 0] = np.nan
    return flags, r
