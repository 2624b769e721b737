"""``ld19 emulate``: the port's path comes first and the port is usable from then on (a reader waits for the first
bytes); the virtual LD14P obeys ``ld19 motor`` as the real one does, read back with ``ld19 scan``. Every wait is on
a line or a count, with generous limits."""

from __future__ import annotations

import re
import time
from collections.abc import Iterator

import pytest
import serial

import ld19
from ld19.apps.cli import main
from ld19.commands import decode_commands, encode_command, encode_scan_hz, encode_start, encode_stop
from support.ld19_process import start_ld19

DEADLINE = 60.0


@pytest.fixture
def emulated() -> Iterator[str]:
    """``ld19 emulate --model LD14P`` in a process; yields the path it printed first."""
    proc, path = start_ld19(["emulate", "--model", "LD14P", "--seconds", "300"], DEADLINE)
    try:
        yield path
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=DEADLINE)
        assert proc.returncode == 0 and "Traceback" not in err, err


def test_the_port_printed_first_is_usable_at_once(emulated: str) -> None:
    """Opened the moment its path is printed, the port holds the reader until the simulator streams."""
    got = b""
    with serial.Serial(emulated, 230400, timeout=1.0) as port:
        end = time.monotonic() + DEADLINE
        while len(ld19.scans(got, model="LD14P")) < 3:
            assert time.monotonic() < end, f"{len(got)} bytes in {DEADLINE} s"
            got += port.read(4096)


def rate(path: str, capsys: pytest.CaptureFixture[str]) -> tuple[int, list[float]]:
    """``ld19 scan PATH --model LD14P`` for 2 s: its exit status and the rates (Hz) it printed."""
    status = main(["scan", path, "--model", "LD14P", "--seconds", "2"])
    out = capsys.readouterr().out
    return status, [float(m) for m in re.findall(r"^ *([0-9.]+) Hz", out, re.MULTILINE)]


def until(path: str, capsys: pytest.CaptureFixture[str], done: object) -> tuple[int, list[float]]:
    """Scan again until ``done(status, rates)``: the motor follows a command with a lag."""
    end = time.monotonic() + DEADLINE
    while True:
        status, rates = rate(path, capsys)
        if done(status, rates):  # type: ignore[operator]
            return status, rates
        assert time.monotonic() < end, f"still {status}, {rates[-3:]} after {DEADLINE} s"


@pytest.mark.slow
def test_the_virtual_ld14p_obeys_ld19_motor(emulated: str, capsys: pytest.CaptureFixture[str]) -> None:
    _, rates = until(emulated, capsys, lambda s, r: s == 0 and r)
    assert rates[-1] == pytest.approx(6.0, abs=0.05)  # the LD14P's own rate
    assert main(["motor", emulated, "hz", "4"]) == 0
    until(emulated, capsys, lambda s, r: s == 0 and len(r) >= 2 and abs(r[-1] - 4.0) < 0.05)
    assert main(["motor", emulated, "stop"]) == 0
    status, _ = until(emulated, capsys, lambda s, r: not r)  # no scans: the port falls silent
    assert status == 2  # `ld19 scan` says no bytes came
    assert main(["motor", emulated, "start"]) == 0
    _, rates = until(emulated, capsys, lambda s, r: s == 0 and len(r) >= 2)
    assert rates[-1] == pytest.approx(4.0, abs=0.05)  # started again at the rate it was set to


def test_command_frames_are_found_in_any_chunking() -> None:
    stream = encode_start() + b"\x54\x00junk" + encode_scan_hz(4) + encode_command(0xA1)[:-1] + b"\x00" + encode_stop()
    expected = [(0xA0, 0), (0xA2, 1440), (0xA1, 0)]  # the frame with a wrong CRC is skipped
    for cut in range(len(stream)):
        first, rest = decode_commands(stream[:cut])
        second, left = decode_commands(rest + stream[cut:])
        assert first + second == expected and left == b"", cut
