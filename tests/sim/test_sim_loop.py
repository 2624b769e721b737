"""The closed loop with the seed's default parameters, in the default room: what the behaviours really achieve.

Each assertion states what happens, good or bad; nothing here is tuned to pass (``Params()`` and ``RobotConfig()``).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from ld19.apps.demo import run_demo
from ld19.apps.evaluate import run_evaluation
from ld19.sim import SensorConfig, room
from ld19.sim.loop import RunResult, TargetMotion, run
from ld19.sim.registry import behaviour_registry


def _target(gap: float, bearing_deg: float) -> TargetMotion:
    return TargetMotion.relative(room("default").start_pose, gap, math.radians(bearing_deg), radius=0.1)


def test_avoid_drives_120_s_in_the_default_room_without_touching_anything() -> None:
    res = run(room("default"), "avoid", seconds=120, seed=0)
    assert res.collision_count == 0
    assert res.first_collision_time is None
    assert res.distance > 15.0  # it keeps moving (0.2 m/s cruising, slower while turning)
    assert res.crc_errors == 0
    assert res.scans == pytest.approx(120 * 10, abs=3)
    assert res.packets == 120 * 375
    assert res.last_scan_xy.shape[1] == 2 and len(res.last_scan_xy) > 300
    assert np.all(np.abs(res.last_scan_xy[:, 0]) < 2.6) and np.all(np.abs(res.last_scan_xy[:, 1]) < 2.1)
    assert res.speedup > 5  # much faster than real time, even on a busy machine


def test_follow_holds_a_target_at_about_threshold_half_not_at_the_02_band() -> None:
    # The distance PID steers to threshold/2 = 0.3 m; it stops once |1.7 (d - 0.3)| < 0.05 m/s (x_zero), i.e.
    # d in 0.27..0.33 m measured. The 0.2 +- 0.02 m band only matters when the robot stops inside it.
    res = run(room("default"), "follow", seconds=20, seed=0, target=_target(0.4, 0.0))
    assert res.target_distance is not None and res.target_bearing is not None
    late = res.times >= 5.0
    assert np.all((res.target_distance[late] > 0.27) & (res.target_distance[late] < 0.35))
    assert np.all(np.abs(np.degrees(res.target_bearing[late])) < 5.0)
    assert res.collision_count == 0


def test_follow_started_in_the_dead_band_with_a_noise_free_sensor_never_moves() -> None:
    quiet = SensorConfig(noise_sigma_m=0.0, near_noise_sigma_m=0.0)
    res = run(room("default"), "follow", seconds=10, seed=0, target=_target(0.2, 0.0), sensor=quiet)
    assert res.distance == 0.0  # 0.2 m is inside |0.2 - d| <= 0.02: no linear command, ever
    # with the sensor's real noise the minimum reading leaves the band and it backs off to about 0.3 m
    noisy = run(room("default"), "follow", seconds=10, seed=0, target=_target(0.2, 0.0))
    assert noisy.target_distance is not None
    assert 0.27 < noisy.target_distance[-1] < 0.35


def _guard(bearing_deg: float) -> RunResult:
    return run(room("default"), "guard", seconds=10, seed=0, target=_target(0.3, bearing_deg))


@pytest.mark.parametrize("bearing_deg", [30.0, -30.0])
def test_guard_faces_a_target_30_degrees_to_the_side_within_its_deadband(bearing_deg: float) -> None:
    res = _guard(bearing_deg)
    assert res.target_bearing is not None
    assert abs(math.degrees(res.target_bearing[-1])) <= 5.0
    assert res.distance < 1e-9  # guard only turns on the spot (x = 0)


def test_guard_never_faces_a_target_at_60_degrees() -> None:
    res = _guard(60.0)  # outside the +-45 degree window, and nothing else within 0.6 m: it publishes (0, 0)
    assert res.target_bearing is not None
    assert np.allclose(np.degrees(res.target_bearing), 60.0)
    assert np.all(res.commands == 0.0)


def test_run_is_deterministic_and_leaves_the_world_alone() -> None:
    world = room("default")
    a = run(world, "follow", seconds=3, seed=4, target=_target(0.4, 10.0))
    b = run(world, "follow", seconds=3, seed=4, target=_target(0.4, 10.0))
    assert np.array_equal(a.path, b.path)
    assert not world.targets
    with pytest.raises(ValueError, match="behaviour"):
        run(world, "dance", seconds=1)


def test_run_demo_writes_a_png_and_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    calls: list[tuple[float, float, str]] = []
    png, js = tmp_path / "demo.png", tmp_path / "demo.json"
    status = run_demo("guard", "default", 3.0, 0, png, js, lambda d, t, label: calls.append((d, t, label)))
    assert status == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads(js.read_text())
    assert summary["behaviour"] == "guard" and summary["scans"] >= 28 and summary["crc_errors"] == 0
    assert calls and calls[-1][0] == pytest.approx(3.0) and calls[-1][1] == pytest.approx(3.0)
    out = capsys.readouterr().out
    assert "collisions 0" in out and "target: final distance" in out


@pytest.mark.slow
def test_run_evaluation_smoke_both_families(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # The report's shape, not the behaviours' long runs, is tested here: 2 simulated seconds per random-room run
    # (60, 20 and 10 in the evaluation) exercise every run kind and every record field alike.
    short = [
        dataclasses.replace(e, trials=dataclasses.replace(e.trials, seconds=2.0))
        for name in ("avoid", "follow", "guard")
        for e in behaviour_registry().entries(name)
    ]
    out = tmp_path / "eval.json"
    names = ("guard-60deg", "follow-60deg")
    assert run_evaluation(1, 0, out, None, family="both", scenario_names=names, behaviour_names=short) == 0
    report = json.loads(out.read_text())
    assert report["families"] == ["seed", "improved"] and report["pole_rooms"] == 1
    assert report["seconds_per_room"] == {"avoid": 2.0, "follow": 2.0, "guard": 2.0}
    # per family: avoid with 3 footprints, follow and guard in the random room; avoid x 3 in the pole room
    assert len(report["random"]) == 2 * (3 + 2 + 3)
    assert {r["room"] for r in report["random"]} == {"random0", "poles0"}
    by = {(s["scenario"], s["family"]): s for s in report["scenarios"]}
    assert not by["guard-60deg", "seed"]["faced"] and not by["follow-60deg", "seed"]["settled"]
    assert by["guard-60deg", "improved"]["faced"] and by["follow-60deg", "improved"]["settled"]
    text = capsys.readouterr().out
    assert "| scenario |" in text and "seed: result | improved: result" in text
    with pytest.raises(ValueError, match="family"):
        run_evaluation(0, 0, None, None, family="best")


def test_improved_guard_faces_a_target_behind_and_follow_one_at_120_degrees() -> None:
    res = run(room("default"), "guard", family="improved", seconds=4, seed=0, target=_target(0.3, 180.0))
    assert res.target_bearing is not None and res.distance < 1e-9
    late = res.times >= 3.0
    assert np.all(np.abs(np.degrees(res.target_bearing[late])) <= 5.0)
    res = run(room("default"), "follow", family="improved", seconds=4, seed=0, target=_target(0.5, 120.0))
    assert res.target_distance is not None and res.target_bearing is not None
    late = res.times >= 2.5
    assert np.all(np.abs(res.target_distance[late] - 0.3) <= 0.05)
    assert np.all(np.abs(np.degrees(res.target_bearing[late])) <= 10.0)
    assert res.collision_count == 0


def test_run_demo_without_matplotlib_names_the_extra(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name, *a))
    png = tmp_path / "demo.png"
    assert run_demo("avoid", "default", 1.0, 0, png, None, None) != 0
    assert not png.exists()
    captured = capsys.readouterr()
    assert "pip install matplotlib" in captured.err
    assert "scans" in captured.out


def test_a_run_result_is_built_once_and_frozen() -> None:
    import dataclasses

    res = run(room("default"), "avoid", seconds=1, seed=0)
    assert res.wall_time > 0 and res.speedup < math.inf  # measured, not a placeholder
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.wall_time = 0.0  # type: ignore[misc]
    later = dataclasses.replace(res, wall_time=2 * res.wall_time)
    assert later.speedup == pytest.approx(res.speedup / 2)


def test_the_sensor_config_reaches_the_sensor_whole() -> None:
    """A faulty link (bit errors) shows in the run's counters; the run's seed replaces the config's."""
    faulty = SensorConfig(bit_error_rate=1e-3, seed=99)
    a = run(room("default"), "avoid", seconds=2, seed=1, sensor=faulty)
    b = run(room("default"), "avoid", seconds=2, seed=1, sensor=dataclasses_replace_seed(faulty, 5))
    clean = run(room("default"), "avoid", seconds=2, seed=1)
    assert a.crc_errors > 0 and clean.crc_errors == 0
    assert a.summary() | {"wall_time_s": 0} == b.summary() | {"wall_time_s": 0}  # only the run's seed counts
    with pytest.raises(TypeError, match="sensor_options"):
        run(room("default"), "avoid", seconds=1, sensor_options={"seed": 1})  # type: ignore[call-arg]


def dataclasses_replace_seed(config: SensorConfig, seed: int) -> SensorConfig:
    import dataclasses

    return dataclasses.replace(config, seed=seed)
