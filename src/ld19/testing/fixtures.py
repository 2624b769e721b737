"""Deterministic (seeded) lidar data for fixtures, where hypothesis does not drive the test."""

from __future__ import annotations

import numpy as np

from ..protocol import PACKET_LEN
from .damaged import RecordedStream, build_stream
from .strategies import SYNC_BYTES

__all__ = ["recorded_stream"]


def recorded_stream(
    seconds: float = 2.0, *, seed: int = 0, damage: bool = True, world: str = "default", model: str = "LD19"
) -> RecordedStream:
    """``seconds`` of the virtual LD19 in ``ld19.sim.room(world)``, damaged from ``seed``, with exact truth.

    With ``damage``: one bit flip per 100 packets (at least one), one garbage burst of 1..80 sync-biased bytes, one
    dropped byte and one inserted byte, at seeded random places. Same arguments, same stream.
    """
    from ..sim import VirtualLD19, room

    wire = VirtualLD19(room(world), model=model, seed=seed, caster="numpy").advance(seconds)
    frames = [wire[k : k + PACKET_LEN] for k in range(0, len(wire), PACKET_LEN)]
    n = len(frames)
    events: list[tuple[str, int, int, int | bytes]] = []
    if damage and n:
        rng = np.random.default_rng(np.random.SeedSequence([0x1D19, seed]))
        for _ in range(max(1, n // 100)):
            events.append(("flip", int(rng.integers(n)), int(rng.integers(PACKET_LEN)), int(rng.integers(8))))
        size = int(rng.integers(1, 81))
        burst = np.where(rng.random(size) < 0.5, rng.choice(np.array(SYNC_BYTES), size), rng.integers(0, 256, size))
        events.append(("garbage", int(rng.integers(n + 1)), 0, burst.astype(np.uint8).tobytes()))
        events.append(("drop", int(rng.integers(n)), int(rng.integers(PACKET_LEN)), 0))
        events.append(("insert", int(rng.integers(n)), int(rng.integers(1, PACKET_LEN)), 0x54))
    return build_stream(frames, events, model=model)
