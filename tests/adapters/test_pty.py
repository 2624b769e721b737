"""The virtual LD19 behind a pseudo-terminal, opened with pyserial like a real port (Linux only; ~2 s in all)."""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import pytest
import serial

import ld19
from ld19.io.pty import PtyLidar
from ld19.sim import VirtualLD19, room


def wait_until(condition: Callable[[], bool], what: str, timeout: float = 60.0) -> None:
    """Wait for ``condition`` (a count, never a span of time), polling, with a generous deadline."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"{what} within {timeout} s"
        time.sleep(0.005)


def read_at_least(port: serial.Serial, count: int, timeout: float = 60.0) -> bytes:
    """Read until ``count`` bytes have arrived (a generous deadline, not a fixed span)."""
    buf = bytearray()
    deadline = time.monotonic() + timeout
    while len(buf) < count:
        assert time.monotonic() < deadline, f"{len(buf)} of {count} bytes within {timeout} s"
        buf += port.read(4096)
    return bytes(buf)


def device_time(dev: PtyLidar) -> float:
    with dev.lock:
        return dev.sensor.time


def line_idle(dev: PtyLidar) -> Callable[[], bool]:
    """A condition: the writer ran 0.05 s of sensor time (several ticks) without writing a byte, so its queue for
    the line is empty (a tick with bytes queued always writes some)."""
    last = {"written": dev.bytes_written, "time": device_time(dev)}

    def idle() -> bool:
        written, now = dev.bytes_written, device_time(dev)
        if written != last["written"]:
            last.update(written=written, time=now)
            return False
        return now > last["time"] + 0.05

    return idle


def read_for(port: serial.Serial, seconds: float) -> bytes:
    buf = bytearray()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        buf += port.read(4096)
    return bytes(buf)


def test_pty_streams_valid_packets_at_the_real_rate() -> None:
    # The rate is judged on the sensor's clock against the wall clock, not on how many bytes a busy machine lets the
    # reader take in a fixed span: the writer advances the sensor by the wall time passed, whatever the load.
    with PtyLidar(VirtualLD19(room("default"))) as dev:
        assert os.path.islink(dev.path) and dev.slave_path is not None and dev.slave_path.startswith("/dev/pts/")
        with serial.Serial(dev.path, 230400, timeout=0.02) as port:
            port.reset_input_buffer()
            t0, s0 = time.monotonic(), device_time(dev)
            data = read_at_least(port, 190 * 47)  # about 0.5 s of packets
            elapsed, advanced = time.monotonic() - t0, device_time(dev) - s0
        dec = ld19.Decoder()
        packets = dec.feed(data)
        assert len(packets) / elapsed < 375 * 1.25, len(packets) / elapsed  # never faster than the real sensor
        assert advanced == pytest.approx(elapsed, rel=0.2, abs=0.05)  # the sensor's time is the wall's
        assert dec.stats.crc_errors == 0


def test_pty_fault_modes_and_reconnect() -> None:
    with PtyLidar(VirtualLD19(room("default")), garbage_bytes_per_s=10_000) as dev:
        port = serial.Serial(dev.path, 230400, timeout=0.02)
        try:
            dev.set_mode("silent")  # the sensor's bytes are discarded; those already queued for the line still go
            wait_until(line_idle(dev), "the line going quiet")
            written, t_quiet = dev.bytes_written, device_time(dev)
            wait_until(lambda: device_time(dev) > t_quiet + 0.15, "0.15 s of the sensor running silently")
            assert dev.bytes_written == written  # nothing was written meanwhile
            port.reset_input_buffer()  # what was written before
            assert read_for(port, 0.15) == b""

            dev.set_mode("garbage")
            junk = read_at_least(port, 500)  # bytes arrive ...
            assert len(ld19.decode(junk)) == 0  # ... that never form a packet

            dev.set_mode("stream")
            dev.disappear()
            assert not dev.present and not os.path.exists(dev.path)
            with pytest.raises(serial.SerialException):  # an open handle sees the device vanish
                port.read(100)
        finally:
            port.close()

        dev.reappear()
        assert dev.present and os.path.exists(dev.path)
        with serial.Serial(dev.path, 230400, timeout=0.02) as port2:
            assert len(ld19.decode(read_at_least(port2, 31 * 47 + 46))) > 30  # 31 whole packets, whatever the phase


def test_bytes_sent_while_the_port_is_closed_are_discarded() -> None:
    with PtyLidar(VirtualLD19(room("default"))) as dev:
        # Nobody has the port open: wait until 0.3 s of the sensor's bytes (5287) have been sent and lost.
        wait_until(lambda: dev.bytes_lost > 0.3 * 17_625, "0.3 s of bytes lost")
        assert dev.bytes_written == 0
        with serial.Serial(dev.path, 230400, timeout=10) as port:
            fresh = port.read(1)  # the first byte to arrive (within the generous timeout) ...
            fresh += port.read(port.in_waiting)  # ... and whatever came with it
        assert len(fresh) >= 1
        assert len(fresh) < 0.15 * 17_625  # not the 0.3 s sent while the port was closed: only what came after
