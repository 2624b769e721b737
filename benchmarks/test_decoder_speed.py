"""Decoder throughput on 100 s of LD19 data (37,500 packets): clean, 1 % damaged and random garbage.

Run: ``python -m pytest benchmarks/ --benchmark-json=benchmarks/results/latest.json`` (see README.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import ld19

from .conftest import record
from .streams import STREAMS

BACKENDS = ld19.BACKENDS
CHUNKS = {"47": 47, "256": 256, "4096": 4096, "whole": None}


@pytest.fixture(scope="module", params=sorted(STREAMS))
def stream(request: pytest.FixtureRequest) -> tuple[str, bytes]:
    name = str(request.param)
    return name, STREAMS[name]()


def test_copy_baseline(benchmark: Any, stream: tuple[str, bytes]) -> None:
    """Memory-bandwidth baseline: one copy of the buffer (bytearray(data))."""
    name, data = stream
    benchmark.group = f"{name}: whole buffer"
    out = benchmark(bytearray, data)
    assert len(out) == len(data)
    record(benchmark, name=f"copy {name}", nbytes=len(data), packets=len(data) // ld19.PACKET_LEN, calls=1)


def test_numpy_copy_baseline(benchmark: Any, stream: tuple[str, bytes]) -> None:
    name, data = stream
    benchmark.group = f"{name}: whole buffer"
    arr = np.frombuffer(data, dtype=np.uint8)
    out = benchmark(np.copy, arr)
    assert len(out) == len(data)
    record(benchmark, name=f"np.copy {name}", nbytes=len(data), packets=len(data) // ld19.PACKET_LEN, calls=1)


@pytest.mark.parametrize("backend", BACKENDS)
def test_decode_whole(benchmark: Any, stream: tuple[str, bytes], backend: str) -> None:
    """``ld19.decode`` of the whole buffer (a fresh Decoder each round)."""
    name, data = stream
    benchmark.group = f"{name}: whole buffer"
    out = benchmark(ld19.decode, data, backend=backend)
    record(benchmark, name=f"decode {name} [{backend}]", nbytes=len(data), packets=len(out), calls=1)


@pytest.mark.parametrize("chunk", list(CHUNKS))
@pytest.mark.parametrize("backend", BACKENDS)
def test_feed_chunks(benchmark: Any, stream: tuple[str, bytes], backend: str, chunk: str) -> None:
    """``Decoder.feed`` on the buffer cut into fixed-size chunks (cut before timing), as a serial port delivers it."""
    name, data = stream
    size = CHUNKS[chunk] or len(data)
    pieces = [data[i : i + size] for i in range(0, len(data), size)]
    benchmark.group = f"{name}: feed in chunks of {chunk}"

    def run() -> int:
        dec = ld19.Decoder(backend=backend)  # type: ignore[arg-type]
        feed = dec.feed
        n = 0
        for piece in pieces:
            n += len(feed(piece))
        return n

    # The pure backend on small chunks takes ~0.3 s a round: a few rounds are enough.
    rounds = 3 if backend == "python" and size < 4096 else 10
    packets = benchmark.pedantic(run, rounds=rounds, warmup_rounds=1)
    record(
        benchmark,
        name=f"feed/{chunk} {name} [{backend}]",
        nbytes=len(data),
        packets=packets,
        calls=len(pieces),
    )
