"""A short soak (2 minutes of device time at 40x; `python -m ld19.apps.soak` runs the hour): the virtual LD19 on
a pty with unplugs, garbage bursts and silences; every byte accounted for, every fault reported by name."""

from __future__ import annotations

from ld19.apps.soak import FAULTS, REPORTED_AS, main, run_soak


def test_short_soak_accounts_for_every_byte_and_reports_every_fault() -> None:
    r = run_soak(minutes=2.0, speed=40.0, seed=1, faults=6)
    assert r.device_s >= 119.0
    assert r.accounted, r.lines()
    assert r.pty_bytes_written > 100_000 and r.packets > 2_000 and r.scans > 50  # a loaded machine reads less
    assert all(r.injected[f] == 2 for f in FAULTS)
    assert all(r.reported[REPORTED_AS[f]] >= r.injected[f] for f in FAULTS), r.lines()
    assert r.missed == []
    assert r.rss_end_mb - r.rss_start_mb < 20.0, r.lines()


def test_soak_command_prints_its_figures(capsys: object) -> None:
    import pytest

    assert isinstance(capsys, pytest.CaptureFixture)
    assert main(["--minutes", "0.5", "--speed", "20", "--faults", "3"]) == 0
    out = capsys.readouterr().out
    assert "accounted: True" in out and "missed: 0" in out and out.rstrip().endswith("soak: PASS")
