"""Benchmark helpers: derived throughput figures (packets/s, MB/s, us per call) kept in extra_info and printed."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

RESULTS = Path(__file__).parent / "results"
_ROWS: list[tuple[str, dict[str, float]]] = []


def record(benchmark: Any, *, name: str, nbytes: int, packets: int, calls: int) -> dict[str, float]:
    """Store throughput derived from the benchmark's best and median round times in ``benchmark.extra_info``.

    ``nbytes``: bytes processed per round; ``packets``: packets decoded per round; ``calls``: feed calls per round.
    Figures: packets/s, MB/s (1e6 bytes per second) and microseconds per call, from the fastest round (``best``) and
    the median round (``median``).
    """
    stats = benchmark.stats.stats
    info: dict[str, float] = {}
    for label, seconds in (("best", stats.min), ("median", stats.median)):
        info[f"packets_per_s_{label}"] = packets / seconds
        info[f"MB_per_s_{label}"] = nbytes / seconds / 1e6
        info[f"us_per_call_{label}"] = seconds / calls * 1e6
    info.update(bytes=nbytes, packets=packets, calls=calls)
    benchmark.extra_info.update(info)
    _ROWS.append((name, info))
    return info


def pytest_configure(config: pytest.Config) -> None:
    RESULTS.mkdir(exist_ok=True)  # default home of --benchmark-json output (gitignored)


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if not _ROWS:
        return
    tr = terminalreporter
    tr.section("ld19 throughput (best round; median in brackets)")
    tr.write_line(f"{'benchmark':58} {'Mpackets/s':>18} {'MB/s':>20} {'us/call':>20}")
    for name, i in _ROWS:
        tr.write_line(
            f"{name:58} {i['packets_per_s_best'] / 1e6:8.3f} [{i['packets_per_s_median'] / 1e6:7.3f}] "
            f"{i['MB_per_s_best']:9.1f} [{i['MB_per_s_median']:8.1f}] "
            f"{i['us_per_call_best']:9.2f} [{i['us_per_call_median']:8.2f}]"
        )
