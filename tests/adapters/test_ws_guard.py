"""ld19 serve's guard: foreign Origin and Host refused (cross-site WebSocket hijacking, DNS rebinding), a client
limit, and a byte-bounded backlog per client (a stalled client is dropped, the others keep receiving)."""

from __future__ import annotations

import contextlib
import json
import socket
import threading
import time
from typing import Any

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import ClientConnection, connect

import ld19
from ld19.io.foxglove import FoxgloveStream
from ld19.sim import VirtualLD19, room

SUBPROTOCOLS: Any = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
DEADLINE = 60.0


def raw_handshake(port: int, host: str, origin: str | None) -> bytes:
    """Send a WebSocket upgrade with these Host/Origin headers; return the start of the reply."""
    lines = [
        "GET / HTTP/1.1",
        f"Host: {host}",
        "Upgrade: websocket",
        "Connection: Upgrade",
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
        "Sec-WebSocket-Version: 13",
        "Sec-WebSocket-Protocol: foxglove.sdk.v1, foxglove.websocket.v1",
    ]
    if origin is not None:
        lines.append(f"Origin: {origin}")
    with socket.create_connection(("127.0.0.1", port), timeout=DEADLINE) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        return s.recv(200)


@pytest.mark.parametrize(
    ("host", "origin", "status"),
    [
        ("localhost:{port}", None, b"101"),
        ("127.0.0.1:{port}", "http://localhost:3000", b"101"),
        ("[::1]:{port}", "http://127.0.0.1", b"101"),
        ("localhost:{port}", "https://evil.example", b"403"),  # a web page elsewhere: hijacking
        ("localhost:{port}", "http://localhost.evil.example", b"403"),
        ("evil.example:{port}", "http://evil.example:{port}", b"403"),  # DNS rebinding
        ("evil.example:{port}", None, b"403"),
        ("localhost:{port}", "https://app.foxglove.dev", b"101"),  # --allow-origin
    ],
)
def test_origin_and_host_are_checked(host: str, origin: str | None, status: bytes) -> None:
    with FoxgloveStream(0, allow_origins=("https://app.foxglove.dev",)) as stream:
        p = stream.port
        reply = raw_handshake(p, host.format(port=p), None if origin is None else origin.format(port=p))
        assert reply.startswith(b"HTTP/1.1 " + status), reply
        c = stream.guard.counts
    assert c["accepted"] == (status == b"101")
    assert c["bad_host"] + c["bad_origin"] == (status == b"403")


def test_client_limit() -> None:
    with FoxgloveStream(0, max_clients=2) as stream:
        url = f"ws://localhost:{stream.port}"
        with connect(url, subprotocols=SUBPROTOCOLS), connect(url, subprotocols=SUBPROTOCOLS):
            with pytest.raises(InvalidStatus, match="503"):
                connect(url, subprotocols=SUBPROTOCOLS)
            assert stream.guard.counts["full"] == 1
        end = time.monotonic() + DEADLINE
        while stream.guard.active:  # both closed: room again
            assert time.monotonic() < end
            time.sleep(0.01)
        with connect(url, subprotocols=SUBPROTOCOLS):
            pass


def subscribe(ws: ClientConnection) -> None:
    while True:
        msg = ws.recv(timeout=DEADLINE)
        if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
            channel = json.loads(msg)["channels"][0]
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": channel["id"]}]}))
            return


def publish_until_dropped(stream: FoxgloveStream, healthy: ClientConnection, scans: list[ld19.Scan]) -> None:
    """Publish until the guard drops the stalled client; then the healthy one must get 20 more scans."""
    received = 0
    stop = threading.Event()

    def read_healthy() -> None:
        nonlocal received
        while not stop.is_set():
            with contextlib.suppress(TimeoutError):
                if isinstance(healthy.recv(timeout=0.5), bytes):
                    received += 1

    reader = threading.Thread(target=read_healthy)
    end = time.monotonic() + DEADLINE
    while not stream.subscribers:
        assert time.monotonic() < end
        time.sleep(0.01)
    reader.start()
    try:
        k = 0
        while stream.guard.counts["dropped_stalled"] == 0:
            assert time.monotonic() < end, "the stalled client was never dropped"
            stream.publish(scans[k % len(scans)])
            k += 1
            time.sleep(0.002)
        before = received
        for j in range(20):  # the healthy client still gets every scan published after the drop
            stream.publish(scans[j % len(scans)])
        while received < before + 20:
            assert time.monotonic() < end, f"the healthy client got {received - before} of 20 scans"
            time.sleep(0.01)
    finally:
        stop.set()
        reader.join(DEADLINE)


@pytest.mark.slow
def test_a_stalled_client_is_dropped_and_the_others_keep_their_rate() -> None:
    scans = ld19.scans(VirtualLD19(room("default"), keep_truth=False).advance(1.0))
    with FoxgloveStream(0, bins=20000, max_backlog=1 << 20) as stream:  # ~160 kB per message
        url = f"ws://localhost:{stream.port}"
        # max_queue=1: the stalled client's library stops reading once one message waits, as a frozen tab would
        with (
            connect(url, subprotocols=SUBPROTOCOLS, max_queue=1) as stalled,
            connect(url, subprotocols=SUBPROTOCOLS) as healthy,
        ):
            subscribe(stalled)
            subscribe(healthy)
            publish_until_dropped(stream, healthy, scans)
        assert stream.guard.counts["dropped_stalled"] == 1
