"""The vendor node's options on the ld19 command (checked in the bag a user would open), help text with units,
the --bins warning, a progress bar that leaves no junk, and the demo picture's legend and summary box."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

import ld19
from ld19.apps.cli import build_parser, main
from ld19.apps.cli.progress import ProgressBar as _Progress
from ld19.sim import VirtualLD19, room


@pytest.fixture(scope="module")
def capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("opts") / "capture.bin"
    path.write_bytes(VirtualLD19(room("default"), seed=5, dropout=0.0).advance(2.0))
    return path


def scans_of(bag: Path, topic: str) -> list[object]:
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        assert [c.topic for c in reader.connections] == [topic]
        return [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]


def test_vendor_layout_crop_range_and_topic_in_the_bag(capture: Path, tmp_path: Path) -> None:
    bag = tmp_path / "vendor"
    argv = ["export", str(capture), str(bag), "--topic-name", "/lidar", "--angle-min", "0", "--laser-scan-dir"]
    argv += ["false", "--enable-angle-crop-func", "--angle-crop-min", "90", "--angle-crop-max", "180"]
    assert main([*argv, "--range-max", "2.5"]) == 0
    msgs = scans_of(bag, "/lidar")
    assert len(msgs) >= 15
    for m in msgs:
        assert m.angle_min == 0.0 and m.angle_increment == pytest.approx(-2 * math.pi / 360)  # clockwise bins
        assert m.time_increment > 0 and m.time_increment == pytest.approx(m.scan_time / 360, rel=1e-6)  # in order
        assert m.range_max == pytest.approx(2.5)
        r = np.asarray(m.ranges)
        # clockwise degrees 90..180 from the sensor's front: bins 90..179 (the crop is inclusive, so the edge bins
        # 89 and 180 may be partly blanked too); the rest of the room is seen, within 2.5 m
        assert np.isnan(r[91:179]).all()
        seen = np.concatenate([r[:88], r[182:]])
        assert np.isfinite(seen).mean() > 0.5 and np.nanmax(seen) <= 2.5


def test_yaw_offset_is_degrees_counter_clockwise(capture: Path, tmp_path: Path) -> None:
    assert main(["export", str(capture), str(tmp_path / "a"), "--angle-min", "0"]) == 0
    assert main(["export", str(capture), str(tmp_path / "b"), "--angle-min", "0", "--yaw-offset", "90"]) == 0
    a, b = (np.array([np.asarray(m.ranges) for m in scans_of(tmp_path / p, "/scan")]) for p in "ab")
    # the same room turned by 90 degrees: what was at bin k is now at bin k + 90 (median over scans: noise)
    shifted = np.nanmedian(np.abs(np.roll(np.nanmedian(a, 0), 90) - np.nanmedian(b, 0)))
    unshifted = np.nanmedian(np.abs(np.nanmedian(a, 0) - np.nanmedian(b, 0)))
    assert shifted < 0.02 < unshifted


def test_bins_beyond_a_turns_points_are_warned_about(
    capture: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["export", str(capture), str(tmp_path / "x"), "--bins", "720"]) == 0
    err = capsys.readouterr().err
    assert "--bins 720 is more than the 450 points a 10 Hz LD19 measures per turn: at least 270 bins stay empty" in err
    assert main(["export", str(capture), str(tmp_path / "y"), "--bins", "360"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_bad_crop_and_direction_name_the_option(
    capture: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    crop = ["--enable-angle-crop-func", "--angle-crop-min", "200", "--angle-crop-max", "100"]
    assert main(["export", str(capture), str(tmp_path / "c"), *crop]) == 2
    assert "--angle-crop-min 200 and --angle-crop-max 100 must be 0 <= min < max <= 360 deg" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["export", str(capture), str(tmp_path / "d"), "--laser-scan-dir", "sideways"])
    assert "expected true (counter-clockwise) or false (clockwise)" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["scan", "record", "export", "serve"])
def test_vendor_options_and_their_units_in_help(command: str) -> None:
    sub = build_parser()._subparsers._group_actions[0].choices[command]  # type: ignore[union-attr]
    text = sub.format_help()
    for option in ("--range-min", "--range-max", "--yaw-offset", "--mirrored", "--enable-angle-crop-func"):
        assert option in text, option
    assert "angle_crop_min" in text and "degrees" in text and ", m (default" in text
    if command in ("export", "serve"):
        assert "--topic-name" in text and "topic_name" in text and "laser_scan_dir" in text


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_redraws_clear_the_rest_of_the_line(monkeypatch: pytest.MonkeyPatch) -> None:
    out = _Tty()
    monkeypatch.setattr("sys.stderr", out)
    bar = _Progress(width=4)
    bar(78, 100, "scenario corridor")  # a longer line first
    bar(100, 100, "avoid")
    redraws = out.getvalue().split("\r")[1:]
    assert redraws == ["scenario corridor [###.]  78.0%\x1b[K", "avoid [####] 100.0%\x1b[K\n"]


def test_demo_picture_legend_and_summary_box(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    import matplotlib.figure

    from ld19.apps.plot import plot_run

    saved: list[matplotlib.figure.Figure] = []
    original = matplotlib.figure.Figure.savefig

    def keep(self: matplotlib.figure.Figure, *args: object, **kwargs: object) -> None:
        saved.append(self)
        original(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    world = room("default")
    path = np.array([[0.0, 0.0, 0.0], [0.5, 0.1, 0.3]])
    plot_run(world, path, tmp_path / "demo.png", summary="line one\nline two")
    ax = saved[0].axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "walls and boxes" in labels and "pillar" in labels and "robot path" in labels
    assert any(label.startswith("robot at the end") for label in labels)
    (box,) = [t for t in ax.texts if t.get_text() == "line one\nline two"]
    assert box.get_position()[1] < 0  # below the axes: it covers no wall
    assert (tmp_path / "demo.png").stat().st_size > 10_000
    assert ld19  # the package under test
