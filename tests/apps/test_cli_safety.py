"""Regression tests of issue 14: the ld19 command loses no data, refuses to overwrite, reads damaged logs up to the
damage, stops cleanly on SIGTERM/SIGHUP, and turns every user error into one clear line with exit status 2."""

from __future__ import annotations

import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ld19.apps.cli import main
from ld19.apps.cli.safety import stop_on_signals, stops_held
from ld19.io import LogWriter
from ld19.io.logs import LogFormatError, read_log, read_log_bytes
from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, room

DEADLINE = 60.0  # s: generous; only reached when something is broken


def one_error_line(capsys: pytest.CaptureFixture[str], *words: str) -> str:
    err = capsys.readouterr().err
    assert err.startswith("ld19: ") and err.count("\n") == 1, err
    assert "Traceback" not in err and all(w in err for w in words), err
    return err


def wait_for(pred: object, what: str) -> None:
    end = time.monotonic() + DEADLINE
    while not pred():  # type: ignore[operator]
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.01)


# -- damaged logs ------------------------------------------------------------------------------------------------
def truncated(good: Path, tmp_path: Path, size: int = 5000) -> Path:
    cut = tmp_path / "cut.ld19"
    cut.write_bytes(good.read_bytes()[:size])  # `head -c 5000 good.ld19 > t.ld19`
    return cut


def test_replay_of_a_truncated_log_keeps_the_good_records(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cut = truncated(good_log, tmp_path)
    assert main(["replay", str(cut)]) == 0
    captured = capsys.readouterr()
    kept = 10 * 470  # the records before the cut: 10 whole ones
    assert f"{cut}: {kept} bytes, " in captured.out
    assert "read stopped at damage; the 10 good records before it were used" in captured.err
    assert "cut short" in captured.err and "--strict" in captured.err
    assert main(["replay", str(cut), "--strict"]) == 2
    assert f"{cut}: {kept} bytes, " in capsys.readouterr().out  # strict still reports what was good


def test_a_nan_or_infinite_host_time_is_damage_not_a_crash(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for bad in (float("nan"), float("inf")):
        log = tmp_path / "bad.ld19"
        # a format-2 record: host time, wall-clock time, length (ld19.io.logs)
        log.write_bytes(good_log.read_bytes() + struct.pack("<ddI", bad, 1.7e9, 3) + b"\x54\x2c\x00")
        with pytest.raises(
            LogFormatError, match=r"host time (nan|inf), wall time \[1700000000\.0\]; the file is damaged"
        ):
            list(read_log(log))
        assert main(["replay", str(log)]) == 0
        captured = capsys.readouterr()
        assert f"{log}: {len(read_log_bytes(good_log))} bytes" in captured.out
        assert "host time" in captured.err
        assert main(["plot", str(log), "--out", str(tmp_path / "p.png"), "--force"]) == 0
        capsys.readouterr()
    with (
        pytest.raises(
            ValueError, match="host_time=nan must be a finite number of seconds"
        ),  # wall_time: NaN is "unknown"
        LogWriter(tmp_path / "w.ld19") as w,
    ):
        w.write(b"x", float("nan"))


def test_plot_of_a_truncated_log_draws_a_good_scan(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cut = truncated(good_log, tmp_path, 40000)
    out = tmp_path / "cut.png"
    assert main(["plot", str(cut), "--out", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert f"wrote {out}\n" in capsys.readouterr().out
    assert main(["plot", str(cut), "--out", str(tmp_path / "s.png"), "--strict"]) == 2


# -- outputs -----------------------------------------------------------------------------------------------------
def test_plot_reports_the_file_it_wrote_and_refuses_to_overwrite(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["plot", str(good_log), "--out", str(tmp_path / "X")]) == 0
    assert capsys.readouterr().out == f"wrote {tmp_path / 'X.png'}\n"
    assert (tmp_path / "X.png").read_bytes()[:4] == b"\x89PNG" and not (tmp_path / "X").exists()
    assert main(["plot", str(good_log), "--out", str(tmp_path / "X.png")]) == 2
    one_error_line(capsys, "exists already", "--force")
    assert main(["plot", str(good_log), "--out", str(tmp_path / "X.png"), "--force"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["X.png"]  # no temporary file left


@pytest.mark.parametrize("scan", ["9999", "-9999"])
def test_plot_scan_out_of_range(good_log: Path, tmp_path: Path, scan: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", str(good_log), "--scan", scan, "--out", str(tmp_path / "a.png")]) == 2
    one_error_line(capsys, f"--scan {scan}:", "complete scans (pick one of")
    assert not list(tmp_path.iterdir())


def test_plot_negative_scan_counts_from_the_end(good_log: Path, tmp_path: Path) -> None:
    assert main(["plot", str(good_log), "--scan", "-2", "--out", str(tmp_path / "a.png")]) == 0
    assert main(["plot", str(good_log), "--scan", "0", "--out", str(tmp_path / "b.png")]) == 0


@pytest.mark.parametrize("command", ["replay", "plot", "export", "serve"])
def test_a_directory_as_input_is_one_clear_line(
    tmp_path: Path, command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    extra = {"export": [str(tmp_path / "bag")], "serve": ["--port", "0"]}.get(command, [])
    argv = ["serve", "--log", str(tmp_path)] if command == "serve" else [command, str(tmp_path)]
    assert main(argv + extra) == 2
    err = capsys.readouterr().err
    assert err.endswith("Is a directory\n") and err.count("ld19: ") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "bag").exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["plot", "{log}", "--out", "/proc/ld19-test/x.png"],
        ["plot", "{log}", "--out", "{tmp}/no/such/dir/x.png"],
        ["export", "{log}", "/proc/ld19-test-bag"],
        ["emulate", "--link", "{tmp}/no/such/dir/tty", "--seconds", "0"],
        ["record", "{tty}", "{tmp}/no/such/dir/x.ld19", "--seconds", "0"],
    ],
)
def test_an_impossible_output_is_one_clear_line(
    good_log: Path, tmp_path: Path, argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with PtyLidar(VirtualLD19(room("default"), seed=1)) as pty:
        args = [a.format(log=good_log, tmp=tmp_path, tty=pty.path) for a in argv]
        assert main(args) == 2
    one_error_line(capsys)


def test_export_leaves_no_partial_bag(
    good_log: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from ld19.io import ros

    def disk_full(self: object, scan: object) -> None:
        raise OSError(28, "No space left on device")

    bag = tmp_path / "bag"
    with monkeypatch.context() as m:
        m.setattr(ros.BagWriter, "write_laserscan", disk_full)
        assert main(["export", str(good_log), str(bag)]) == 2
    one_error_line(capsys, "No space left on device")
    assert not bag.exists()
    assert main(["export", str(good_log), str(bag)]) == 0  # the re-run works


def test_export_of_a_damaged_log_keeps_the_good_part(
    good_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cut = truncated(good_log, tmp_path, 40000)
    assert main(["export", str(cut), str(tmp_path / "bag")]) == 0
    captured = capsys.readouterr()
    assert "LaserScan on /scan" in captured.out and "read stopped at damage" in captured.err
    assert main(["export", str(cut), str(tmp_path / "bag2"), "--strict"]) == 2
    assert (tmp_path / "bag2").is_dir()  # strict: an error status, but the good scans are still written


@pytest.mark.parametrize(
    "argv",
    [
        ["scan", "/dev/null", "--baud", "0"],
        ["serve", "--virtual", "--port", "70000"],
        ["record", "x", "y", "--baud", "-5"],
    ],
)
def test_impossible_numbers_are_refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "expected a" in err and "Traceback" not in err


# -- record ------------------------------------------------------------------------------------------------------
def test_record_refuses_to_overwrite_without_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run.ld19"
    out.write_bytes(b"precious")
    with PtyLidar(VirtualLD19(room("default"), seed=1)) as pty:
        assert main(["record", pty.path, str(out), "--seconds", "0.3"]) == 2
        one_error_line(capsys, "exists already", "--force")
        assert out.read_bytes() == b"precious"
        assert main(["record", pty.path, str(out), "--seconds", "0.3", "--force"]) == 0
    assert "wrote " in capsys.readouterr().err
    assert out.read_bytes()[:7] == b"LD19LOG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.ld19"]


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "ld19", *args]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_record_stopped_by_a_signal_keeps_every_byte(tmp_path: Path, sig: signal.Signals) -> None:
    out = tmp_path / "run.ld19"
    with PtyLidar(VirtualLD19(room("default"), seed=2)) as pty:
        proc = subprocess.Popen(cli("record", pty.path, str(out)), stderr=subprocess.PIPE, text=True)
        try:
            wait_for(lambda: any(p.stat().st_size > 20000 for p in tmp_path.iterdir()), "the log to grow")
            proc.send_signal(sig)
            _, err = proc.communicate(timeout=DEADLINE)
        finally:
            proc.kill()
    assert proc.returncode == 0, err
    summary = [line for line in err.splitlines() if line.startswith("wrote ")]
    assert len(summary) == 1, err
    written = int(summary[0].split()[1])
    assert written > 10000 and len(read_log_bytes(out)) == written  # nothing lost in a buffer
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.ld19"]


# -- emulate, replay | head --------------------------------------------------------------------------------------
def test_emulate_stopped_by_sigterm_removes_its_link(tmp_path: Path) -> None:
    link = tmp_path / "ttyLD19"
    proc = subprocess.Popen(cli("emulate", "--link", str(link)), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().decode().strip() == str(link)
        assert os.path.islink(link)
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=DEADLINE)
    finally:
        proc.kill()
    assert proc.returncode == 0 and not os.path.lexists(link)


class _Finalized:
    """An object whose finalizer is where the stop signal lands: the garbage collector may run one at any moment."""

    def __del__(self) -> None:
        os.kill(os.getpid(), signal.SIGTERM)  # the handler runs at the finalizer's next instruction
        time.sleep(0.001)


def test_a_stop_signal_that_lands_in_a_finalizer_still_stops(capsys: pytest.CaptureFixture[str]) -> None:
    """Python drops an exception raised in a finalizer (it prints "Exception ignored in ..."): a SIGTERM caught
    there was once lost, and ``ld19 serve`` went on until its --seconds ran out. It is delivered again."""
    end = time.monotonic() + DEADLINE
    with pytest.raises(KeyboardInterrupt, match="SIGTERM"), stop_on_signals():
        _Finalized()  # finalized at once: no name holds it
        while time.monotonic() < end:  # until the signal, delivered again, interrupts the wait
            time.sleep(0.01)
    assert "Exception ignored" not in capsys.readouterr().err


def test_emulate_never_replaces_a_file_that_is_not_a_link(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "notes.txt"
    path.write_text("mine")
    assert main(["emulate", "--link", str(path), "--seconds", "0"]) == 2
    one_error_line(capsys, "exists and is not a symlink")
    assert path.read_text() == "mine"


def test_replay_into_a_closed_pipe_ends_quietly(good_log: Path) -> None:
    """`ld19 replay log -v | head -0`: the reader is gone before anything is written."""
    read, write = os.pipe()
    os.close(read)
    try:
        proc = subprocess.run(
            cli("replay", str(good_log), "-v"), stdout=write, stderr=subprocess.PIPE, timeout=DEADLINE
        )
    finally:
        os.close(write)
    assert proc.returncode == 141 and proc.stderr == b"", proc.stderr


def test_stops_held_while_the_ray_caster_loads_are_delivered_after() -> None:
    # the mechanism that keeps a Ctrl-C from the compiler's runtime while the virtual LD19 loads (view, serve,
    # emulate): inside, the signal waits; as the block ends it is the ordinary KeyboardInterrupt
    reached = []
    with pytest.raises(KeyboardInterrupt), stops_held():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        reached.append("the rest of the block")
    assert reached == ["the rest of the block"]
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())  # the mask as it was
