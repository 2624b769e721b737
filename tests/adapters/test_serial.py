"""The serial adapter through a real tty: the virtual LD19 behind a pseudo-terminal, read with pyserial."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable, Iterator

import pytest

import ld19
from ld19.commands import encode_scan_hz, encode_start, encode_stop
from ld19.errors import LD19TypeError, LD19ValueError
from ld19.io.pty import PtyLidar
from ld19.io.serial import (
    BackgroundLidar,
    Lidar,
    LidarDisconnectedError,
    LidarError,
    NoDataError,
    NoPacketsError,
    PortNotFoundError,
    PortPermissionError,
    send_frame,
)
from ld19.sim import VirtualLD19, room
from support.raw_pty import raw_pty


@pytest.fixture
def device() -> Iterator[PtyLidar]:
    with PtyLidar(VirtualLD19(room("default"), scan_hz=10.0)) as dev:
        yield dev


REVOLUTION_BYTES = 47 * 4500 // 12 // 10  # one turn of the virtual LD19 at 10 Hz: 37.5 packets of 47 bytes


def wait_until(condition: Callable[[], bool], what: str, timeout: float = 60.0) -> None:
    """Wait for ``condition`` (a count or an event, never a span of time), polling, with a generous deadline."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"{what} within {timeout} s"
        time.sleep(0.005)


def complete_scans(lidar: Lidar, n: int, timeout: float = 60.0) -> list[ld19.Scan]:
    out: list[ld19.Scan] = []
    end = time.monotonic() + timeout
    while len(out) < n and time.monotonic() < end:
        out += [s for s in lidar.read_scans() if s.complete]
    return out


def test_scans_from_a_real_tty(device: PtyLidar) -> None:
    with Lidar(device.path) as lidar:
        assert lidar.baudrate == 230400
        scans = complete_scans(lidar, 3)
        assert len(scans) == 3
        for scan in scans:
            assert 9.5 < scan.frequency < 10.5
            assert 420 < len(scan) < 480  # 4500 samples/s at 10 Hz
            assert scan.clock_offset is not None  # stamped with the host clock
            assert scan.valid.mean() > 0.9  # the default room is within range everywhere
        assert lidar.stream.stats.crc_errors == 0
    assert lidar.closed


def test_iterating_and_latest(device: PtyLidar) -> None:
    with Lidar(device.path) as lidar:
        first = next(s for s in lidar if s.complete)
        assert first.complete
        # Four more turns wait in the port: counted as the device writes them, however slowly a loaded machine runs.
        written = device.bytes_written
        wait_until(lambda: device.bytes_written >= written + 4 * REVOLUTION_BYTES, "four turns written")
        newest = lidar.latest()
        # Not the next scan in line (it starts 0.1 s after the first) but a later one: the older ones were skipped.
        # (0.15, not 0.3: a pty hands its reader at most 4 KiB at a time, about 2.3 turns, and latest() stops when
        # nothing is waiting at that instant.)
        assert newest is not None and newest.start_time > first.start_time + 0.15
        # With nothing more arriving, latest() hands back what is left and then None: it never waits for a scan
        # (if it did, the silence would end it with NoDataError after no_data_timeout instead).
        device.set_mode("silent")
        wait_until(lambda: lidar.latest() is None, "latest() returning None on a silent port")


def test_port_missing_is_named(tmp_path: os.PathLike[str]) -> None:
    with pytest.raises(PortNotFoundError, match=r"^no such serial port: .*ttyNOPE does not exist .*plugged in"):
        Lidar(os.path.join(tmp_path, "ttyNOPE"))


def test_permission_denied_is_explained(device: PtyLidar) -> None:
    assert device.slave_path is not None
    os.chmod(device.slave_path, 0)
    if os.geteuid() != 0:
        with pytest.raises(PortPermissionError, match=r"permission denied opening .*dialout"):
            Lidar(device.path)
        return
    # Root opens anything: run the check in a child without the capabilities that bypass file permissions.
    code = textwrap.dedent(
        f"""
        import sys
        from ld19.io.serial import Lidar, PortPermissionError
        try:
            Lidar({device.path!r})
        except PortPermissionError as exc:
            print(exc)
            sys.exit(0)
        sys.exit(1)
        """
    )
    drop = ["setpriv", "--bounding-set=-dac_override,-dac_read_search", "--"]
    out = subprocess.run([*drop, sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert "permission denied opening" in out.stdout and "dialout" in out.stdout


def test_silence_is_reported(device: PtyLidar) -> None:
    device.set_mode("silent")
    with Lidar(device.path, no_data_timeout=0.4) as lidar:
        t0 = time.monotonic()
        with pytest.raises(NoDataError, match=r"no bytes from .* in 0.4 s: is the lidar powered, and its TX"):
            while True:
                lidar.read_scans()
        # not before the 0.4 s (that bound holds on any machine); the upper one only catches a silence never noticed
        assert 0.35 < time.monotonic() - t0 < 30.0


def test_bytes_without_packets_suggest_the_baud_rate(device: PtyLidar) -> None:
    device.set_mode("garbage")
    with (
        Lidar(device.path) as lidar,
        pytest.raises(NoPacketsError, match=r"at 230400 baud but none formed a valid LD19 packet: wrong baud rate"),
    ):
        while True:
            lidar.read_scans()
    assert lidar.stream.stats.packets == 0


def test_reconnects_after_the_port_comes_back(device: PtyLidar) -> None:
    with Lidar(device.path, reconnect_timeout=10.0) as lidar:
        assert complete_scans(lidar, 1)
        device.disappear()
        # The reader notices while reading: its read fails, it closes the port and retries opening it...
        got: list[ld19.Scan] = []
        reader = threading.Thread(target=lambda: got.extend(complete_scans(lidar, 2, timeout=20.0)))
        reader.start()
        try:
            wait_until(lambda: lidar.closed, "the reader noticing the port gone")
        finally:
            device.reappear()  # ... and the port comes back while it retries
            reader.join(timeout=30.0)
        assert not reader.is_alive()
        assert len(got) == 2
        assert lidar.stats.reconnects == 1


def test_gives_up_when_the_port_stays_away(device: PtyLidar) -> None:
    with Lidar(device.path, reconnect_timeout=0.3) as lidar:
        assert complete_scans(lidar, 1)
        device.disappear()
        with pytest.raises(LidarDisconnectedError, match=r"did not come back within 0\.3 s"):
            for _ in range(200):
                lidar.read_scans()


def test_background_reader_never_lags(device: PtyLidar) -> None:
    with BackgroundLidar(device.path) as lidar:
        first = lidar.get(timeout=60.0)
        assert first is not None
        # A slow consumer: six more scans complete meanwhile (counted by the reader, not timed).
        done = lidar.stats.scans
        wait_until(lambda: lidar.stats.scans >= done + 6, "six more scans read")
        newest = lidar.get(timeout=60.0)
        assert newest is not None
        assert newest.start_time - first.start_time > 0.4  # not the next one in line: the newest
        assert lidar.stats.dropped_scans >= 3
        assert lidar.latest() is None or lidar.stats.dropped_scans >= 3


def test_background_reader_hands_errors_to_the_consumer(device: PtyLidar) -> None:
    device.set_mode("silent")
    with BackgroundLidar(device.path, no_data_timeout=0.3) as lidar, pytest.raises(NoDataError):
        lidar.get(timeout=60.0)


def test_invalid_options() -> None:
    with pytest.raises(ValueError, match=r"no_data_timeout=0 is out of range: expected \(0, 86400\] \(seconds\)"):
        Lidar("/dev/null", no_data_timeout=0)
    with pytest.raises(TypeError, match="sync_bytes must be an integer"):
        Lidar("/dev/null", sync_bytes=4096.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="keep=0 is out of range"):
        BackgroundLidar("/dev/null", keep=0)
    with pytest.raises(TypeError, match=r"config must be an instance of ld19\.scan_config\.ScanConfig"):
        Lidar("/dev/null", config={"body_radius": 0.1})  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="body_radius"):  # scan options come as one ScanConfig, not as keywords
        Lidar("/dev/null", body_radius=0.1)  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="the STL-26 has no published baud rate: pass baudrate"):
        Lidar("/dev/null", "STL-26")


def test_send_writes_command_frames_to_the_port() -> None:
    with raw_pty() as (path, read):
        with Lidar(path, "LD14P") as lidar:
            lidar.send(encode_start())
            lidar.send(encode_scan_hz(6))
            assert read(0.3) == bytes.fromhex("54 A0 04 00 00 00 00 5E 54 A2 04 70 08 00 00 A1")
        with pytest.raises(LidarError, match="is closed: call open"):
            lidar.send(encode_stop())
        send_frame(path, encode_stop(), 230400)
        assert read(0.3) == bytes.fromhex("54 A1 04 00 00 00 00 4A")


def test_open_at_top_level_is_exclusive_and_yields_complete_scans(device: PtyLidar) -> None:
    """``ld19.open`` reads complete revolutions; a second reader of the same port is refused, not half-fed."""
    import ld19
    from ld19.io.serial import PortBusyError

    with ld19.open(device.path, "LD19") as lidar:
        assert isinstance(lidar, ld19.Lidar)
        scans = [next(iter(lidar)) for _ in range(3)]
        assert all(s.complete for s in scans)
        with pytest.raises(PortBusyError, match="already open by another reader"):
            ld19.open(device.path, "LD19")
        assert lidar.stream.stats.scans >= 3
    with ld19.open(device.path) as again:  # free once the first reader closed it
        assert next(iter(again)).complete


def test_a_scan_config_reaches_the_stream_whole_and_survives_a_reconnect(device: PtyLidar) -> None:
    config = ld19.ScanConfig(yaw_offset=0.5, masked_sectors=((-3.0, 3.0),))  # only a 0.28 rad arc left unmasked
    with ld19.open(device.path, config=config) as lidar:
        assert isinstance(lidar, ld19.Lidar)
        assert lidar.config is config and lidar.stream.config is config
        scan = next(s for s in lidar if s.complete)
        assert 0 < scan.valid.sum() < 0.1 * len(scan)  # the mask holds: most points are flagged
        lidar._reopen(OSError("a test's unplug"))
        assert lidar.stream.config is config
    with ld19.open(device.path, background=True, config=config, keep=2) as background:
        assert isinstance(background, BackgroundLidar)
        assert background.lidar.stream.config is config


@pytest.mark.parametrize("what", ["/dev/null", "directory", "regular file"])
def test_a_path_that_is_no_serial_port_is_named_so(tmp_path: os.PathLike[str], what: str) -> None:
    path = {"/dev/null": "/dev/null", "directory": str(tmp_path), "regular file": os.path.join(tmp_path, "notes")}
    if what == "regular file":
        with open(path[what], "w") as f:
            f.write("not a tty\n")
    with pytest.raises(LidarError, match=r" is not a serial port \(.*\): give the lidar's port") as caught:
        Lidar(path[what])
    assert caught.value.__cause__ is None and caught.value.__suppress_context__  # prints as one line
    assert "ioctl" not in str(caught.value)


def test_open_errors_print_without_the_pyserial_chain(tmp_path: os.PathLike[str]) -> None:
    with pytest.raises(PortNotFoundError, match=r"^no such serial port: .*ls /dev/ttyUSB\*") as caught:
        Lidar(os.path.join(tmp_path, "ttyNOPE"))
    assert caught.value.__cause__ is None and caught.value.__suppress_context__


@pytest.mark.parametrize(("port", "error"), [("\x00bad", LD19ValueError), ("", LD19ValueError), (3, LD19TypeError)])
def test_a_port_that_cannot_name_a_device_is_an_ld19_error(port: object, error: type[Exception]) -> None:
    with pytest.raises(error, match="port"):
        ld19.open(port)  # type: ignore[arg-type]
