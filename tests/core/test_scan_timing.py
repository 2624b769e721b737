"""Device-to-host clock mapping: the offset estimate ignores late arrivals, follows drift, stamps the scans."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ld19
from ld19._py.clock import HostClock
from support.scan_synth import synth_packets

TX = 47 * 10 / 230400  # one packet on the wire at 230400 baud
PACKETS = ld19.decode(b"".join(synth_packets(375 * 3, t0=3.0)))  # 3 s of a 10 Hz LD19


def newest_point_time(k: int) -> float:
    """Device time (s) of the last point of packet k of PACKETS (timestamps start at 3 s, no wrap)."""
    return float(PACKETS["timestamp"][k]) / 1000 + 11 * 0.8 / 3600


@given(
    offset=st.floats(min_value=-1e6, max_value=1e6),
    chunk=st.integers(min_value=1, max_value=40),
    latencies=st.lists(st.floats(min_value=0.0, max_value=0.2), min_size=8, max_size=64),
    base=st.floats(min_value=0.0, max_value=0.01),
)
def test_offset_estimate_ignores_late_arrivals(offset: float, chunk: int, latencies: list[float], base: float) -> None:
    asm = ld19.ScanAssembler(include_incomplete=True)
    stamped: list[ld19.Scan] = []
    for n, pos in enumerate(range(0, len(PACKETS), chunk)):
        part = PACKETS[pos : pos + chunk]
        late = latencies[n % len(latencies)] if n % 5 else 0.0  # every fifth chunk arrives promptly
        arrival = newest_point_time(pos + len(part) - 1) + TX + offset + base + late
        stamped += asm.push(part, host_time=arrival)
    assert asm.clock_offset == pytest.approx(offset + base, abs=1e-6)
    late_scans = [s for s in stamped if s.host_start_time is not None]
    assert len(late_scans) == len(stamped) > 0
    for s in stamped[5:]:  # once the estimator has seen a prompt chunk, stamps are the true times + base
        assert s.host_start_time == pytest.approx(s.start_time + offset + base, abs=1e-6)
        assert s.stamp == s.host_start_time
        times = s.host_times()
        assert times is not None
        np.testing.assert_allclose(times - s.time, s.clock_offset, rtol=0, atol=1e-9)  # seconds; offsets can be ~0
    ls, dev = stamped[-1].to_laserscan(), ld19.Scan(**{**_fields(stamped[-1]), "clock_offset": None}).to_laserscan()
    assert ls.stamp == pytest.approx(dev.stamp + stamped[-1].clock_offset, abs=1e-9)  # the same bin time, host clock


def test_without_host_time_the_stamps_are_device_time() -> None:
    scans = ld19.scans(PACKETS, include_incomplete=True)
    assert all(s.clock_offset is None and s.host_start_time is None and s.host_times() is None for s in scans)
    assert all(s.stamp == s.start_time for s in scans)
    scan = scans[1]
    first = scan.to_laserscan(angle_min=0.0)  # bin 0 ends the turn: swept a turn less half a bin after native 0
    turns = 1 - 1 / 720 - scan.native_angle[0] / 360
    assert first.stamp == pytest.approx(scan.start_time + turns / scan.frequency, abs=1e-9)


def _fields(scan: ld19.Scan) -> dict[str, object]:
    return {name: getattr(scan, name) for name in ld19.Scan.__dataclass_fields__}


def test_host_time_never_changes_the_device_side_of_the_scans() -> None:
    plain = ld19.scans(PACKETS, include_incomplete=True)
    asm = ld19.ScanAssembler(include_incomplete=True)
    timed: list[ld19.Scan] = []
    for k in range(0, len(PACKETS), 3):
        timed += asm.push(PACKETS[k : k + 3], host_time=1000.0 + k)
    timed += asm.flush()
    assert len(plain) == len(timed)
    for a, b in zip(plain, timed, strict=True):
        np.testing.assert_array_equal(a.time, b.time)
        assert a.start_time == b.start_time and a.complete == b.complete


@given(drift=st.floats(min_value=-2e-4, max_value=2e-4), window=st.sampled_from([0.5, 2.0, 10.0]))
def test_estimate_follows_clock_drift_within_drift_times_window(drift: float, window: float) -> None:
    clock = HostClock(window)
    err = 0.0
    for k in range(6000):  # 60 s at 100 samples/s
        t = k * 0.01
        latency = 0.002 + (0.05 if k % 7 else 0.0)  # mostly late, promptly every 7th sample
        true_offset = 5.0 + drift * t
        est = clock.update(t, t + true_offset + latency)
        if t > window:
            err = max(err, abs(est - (true_offset + 0.002)))
    assert err <= abs(drift) * (window + 0.07) + 1e-9


def test_host_clock_basics() -> None:
    clock = HostClock(1.0)
    assert clock.offset is None
    assert clock.update(0.0, 10.5) == 10.5
    assert clock.update(0.1, 10.3) == pytest.approx(10.2)  # an earlier (smaller) sample wins at once
    assert clock.update(0.2, 12.0) == pytest.approx(10.2)  # a late one is ignored
    assert clock.update(1.5, 11.6) == pytest.approx(10.1)  # the old minimum has left the window
    clock.reset()
    assert clock.offset is None


def test_flush_forgets_the_clocks() -> None:
    asm = ld19.ScanAssembler(include_incomplete=True)
    asm.push(PACKETS[:100], host_time=50.0)
    assert asm.clock_offset is not None
    (tail,) = asm.flush()
    assert not tail.complete and asm.clock_offset is None and asm.pending_points == 0
    assert asm.flush() == []
    again = asm.push(PACKETS[:100])
    assert again[0].start_time == ld19.scans(PACKETS[:100], include_incomplete=True)[0].start_time


def test_host_time_must_be_finite() -> None:
    with pytest.raises(ValueError, match="host_time"):
        ld19.ScanAssembler(include_incomplete=True).push(PACKETS[:3], host_time=math.nan)


def test_import_ld19_does_not_import_numba() -> None:
    code = (
        "import sys, ld19; s = ld19.Stream(); s.feed(bytes(100)); ld19.scans(bytes(500)); ld19.laserscans(bytes(500));"
        " assert 'numba' not in sys.modules, 'numba imported on the streaming path'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
