"""``ld19 emulate --drive``: the robot the virtual LD19 sits on moves, so the bytes a program reads change.

The command runs as a user runs it (a subprocess on a pty); the test reads the pty with pyserial and ld19.Stream,
and the poses the command prints. Waits are on counts (scans read, poses printed) with generous deadlines."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import serial

import ld19
from ld19.sim import room
from ld19.sim.drive import DrivenLD19, parse_drive
from ld19.sim.drive import Path as DrivePath

POSE = re.compile(r"t=(\S+) s pose x=(\S+) m y=(\S+) m yaw=(\S+) deg")


@pytest.mark.slow
def test_emulate_drive_avoid_moves_the_robot_and_the_scans() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "ld19", "emulate", "--drive", "avoid", "--seconds", "60"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    poses: list[tuple[float, float, float]] = []
    try:
        assert proc.stdout is not None and proc.stderr is not None
        path = proc.stdout.readline().strip()
        err = proc.stderr
        threading.Thread(target=lambda: [_pose(line, poses) for line in err], daemon=True).start()
        stream = ld19.Stream()
        scans: list[ld19.LaserScan] = []
        deadline = time.monotonic() + 60
        with serial.Serial(path, 230400, timeout=0.1) as port:
            while len(scans) < 40 or len(poses) < 3:  # 4 s of scans, 3 poses printed
                assert time.monotonic() < deadline, f"{len(scans)} scans and {len(poses)} poses within 60 s"
                scans += [s.to_laserscan() for s in stream.feed(port.read(4096))]
    finally:
        proc.terminate()
        proc.wait(10)
    (x0, y0, _), (x1, y1, _) = poses[0], poses[-1]
    assert math.hypot(x1 - x0, y1 - y0) > 0.1  # avoid drives on (0.2 m/s) in the default room's clear start
    first, last = scans[0].ranges, scans[-1].ranges
    both = np.isfinite(first) & np.isfinite(last)
    assert both.sum() > 200
    # the room seen from elsewhere: far more change than the sensor's 1 cm noise
    assert float(np.median(np.abs(first[both] - last[both]))) > 0.05


def _pose(line: str, out: list[tuple[float, float, float]]) -> None:
    if m := POSE.search(line):
        out.append((float(m[2]), float(m[3]), math.radians(float(m[4]))))


def test_a_still_emulator_and_a_driven_one_differ_only_by_the_motion() -> None:
    """Sans-I/O, in device time: same seed, same room; the driven robot's scans change, the still one's do not."""
    driven = DrivenLD19(room("default"), "avoid", keep_truth=False)
    still = ld19.sim.VirtualLD19(room("default"), keep_truth=False)
    streams = ld19.Stream(), ld19.Stream()
    got: tuple[list[ld19.Scan], list[ld19.Scan]] = ([], [])
    for _ in range(60):  # 3 s
        for sensor, stream, out in zip((driven, still), streams, got, strict=True):
            out += stream.feed(sensor.advance(0.05))
    assert driven.scans_seen >= 25 and driven.robot_pose[0] > 0.2  # it reacted to its scans, and drove forward
    assert still.pose == room("default").start_pose
    for scans, moved in zip(got, (True, False), strict=True):
        a, b = scans[0].to_laserscan().ranges, scans[-1].to_laserscan().ranges
        ok = np.isfinite(a) & np.isfinite(b)
        assert (float(np.median(np.abs(a[ok] - b[ok]))) > 0.05) is moved


def test_a_path_file_is_followed_exactly(tmp_path: Path) -> None:
    file = tmp_path / "path.txt"
    file.write_text("# time_s x_m y_m yaw_rad\n0 0 0 0\n2, 1.0, 0.5, 1.5708\n")
    drive = parse_drive(f"path:{file}")
    assert isinstance(drive, DrivePath)
    sensor = DrivenLD19(room("default"), drive, keep_truth=False)
    sensor.advance(1.0)
    assert sensor.robot_pose == pytest.approx((0.5, 0.25, 0.7854), abs=1e-6)
    sensor.advance(5.0)
    assert sensor.robot_pose == pytest.approx((1.0, 0.5, 1.5708))  # held at the end
    file.write_text("0 0 0 0\n0 1 1 1\n")
    with pytest.raises(ValueError, match=r"path.txt:2: times must be finite and strictly increasing"):
        parse_drive(f"path:{file}")
    with pytest.raises(ValueError, match="expected one of avoid, follow, guard or path:FILE"):
        parse_drive("wander")
