"""What both stream cores are configured with, :class:`CoreConfig`: the twin of ``_bind/config.c``.

A module of its own, light (no numpy), so that ``ld19.stream`` builds the configuration of either backend without
loading the pure one.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["CoreConfig"]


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
