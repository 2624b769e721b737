"""The README's programs, run exactly as written: the robot program on the virtual LD19's pty."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, room

README = Path(__file__).resolve().parents[1] / "README.md"


def block_after(marker: str) -> str:
    """The fenced code block that follows ``<!-- marker -->`` in the README."""
    text = README.read_text()
    match = re.search(rf"<!-- {re.escape(marker)} -->\s*```\w*\n(.*?)```", text, re.S)
    assert match, f"README.md has no code block after <!-- {marker} -->"
    return match.group(1)


def test_the_robot_program_drives_on_the_virtual_ld19_and_stops_the_base(tmp_path: Path) -> None:
    program = tmp_path / "robot.py"
    program.write_text(block_after("robot-program"))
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


def test_the_robot_program_stops_the_base_when_the_port_is_wrong(tmp_path: Path) -> None:
    program = tmp_path / "robot.py"
    program.write_text(block_after("robot-program"))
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
    assert lines[0].startswith(f"no lidar: no such serial port: {tmp_path / 'ttyNONE'} does not exist")
    assert lines[1] == "min_intensity=300 is out of range: expected 0..255"
