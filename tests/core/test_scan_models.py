"""Scans of every model across its whole rotation range, through the public API (``ld19.scans`` on bytes)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ld19
from support.scan_synth import packets_per_turn, synth_packets


def turns(model: ld19.Model, speed: int, n_turns: float, start_deg: float = 0.0) -> bytes:
    """``n_turns`` clean revolutions of ``model`` at ``speed`` deg/s, as bytes."""
    sps = model.samples_per_second
    n = math.ceil(n_turns * packets_per_turn(speed, sps))
    return b"".join(synth_packets(n, speed=speed, sps=sps, start_deg=start_deg))


def test_ld14p_at_2_hz_gives_complete_2000_point_scans() -> None:
    # The LD14P turns at 2-8 Hz: at 720 deg/s and 4000 samples/s a turn is 2000 points. With the LD19's 5-13 Hz
    # in its model, the runaway guard cut every turn at 1600 points: [1600, 400, 1600, 400, ...], none complete.
    model = ld19.MODELS["LD14P"]
    scans = ld19.scans(turns(model, 720, 3.01), "LD14P", include_incomplete=True)
    assert [len(s) for s in scans[:3]] == [2000, 2000, 2000]
    assert [s.complete for s in scans[:3]] == [False, True, True]  # the first starts with the stream: incomplete
    assert [len(s) for s in scans if s.complete] == [2000, 2000]
    assert all(s.frequency == pytest.approx(2.0) and s.lost_packets == 0 for s in scans)


@pytest.mark.parametrize("name", sorted(ld19.MODELS))
@pytest.mark.parametrize("end", [0, 1], ids=["slowest", "fastest"])
@settings(max_examples=min(settings.default.max_examples, 20))
@given(start_deg=st.floats(0.0, 359.99), extra=st.floats(0.05, 0.95))
def test_every_model_at_the_ends_of_its_rotation_range(name: str, end: int, start_deg: float, extra: float) -> None:
    model = ld19.MODELS[name]
    hz = model.scan_hz[end]
    speed = math.ceil(360 * hz) if end == 0 else math.floor(360 * hz)  # deg/s inside the rated range
    per_turn = model.samples_per_second * 360 / speed
    scans = ld19.scans(turns(model, speed, 3 + extra, start_deg), name, include_incomplete=True)
    complete = [s for s in scans if s.complete]
    assert len(complete) >= 2  # every whole turn after the first crossing of 0 degrees
    assert all(s.complete for s in scans[1:-1])  # nothing in between is cut short (the runaway guard)
    for s in complete:
        assert abs(len(s) - per_turn) < 1.5, (len(s), per_turn)  # one turn: a point more or less at the seam
        assert s.frequency == pytest.approx(speed / 360)
        assert s.lost_packets == 0
    assert sum(len(s) for s in scans) == len(ld19.decode(turns(model, speed, 3 + extra, start_deg))) * 12


def test_shared_angle_between_packets_keeps_both_points_in_order() -> None:
    # Real sensors (and lds2d's test packets) may end a packet at the very angle the next one starts at: here
    # 36 packets of 10 degrees per turn, each ending where the next begins.
    span = 1000  # 0.01 deg
    packets = [
        ld19.encode_packet(
            speed=3600,
            start_angle=(k * span) % 36000,
            end_angle=((k + 1) * span) % 36000,
            timestamp=(k * 8 // 3) % 30000,  # 12 points at 4500/s: 2.67 ms per packet
            distances=[1000 + k % 7] * 12,
            intensities=[200] * 12,
        )
        for k in range(3 * 36 + 2)
    ]
    scans = ld19.scans(b"".join(packets), "LD19", include_incomplete=True)
    complete = [s for s in scans if s.complete]
    assert len(complete) == 2
    for s in complete:
        # The last point of the packet that ends at 0 degrees opens the turn, then 36 packets whose last point
        # (at 0 degrees again) opens the next one: 1 + 36 * 12 - 1 points, none dropped.
        assert len(s) == 36 * 12
        steps = np.diff(s.native_angle)
        assert np.all(steps >= 0)  # non-decreasing ...
        assert np.count_nonzero(steps == 0) == 36  # ... with one repeated angle at every packet boundary
        assert s.native_angle[0] == s.native_angle[1] == 0.0
        assert s.lost_packets == 0
