"""The live scan sources take one ScanConfig, passed whole to the stream they decode with."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

import ld19
from ld19.apps.virtual import virtual_scans
from ld19.io.pty import PtyLidar
from ld19.io.sources import log_scans, serial_scans
from ld19.sim import VirtualLD19, room

#: Only the 0.28 rad around the robot's back is left unmasked: most points of every scan are flagged.
CONFIG = ld19.ScanConfig(masked_sectors=((-3.0, 3.0),), body_radius=0.05)


def _first(source: object, streams: list[ld19.Stream]) -> ld19.Scan:
    _, scan = next(iter(source))  # type: ignore[call-overload]
    assert streams and all(s.config is CONFIG for s in streams)
    assert 0 < scan.valid.sum() < 0.1 * len(scan)
    return scan


def test_each_source_decodes_with_the_config_it_was_given(tmp_path: Path) -> None:
    capture = tmp_path / "capture.bin"
    capture.write_bytes(VirtualLD19(room("default"), keep_truth=False).advance(1.0))
    until = time.monotonic() + 120  # a bound for a hang only: each source stops at its first scans
    seen: list[ld19.Stream] = []
    _first(log_scans(capture, speed=100, until=until, watch=seen.append, config=CONFIG), seen)
    seen = []
    _first(virtual_scans("default", until=until, watch=seen.append, config=CONFIG), seen)
    seen = []
    with PtyLidar(VirtualLD19(room("default"), keep_truth=False)) as pty:
        _first(serial_scans(pty.path, until=until, watch=seen.append, config=CONFIG), seen)


def test_scan_options_are_not_keywords_of_a_source(tmp_path: Path) -> None:
    with pytest.raises(TypeError, match="body_radius"):
        next(log_scans(tmp_path / "none.bin", body_radius=0.1))  # type: ignore[call-arg]
    with pytest.raises(ValueError, match=r"speed=0 is out of range"):
        next(log_scans(tmp_path / "none.bin", speed=0))
