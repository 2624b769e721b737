"""``ld19 record`` never loses what it has (issue 24, findings 2 and 3): the log is written at the user's path,
created exclusively, handed to the operating system at least once a second, kept and truthfully reported when the
disk fills, readable after ``kill -KILL``; an old file given with ``--force`` stays until the new one has data."""

from __future__ import annotations

import errno
import io
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

import ld19.io.logs
import ld19.io.serial
from ld19.apps.cli import hardware, main
from ld19.io.pty import PtyLidar
from ld19.io.salvage import GoodChunks
from ld19.sim import VirtualLD19, room

DEADLINE = 60.0  # s: generous; only reached when something is broken
READ = 470  # bytes the fake port returns per read
HEADER = 16 + len("LD19")  # an ld19 log's header and model name (ld19.io.logs)
RECORD = 20  # a format-2 record's header: host time, wall time, length


class FakePort:
    """A serial port that returns the virtual LD19's bytes, ``READ`` at a time, each read taking ``step`` s of a
    fake clock; ``on_read(now)`` is called before each read returns."""

    def __init__(self, step: float = 0.3, silent: bool = False) -> None:
        self.data = VirtualLD19(room("default"), seed=5).advance(3.0)
        self.clock, self.step, self.silent, self.reads, self.on_read = 0.0, step, silent, 0, None
        self.in_waiting = 0

    def read(self, n: int) -> bytes:
        self.clock += self.step
        if self.on_read is not None:
            self.on_read(self.clock)
        if self.silent:
            return b""
        k = self.reads % (len(self.data) // READ)
        self.reads += 1
        return self.data[k * READ : (k + 1) * READ]

    def close(self) -> None:
        pass


def fake_port(monkeypatch: pytest.MonkeyPatch, port: FakePort) -> None:
    """``ld19 record`` reads ``port`` and tells time by its fake clock."""
    monkeypatch.setattr(ld19.io.serial, "open_serial", lambda *a, **k: port)
    clock = SimpleNamespace(monotonic=lambda: port.clock, time=lambda: 1.7e9 + port.clock)
    monkeypatch.setattr(hardware, "time", clock)


class FullDisk(io.RawIOBase):
    """A file on a disk with ``room`` bytes free: it writes what fits, then fails with ENOSPC, as a disk does."""

    def __init__(self, path: Any, mode: str, room: int) -> None:
        self.file, self.room = io.FileIO(path, mode.replace("b", "")), room

    def writable(self) -> bool:
        return True

    def write(self, b: Any) -> int:
        if self.room <= 0:
            raise OSError(errno.ENOSPC, "No space left on device")
        n = min(self.room, len(b))
        self.room -= self.file.write(bytes(b)[:n]) or 0
        return n

    def fileno(self) -> int:
        return self.file.fileno()

    def close(self) -> None:
        self.file.close()
        super().close()


def test_a_full_disk_keeps_the_log_and_says_what_it_holds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.ld19"
    fake_port(monkeypatch, FakePort())
    room = 20000

    def full_disk_open(path: Any, mode: str = "r", *args: Any) -> Any:  # reading goes to the real file
        return open(path, mode, *args) if "r" in mode else io.BufferedWriter(FullDisk(path, mode, room))

    monkeypatch.setattr(ld19.io.logs, "open", full_disk_open, raising=False)
    assert main(["record", "/dev/ttyFAKE", str(out), "--seconds", "600"]) == 2
    err = capsys.readouterr().err
    assert "went away" not in err and "Traceback" not in err, err  # a write error is not a lost port
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"ld19: cannot write {out}: No space left on device; recording stopped, {out} keeps"), err
    good = GoodChunks(out)
    data = b"".join(c.data for c in good)
    assert good.records > 0 and HEADER + good.records * (RECORD + READ) <= room
    assert f"keeps the first {good.records} reads ({len(data)} bytes)" in last, last
    assert out.stat().st_size == room  # everything the disk took is still there
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.ld19"]


def test_the_log_is_on_disk_within_a_second_of_each_read(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.ld19"
    port = FakePort(step=0.3)
    fake_port(monkeypatch, port)
    returned: list[tuple[float, int]] = []  # (fake time a read returned, log bytes up to and including it)
    late: list[str] = []

    def check(now: float) -> None:
        due = max((size for t, size in returned if t <= now - 1.0), default=0)
        on_disk = out.stat().st_size if out.exists() else 0
        if on_disk < due:
            late.append(f"at {now:.1f} s: {on_disk} bytes at {out}, {due} due")
        returned.append((now, HEADER + (port.reads + 1) * (RECORD + READ)))

    port.on_read = check
    assert main(["record", "/dev/ttyFAKE", str(out), "--seconds", "9"]) == 0
    assert port.reads >= 25 and not late, late
    assert len(b"".join(c.data for c in GoodChunks(out))) == port.reads * READ
    capsys.readouterr()


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "ld19", *args]


def wait_for(pred: Any, what: str) -> None:
    end = time.monotonic() + DEADLINE
    while not pred():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        time.sleep(0.01)


def test_kill_minus_kill_leaves_the_recording_at_the_users_path(tmp_path: Path) -> None:
    out = tmp_path / "run.ld19"
    with PtyLidar(VirtualLD19(room("default"), seed=2)) as pty:
        proc = subprocess.Popen(cli("record", pty.path, str(out)), stderr=subprocess.PIPE, text=True)
        try:
            wait_for(lambda: any(p.stat().st_size > 20000 for p in tmp_path.iterdir()), "the log to grow")
            seen = max(p.stat().st_size for p in tmp_path.iterdir())
            proc.send_signal(signal.SIGKILL)
            proc.communicate(timeout=DEADLINE)
        finally:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.ld19"]  # no hidden partial file
    good = GoodChunks(out)
    kept = sum(len(c.data) for c in good)
    assert kept > 10000 and HEADER + (good.records + 1) * RECORD + kept + (1 << 16) >= seen  # one cut record at most
    assert main(["replay", str(out)]) == 0


def test_a_second_recorder_to_the_same_path_is_refused_at_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.ld19"
    with PtyLidar(VirtualLD19(room("default"), seed=3)) as pty, PtyLidar(VirtualLD19(room("default"))) as other:
        first = subprocess.Popen(cli("record", pty.path, str(out)), stderr=subprocess.PIPE, text=True)
        try:
            wait_for(lambda: any(tmp_path.iterdir()), "the first recorder to create its log")
            assert main(["record", other.path, str(out), "--seconds", "0.5"]) == 2  # another sensor, one name
            err = capsys.readouterr().err
            assert err == f"ld19: {out} exists already: pass --force to overwrite it, or pick another name\n", err
            wait_for(lambda: out.exists() and out.stat().st_size > 5000, "the first recording to grow")
            first.send_signal(signal.SIGTERM)
            _, first_err = first.communicate(timeout=DEADLINE)
        finally:
            first.kill()
    assert first.returncode == 0, first_err
    written = int(next(line for line in first_err.splitlines() if line.startswith("wrote ")).split()[1])
    assert written > 5000 and sum(len(c.data) for c in GoodChunks(out)) == written  # the first one's, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.ld19"]


def test_force_keeps_the_old_file_until_the_new_one_has_data(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.ld19"
    out.write_bytes(b"precious")
    silent = FakePort(silent=True)
    fake_port(monkeypatch, silent)
    seen: list[bytes] = []
    silent.on_read = lambda now: seen.append(out.read_bytes())
    assert main(["record", "/dev/ttyFAKE", str(out), "--seconds", "3", "--force"]) == 0
    assert "read nothing" in capsys.readouterr().err
    assert set(seen) == {b"precious"} and out.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.ld19"]

    talking = FakePort()
    fake_port(monkeypatch, talking)
    assert main(["record", "/dev/ttyFAKE", str(out), "--seconds", "3", "--force"]) == 0
    assert f"wrote {talking.reads * READ} bytes" in capsys.readouterr().err
    assert len(b"".join(c.data for c in GoodChunks(out))) == talking.reads * READ
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.ld19"]
