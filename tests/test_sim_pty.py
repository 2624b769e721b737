"""The virtual LD19 behind a pseudo-terminal, opened with pyserial like a real port (Linux only; ~2 s in all)."""

from __future__ import annotations

import os
import time

import pytest
import serial

import ld19
from ld19.sim import VirtualLD19, room
from ld19.sim.pty import PtyLidar


def read_for(port: serial.Serial, seconds: float) -> bytes:
    buf = bytearray()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        buf += port.read(4096)
    return bytes(buf)


def test_pty_streams_valid_packets_at_the_real_rate() -> None:
    with PtyLidar(VirtualLD19(room("default"))) as dev:
        assert os.path.islink(dev.path) and dev.slave_path is not None and dev.slave_path.startswith("/dev/pts/")
        with serial.Serial(dev.path, 230400, timeout=0.02) as port:
            port.reset_input_buffer()
            t0 = time.monotonic()
            data = read_for(port, 0.5)
            elapsed = time.monotonic() - t0
        dec = ld19.Decoder()
        packets = dec.feed(data)
        rate = len(packets) / elapsed
        assert 375 * 0.6 < rate < 375 * 1.25, rate  # loose: the test machine is shared
        assert dec.stats.crc_errors == 0
        assert dec.stats.bytes_skipped < 47  # at most the tail of a packet flushed by reset_input_buffer
        assert abs(float(packets["speed"].mean()) - 3600) < 10
        assert dev.bytes_written > 0
        path = dev.path
    assert not os.path.exists(path)  # stop() removes the link and its directory


def test_pty_fault_modes_and_reconnect() -> None:
    with PtyLidar(VirtualLD19(room("default")), garbage_bytes_per_s=10_000) as dev:
        port = serial.Serial(dev.path, 230400, timeout=0.02)
        try:
            dev.set_mode("silent")
            time.sleep(0.03)
            port.reset_input_buffer()
            assert read_for(port, 0.15) == b""

            dev.set_mode("garbage")
            time.sleep(0.03)
            port.reset_input_buffer()
            junk = read_for(port, 0.2)
            assert len(junk) > 500  # bytes arrive ...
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
            assert len(ld19.decode(read_for(port2, 0.2))) > 30


def test_bytes_sent_while_the_port_is_closed_are_discarded() -> None:
    with PtyLidar(VirtualLD19(room("default"))) as dev:
        time.sleep(0.25)  # nobody has the port open
        assert dev.bytes_written == 0 and dev.bytes_lost > 2000
        with serial.Serial(dev.path, 230400, timeout=0) as port:
            time.sleep(0.05)
            fresh = port.read(100_000)
        assert 0 < len(fresh) < 0.15 * 17_625  # only what was sent since the port was opened
