"""The README's programs (and those the site took from it), run exactly as written: the robot programs (blocking
and asyncio) on the virtual LD19's pty."""

from __future__ import annotations

import os
import random
import re
import select
import subprocess
import sys
import threading
import tty
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, room

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def block_after(marker: str) -> str:
    """The fenced code block that follows ``<!-- marker -->`` in the README or, where it moved, a page of the site."""
    found = [
        match.group(1)
        for page in PAGES
        for match in re.finditer(rf"<!-- {re.escape(marker)} -->\s*```\w*\n(.*?)```", page.read_text(), re.S)
    ]
    assert len(found) == 1, f"{len(found)} code blocks after <!-- {marker} --> in README.md and docs/: expected one"
    return found[0]


#: The README's two robot programs: the blocking one and its asyncio twin (ld19.aio).
ROBOT_PROGRAMS = pytest.mark.parametrize("marker", ["robot-program", "async-robot-program"])


@ROBOT_PROGRAMS
def test_the_robot_program_drives_on_the_virtual_ld19_and_stops_the_base(tmp_path: Path, marker: str) -> None:
    program = tmp_path / "robot.py"
    program.write_text(block_after(marker))
    with PtyLidar(VirtualLD19(room("default"))) as device:
        run = subprocess.run(
            [sys.executable, str(program), device.path, "1.5"], capture_output=True, text=True, timeout=120
        )
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    drives = [line for line in lines if re.fullmatch(r"drive [+-]\d+\.\d\d m/s [+-]\d+\.\d\d rad/s", line)]
    # A command per revolution, then the stop. How many of the 15 revolutions of 1.5 s the program gets to read
    # depends on the machine's load (one, at a load of 7 on 2 cores), so only one is required.
    assert len(drives) == len(lines) >= 2
    assert lines[-1] == "drive +0.00 m/s +0.00 rad/s"  # the base is stopped on exit
    assert any(not line.startswith("drive +0.00 m/s +0.00") for line in drives)  # and it did drive


def _robot_program_on(port: str, tmp_path: Path, marker: str) -> subprocess.CompletedProcess[str]:
    program = tmp_path / "robot.py"
    program.write_text(block_after(marker))
    return subprocess.run([sys.executable, str(program), port, "30"], capture_output=True, text=True, timeout=120)


def _one_line_and_stopped(run: subprocess.CompletedProcess[str], expected: str) -> None:
    """The program failed with one line on stderr, ``lidar: `` and the message ``expected``, and stopped the base."""
    assert run.returncode == 1, run.stderr
    assert run.stderr.count("\n") == 1 and "Traceback" not in run.stderr, run.stderr
    assert re.fullmatch(rf"lidar: {expected}.*\n", run.stderr), run.stderr
    assert run.stdout.splitlines() == ["drive +0.00 m/s +0.00 rad/s"]


@ROBOT_PROGRAMS
def test_the_robot_program_names_a_missing_port_in_one_line(tmp_path: Path, marker: str) -> None:
    run = _robot_program_on(str(tmp_path / "ttyNONE"), tmp_path, marker)
    _one_line_and_stopped(run, r"no such serial port: .*ttyNONE does not exist .*plugged in.*ls /dev/ttyUSB\*")


@ROBOT_PROGRAMS
def test_the_robot_program_says_dev_null_is_not_a_serial_port(tmp_path: Path, marker: str) -> None:
    run = _robot_program_on("/dev/null", tmp_path, marker)
    _one_line_and_stopped(run, r"/dev/null is not a serial port")
    assert "ioctl" not in run.stderr


@contextmanager
def _pty(noise: bool) -> Iterator[str]:
    """A pseudo-terminal's path: silent, or with random bytes (no valid packet) written on it until the end."""
    master, slave = os.openpty()
    tty.setraw(slave)
    stop = threading.Event()

    def write_noise() -> None:
        rng = random.Random(7)
        while not stop.is_set():
            block = bytes(rng.getrandbits(8) for _ in range(512)).replace(b"\x54", b"\x55")  # no header byte
            if select.select([], [master], [], 0.05)[1]:
                os.write(master, block)
            drain = select.select([master], [], [], 0)[0]  # the program writes nothing; keep the pty's echo empty
            if drain:
                os.read(master, 4096)

    writer = threading.Thread(target=write_noise, daemon=True)
    if noise:
        writer.start()
    try:
        yield os.ttyname(slave)
    finally:
        stop.set()
        if noise:
            writer.join(timeout=10)
        os.close(slave)
        os.close(master)


@ROBOT_PROGRAMS
def test_the_robot_program_names_a_silent_port_in_one_line(tmp_path: Path, marker: str) -> None:
    with _pty(noise=False) as port:
        run = _robot_program_on(port, tmp_path, marker)
    _one_line_and_stopped(run, rf"no bytes from {re.escape(port)} in 2 s: is the lidar powered")


@ROBOT_PROGRAMS
def test_the_robot_program_names_a_noisy_port_in_one_line(tmp_path: Path, marker: str) -> None:
    with _pty(noise=True) as port:
        run = _robot_program_on(port, tmp_path, marker)
    _one_line_and_stopped(run, rf"\d+ bytes arrived from {re.escape(port)} at 230400 baud but none formed a valid")


def test_the_configuration_and_errors_program_names_what_is_wrong(tmp_path: Path) -> None:
    program = tmp_path / "config.py"
    program.write_text(block_after("config-and-errors"))
    run = subprocess.run(
        [sys.executable, str(program), str(tmp_path / "ttyNONE")], capture_output=True, text=True, timeout=60
    )
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0].startswith(f"no lidar: no such serial port: {tmp_path / 'ttyNONE'} does not exist")
    assert lines[1] == "min_intensity=300 is out of range: expected 0..255"
