"""The ld19 command: help everywhere, replay/plot of logs, demo, errors as one clear line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ld19.apps.cli import build_parser, main
from ld19.io import LogWriter
from ld19.sim import VirtualLD19, room
from support.raw_pty import raw_pty

COMMANDS = [
    "demo",
    "evaluate",
    "scan",
    "record",
    "replay",
    "plot",
    "emulate",
    "motor",
    "export",
    "serve",
    "view",
    "convert",
]


@pytest.fixture(scope="module")
def capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cli") / "capture.bin"
    path.write_bytes(VirtualLD19(room("default"), bit_error_rate=2e-5, seed=3).advance(3.0))
    return path


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main([command, "--help"])
    assert exit_.value.code == 0
    assert "usage: ld19 " + command in capsys.readouterr().out


def test_python_dash_m_works_the_same() -> None:
    out = subprocess.run([sys.executable, "-m", "ld19", "--help"], capture_output=True, text=True, check=True)
    assert all(c in out.stdout for c in COMMANDS)
    assert set(build_parser()._subparsers._group_actions[0].choices) == set(COMMANDS)  # type: ignore[union-attr]


def test_replay_raw_capture(capture: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(capture)]) == 0
    out = capsys.readouterr().out
    assert f"{capture}: 52875 bytes, " in out  # 3 s of LD19: 1125 packets of 47 bytes
    assert "complete scans" in out and "median 10.00 Hz" in out


def test_replay_ld19_log_with_times(tmp_path: Path, capture: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = capture.read_bytes()
    log = tmp_path / "a.ld19"
    with LogWriter(log) as w:
        for k in range(0, len(data), 470):
            w.write(data[k : k + 470], 1000.0 + k / 17625)
    assert main(["replay", str(log), "-v"]) == 0
    out = capsys.readouterr().out
    assert "scan     1" in out and "complete" in out


def test_plot_writes_a_png(tmp_path: Path, capture: Path) -> None:
    out = tmp_path / "scan.png"
    assert main(["plot", str(capture), "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_demo_writes_png_and_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png, js = tmp_path / "demo.png", tmp_path / "demo.json"
    assert main(["demo", "--seconds", "3", "--out", str(png), "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "collisions 0" in out and "scans " in out
    assert png.read_bytes()[:4] == b"\x89PNG" and js.stat().st_size > 0


def test_demo_drives_goto_to_its_goal_and_stops(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png, js = tmp_path / "goto.png", tmp_path / "goto.json"
    assert main(["demo", "--behaviour", "goto", "--goal", "1.5,0.5", "--out", str(png), "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "collisions 0" in out and "goal (1.5, 0.5) m: reached at " in out
    summary = json.loads(js.read_text())
    assert summary["behaviour"] == "goto" and summary["goal_xy"] == [1.5, 0.5] and summary["goal_reached"]
    assert summary["seconds"] < 60 and summary["goal_distance_final_m"] <= 0.2  # ended there, not at --seconds
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    ("argv", "error"),
    [
        (["demo", "--behaviour", "goto"], "--behaviour goto steers to a goal: give --goal X,Y (m)"),
        (["demo", "--goal", "1,2"], "--goal 1,2: --behaviour avoid takes no goal"),
        (["demo", "--behaviour", "follow", "--goal=-1,0.5"], "--goal -1,0.5: --behaviour follow takes no goal"),
        (["emulate", "--drive", "goto"], "--drive goto steers to a goal: give --goal X,Y (m)"),
        (["emulate", "--goal", "1,2"], "--goal 1,2: it needs --drive goto"),
        (["emulate", "--drive", "path:p.txt", "--goal", "1,2"], "--goal 1,2: --drive path:p.txt takes no goal"),
    ],
)
def test_a_goal_that_does_not_fit_the_behaviour_is_one_line(
    argv: list[str], error: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([*argv, "--out" if argv[0] == "demo" else "--link", str(tmp_path / "x")]) == 2
    assert capsys.readouterr() == ("", f"ld19: {error}\n")
    assert not list(tmp_path.iterdir())  # refused before anything is written or opened


@pytest.mark.parametrize(
    ("text", "error"),
    [
        ("1", "'1': expected X,Y, two numbers in m"),
        ("1,2,3", "'1,2,3': expected X,Y, two numbers in m"),
        ("1;2", "'1;2': expected X,Y, two numbers in m"),
        ("", "'': expected X,Y, two numbers in m"),
        ("a,b", "'a': expected a number from -10000 to 10000 m"),
        ("1,nan", "'nan': expected a number from -10000 to 10000 m"),
        ("inf,0", "'inf': expected a number from -10000 to 10000 m"),
        ("0,2e4", "'2e4': expected a number from -10000 to 10000 m"),
    ],
)
def test_goal_is_two_numbers_within_its_limits(text: str, error: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["demo", "--behaviour", "goto", f"--goal={text}"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and f"argument --goal: {error}" in err
    assert build_parser().parse_args(["demo", "--goal=-1.5, 2e-1"]).goal == (-1.5, 0.2)


def test_evaluate_takes_a_family() -> None:
    parser = build_parser()
    assert parser.parse_args(["evaluate"]).family == "seed"
    assert parser.parse_args(["evaluate", "--family", "both"]).family == "both"
    with pytest.raises(SystemExit):
        parser.parse_args(["evaluate", "--family", "best"])


def test_errors_are_one_clear_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(tmp_path / "missing.bin")]) == 2
    assert "ld19: " in capsys.readouterr().err
    assert main(["scan", str(tmp_path / "ttyNONE"), "--seconds", "1"]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and err.count("\n") == 1


def test_model_names_as_users_type_them(capture: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(capture), "--model", "ldrobot_ld19"]) == 0
    assert "median 10.00 Hz" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_:
        main(["replay", str(capture), "--model", "LD99"])
    assert exit_.value.code == 2
    assert "unknown lidar model 'LD99': expected one of LD06, LD19, STL-19P" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "what", "sent"),
    [
        (["start"], "start", "54 A0 04 00 00 00 00 5E"),
        (["stop", "--model", "LDROBOT-LD14P"], "stop", "54 A1 04 00 00 00 00 4A"),
        (["hz", "6"], "hz 6", "54 A2 04 70 08 00 00 A1"),  # 6 Hz = 2160 deg/s
    ],
)
def test_motor_sends_the_frame_to_the_port(
    argv: list[str], what: str, sent: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with raw_pty() as (path, read):
        assert main(["motor", path, *argv]) == 0
        assert read(0.3) == bytes.fromhex(sent)  # the bytes seen on the other end of the line
    assert capsys.readouterr().out == f"sent {what} to the LD14P on {path}: {sent}\n"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["start", "--model", "LD19"], "the LD19 takes no commands on its UART: its rotation speed is set by a PWM"),
        (["hz", "10", "--model", "stl27l"], "the STL-27L takes no commands on its UART"),
        (["start", "--model", "LD14"], "no command frames are published for the LD14"),
        (["hz"], "`motor PORT hz N` takes the rate N in Hz"),
        (["stop", "3"], "`start` and `stop` take no value"),
        (["hz", "9"], "hz=9 is outside the LD14P's rotation range 2-8 Hz"),
    ],
)
def test_motor_refuses_with_one_clear_line(argv: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    with raw_pty() as (path, read):
        assert main(["motor", path, *argv]) == 2
        assert read(0.1) == b""  # nothing was sent
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_an_explicit_model_overrides_the_one_a_log_names(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--model LD19`` is a request like any other: it is not mistaken for "not given" (the default)."""
    log = tmp_path / "stl.ld19"
    sensor = VirtualLD19(room("default"), model="STL-27L", keep_truth=False)
    with LogWriter(log, model="STL-27L") as writer:
        for k in range(10):
            writer.write(sensor.advance(0.1), host_time=0.1 * (k + 1))
    outputs = {}
    for given in ([], ["--model", "STL-27L"], ["--model", "LD19"]):
        assert main(["replay", str(log), *given]) == 0
        outputs[" ".join(given)] = capsys.readouterr().out
    assert outputs[""] == outputs["--model STL-27L"]  # the log's own model by default
    assert " 0 impossible packets rejected" in outputs[""]
    assert outputs["--model LD19"] != outputs[""]  # decoded as an LD19 (another sample rate: other scans)


def test_import_and_top_level_help_load_no_numpy() -> None:
    code = (
        "import sys, contextlib, io\n"
        "import ld19.apps.cli\n"
        "assert 'numpy' not in sys.modules, 'import ld19.apps.cli loaded numpy'\n"
        "with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.suppress(SystemExit):\n"
        "    ld19.apps.cli.main(['--help'])\n"
        "assert 'convert' in out.getvalue()\n"
        "assert 'numpy' not in sys.modules, 'ld19 --help loaded numpy'\n"
        "ld19.apps.cli.build_parser().parse_args(['replay', 'x.bin'])\n"  # a command's options load its registries
        "assert 'numpy' in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


@pytest.mark.parametrize("command", ["demo", "emulate", "serve", "view", "export"])
def test_names_come_from_the_registries(command: str) -> None:
    from behaviours.registry import BEHAVIOUR_NAMES
    from ld19 import MODELS
    from ld19.sim import ROOMS

    sub = build_parser()._subparsers._group_actions[0].choices[command]  # type: ignore[union-attr]
    text = " ".join(sub.format_help().split())  # (a command's options are added on first use)
    options = {a.dest: a for a in sub._actions}
    if "model" in options:
        assert f"sensor model: {', '.join(MODELS)} " in text
    if "room" in options:
        assert options["room"].choices == list(ROOMS)
    if "behaviour" in options:
        assert options["behaviour"].choices == list(BEHAVIOUR_NAMES)
    if command == "emulate":
        assert options["drive"].metavar == "|".join((*BEHAVIOUR_NAMES, "path:FILE"))
    assert {"room", "behaviour"} & set(options)
