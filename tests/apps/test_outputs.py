"""One output rule for every command that writes (issues 23 and 24): an existing output is refused without
``--force`` (one line, status 2, the file untouched) and replaced with it; outputs are published exclusively, so of
two writers to one name the second is refused; a damaged log header is a damaged log; a file with no lidar data is
one clear error."""

from __future__ import annotations

import argparse
import re
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

import ld19.apps.evaluate
from ld19.apps.cli import build_parser, main
from ld19.apps.cli.safety import safe_output
from ld19.errors import OutputExistsError
from ld19.io.logs import LogFormatError, read_log
from ld19.io.pty import PtyLidar
from ld19.protocol import LOG_MAGIC
from ld19.sim import VirtualLD19, room

PRECIOUS = b"precious: never overwritten without --force"


@pytest.fixture(scope="module")
def tty() -> Iterator[str]:
    with PtyLidar(VirtualLD19(room("default"), seed=1)) as pty:
        yield pty.path


# -- the command table -------------------------------------------------------------------------------------------
#: An output option's help says what it writes ("... to write", "... to create", "write ... to this file") or the
#: option is named out, output or json: that is how the walk below finds a new command's outputs.
WRITES = re.compile(r"\bto (write|create)\b|\bwrite .* to this file\b")
#: Paths a command creates that hold no data, and why they are outside the rule.
NOT_OUTPUTS = {("emulate", "link"): "a symlink to the pseudo-terminal, removed at exit; it never replaces a file"}


def output_options() -> set[tuple[str, str]]:
    """(command, option) of every output option in the ``ld19`` command table."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    found = set()
    for name, command in sub.choices.items():
        command.format_help()  # adds its options (they are added on first use)
        for action in command._actions:
            if action.dest in ("out", "output", "json") or WRITES.search(action.help or ""):
                found.add((name, action.dest))
    return found


def force_options() -> set[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {name for name, p in sub.choices.items() if p.format_help() and "--force" in p._option_string_actions}


#: How each output is tried: (argv, the output's path), given the test's directory, a good log and a serial port.
Invocation = Callable[[Path, Path, str], tuple[list[str], Path]]


def _convert(tmp: Path, log: Path, tty: str) -> tuple[list[str], Path]:
    (tmp / "r0").mkdir(exist_ok=True)
    shutil.copy(log, tmp / "r0" / "log0.ld19")
    return ["convert", str(tmp / "r0" / "log0.ld19"), "--out", str(tmp / "out")], tmp / "out/scans/r0/log0.parquet"


INVOCATIONS: dict[tuple[str, str], Invocation] = {
    ("demo", "out"): lambda t, log, tty: (["demo", "--seconds", "1", "--out", str(t / "d.png")], t / "d.png"),
    ("demo", "json"): lambda t, log, tty: (
        ["demo", "--seconds", "1", "--out", str(t / "j.png"), "--json", str(t / "d.json")],
        t / "d.json",
    ),
    ("evaluate", "json"): lambda t, log, tty: (["evaluate", "--rooms", "0", "--json", str(t / "e.json")], t / "e.json"),
    ("record", "file"): lambda t, log, tty: (["record", tty, str(t / "r.ld19"), "--seconds", "0.5"], t / "r.ld19"),
    ("plot", "out"): lambda t, log, tty: (["plot", str(log), "--out", str(t / "p.png")], t / "p.png"),
    ("export", "out"): lambda t, log, tty: (["export", str(log), str(t / "bag")], t / "bag"),
    ("convert", "out"): _convert,
}


def test_every_output_option_is_tried_below() -> None:
    outputs = output_options()
    assert set(NOT_OUTPUTS) <= outputs  # the exemptions still exist
    assert outputs - set(NOT_OUTPUTS) == set(INVOCATIONS), "a command writes an output that no test tries"
    assert {command for command, _ in INVOCATIONS} <= force_options(), "every writing command takes --force"


@pytest.mark.parametrize("output", sorted(INVOCATIONS), ids="-".join)
def test_an_existing_output_is_refused_without_force_and_replaced_with_it(
    output: tuple[str, str],
    good_log: Path,
    tty: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(ld19.apps.evaluate, "SCENARIOS", ())  # evaluate --rooms 0 then runs nothing: seconds
    argv, target = INVOCATIONS[output](tmp_path, good_log, tty)
    target.parent.mkdir(parents=True, exist_ok=True)
    directory = output == ("export", "out")
    if directory:
        target.mkdir()
        (target / "mine").write_bytes(PRECIOUS)
    else:
        target.write_bytes(PRECIOUS)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err == f"ld19: {target} exists already: pass --force to overwrite it, or pick another name\n", err
    assert (target / "mine" if directory else target).read_bytes() == PRECIOUS
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before  # nothing else written either
    assert main([*argv, "--force"]) == 0, capsys.readouterr().err
    capsys.readouterr()
    if directory:
        assert not (target / "mine").exists() and (target / "metadata.yaml").is_file()
    else:
        assert target.stat().st_size > 0 and PRECIOUS not in target.read_bytes()
    assert not [p for p in tmp_path.rglob(".*") if "partial" in p.name or p.name.endswith(".tmp")]  # none left


# -- exclusive publish -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("directory", [False, True], ids=["file", "directory"])
def test_of_two_writers_to_one_name_the_second_is_refused(tmp_path: Path, directory: bool) -> None:
    """The other writer finishes while this one is still writing: this one's publish is refused, the other's
    output stays (the old rule checked at the start and replaced at the end)."""
    target = tmp_path / ("bag" if directory else "scan.png")
    writer = safe_output(target, directory=True) if directory else safe_output(target)
    with pytest.raises(OutputExistsError, match="exists already"), writer as tmp:
        if directory:
            tmp.mkdir()
            (tmp / "ours").write_bytes(b"ours")
            target.mkdir()
            (target / "theirs").write_bytes(b"theirs")
        else:
            tmp.write_bytes(b"ours")
            target.write_bytes(b"theirs")
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]
    assert (target / "theirs" if directory else target).read_bytes() == b"theirs"


# -- a damaged header --------------------------------------------------------------------------------------------
def flips(path: Path) -> Iterator[tuple[int, bytes]]:
    data = path.read_bytes()
    for bit in range(8 * len(LOG_MAGIC)):
        yield bit, data[: bit // 8] + bytes([data[bit // 8] ^ (1 << bit % 8)]) + data[bit // 8 + 1 :]


def test_every_single_bit_flip_of_the_header_is_a_damaged_log(good_log: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.ld19"
    for bit, data in flips(good_log):
        bad.write_bytes(data)
        with pytest.raises(LogFormatError, match="damaged ld19 log header") as caught:
            list(read_log(bad))
        assert f"{bad}: " in str(caught.value) and "1 bits" in str(caught.value), bit


def test_a_flipped_header_bit_fails_replay_strict_and_export(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.ld19"
    for bit, data in list(flips(good_log))[::9]:  # the commands on a sample of the flips (all of them: above)
        bad.write_bytes(data)
        assert main(["replay", str(bad), "--strict"]) == 2, bit
        err = capsys.readouterr().err
        assert err.startswith(f"ld19: {bad}: damaged ld19 log header") and err.count("\n") == 1, err
        assert main(["export", str(bad), str(tmp_path / "bag"), "--clock", "wall"]) == 2, bit
        err = capsys.readouterr().err.splitlines()[-1]
        assert err.startswith(f"ld19: {bad}: damaged ld19 log header"), err
        assert not (tmp_path / "bag").exists()  # no bag stamped from the file's modification time


# -- no lidar data -----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("content", [b"", b"print('not a lidar')\n" * 200], ids=["empty", "script"])
@pytest.mark.parametrize("command", ["replay", "plot", "export", "convert"])
def test_a_file_with_no_lidar_data_is_one_clear_error(
    tmp_path: Path, command: str, content: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "r0").mkdir()
    path = tmp_path / "r0" / "script.py"
    path.write_bytes(content)
    out = str(tmp_path / "out")
    extra = {"plot": ["--out", out + ".png"], "export": [out], "convert": ["--out", out]}.get(command, [])
    assert main([command, str(path), *extra]) == 2
    err = capsys.readouterr().err.splitlines()[-1]
    assert err == f"ld19: {path} holds no LD19-family packets ({len(content)} bytes read): it is no log or capture " + (
        "of an LD19-family lidar"
    ), err
    scans = tmp_path / "out" / "scans"  # convert: its summary says why the log has no scans file
    assert not list(scans.rglob("*.parquet")) if command == "convert" else not Path(out).exists()


def test_a_failed_reconversion_keeps_the_earlier_file_in_the_summary(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import pyarrow.parquet as pq

    argv, scans = _convert(tmp_path, good_log, "")
    assert main(argv) == 0
    earlier = scans.read_bytes()
    log = tmp_path / "r0" / "log0.ld19"
    log.write_bytes(b"LD19LOG\x01" + log.read_bytes()[8:])  # the log is damaged since: its re-run reads nothing
    assert main([*argv, "--force"]) == 2
    assert capsys.readouterr().err.splitlines()[-1].startswith(f"ld19: {log}: damaged ld19 log header")
    assert scans.read_bytes() == earlier
    (row,) = pq.read_table(tmp_path / "out" / "summary.parquet").to_pylist()
    assert row["output"] == "scans/r0/log0.parquet" and "scans/r0/log0.parquet is an earlier run's file" in row["error"]


def test_the_summary_covers_every_scans_file_on_disk(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A run interrupted before its summary (or one whose summary another run overwrote) leaves a scans file no row
    names: the next run's summary rebuilds its row from the file."""
    import pyarrow.parquet as pq

    argv, scans = _convert(tmp_path, good_log, "")
    assert main(argv) == 0
    first = pq.read_table(tmp_path / "out" / "summary.parquet").to_pylist()[0]
    (tmp_path / "out" / "summary.parquet").unlink()  # as if the run had been killed before writing it
    (tmp_path / "r1").mkdir()
    shutil.copy(good_log, tmp_path / "r1" / "log1.ld19")
    assert main(["convert", str(tmp_path / "r1" / "log1.ld19"), "--out", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    rows = {row["robot"]: row for row in pq.read_table(tmp_path / "out" / "summary.parquet").to_pylist()}
    assert set(rows) == {"r0", "r1"} and rows["r1"]["error"] is None
    rebuilt = rows["r0"]
    assert rebuilt["output"] == "scans/r0/log0.parquet" and "rebuilt from the file" in rebuilt["error"]
    assert rebuilt["scans"] == pq.ParquetFile(scans).metadata.num_rows == first["scans"] > 0
    assert (rebuilt["first_stamp"], rebuilt["last_stamp"], rebuilt["model"], rebuilt["clock"]) == (
        first["first_stamp"],
        first["last_stamp"],
        first["model"],
        first["clock"],
    )
    assert rebuilt["duration"] == pytest.approx(first["duration"], abs=1e-9)
    assert rebuilt["source"] == first["source"]
