"""``ld19 evaluate`` and goto: the default evaluation stays the three behaviours' runs; goto, named, runs on the
seeded goal courses (``--quick``: the first course of each kind) and its report is the course table."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ld19.apps.cli import main
from ld19.apps.evaluate import evaluated, run_evaluation
from ld19.apps.goal_evaluation import QUICK_COURSES, chosen_courses
from ld19.errors import LD19ValueError
from ld19.sim import courses, goals


def test_the_default_evaluation_is_the_three_behaviours_alone(tmp_path: Path) -> None:
    names = [(e.family, e.name) for e in evaluated(None, ("seed", "improved"))]
    assert names == [(f, n) for n in ("avoid", "follow", "guard") for f in ("seed", "improved")]
    out = tmp_path / "none.json"
    assert main(["evaluate", "--rooms", "0", "--scenarios", "none", "--json", str(out)]) == 0
    assert "goals" not in json.loads(out.read_text())


@pytest.mark.slow
def test_goto_runs_on_the_quick_goal_courses(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "goto.json"
    assert main(["evaluate", "--quick", "--behaviours", "goto", "--family", "improved", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert tuple(f"{family}-0" for family in courses.FAMILIES) == QUICK_COURSES
    assert report["goals"]["courses"] == list(QUICK_COURSES)
    assert report["rooms"] == 0 and report["random"] == [] and report["scenarios"] == []  # no room run for goto
    runs = report["goals"]["runs"]
    assert [(r["family"], r["behaviour"], r["course"]) for r in runs] == [
        ("improved", "goto", c) for c in QUICK_COURSES
    ]
    assert all(r["contacts"] == 0 for r in runs) and sum(r["success"] for r in runs) >= 5
    every = report["goals"]["tables"]["improved"][-1]
    assert (every["family"], every["runs"], every["contacts"]) == ("all", 6, 0)
    assert report["simulated_s"] == sum(c.seconds for c in chosen_courses(QUICK_COURSES))  # each full time limit
    assert report["goals"]["params"]["improved"] == repr(goals.goal_params("improved"))
    assert report["params"] == {} and report["families"] == ["improved"]  # no room parameters: none ran
    text = capsys.readouterr().out
    assert text.startswith("#### Goal courses: 6 courses, footprint 0.2 m, top speed 0.3 m/s")
    assert "| improved | all | 6 |" in text and "Random rooms" not in text


def test_goto_beside_another_behaviour_and_both_families(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "both.json"
    assert run_evaluation(
        0, 0, out, family="both", scenario_names=["guard-30deg"], behaviour_names=["guard", "goto"],
        seconds_scale=0.25, course_names=["behind-0"],
    ) == 0  # fmt: skip
    report = json.loads(out.read_text())
    assert [(r["family"], r["behaviour"]) for r in report["scenarios"]] == [("seed", "guard"), ("improved", "guard")]
    assert [(r["family"], r["course"], r["course_family"]) for r in report["goals"]["runs"]] == [
        ("seed", "behind-0", "behind"),
        ("improved", "behind-0", "behind"),
    ]
    assert set(report["goals"]["tables"]) == {"seed", "improved"} and report["seconds_per_room"] == {"guard": 2.5}
    text = capsys.readouterr().out
    assert "#### Named scenarios" in text and "#### Goal courses: 1 courses" in text
    with pytest.raises(LD19ValueError, match=r"^course 'behind-x': expected FAMILY-SEED"):
        run_evaluation(0, 0, None, behaviour_names=["goto"], course_names=["behind-x"])


def test_worker_processes_give_the_serial_report(tmp_path: Path) -> None:
    from ld19.apps.goal_evaluation import goal_report
    from ld19.sim.registry import behaviour_registry

    entries = [e for e in behaviour_registry().entries("goto") if e.family == "improved"]
    chosen = chosen_courses(["behind-0", "inside-0", "behind-1"])
    ticks: list[list[str]] = [[], []]
    serial = goal_report(entries, chosen, lambda s, label: ticks[0].append(label), jobs=1)
    parallel = goal_report(entries, chosen, lambda s, label: ticks[1].append(label), jobs=2)
    assert [r["course"] for r in serial["runs"]] == ["behind-0", "inside-0", "behind-1"]
    assert parallel == serial and ticks[0] == ticks[1] and len(ticks[0]) == 3
    assert any(r["success"] for r in serial["runs"]) and len({r["seconds"] for r in serial["runs"]}) == 3
    with pytest.raises(LD19ValueError, match=r"^jobs=0 is out of range"):
        goal_report(entries, chosen, lambda s, label: None, jobs=0)


def test_kinds_pick_the_courses_of_a_kind(tmp_path: Path) -> None:
    from ld19.apps.goal_evaluation import kind_courses

    assert kind_courses(["utrap", "inside"], quick=True) == ("utrap-0", "inside-0")
    assert kind_courses(["inside"]) == tuple(f"inside-{s}" for s in range(courses.FAMILIES["inside"]))
    with pytest.raises(LD19ValueError, match=r"^course kinds \['maze'\]"):
        kind_courses(["maze"])
    out = tmp_path / "one.json"
    argv = ["evaluate", "--behaviours", "goto", "--family", "improved", "--kinds", "inside", "--quick"]
    assert main([*argv, "--jobs", "1", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["goals"]["courses"] == ["inside-0"]
    with pytest.raises(SystemExit) as stop:
        main([*argv, "--kinds", "maze"])
    assert stop.value.code == 2
