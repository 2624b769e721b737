"""A user's behaviour, installed by pip from its own package, runs through the whole toolchain by its entry point.

``examples/wall_follower`` is built and installed by pip (``--target``, a directory that is then put on the child
processes' path: pip writes the package and its ``.dist-info``, whose ``entry_points.txt`` is the registration).
Each command then runs in a child process that finds the behaviour only through ``importlib.metadata``'s entry
points; without that directory on its path the same command refuses the name.
"""

from __future__ import annotations

import json
import math
import os
import selectors
import shutil
import subprocess
import sys
from collections.abc import Iterator
from importlib.metadata import distributions
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import behaviours
import ld19
from ld19.errors import LD19TypeError, LD19ValueError
from ld19.sim import VirtualLD19, room, run
from ld19.sim.drive import DrivenLD19
from ld19.sim.registry import Registry, resolve

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "wall_follower"
LD19_SRC = str(Path(ld19.__file__).resolve().parents[1])


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The example installed by pip into a directory of its own (built from a copy: the tree stays clean)."""
    root = tmp_path_factory.mktemp("plugin")
    shutil.copytree(EXAMPLE, root / "src", ignore=shutil.ignore_patterns("build", "*.egg-info"))
    target = root / "site"
    cmd = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "--target", str(target)]
    done = subprocess.run([*cmd, str(root / "src")], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return target


@pytest.fixture
def imported(site: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[object]:
    """The installed ``wall_follower`` module, imported in this process."""
    monkeypatch.syspath_prepend(str(site))
    import wall_follower

    yield wall_follower
    for name in [m for m in sys.modules if m == "wall_follower" or m.startswith("wall_follower.")]:
        del sys.modules[name]


@pytest.fixture(scope="module")
def capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """5 s of the virtual LD19 in the default room, as a raw capture."""
    path = tmp_path_factory.mktemp("plugin-capture") / "capture.bin"
    path.write_bytes(VirtualLD19(room("default"), keep_truth=False).advance(5))
    return path


def ld19_cli(args: list[str], cwd: Path, site: Path | None) -> subprocess.CompletedProcess[str]:
    """``python -m ld19 ARGS`` in ``cwd``, with the installed example on the path when ``site`` is given."""
    path = [str(site)] if site is not None else []
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([*path, LD19_SRC])}
    return subprocess.run(
        [sys.executable, "-m", "ld19", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def test_pip_wrote_the_entry_point_and_it_loads(site: Path, imported: object) -> None:
    (dist,) = [d for d in distributions(path=[str(site)]) if d.metadata["Name"] == "ld19-wall-follower"]
    points = [p for p in dist.entry_points if p.group == "ld19.behaviours"]
    assert [(p.name, p.value) for p in points] == [("wall_follow", "wall_follower:ENTRY")]
    entry = Registry((), points).get("wall_follow")
    assert (entry.name, entry.family, entry.params.__qualname__) == ("wall_follow", "wall", "Params")


def test_demo_runs_it_and_refuses_it_without_the_plug_in(site: Path, tmp_path: Path) -> None:
    done = ld19_cli(["demo", "--behaviour", "wall_follow", "--seconds", "10", "--json", "d.json"], tmp_path, site)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("wall_follow in room 'default': 10 simulated s")
    summary = json.loads((tmp_path / "d.json").read_text())
    assert summary["behaviour"] == "wall_follow" and summary["scans"] >= 95 and summary["distance_m"] > 0.5
    assert (tmp_path / "ld19-demo.png").stat().st_size > 10_000
    refused = ld19_cli(["demo", "--behaviour", "wall_follow", "--out", "x.png"], tmp_path, None)
    assert refused.returncode == 2 and "invalid choice: 'wall_follow'" in refused.stderr
    assert refused.stderr.count("\n") == 1 and not (tmp_path / "x.png").exists()


def test_evaluate_quick_measures_it_with_its_own_metrics_and_table(site: Path, tmp_path: Path) -> None:
    done = ld19_cli(["evaluate", "--quick", "--behaviours", "wall_follow", "--json", "e.json"], tmp_path, site)
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "e.json").read_text())
    assert report["families"] == ["wall"] and report["seconds_per_room"] == {"wall_follow": 7.5}
    assert [(r["set"], r["behaviour"], r["family"]) for r in report["random"]] == [("random", "wall_follow", "wall")]
    assert report["scenarios"] == [] and report["simulated_s"] == 7.5
    (run_,) = report["random"]
    assert 0 <= run_["at_wall_share"] <= 1 and run_["wall_gap_m"] > 0 and run_["wall_error_m"] >= 0
    assert "##### wall_follow (7.5 s per room" in done.stdout and "| wall | 1 |" in done.stdout


def _bag_twists(bag: Path) -> list[tuple[float, float]]:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic == "/cmd_vel"]
        msgs: list[Any] = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)]
    return [(m.linear.x, m.angular.z) for m in msgs]


def test_export_writes_its_commands(site: Path, capture: Path, tmp_path: Path, imported: object) -> None:
    done = ld19_cli(["export", str(capture), "bag", "--format", "mcap", "--behaviour", "wall_follow"], tmp_path, site)
    assert done.returncode == 0, done.stderr
    got = _bag_twists(tmp_path / "bag")
    stream = ld19.Stream("LD19")
    scans = [*stream.feed(capture.read_bytes()), *stream.flush()]
    follow_wall, params, state = imported.follow_wall, imported.Params(), None  # type: ignore[attr-defined]
    expected = []
    for scan in scans:
        twist, state = follow_wall(scan.to_laserscan(), state, now=scan.stamp, params=params)
        expected.append((twist.linear_x, twist.angular_z))
    assert len(got) == len(scans) >= 45 and got == expected
    assert any(x == 0.15 for x, _ in got)  # the wall follower's own speed: no library behaviour drives at 0.15 m/s


def test_view_steps_it_on_each_scan(site: Path, capture: Path, tmp_path: Path) -> None:
    from websockets.sync.client import connect

    from ld19.io.view import HEADER

    path = [str(site), LD19_SRC]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path)}
    cmd = [sys.executable, "-m", "ld19", "view", "--http-port", "0", "--seconds", "120", "--log", str(capture)]
    proc = subprocess.Popen([*cmd, "--behaviour", "wall_follow"], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout is not None
        with selectors.DefaultSelector() as sel:  # the bound only ends a hang, even under load
            sel.register(proc.stdout, selectors.EVENT_READ)
            assert sel.select(timeout=120), "ld19 view printed no URL within 120 s"
        url = proc.stdout.readline().strip()  # the server prints its address first; a failure closes stdout
        assert url.startswith("http://127.0.0.1:"), url
        with connect(url.replace("http://", "ws://") + "ws", open_timeout=30) as ws:
            hello = json.loads(ws.recv(timeout=60))
            heads = []
            for _ in range(3):
                ws.send("next")
                data = ws.recv(timeout=60)
                assert isinstance(data, bytes)
                heads.append(HEADER.unpack_from(data))
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    assert hello["behaviour"] == {"name": "wall_follow"}  # no window of the seed's kind to draw
    for head in heads:
        x, z, flags = head[-3:]
        assert flags == 0b11 and x in (0.0, np.float32(0.15)) and math.isfinite(z)


def test_the_simulator_runs_it_with_the_same_input_checks(imported: object) -> None:
    entry, params_cls = imported.ENTRY, imported.Params  # type: ignore[attr-defined]
    res = run(room("default"), entry, seconds=3, seed=1)
    assert res.behaviour == "wall_follow" and res.params == params_cls() and res.scans >= 28
    assert float(np.max(res.commands[:, 0])) == pytest.approx(0.15)
    with pytest.raises(LD19TypeError, match=r"params must be a wall_follower\.Params .* got behaviours\.params"):
        run(room("default"), entry, seconds=1, params=behaviours.Params())
    with pytest.raises(TypeError, match="distance must be a real number"):
        params_cls(distance="near")
    with pytest.raises(ValueError, match=r"distance must be in \[0.1, 2\] m"):
        params_cls(distance=5.0)
    driven = DrivenLD19(room("default"), entry)
    for _ in range(20):  # the base drives each step with the command the scans of the step before set
        driven.advance(0.1)
    assert driven.drive == "wall_follow" and driven.scans_seen >= 18 and driven.robot_pose[0] > 0.1


def _broken(tmp_path: Path, points: str, module: str = "") -> Registry:
    """A registry of the entry points of a distribution ``broken-plugin`` written into ``tmp_path``."""
    info = tmp_path / "broken_plugin-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-plugin\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[ld19.behaviours]\n" + points)
    if module:
        (tmp_path / "broken_plugin_mod.py").write_text(module)
    (dist,) = distributions(path=[str(tmp_path)])
    return Registry([resolve("avoid")], dist.entry_points)


def test_a_broken_plug_in_is_named_with_its_distribution_and_entry_point(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.syspath_prepend(str(tmp_path))
    module = "from ld19.sim.registry import resolve\nENTRY = resolve('follow')\nNOT_ONE = 3\n"
    points = (
        "gone = no_such_module_here:ENTRY\nnumber = broken_plugin_mod:NOT_ONE\nmisnamed = broken_plugin_mod:ENTRY\n"
    )
    registry = _broken(tmp_path, points, module)
    assert registry.names == ("avoid", "gone", "number", "misnamed")  # listed without loading anything
    with pytest.raises(LD19ValueError) as gone:
        registry.get("gone")
    assert "'gone' of broken-plugin (entry point 'no_such_module_here:ENTRY'" in str(gone.value)
    assert "ModuleNotFoundError" in str(gone.value)
    with pytest.raises(LD19TypeError, match=r"'number' of broken-plugin .* expected a BehaviourEntry, got int"):
        registry.get("number")
    with pytest.raises(LD19ValueError, match=r"'misnamed' of broken-plugin .* its entry is named 'follow'"):
        registry.get("misnamed")
    with pytest.raises(LD19ValueError, match="unknown behaviour 'wander': expected one of avoid, gone, number"):
        registry.get("wander")
    with pytest.raises(LD19ValueError, match="behaviour 'avoid' has no family 'best': expected one of seed"):
        registry.get("avoid", "best")
    del sys.modules["broken_plugin_mod"]


def test_unknown_names_list_the_known_ones() -> None:
    with pytest.raises(LD19ValueError, match="unknown behaviour 'wander': expected one of avoid, follow, guard"):
        run(room("default"), "wander", seconds=1)
    with pytest.raises(LD19ValueError, match="behaviour 'guard' has no family 'best': expected one of seed, improved"):
        run(room("default"), "guard", family="best", seconds=1)


def _spin(scan: object, state: object, *, now: float, params: behaviours.Params) -> tuple[behaviours.Twist, None]:
    return behaviours.Twist(0.0, 0.5), None


def test_a_library_behaviour_needs_only_its_line_in_the_families(tmp_path: Path) -> None:
    """A behaviour named in ``behaviours.FAMILIES`` alone (its module, its tests and that line: three files) gets a
    registry entry with the default runs, metrics and report, and runs through the evaluation and its report."""
    from ld19.apps.evaluate import run_evaluation
    from ld19.sim.library import entries

    families = {"seed": {**behaviours.FAMILIES["seed"], "spin": _spin}}
    registry = Registry(entries(families))
    assert registry.names == ("avoid", "follow", "guard", "spin") == registry.library
    spin = registry.get("spin")
    assert (spin.params, spin.trials.seconds, spin.metrics, spin.report.table, spin.window) == (
        behaviours.Params,
        20.0,
        None,
        None,
        None,
    )
    out = tmp_path / "spin.json"
    assert run_evaluation(1, 0, out, None, scenario_names=(), behaviour_names=[spin], seconds_scale=0.1) == 0
    (record,) = json.loads(out.read_text())["random"]
    assert record["behaviour"] == "spin" and record["distance_m"] == 0.0 and record["collisions"] == 0
