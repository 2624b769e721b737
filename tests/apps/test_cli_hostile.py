"""Hostile input on the command line: every numeric option of every command (walked from the parser, so a new one
cannot be left out; each of a pair's two numbers, ``--goal X,Y``) refuses nan, inf, 1e308, a 30-digit integer, an
empty string and values outside its limits with exit status 2 and one line on stderr; a few whole commands show
the same end to end, writing nothing."""

from __future__ import annotations

import argparse
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ld19.apps.cli import build_parser, main
from ld19.sim import VirtualLD19, room

HOSTILE = ["nan", "inf", "-inf", "-1", "1e308", "9" * 30, "-" + "9" * 30, "", "1e3x", "0x10"]
#: names and a direction: no numbers
NOT_NUMERIC = {"_model_name", "_direction", "_scenario_names", "_behaviour_names", "_course_kinds"}


def commands() -> Iterator[tuple[str, argparse.ArgumentParser]]:
    parser = build_parser()
    (sub,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, command in sub.choices.items():
        command.format_usage()  # a command's options are added when it is first used
        yield name, command


def numeric_options() -> list[tuple[str, argparse.Action, list[str]]]:
    """(command, action, the positionals that come before it) of every option whose type is not a known
    non-numeric one; each must be one of ``LIMITS``'s."""
    found = []
    for name, command in commands():
        before: list[str] = []
        for action in command._actions:
            if action.type is not None and getattr(action.type, "__name__", "") not in NOT_NUMERIC:
                found.append((name, action, list(before)))
            if not action.option_strings and action.nargs != argparse.SUPPRESS:
                before.append(str(action.choices[-1]) if action.choices else "x")
    return found


NUMERIC = numeric_options()


def limits() -> dict[str, Any]:
    """The table of the options' limits (imported here, so the whole-command tests run on any version)."""
    from ld19.apps.cli.options import LIMITS

    return LIMITS


def key(action: argparse.Action) -> str:
    return action.option_strings[0] if action.option_strings else action.dest


def test_every_numeric_option_is_checked_by_the_one_rule_and_every_limit_is_used() -> None:
    unchecked = [f"{name} {key(a)}" for name, a, _ in NUMERIC if not hasattr(a.type, "limit")]
    assert not unchecked, f"numeric options with their own type, not options.number: {unchecked}"
    assert {key(a) for _, a, _ in NUMERIC} == set(limits())
    assert len(NUMERIC) > 50  # every command's: the walk found them (demo, evaluate, scan, ... convert)


def inside(value: str, option: str) -> bool:
    """Whether ``value`` is a number within ``limits()[option]`` (read from the table, judged here)."""
    limit = limits()[option]
    try:
        x = int(value) if limit.integer else float(value)
    except ValueError:
        return False
    return x == x and (limit.lo < x if limit.open_lo else limit.lo <= x) and x <= limit.hi and abs(x) != float("inf")


@pytest.mark.parametrize(("command", "action", "before"), NUMERIC, ids=lambda v: key(v) if hasattr(v, "dest") else "")
def test_hostile_values_are_one_line_and_exit_2(
    command: str, action: argparse.Action, before: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    option = key(action)
    pair = getattr(action.type, "pair", False)  # X,Y (--goal): each value as X, then as Y
    for value, text in [(v, t) for v in HOSTILE for t in ((f"{v},0", f"0,{v}") if pair else (v,))]:
        if inside(value, option):  # e.g. -1 for --yaw-offset: a valid value parses as itself
            assert action.type is not None
            parsed = action.type(text)
            assert parsed == (tuple(float(v) for v in text.split(",")) if pair else float(value))
            continue
        argv = [command, *before, "--", text] if not action.option_strings else [command, f"{option}={text}"]
        with pytest.raises(SystemExit) as stop:
            build_parser().parse_args(argv)
        err = capsys.readouterr().err
        assert stop.value.code == 2, (argv, err)
        assert err.count("\n") == 1 and err.startswith(f"ld19 {command}: error: argument {option}"), (argv, err)
        assert "Traceback" not in err and repr(value) in err, (argv, err)


def test_the_limits_bound_what_the_formats_hold() -> None:
    LIMITS = limits()
    assert LIMITS["--start-time"].hi <= 2**31 - 1  # a ROS 2 stamp's int32 seconds
    assert LIMITS["--max-backlog"].lo * 1e6 >= 65536  # the guard's smallest backlog
    assert LIMITS["--port"].hi == LIMITS["--http-port"].hi == 65535
    assert all(limit.hi < 1e300 and limit.lo > -1e300 for limit in LIMITS.values())


@pytest.fixture(scope="module")
def capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("hostile") / "good.bin"
    path.write_bytes(VirtualLD19(room("default"), seed=3).advance(1.0))
    return path


@pytest.mark.parametrize(
    "argv",
    [
        ["export", "{good}", "{out}/X", "--angle-min", "1e308"],
        ["export", "{good}", "{out}/X", "--start-time", "1e308"],
        ["export", "{good}", "{out}/X", "--start-time", "99999999999999999999"],
        ["export", "{good}", "{out}/X", "--start-time", "2200-01-01"],
        ["serve", "--virtual", "--max-backlog", "inf"],
        ["emulate", "--seconds", "nan"],
        ["emulate", "--seconds", "-1"],
        ["emulate", "--seconds", "-0.5"],
        ["plot", "{good}", "--out", "{out}/p.png", "--scan", "9" * 30],
        ["replay", "{out}"],  # a directory where a file is expected
        ["plot", "{out}", "--out", "{out}/p.png"],
        ["export", "{out}", "{out}/X"],
    ],
)
def test_whole_commands_refuse_in_one_line_and_write_nothing(
    argv: list[str], capture: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    args = [a.format(good=capture, out=out) for a in argv]
    with pytest.raises(SystemExit) as stop:
        status = main(args)
        raise SystemExit(status)
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and err.startswith("ld19"), err
    assert list(out.iterdir()) == []


def test_end_to_end_in_a_process(capture: Path, tmp_path: Path) -> None:
    for argv in (["emulate", "--seconds", "nan"], ["export", str(capture), str(tmp_path / "X"), "--angle-min", "inf"]):
        run = subprocess.run([sys.executable, "-m", "ld19", *argv], capture_output=True, text=True, timeout=120)
        assert run.returncode == 2 and run.stdout == "" and run.stderr.count("\n") == 1, run
    assert list(tmp_path.iterdir()) == []
