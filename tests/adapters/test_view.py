"""``ld19 view`` without a browser: the binary message against its documented layout, the page's files, the Host
and Origin checks, loopback-only binding, and that stalled or slow pages do not grow the server's memory.
Everything runs on 127.0.0.1 and every wait is bounded (the page itself is tested in test_view_browser.py)."""

from __future__ import annotations

import base64
import contextlib
import http.client
import json
import math
import os
import selectors
import socket
import struct
import subprocess
import sys
import threading
import time
import tracemalloc
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import ClientConnection, connect

import ld19
from behaviours import Twist
from ld19.apps.cli import build_parser
from ld19.io.view import HEADER, BehaviourRunner, ViewServer, encode_scan
from ld19.scan import Scan
from ld19.sim import VirtualLD19, room


@pytest.fixture(scope="module")
def stl_scans() -> list[Scan]:
    """Complete scans of the virtual STL-27L (2160 points each at 10 Hz) in the default room."""
    sensor = VirtualLD19(room("default"), model="STL-27L", seed=3, keep_truth=False)
    scans = ld19.scans(sensor.advance(0.65), "STL-27L")
    assert len(scans) >= 5
    return scans


@pytest.fixture
def server() -> Iterator[ViewServer]:
    with ViewServer(0, hello={"source": "test", "behaviour": None}) as srv:
        yield srv


def _unpack(data: bytes) -> dict[str, object]:
    """The scan message read field by field at the offsets of the table in ld19.io.view's docstring."""
    u32 = lambda at: struct.unpack_from("<I", data, at)[0]  # noqa: E731
    n = u32(32)
    return {
        "magic": data[:4],
        "format": struct.unpack_from("<H", data, 4)[0],
        "header": struct.unpack_from("<H", data, 6)[0],
        "seq": u32(8),
        "stamp": struct.unpack_from("<d", data, 12)[0],
        "completed": struct.unpack_from("<d", data, 20)[0],
        "frequency": struct.unpack_from("<f", data, 28)[0],
        "n": n,
        "lost": u32(36),
        "lost_total": u32(40),
        "crc": u32(44),
        "rejected": u32(48),
        "twist": struct.unpack_from("<ff", data, 52),
        "flags": u32(60),
        "angle": np.frombuffer(data, "<f4", n, 64),
        "range": np.frombuffer(data, "<f4", n, 64 + 4 * n),
        "intensity": np.frombuffer(data, np.uint8, n, 64 + 8 * n),
        "size": len(data),
    }


def test_scan_message_matches_the_documented_layout(stl_scans: list[Scan]) -> None:
    scan = stl_scans[1]
    stream = ld19.Stream("STL-27L")
    stream.feed(b"\x54\x2c" + bytes(45))  # a candidate with a bad CRC
    stats = stream.stats
    assert stats.crc_errors == 1
    m = _unpack(encode_scan(7, scan, stats, 1234.5, Twist(0.2, -0.5), True))
    assert (m["magic"], m["format"], m["header"], m["seq"]) == (b"LD19", 1, 64, 7)
    assert m["stamp"] == scan.stamp and m["completed"] == 1234.5
    assert m["frequency"] == pytest.approx(scan.frequency, rel=1e-6)
    assert HEADER.size == 64 and m["n"] == len(scan) >= 2100 and m["size"] == 64 + 9 * len(scan)
    assert (m["lost"], m["lost_total"], m["crc"], m["rejected"]) == (scan.lost_packets, 0, 1, stats.rejected)
    assert m["twist"] == pytest.approx((0.2, -0.5)) and m["flags"] == 3
    np.testing.assert_allclose(m["angle"], scan.angle, atol=1e-6)  # type: ignore[arg-type]
    np.testing.assert_array_equal(np.isnan(m["range"]), ~scan.valid)  # type: ignore[arg-type]
    np.testing.assert_allclose(m["range"][scan.valid], scan.range[scan.valid], rtol=1e-6)  # type: ignore[index]
    np.testing.assert_array_equal(m["intensity"], scan.intensity)  # type: ignore[arg-type]
    plain = _unpack(encode_scan(8, scan, None, 0.0))
    assert all(math.isnan(v) for v in plain["twist"]) and plain["flags"] == 0  # type: ignore[attr-defined]
    assert (plain["lost_total"], plain["crc"], plain["rejected"]) == (0, 0, 0)


def _get(port: int, path: str, host: str | None = None) -> http.client.HTTPResponse:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.putrequest("GET", path, skip_host=True)
    conn.putheader("Host", host or f"127.0.0.1:{port}")
    conn.endheaders()
    return conn.getresponse()


def test_page_files_are_served_with_a_strict_policy(server: ViewServer) -> None:
    page = _get(server.port, "/")
    assert page.status == 200 and page.getheader("Content-Type") == "text/html; charset=utf-8"
    assert "default-src 'none'" in (page.getheader("Content-Security-Policy") or "")
    html = page.read().decode()
    assert '<script src="view.js">' in html and "http" not in html  # nothing fetched from elsewhere
    script = _get(server.port, "/view.js", host=f"localhost:{server.port}")
    assert script.status == 200 and b"function decode(" in script.read()
    assert _get(server.port, "/view.css").status == 200
    assert _get(server.port, "/../pyproject.toml").status == 404
    assert _get(server.port, "/nothing").status == 404


def test_foreign_host_and_origin_are_refused(server: ViewServer) -> None:
    forged = _get(server.port, "/", host=f"attacker.example:{server.port}")  # DNS rebinding: the name is not ours
    assert forged.status == 403 and b"Host" in forged.read()
    assert _get(server.port, "/", host="127.0.0.1:1").status == 403
    url = f"ws://127.0.0.1:{server.port}/ws"
    with pytest.raises(InvalidStatus) as refused:
        connect(url, origin="http://attacker.example", open_timeout=10)  # type: ignore[arg-type]
    assert refused.value.response.status_code == 403
    for origin in (f"http://127.0.0.1:{server.port}", f"http://localhost:{server.port}", None):
        with connect(url, origin=origin, open_timeout=10) as ws:  # type: ignore[arg-type]
            hello = json.loads(ws.recv(timeout=10))
            assert hello == {"type": "hello", "format": 1, "header_bytes": 64, "source": "test", "behaviour": None}


def test_binds_to_loopback_only(server: ViewServer) -> None:
    assert server.addresses == [("127.0.0.1", server.port)]
    assert server.url == f"http://127.0.0.1:{server.port}/"


def _raw_websocket(port: int) -> socket.socket:
    """A bare TCP connection that completes the WebSocket handshake (and then never reads)."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=10)
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(
        f"GET /ws HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n".encode()
    )
    reply = b""
    while b"\r\n\r\n" not in reply:
        reply += sock.recv(1)
    assert reply.startswith(b"HTTP/1.1 101"), reply
    return sock


def _masked_next() -> bytes:
    """One client text frame "next" (FIN, opcode 1, masked with a zero key)."""
    return bytes([0x81, 0x80 | 4, 0, 0, 0, 0]) + b"next"


class _Reader(threading.Thread):
    """A page that asks for scans and reads them, ``pause`` s per scan; it records their sequence numbers."""

    def __init__(self, ws: ClientConnection, pause: float, stop: threading.Event) -> None:
        super().__init__(daemon=True)
        self.ws, self.pause, self.stop, self.seqs = ws, pause, stop, list[int]()

    def run(self) -> None:
        try:
            self.ws.recv(timeout=10)  # hello
            while not self.stop.is_set():
                self.ws.send("next")
                data = self.ws.recv(timeout=10)
                assert isinstance(data, bytes)
                self.seqs.append(struct.unpack_from("<I", data, 8)[0])
                time.sleep(self.pause)
        except ConnectionClosed:
            assert self.stop.is_set(), "the server closed a page's connection"


def test_stalled_and_slow_pages_do_not_grow_the_servers_memory(server: ViewServer, stl_scans: list[Scan]) -> None:
    url = f"ws://127.0.0.1:{server.port}/ws"
    stop = threading.Event()
    with contextlib.ExitStack() as pages:
        stalled = pages.enter_context(connect(url, open_timeout=10))  # asks three times, then never reads again
        for _ in range(3):
            stalled.send("next")
        greedy = pages.enter_context(_raw_websocket(server.port))  # asks 200 times and never reads a byte
        greedy.sendall(_masked_next() * 200)
        pages.enter_context(_raw_websocket(server.port))  # never asks, never reads
        slow = _Reader(pages.enter_context(connect(url, open_timeout=10)), 0.1, stop)
        fast = _Reader(pages.enter_context(connect(url, open_timeout=10)), 0.0, stop)
        slow.start()
        fast.start()
        pages.callback(_stop, stop, slow, fast)
        grown = _publish_and_measure(server, stl_scans, slow)
    message = len(encode_scan(1, stl_scans[0], None, 0.0))
    assert message > 19_000 and 1500 * message > 28e6
    assert grown < 2e6, f"the server's traced memory grew by {grown / 1e6:.1f} MB"
    assert len(fast.seqs) > 100 and slow.seqs[-1] > 1000  # the stalled pages held up nobody
    gaps = np.diff(slow.seqs)
    assert gaps.min() >= 1 and gaps.max() > 10  # the slow page skipped to the newest scan each time it asked


def _stop(stop: threading.Event, *readers: _Reader) -> None:
    stop.set()
    for reader in readers:
        reader.ws.close()
        reader.join(15)


def _publish_and_measure(server: ViewServer, scans: list[Scan], slow: _Reader) -> int:
    """Publish 50 scans, wait for the five pages, publish 1500 more; the bytes of traced memory that grew then."""
    for k in range(50):  # warm up: every page is connected and has had its first scans
        server.publish(scans[k % len(scans)], completed=time.time())
        time.sleep(0.002)
    deadline = time.monotonic() + 30
    while server.pages < 5 or len(slow.seqs) < 2:
        assert time.monotonic() < deadline, f"{server.pages} pages connected, slow page got {slow.seqs}"
        time.sleep(0.01)
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for k in range(1500):  # 1500 scans of 2160 points: 29 MB of messages while three pages read nothing
        server.publish(scans[k % len(scans)], completed=time.time())
        time.sleep(0.002)
    grown = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    print(f"traced memory grew by {grown} bytes over 1500 scans")
    return grown


def test_view_without_websockets_names_the_extra() -> None:
    code = (
        "import sys; sys.modules['websockets'] = None; from ld19.apps.cli import main; "
        "sys.exit(main(['view', '--virtual']))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert "pip install websockets" in out.stderr and "'view' extra" in out.stderr


def test_view_takes_exactly_one_source() -> None:
    parser = build_parser()
    assert parser.parse_args(["view", "/dev/ttyUSB0"]).port == "/dev/ttyUSB0"
    args = parser.parse_args(["view", "--virtual", "--behaviour", "guard", "--http-port", "0"])
    assert (args.virtual, args.port, args.log, args.behaviour, args.http_port) == (True, None, None, "guard", 0)
    for wrong in (
        [],
        ["/dev/ttyUSB0", "--virtual"],
        ["--virtual", "--log", "x.ld19"],
        ["--virtual", "--behaviour", "x"],
    ):
        with pytest.raises(SystemExit):
            parser.parse_args(["view", *wrong])


@contextlib.contextmanager
def view_process(*args: str, env: dict[str, str] | None = None) -> Iterator[str]:
    """Run ``ld19 view ARGS`` on a free port; yield the page's URL, the first line it prints."""
    cmd = [sys.executable, "-m", "ld19", "view", "--http-port", "0", "--seconds", "120", *args]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout is not None
        with selectors.DefaultSelector() as sel:
            sel.register(proc.stdout, selectors.EVENT_READ)
            assert sel.select(timeout=60), "ld19 view printed no URL within 60 s"
        url = proc.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:"), (url, proc.stderr.read() if proc.poll() is not None else "")
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def _scans_from(url: str, count: int) -> tuple[dict[str, object], list[dict[str, object]]]:
    """The hello and ``count`` scan messages of the page WebSocket behind the page ``url``."""
    with connect(url.replace("http://", "ws://") + "ws", open_timeout=10) as ws:
        hello = json.loads(ws.recv(timeout=30))
        got = []
        for _ in range(count):
            ws.send("next")
            data = ws.recv(timeout=30)
            assert isinstance(data, bytes)
            got.append(_unpack(data))
    return hello, got


def test_view_of_a_serial_port() -> None:
    from ld19.io.pty import PtyLidar

    with PtyLidar(VirtualLD19(room("corridor"), keep_truth=False)) as pty, view_process(pty.path) as url:
        hello, got = _scans_from(url, 3)
        assert hello["source"] == pty.path and hello["behaviour"] is None
    for m in got:
        assert 440 <= m["n"] <= 460 and m["frequency"] == pytest.approx(10, abs=0.3)  # type: ignore[operator]
        assert abs(m["stamp"] - time.time()) < 10 and m["completed"] >= m["stamp"]  # type: ignore[operator]


def test_view_of_a_log_counts_crc_failures(tmp_path: Path) -> None:
    capture = str(tmp_path / "capture.bin")
    Path(capture).write_bytes(VirtualLD19(room("default"), bit_error_rate=2e-4, seed=5).advance(20))
    with view_process("--log", capture, "--behaviour", "guard") as url:
        hello, got = _scans_from(url, 4)
    assert hello["source"] == capture
    assert hello["behaviour"] == {
        "name": "guard",
        "threshold": 0.6,
        "scan_angle": math.pi / 2,
        "half_angle": 2 * math.pi / 3,
    }  # type: ignore[comparison-overlap]
    crc = [m["crc"] for m in got]
    assert crc == sorted(crc) and crc[-1] > 0  # the stream's counters since the start, growing
    assert all(m["flags"] & 1 and not math.isnan(m["twist"][1]) for m in got)  # type: ignore[index, operator]


def test_open_hands_the_url_to_the_browser(tmp_path: Path) -> None:
    opened, browser = tmp_path / "opened", tmp_path / "browser.py"
    browser.write_text(f"import sys\nopen({str(opened)!r}, 'w').write(sys.argv[1])\n")
    env = {**os.environ, "BROWSER": f"{sys.executable} {browser} %s"}
    with view_process("--virtual", "--open", env=env) as url:
        deadline = time.monotonic() + 120  # the event is waited for; the bound only ends a hang, even under load
        while not (opened.exists() and opened.read_text()):
            assert time.monotonic() < deadline, "the browser was not started within 120 s"
            time.sleep(0.05)
    assert opened.read_text() == url


def test_behaviour_runner_steps_each_behaviour(stl_scans: list[Scan]) -> None:
    for name in ("avoid", "follow", "guard"):
        runner = BehaviourRunner(name)
        twist, published = runner.step(stl_scans[0])
        assert isinstance(twist, Twist) and isinstance(published, bool)
    assert BehaviourRunner("avoid").step(stl_scans[0]) == (Twist(0.2, 0.0), True)  # nothing within 0.6 m: straight on
    with pytest.raises(ValueError, match="expected one of avoid, follow, guard"):
        BehaviourRunner("wander")
