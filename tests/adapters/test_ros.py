"""ROS 2 bag export (``ld19.io.ros``, ``ld19 export``), read back with rosbags' own reader and with Foxglove's
``mcap`` / ``mcap-ros2-support`` readers: real clients, not ld19 code."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from ruamel.yaml import YAML

import ld19
import ld19.io
from behaviours import Twist, avoid, follow, goto, guard
from ld19.apps.cli import main
from ld19.errors import LD19ValueError
from ld19.io.logs import LogWriter, read_log
from ld19.sim import VirtualLD19, room

SECONDS = 10.0
HOST_EPOCH = 7000.0  # s: host clock at the virtual sensor's power-on
WALL_EPOCH = 1_781_000_000.25  # s since the Unix epoch (June 2026): the wall clock at that moment
BEHAVIOURS = {"avoid": avoid, "follow": follow, "guard": guard}


def _write_log(path: Path, data: bytes, packets_per_read: int = 10) -> None:
    """An ld19 log of ``data`` cut into reads, each stamped when its last packet would have arrived."""
    rec = packets_per_read * ld19.PACKET_LEN
    period = ld19.POINTS_PER_PACKET / 4500  # s per packet at the LD19's 4500 samples/s
    with LogWriter(path) as log:
        for k in range(0, len(data), rec):
            piece = data[k : k + rec]
            t = (k + len(piece)) // ld19.PACKET_LEN * period + 0.003
            log.write(piece, HOST_EPOCH + t, WALL_EPOCH + t)


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """10 s of the virtual LD19 as an ld19 log (host times) and as a raw capture (no times)."""
    root = tmp_path_factory.mktemp("ros-logs")
    data = VirtualLD19(room("default"), keep_truth=False).advance(SECONDS)
    raw = root / "capture.bin"
    raw.write_bytes(data)
    log = root / "virtual.ld19"
    _write_log(log, data)
    return {"log": log, "raw": raw}


def reference(path: Path, bins: int = 360) -> list[ld19.LaserScan]:
    """Our own LaserScans of the complete scans of a log, assembled independently of the exporter, on the wall
    clock as documented: a log's monotonic stamps plus its first read's wall-minus-monotonic offset; a raw
    capture's device stamps moved so that its first scan starts at the file's modification time."""
    dec = ld19.Decoder("LD19")
    asm = ld19.ScanAssembler("LD19")
    out: list[ld19.Scan] = []
    chunks = list(read_log(path))
    for chunk in chunks:
        out += asm.push(dec.feed(chunk.data), host_time=chunk.host_time)
    out += asm.flush()
    first = chunks[0]
    if first.wall_time is not None and first.host_time is not None:
        shift = first.wall_time - first.host_time
    else:
        shift = path.stat().st_mtime - out[0].start_time
    return [dataclasses.replace(ls, stamp=ls.stamp + shift) for ls in (s.to_laserscan(bins) for s in out if s.complete)]


def read_bag(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Every message of a bag by topic, as (bag timestamp ns, deserialised message), with rosbags' AnyReader."""
    out: dict[str, list[tuple[int, object]]] = {}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, timestamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((timestamp, reader.deserialize(raw, conn.msgtype)))
    return out


def check_scans(msgs: list[tuple[int, object]], ours: list[ld19.LaserScan], frame_id: str, bins: int) -> None:
    assert len(msgs) == len(ours) >= SECONDS * 10 - 3
    stamps = np.array([t for t, _ in msgs], np.int64)
    assert np.all(np.diff(stamps) > 0), "bag timestamps must be strictly increasing"
    increments = set()
    for (t, m), ls in zip(msgs, ours, strict=True):
        h = m.header
        assert h.stamp.sec * 1_000_000_000 + h.stamp.nanosec == t
        assert t == round(ls.stamp * 1e9)
        assert h.frame_id == frame_id
        assert m.ranges.dtype == np.float32 and m.ranges.shape == (bins,)
        np.testing.assert_array_equal(m.ranges, ls.ranges)  # NaN == NaN here
        np.testing.assert_array_equal(m.intensities, ls.intensities)
        assert m.angle_min == np.float32(ls.angle_min)
        assert m.angle_max == np.float32(ls.angle_max)
        assert m.time_increment == np.float32(ls.time_increment)
        assert ls.time_increment == pytest.approx(-ls.scan_time / bins, rel=1e-12)  # ccw bins, clockwise sensor
        assert m.scan_time == pytest.approx(0.1, rel=0.01)
        assert (m.range_min, m.range_max) == (np.float32(ls.range_min), np.float32(ls.range_max))
        finite = m.ranges[np.isfinite(m.ranges)]
        assert finite.size > bins // 2 and np.all((finite >= m.range_min) & (finite <= m.range_max))
        increments.add(float(m.angle_increment))
        # The bins tile one turn exactly once: angle_min + bins * angle_increment == angle_min + 2*pi.
        assert m.angle_min + bins * m.angle_increment == pytest.approx(m.angle_min + 2 * math.pi, abs=1e-5)
    assert increments == {float(np.float32(2 * math.pi / bins))}


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
@pytest.mark.parametrize("source", ["log", "raw"])
def test_bag_round_trip(logs: dict[str, Path], tmp_path: Path, storage: str, source: str) -> None:
    from ld19.io.ros import export_log

    bag = tmp_path / "bag"
    stats = export_log(logs[source], bag, storage=storage)
    ours = reference(logs[source])
    assert stats.storage_file == bag / f"bag{'.db3' if storage == 'sqlite3' else '.mcap'}"
    assert stats.storage_file.is_file() and (bag / "metadata.yaml").is_file()
    assert (stats.scans, stats.twists) == (len(ours), 0)
    msgs = read_bag(bag)
    assert set(msgs) == {"/scan"}
    check_scans(msgs["/scan"], ours, "laser", 360)
    first = msgs["/scan"][0][0] / 1e9
    if source == "log":  # the wall-clock time of the log's reads
        assert WALL_EPOCH < first < WALL_EPOCH + 0.5
    else:  # the sensor clock, its first scan at the file's modification time
        assert abs(first - logs[source].stat().st_mtime) < 0.2
    # The plain rosbag2 Reader and metadata.yaml agree on the storage, the version and the message types.
    with Reader(bag) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == {"/scan": "sensor_msgs/msg/LaserScan"}
        assert reader.message_count == len(ours)
        assert (reader.start_time, reader.end_time - 1) == (msgs["/scan"][0][0], msgs["/scan"][-1][0])
    info = YAML(typ="safe").load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert (info["storage_identifier"], info["version"]) == (storage, 8)


@pytest.mark.parametrize("name", ["avoid", "follow", "guard"])
def test_cmd_vel_is_the_behaviours_command(logs: dict[str, Path], tmp_path: Path, name: str) -> None:
    from ld19.io.ros import export_log

    bag = tmp_path / "bag"
    stats = export_log(logs["log"], bag, storage="mcap", behaviour=name)
    msgs = read_bag(bag)
    ours = reference(logs["log"])
    assert stats.twists == stats.scans == len(ours)
    assert [t for t, _ in msgs["/cmd_vel"]] == [t for t, _ in msgs["/scan"]]
    state = None
    expected = []
    for ls in ours:
        twist, state = BEHAVIOURS[name](ls, state, now=ls.stamp)
        expected.append((twist.linear_x, twist.angular_z))
    got = [(m.linear.x, m.angular.z) for _, m in msgs["/cmd_vel"]]
    assert got == expected
    assert all((m.linear.y, m.linear.z, m.angular.x, m.angular.y) == (0, 0, 0, 0) for _, m in msgs["/cmd_vel"])
    if name == "avoid":  # the default room leaves the way ahead clear at first: avoid drives on
        assert got[0] == (0.2, 0.0)


def test_cmd_vel_of_goto_is_its_command_toward_a_goal_held_in_the_robot_frame(
    logs: dict[str, Path], tmp_path: Path
) -> None:
    from ld19.io.ros import export_log

    goal = (1.5, 0.5)  # m, the frame of the robot at the log's start; a log has no odometry: held there
    stats = export_log(logs["log"], tmp_path / "bag", storage="mcap", behaviour="goto", goal=goal)
    ours = reference(logs["log"])
    state, expected = None, []
    for ls in ours:
        twist, state = goto(ls, state, now=ls.stamp, goal=goal)
        expected.append((twist.linear_x, twist.angular_z))
    got = [(m.linear.x, m.angular.z) for _, m in read_bag(tmp_path / "bag")["/cmd_vel"]]
    assert stats.twists == len(ours) and got == expected
    assert any(z > 0 for _, z in got)  # the goal is to the left: goto turns toward it
    with pytest.raises(LD19ValueError, match=r"^behaviour 'goto' steers to a goal"):
        export_log(logs["log"], tmp_path / "none", storage="mcap", behaviour="goto")
    with pytest.raises(LD19ValueError, match=r"^behaviour 'avoid' takes no goal"):
        export_log(logs["log"], tmp_path / "avoid", storage="mcap", behaviour="avoid", goal=goal)
    with pytest.raises(LD19ValueError, match=r"^goal\[0\]=inf must be a finite number"):
        export_log(logs["log"], tmp_path / "inf", storage="mcap", behaviour="goto", goal=(math.inf, 0.0))
    assert not any((tmp_path / name).exists() for name in ("none", "avoid", "inf"))


def test_mcap_opens_in_foxglove_readers(logs: dict[str, Path], tmp_path: Path) -> None:
    """The .mcap file through Foxglove's own MCAP reader and ROS 2 decoder (what Foxglove does when opening it)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from ld19.io.ros import export_log

    stats = export_log(logs["log"], tmp_path / "bag", storage="mcap", behaviour="avoid")
    ours = reference(logs["log"])
    with open(stats.storage_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == 2 * len(ours)
        schemas = {s.name: s for s in summary.schemas.values()}
        assert set(schemas) == {"sensor_msgs/msg/LaserScan", "geometry_msgs/msg/Twist"}
        assert all(s.encoding == "ros2msg" for s in schemas.values())
        assert all(c.message_encoding == "cdr" for c in summary.channels.values())
        scans = [(m.log_time, d) for _, ch, m, d in reader.iter_decoded_messages(topics=["/scan"])]
    assert len(scans) == len(ours)
    for (log_time, d), ls in zip(scans, ours, strict=True):
        assert log_time == d.header.stamp.sec * 1_000_000_000 + d.header.stamp.nanosec
        np.testing.assert_array_equal(np.array(d.ranges, np.float32), ls.ranges)


def test_cli_export(logs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli-bag"
    args = ["export", str(logs["raw"]), str(out), "--format", "mcap", "--bins", "720", "--frame-id", "base_laser"]
    assert main([*args, "--behaviour", "guard"]) == 0
    ours = reference(logs["raw"], bins=720)
    assert f"wrote {len(ours)} LaserScan on /scan, {len(ours)} Twist on /cmd_vel to {out / 'cli-bag.mcap'}" in (
        capsys.readouterr().out
    )
    msgs = read_bag(out)
    check_scans(msgs["/scan"], ours, "base_laser", 720)
    assert len(msgs["/cmd_vel"]) == len(ours)

    assert main(args) == 2  # never overwrites
    assert "exists already" in capsys.readouterr().err

    sqlite = tmp_path / "cli-sqlite"
    assert main(["export", str(logs["log"]), str(sqlite)]) == 0  # default: rosbag2 (sqlite3), 360 bins, laser
    assert (sqlite / "cli-sqlite.db3").is_file()
    check_scans(read_bag(sqlite)["/scan"], reference(logs["log"]), "laser", 360)

    assert main(["export", str(tmp_path / "missing.bin"), str(tmp_path / "x")]) == 2
    assert "missing.bin" in capsys.readouterr().err
    with pytest.raises(SystemExit) as refused:  # the option's own rule, at parse time: one line, exit 2
        main(["export", str(logs["raw"]), str(tmp_path / "y"), "--bins", "0"])
    assert refused.value.code == 2
    assert "--bins: '0': expected a whole number from 1" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()  # no half-made bag is left behind


def test_cli_export_progress(logs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", str(logs["log"]), str(tmp_path / "p"), "--format", "mcap"]) == 0
    err = capsys.readouterr().err  # not a terminal: one line per quarter
    assert err.rstrip().endswith("export: 100%")


def test_stamps_are_made_strictly_increasing(logs: dict[str, Path], tmp_path: Path) -> None:
    from ld19.io.ros import BagWriter

    ls = reference(logs["raw"])[0]
    with BagWriter(tmp_path / "b", "sqlite3") as bag:
        t0 = bag.write_laserscan(ls)
        t1 = bag.write_laserscan(ls)  # same stamp
        t2 = bag.write_laserscan(dataclasses.replace(ls, stamp=ls.stamp - 0.05))  # going back
        with pytest.raises(ValueError, match="no cmd_vel topic"):
            bag.write_twist(Twist(0.1, 0.2), t0)
    assert (t1, t2) == (t0 + 1, t0 + 2)
    msgs = read_bag(tmp_path / "b")["/scan"]
    assert [t for t, _ in msgs] == [t0, t0 + 1, t0 + 2]
    with pytest.raises(ValueError, match="cannot be a ROS time"), BagWriter(tmp_path / "c", "mcap") as bag:
        bag.write_laserscan(dataclasses.replace(ls, stamp=-1.0))
    with pytest.raises(ValueError, match="cannot be a ROS time"), BagWriter(tmp_path / "n", "mcap") as bag:
        bag.write_laserscan(dataclasses.replace(ls, stamp=math.nan))
    with pytest.raises(ValueError, match="storage"):
        BagWriter(tmp_path / "d", "bag")


def test_missing_extra_names_the_pip_command(
    logs: dict[str, Path], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in ("rosbags", "rosbags.rosbag2", "rosbags.typesys", "foxglove", "foxglove.channels", "foxglove.messages"):
        monkeypatch.setitem(sys.modules, name, None)  # import of these now raises ImportError
    for name in ("ros", "foxglove"):  # forget earlier imports of the adapters (module and package attribute)
        monkeypatch.delitem(sys.modules, f"ld19.io.{name}", raising=False)
        monkeypatch.delattr(ld19.io, name, raising=False)
    assert main(["export", str(logs["raw"]), str(tmp_path / "bag")]) == 2
    err = capsys.readouterr().err
    assert "'rosbags'" in err and "pip install rosbags (or" in err and "pip install '.[ros]'" in err
    assert not (tmp_path / "bag").exists()
    assert main(["serve", "--virtual", "--port", "0", "--seconds", "0"]) == 2
    err = capsys.readouterr().err
    assert "'foxglove-sdk'" in err and "pip install foxglove-sdk (or" in err


def test_import_ld19_does_not_import_the_extras() -> None:
    code = (
        "import sys, ld19, ld19.io, ld19.apps.cli; ld19.apps.cli.build_parser(); "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('rosbags', 'foxglove', 'mcap')]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_cli_export_of_goto_takes_a_goal(
    logs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "goto-bag"
    args = ["export", str(logs["raw"]), str(out), "--format", "mcap", "--behaviour", "goto"]
    assert main([*args, "--goal", "1.5,0.5"]) == 0
    ours = reference(logs["raw"])
    assert f"{len(ours)} Twist on /cmd_vel" in capsys.readouterr().out
    assert len(read_bag(out)["/cmd_vel"]) == len(ours)
    assert main([*args[:-2], "--behaviour", "goto", "--force"]) == 2  # no goal: one line, nothing written
    assert capsys.readouterr().err == "ld19: --behaviour goto steers to a goal: give --goal X,Y (m)\n"
    assert main([*args[:-2], "--behaviour", "guard", "--goal", "1,2", "--force"]) == 2
    assert capsys.readouterr().err == "ld19: --goal 1,2: --behaviour guard takes no goal\n"
    assert main([*args[:-2], "--goal", "1,2", "--force"]) == 2
    assert capsys.readouterr().err == "ld19: --goal 1,2: it needs --behaviour goto\n"
    assert len(read_bag(out)["/cmd_vel"]) == len(ours)  # the first bag stands
    with pytest.raises(SystemExit) as stop:
        main([*args, "--goal", "1,2,3"])
    assert stop.value.code == 2 and "'1,2,3': expected X,Y, two numbers in m" in capsys.readouterr().err
