"""Bag clocks: a fresh ``ld19 record`` log holds both clocks, and its export is stamped on the wall clock; the
``monotonic`` and ``sensor`` clocks, format-1 logs and raw captures anchored at ``--start-time``; an empty capture
is refused. Bags are read back with rosbags' ``AnyReader`` and ``metadata.yaml`` (not ld19 code)."""

from __future__ import annotations

import contextlib
import datetime
import io
import itertools
import re
import struct
import time
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from ruamel.yaml import YAML

import ld19
from ld19.apps.cli import main
from ld19.io import read_log
from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, room


def bag_stamps(bag: Path) -> list[int]:
    """header.stamp of every /scan message, ns, read with rosbags' AnyReader."""
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        out = []
        for conn, _, raw in reader.messages():
            stamp = reader.deserialize(raw, conn.msgtype).header.stamp
            out.append(stamp.sec * 1_000_000_000 + stamp.nanosec)
    return out


def metadata_start_ns(bag: Path) -> int:
    info = YAML(typ="safe").load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return int(info["starting_time"]["nanoseconds_since_epoch"])


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, float, float]:
    """A fresh `ld19 record` log of 1.5 s of the virtual LD19 on a pty, and the wall clock before and after."""
    log = tmp_path_factory.mktemp("record") / "fresh.ld19"
    err = io.StringIO()
    with PtyLidar(VirtualLD19(room("default"), keep_truth=False)) as pty, contextlib.redirect_stderr(err):
        before = time.time()
        assert main(["record", pty.path, str(log), "--seconds", "1.5"]) == 0
        after = time.time()
    # not silent until the end: a status line after the first second (not a terminal: then one every 5 s)
    status = [s for s in err.getvalue().splitlines() if re.match(r"recording: \d of 1.5 s, \d+ bytes, \d+ scans", s)]
    assert len(status) == 1, err.getvalue()
    return log, before, after


def test_a_fresh_recording_exports_on_the_wall_clock(recorded: tuple[Path, float, float], tmp_path: Path) -> None:
    log, before, after = recorded
    chunks = list(read_log(log))
    assert chunks and all(c.wall_time is not None and c.host_time is not None for c in chunks)
    assert all(before <= c.wall_time <= after for c in chunks if c.wall_time is not None)
    bag = tmp_path / "bag"
    assert main(["export", str(log), str(bag), "--format", "mcap"]) == 0
    stamps = bag_stamps(bag)
    assert len(stamps) >= 5  # 1.5 s at 10 Hz, less the first partial turn
    assert all(before - 1.0 < ns / 1e9 < after + 1.0 for ns in stamps)  # within a second of the recording
    assert metadata_start_ns(bag) == stamps[0]  # metadata.yaml agrees: a 2026 date, not 1970


def test_monotonic_and_sensor_clocks(recorded: tuple[Path, float, float], tmp_path: Path) -> None:
    log, _, _ = recorded
    chunks = list(read_log(log))
    assert main(["export", str(log), str(tmp_path / "mono"), "--clock", "monotonic"]) == 0
    mono = bag_stamps(tmp_path / "mono")
    assert all(chunks[0].host_time - 1.0 < ns / 1e9 < chunks[-1].host_time + 1.0 for ns in mono)  # type: ignore[operator]
    start = "2026-12-15T12:00:00+00:00"
    assert main(["export", str(log), str(tmp_path / "dev"), "--clock", "sensor", "--start-time", start]) == 0
    dev = bag_stamps(tmp_path / "dev")
    t0 = datetime.datetime.fromisoformat(start).timestamp()
    assert len(dev) == len(mono)
    # the first scan's first point at the start time; bin 0 (behind, native 180 deg) is swept half a turn later
    assert 0.0 <= dev[0] / 1e9 - t0 < 0.11
    assert all(0.08 < (b - a) / 1e9 < 0.12 for a, b in itertools.pairwise(dev))  # 10 Hz on the sensor clock


def test_format_1_logs_and_raw_captures_start_at_start_time(tmp_path: Path) -> None:
    data = VirtualLD19(room("default"), keep_truth=False).advance(1.0)
    old = tmp_path / "old.ld19"  # format 1, written byte by byte: monotonic host times only
    pieces = [data[k : k + 470] for k in range(0, len(data), 470)]
    records = b"".join(struct.pack("<dI", 500.0 + k * 0.0266, len(p)) + p for k, p in enumerate(pieces))
    old.write_bytes(struct.pack("<8sHH4x", b"LD19LOG\x00", 1, 4) + b"LD19" + records)
    raw = tmp_path / "capture.bin"
    raw.write_bytes(data)
    for source in (old, raw):
        bag = tmp_path / f"{source.stem}-bag"
        assert main(["export", str(source), str(bag), "--start-time", "1781000000"]) == 0
        stamps = bag_stamps(bag)
        assert stamps and all(1_781_000_000 <= ns / 1e9 < 1_781_000_001.2 for ns in stamps)
    with pytest.raises(ValueError, match="raw capture with no host times"):
        ld19.io.ros.export_log(raw, tmp_path / "never", clock="monotonic")
    assert not (tmp_path / "never").exists()


def test_an_empty_capture_is_refused_and_leaves_no_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "empty.bin"
    empty.write_bytes(b"")
    assert main(["export", str(empty), str(tmp_path / "out")]) == 2
    assert "holds no LD19-family packets" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
