"""The README's programs (and those the site took from it), run exactly as written: the robot programs (blocking
and asyncio) on the virtual LD19's pty."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, room

ROOT = Path(__file__).resolve().parents[1]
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
    assert len(drives) == len(lines) >= 10  # a command per revolution (10 Hz) for 1.5 s, then the stop
    assert lines[-1] == "drive +0.00 m/s +0.00 rad/s"  # the base is stopped on exit
    assert any(not line.startswith("drive +0.00 m/s +0.00") for line in drives)  # and it did drive


@ROBOT_PROGRAMS
def test_the_robot_program_stops_the_base_when_the_port_is_wrong(tmp_path: Path, marker: str) -> None:
    program = tmp_path / "robot.py"
    program.write_text(block_after(marker))
    run = subprocess.run(
        [sys.executable, str(program), str(tmp_path / "ttyNONE"), "1"], capture_output=True, text=True, timeout=60
    )
    assert run.returncode != 0
    assert "PortNotFoundError" in run.stderr and "does not exist" in run.stderr
    assert run.stdout.splitlines() == ["drive +0.00 m/s +0.00 rad/s"]


def test_the_configuration_and_errors_program_names_what_is_wrong(tmp_path: Path) -> None:
    program = tmp_path / "config.py"
    program.write_text(block_after("config-and-errors"))
    run = subprocess.run(
        [sys.executable, str(program), str(tmp_path / "ttyNONE")], capture_output=True, text=True, timeout=60
    )
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0].startswith(f"no lidar: serial port {tmp_path / 'ttyNONE'} does not exist")
    assert lines[1] == "min_intensity=300 is out of range: expected 0..255"
