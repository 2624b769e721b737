"""Synthetic LD19 streams from known geometry (a test helper for tests/core/test_scan*.py, built with encode_packet).

The simulated sensor turns at ``speed`` deg/s and samples ``sps`` points per second; point ``j`` is measured at
``t0 + j / sps`` seconds in the native direction ``start_deg + j * speed / sps`` degrees (clockwise). Each packet's
distances are evaluated at exactly the angles the decoder assigns (``start + diff * i / 11``), so geometric
properties can be checked to the millimetre rounding.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

import ld19

DistanceFn = Callable[[float], float]  # native degrees -> millimetres (0 = no return)


def synth_packets(
    n_packets: int,
    *,
    speed: int = 3600,
    sps: int = 4500,
    start_deg: float = 0.0,
    t0: float = 0.0,
    distance: DistanceFn | None = None,
    intensity: int | Callable[[float], int] = 200,
    drop: Iterable[int] = (),
) -> list[bytes]:
    """Encode ``n_packets`` consecutive packets (those whose index is in ``drop`` are omitted)."""
    dropped = set(drop)
    step = speed / sps
    out = []
    for k in range(n_packets):
        if k in dropped:
            continue
        j0 = k * 12
        a0 = start_deg + step * j0
        s = round(a0 * 100) % 36000
        e = round((a0 + 11 * step) * 100) % 36000
        diff = (e - s) % 36000
        native = [((s + diff * i / 11) % 36000) / 100 for i in range(12)]
        dists = [1000 if distance is None else max(0, min(65535, round(distance(a)))) for a in native]
        intens = [intensity(a) if callable(intensity) else intensity for a in native]
        ts = math.floor((t0 + j0 / sps) * 1000 + 0.5) % 30000
        out.append(
            ld19.encode_packet(
                speed=speed, start_angle=s, end_angle=e, timestamp=ts, distances=dists, intensities=intens
            )
        )
    return out


def packets_per_turn(speed: int = 3600, sps: int = 4500) -> float:
    """Packets in one revolution at ``speed`` deg/s."""
    return 360.0 / (speed / sps) / 12


def wall_distance(d_mm: float, normal_deg: float = 0.0) -> DistanceFn:
    """A straight wall at ``d_mm`` from the sensor, its normal at native ``normal_deg``; no return behind it."""

    def f(a: float) -> float:
        c = math.cos(math.radians(a - normal_deg))
        return d_mm / c if c > 0.2 else 0.0

    return f


def full_scan(distance: Any = None, intensity: Any = 200, model: str = "LD19", **config: Any) -> ld19.Scan:
    """The first complete revolution of synthetic packets of ``model`` (``distance``/``intensity`` as synth_packets)."""
    sps = ld19.get_model(model).samples_per_second  # packets as that model samples: a plausible span per packet
    data = b"".join(synth_packets(120 * sps // 4500, sps=sps, distance=distance, intensity=intensity))
    return next(s for s in ld19.scans(data, model=model, **config, include_incomplete=True) if s.complete)
