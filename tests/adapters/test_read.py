"""ld19.read: a recorded log or a raw capture of the virtual LD19 to its complete scans, in one call."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import ld19
from ld19.io import LogWriter
from ld19.sim import VirtualLD19, room

SECONDS = 1.6
STEP = 0.02  # s of device time per logged read
HOST_START = 500.0  # s: the host clock reads 500 s more than the device clock, plus the read's delay


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, int]:
    """An ld19 log and a raw capture of the same bytes, and how many reads the log holds."""
    folder = tmp_path_factory.mktemp("read")
    sensor = VirtualLD19(room("default"), keep_truth=False, seed=4)
    reads = [sensor.advance(STEP) for _ in range(round(SECONDS / STEP))]
    with LogWriter(folder / "run.ld19", model="LD19") as log:
        for k, data in enumerate(reads):
            log.write(data, HOST_START + (k + 1) * STEP)  # stamped when the read ends: after its last byte
    (folder / "capture.bin").write_bytes(b"".join(reads))
    return folder / "run.ld19", folder / "capture.bin", len(reads)


def test_a_log_gives_its_complete_scans_on_the_host_clock(recording: tuple[Path, Path, int]) -> None:
    log, _, _ = recording
    scans = ld19.read(log)
    assert 13 <= len(scans) <= 15  # 1.6 s at 10 Hz, less the partial first and last turns
    for scan in scans:
        assert isinstance(scan, ld19.Scan) and scan.complete
        # the estimate allows for the packet's time on the wire (2 ms at 230400 baud): the offset is within one read
        assert scan.clock_offset is not None and HOST_START - 0.01 <= scan.clock_offset <= HOST_START + STEP
        assert scan.stamp == pytest.approx(scan.time[0] + scan.clock_offset)
        assert 9.5 <= scan.frequency <= 10.5
    assert np.all(np.diff([s.stamp for s in scans]) > 0.09)


def test_a_raw_capture_gives_the_same_scans_on_the_device_clock(recording: tuple[Path, Path, int]) -> None:
    log, raw, _ = recording
    from_log, from_raw = ld19.read(log), ld19.read(raw)
    assert len(from_raw) == len(from_log)
    for a, b in zip(from_log, from_raw, strict=True):
        assert b.clock_offset is None and b.stamp == a.time[0]
        np.testing.assert_array_equal(a.range, b.range)
        np.testing.assert_array_equal(a.angle, b.angle)
    by_model = ld19.read(raw, "LD06")  # the LD06 shares the LD19's packets and rates
    assert len(by_model) == len(from_raw)


def test_a_truncated_log_is_read_up_to_the_cut_with_a_warning(
    recording: tuple[Path, Path, int], tmp_path: Path
) -> None:
    log, _, _ = recording
    data = log.read_bytes()
    cut = tmp_path / "cut.ld19"
    cut.write_bytes(data[: len(data) // 2 + 5])  # inside a record
    with pytest.warns(UserWarning, match=r"cut\.ld19.*cut short.*read the \d+ scans before it"):
        part = ld19.read(cut)
    whole = ld19.read(log)
    assert 5 <= len(part) < len(whole)
    for a, b in zip(part, whole, strict=False):
        np.testing.assert_array_equal(a.range, b.range)
        assert a.stamp == b.stamp
    with pytest.raises(ld19.LogFormatError, match="cut short"), warnings.catch_warnings():
        warnings.simplefilter("error")
        ld19.read(cut, strict=True)


@pytest.mark.parametrize("content", [b"import sys\nprint('not a lidar')\n", b"", bytes(range(256)) * 40])
def test_a_file_without_lidar_data_is_one_line_naming_it(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "robot.py"
    path.write_bytes(content)
    with pytest.raises(ld19.LD19ValueError) as caught:
        ld19.read(path)
    message = str(caught.value)
    assert str(path) in message and "no LD19 lidar data" in message and "\n" not in message


def test_read_is_a_lazy_top_level_export() -> None:
    assert ld19.read is ld19.io.read
    assert "read" in ld19.__all__ and "read" in ld19.io.__all__
