"""Live streaming to Foxglove (``ld19.io.foxglove``, ``ld19 serve``): a loopback WebSocket client speaking the
Foxglove WebSocket protocol receives scans; only 127.0.0.1 is used, every wait is bounded."""

from __future__ import annotations

import base64
import json
import math
import queue
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from websockets.sync.client import connect

from ld19.sim import VirtualLD19, room

# foxglove-sdk >= 0.2x speaks "foxglove.sdk.v1"; older servers (and the protocol's spec) "foxglove.websocket.v1".
SUBPROTOCOLS: Any = ["foxglove.sdk.v1", "foxglove.websocket.v1"]


# -- a minimal protobuf wire-format reader (the test must not trust ld19 or the SDK to decode) ---------------
def _varint(buf: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        b = buf[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, i


def pb_fields(buf: bytes) -> dict[int, list[Any]]:
    """Field number -> values (int for varints, bytes for the other wire types), in order."""
    out: dict[int, list[Any]] = {}
    i = 0
    while i < len(buf):
        key, i = _varint(buf, i)
        field, wire = key >> 3, key & 7
        value: Any
        if wire == 0:
            value, i = _varint(buf, i)
        elif wire == 1:
            value, i = buf[i : i + 8], i + 8
        elif wire == 2:
            n, i = _varint(buf, i)
            value, i = buf[i : i + n], i + n
        elif wire == 5:
            value, i = buf[i : i + 4], i + 4
        else:
            raise AssertionError(f"unexpected protobuf wire type {wire}")
        out.setdefault(field, []).append(value)
    return out


def field_numbers(descriptor_set: bytes, message: str) -> dict[str, int]:
    """Field name -> number of ``message`` in a serialised google.protobuf.FileDescriptorSet."""
    for file in pb_fields(descriptor_set).get(1, []):
        fd = pb_fields(file)
        package = fd.get(2, [b""])[0].decode()
        for msg in fd.get(4, []):
            md = pb_fields(msg)
            if f"{package}.{md[1][0].decode()}" == message:
                return {pb_fields(f)[1][0].decode(): pb_fields(f)[3][0] for f in md.get(2, [])}
    raise AssertionError(f"{message} not in the advertised schema")


def _stdout_line(proc: subprocess.Popen[str], timeout: float) -> str:
    q: queue.Queue[str] = queue.Queue()
    assert proc.stdout is not None
    threading.Thread(target=lambda: q.put(proc.stdout.readline() if proc.stdout else ""), daemon=True).start()
    try:
        return q.get(timeout=timeout).strip()
    except queue.Empty:
        raise AssertionError(f"ld19 serve printed no URL within {timeout} s") from None


def _listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, as /proc/net/tcp* shows them) of the sockets listening on ``port``."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            addr, port_hex = local.split(":")
            if state == "0A" and int(port_hex, 16) == port:
                found.add(addr)
    return found


def receive_scans(url: str, count: int, timeout: float) -> tuple[dict[str, Any], list[tuple[int, bytes]]]:
    """Connect, subscribe to /scan, return its advertised channel and ``count`` (log_time ns, payload) pairs."""
    deadline = time.monotonic() + timeout
    with connect(url, subprotocols=SUBPROTOCOLS, open_timeout=10) as ws:
        assert ws.subprotocol in SUBPROTOCOLS
        channel: dict[str, Any] | None = None
        got: list[tuple[int, bytes]] = []
        while len(got) < count:
            left = deadline - time.monotonic()
            assert left > 0, f"received {len(got)} of {count} scans in {timeout} s"
            frame = ws.recv(timeout=left)
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "serverInfo":
                    assert msg["name"] == "ld19"
                elif msg["op"] == "advertise":
                    channel = next(c for c in msg["channels"] if c["topic"] == "/scan")
                    ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": channel["id"]}]}))
            else:
                opcode, sub_id, log_time = struct.unpack_from("<BIQ", frame)
                assert (opcode, sub_id) == (0x01, 7)  # messageData for our subscription
                got.append((log_time, frame[13:]))
    assert channel is not None
    return channel, got


def check_laserscan(channel: dict[str, Any], payload: bytes, frame_id: str, bins: int) -> float:
    """Decode one foxglove.LaserScan by the advertised schema's field numbers; return its timestamp (s)."""
    assert (channel["schemaName"], channel["encoding"]) == ("foxglove.LaserScan", "protobuf")
    num = field_numbers(base64.b64decode(channel["schema"]), "foxglove.LaserScan")
    f = pb_fields(payload)
    assert f[num["frame_id"]] == [frame_id.encode()]
    start = struct.unpack("<d", f[num["start_angle"]][0])[0]
    end = struct.unpack("<d", f[num["end_angle"]][0])[0]
    assert start == pytest.approx(-math.pi) and end == pytest.approx(-math.pi + (bins - 1) * 2 * math.pi / bins)
    ranges = np.frombuffer(f[num["ranges"]][0], "<f8")  # packed repeated double
    intensities = np.frombuffer(f[num["intensities"]][0], "<f8")
    assert ranges.shape == intensities.shape == (bins,)
    finite = ranges[np.isfinite(ranges)]
    assert finite.size > bins // 2 and np.all((finite > 0.02) & (finite < 12.0))  # inside the default room
    stamp = pb_fields(f[num["timestamp"]][0])
    return float(stamp.get(1, [0])[0] + stamp.get(2, [0])[0] / 1e9)


def test_serve_virtual_streams_scans_to_a_loopback_client() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "ld19", "serve", "--virtual", "--port", "0", "--seconds", "60", "--bins", "720"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = _stdout_line(proc, 30)
        assert url.startswith("ws://127.0.0.1:"), url
        port = int(url.rsplit(":", 1)[1])
        assert _listening_addresses(port) == {"0100007F"}  # 127.0.0.1 only, no IPv6 or wildcard socket
        channel, got = receive_scans(url, 3, timeout=30)
        stamps = [check_laserscan(channel, payload, "laser", 720) for _, payload in got]
        assert all(abs(s - time.time()) < 10 for s in stamps)  # wall-clock stamps
        assert stamps == sorted(stamps) and len(set(stamps)) == 3
        assert [round(s * 1e9) for s in stamps] == [t for t, _ in got]  # log time = the scan's timestamp
    finally:
        proc.terminate()
        proc.wait(timeout=10)


class _CountedSleeps:
    """The ``time`` module as the replay sees it, adding up the sleeps it asks for (s)."""

    def __init__(self) -> None:
        self.slept = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(time, name)

    def sleep(self, seconds: float) -> None:
        self.slept += seconds
        time.sleep(seconds)


def test_serve_log_in_process(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """FoxgloveStream with log_scans (replayed at 10x): scans arrive paced by their own times."""
    from ld19.io import sources
    from ld19.io.foxglove import FoxgloveStream, log_scans

    clock = _CountedSleeps()
    monkeypatch.setattr(sources, "time", clock)

    capture = tmp_path / "capture.bin"
    capture.write_bytes(VirtualLD19(room("default"), keep_truth=False).advance(3.0))
    with FoxgloveStream(0, frame_id="lidar") as stream:
        url = f"ws://127.0.0.1:{stream.port}"
        result: dict[str, Any] = {}
        client = threading.Thread(
            target=lambda: result.update(zip(("channel", "got"), receive_scans(url, 5, 30), strict=True))
        )
        client.start()
        deadline = time.monotonic() + 30
        while not stream.subscribers:  # the client has subscribed (messages before that are dropped)
            assert time.monotonic() < deadline and client.is_alive(), "the client did not subscribe"
            time.sleep(0.005)
        started = time.monotonic()
        sent = []
        for stamp, scan in log_scans(capture, speed=10):
            stream.publish(scan, stamp)
            sent.append(stamp)
        elapsed = time.monotonic() - started
        client.join(timeout=30)
    assert len(sent) == stream.published >= 27
    # ~2.9 s of scans at 10x: never sooner than their times allow, and the replay waits no longer than they say
    # (the sleeps it asks for, which a busy machine only shortens; the wall time it takes is the machine's)
    assert elapsed > 0.2 and clock.slept < 0.35
    assert np.allclose(np.diff(sent), 0.01, atol=0.002)  # 10 Hz scans, 10x faster
    assert len(result["got"]) == 5
    for _, payload in result["got"]:
        check_laserscan(result["channel"], payload, "lidar", 360)


def test_serial_source_reads_the_virtual_sensor_on_a_pty() -> None:
    from ld19.io.foxglove import serial_scans
    from ld19.io.pty import PtyLidar

    with PtyLidar(VirtualLD19(room("default"), keep_truth=False)) as pty:
        got = []
        for stamp, scan in serial_scans(pty.path, until=time.monotonic() + 10):
            got.append((stamp, scan))
            if len(got) == 3:
                break
    assert len(got) == 3
    assert all(scan.complete and abs(stamp - time.time()) < 5 for stamp, scan in got)
