"""``ld19 evaluate --quick``: one random room, its pole room and one named scenario per behaviour, each run a
quarter of its usual length; ``--scenarios`` picks the named scenarios (all, none, or by name)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ld19.apps.cli import main


@pytest.mark.slow
def test_quick_runs_a_small_representative_set_of_short_runs(tmp_path: Path) -> None:
    out = tmp_path / "quick.json"
    assert main(["evaluate", "--quick", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["rooms"] == 1 and report["pole_rooms"] == 1 and report["seconds_scale"] == 0.25
    runs = [(r["set"], r["behaviour"]) for r in report["random"]]
    assert runs == [("random", "avoid")] * 3 + [("random", "follow"), ("random", "guard")] + [("poles", "avoid")] * 3
    named = {r["scenario"]: r["seconds"] for r in report["scenarios"]}
    assert named == {"avoid-table-legs": 30.0, "follow-0.4-ahead": 7.5, "guard-30deg": 3.75}
    assert report["simulated_s"] == 138.75  # (3*60 + 20 + 10 + 3*60 + 120 + 30 + 15) / 4


def test_scenarios_none_or_by_name(tmp_path: Path) -> None:
    out = tmp_path / "none.json"
    assert main(["evaluate", "--rooms", "0", "--scenarios", "none", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["random"] == [] and report["scenarios"] == [] and report["simulated_s"] == 0
    out = tmp_path / "one.json"
    assert main(["evaluate", "--rooms", "0", "--scenarios", "guard-30deg", "--json", str(out)]) == 0
    assert [(r["scenario"], r["seconds"]) for r in json.loads(out.read_text())["scenarios"]] == [("guard-30deg", 15)]


def test_an_unknown_scenario_is_one_line_naming_the_choices(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["evaluate", "--scenarios", "guard-30deg,nope"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and "'nope'" in err and "avoid-default" in err


def test_behaviours_picks_what_runs_and_a_wrong_name_lists_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "guard.json"
    args = ["evaluate", "--rooms", "0", "--scenarios", "guard-30deg,avoid-default", "--behaviours", "guard"]
    assert main([*args, "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert [r["scenario"] for r in report["scenarios"]] == ["guard-30deg"]  # avoid-default: not a guard scenario
    assert report["seconds_per_room"] == {"guard": 10.0} and report["targets"] == {
        "guard": [[0.2, 0.5], 180.0],
        "radius_m": 0.1,
    }
    capsys.readouterr()
    with pytest.raises(SystemExit) as stop:
        main(["evaluate", "--behaviours", "guard,wander"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and "'wander'" in err and "avoid, follow, guard" in err
