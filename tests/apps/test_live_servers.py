"""Every socket ``ld19 serve`` and ``ld19 view`` listen on refuses hostile handshakes, and both end without a
traceback whatever their clients do. The sockets are found as an attacker finds them: the process's listening TCP
sockets, from ``/proc/PID/net/tcp*`` matched against its ``/proc/PID/fd`` inodes. Every wait is bounded."""

from __future__ import annotations

import base64
import contextlib
import json
import os
import socket
import struct
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from support.ld19_process import start_ld19

SUBPROTOCOLS = "foxglove.sdk.v1, foxglove.websocket.v1"
KEY = base64.b64encode(b"0123456789abcdef").decode()
DEADLINE = 60.0
COMMANDS = {
    "serve": (["serve", "--virtual", "--port", "0"], "/"),
    "view": (["view", "--virtual", "--http-port", "0"], "/ws"),
}


def start(command: str, seconds: float) -> tuple[subprocess.Popen[str], str]:
    """Start ``ld19 COMMAND --virtual`` for ``seconds``; return it and the first line it prints (its address)."""
    args, _ = COMMANDS[command]
    return start_ld19([*args, "--seconds", str(seconds)], DEADLINE)


def listening_sockets(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every TCP socket the process ``pid`` listens on, IPv4 and IPv6."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with contextlib.suppress(OSError):
            target = os.readlink(fd)
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = set()
    for table, family in (("tcp", socket.AF_INET), ("tcp6", socket.AF_INET6)):
        for line in Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            addr_hex, port_hex = fields[1].split(":")
            if fields[3] == "0A" and fields[9] in inodes:
                raw = bytes.fromhex(addr_hex)
                raw = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))  # /proc prints host order
                found.add((socket.inet_ntop(family, raw), int(port_hex, 16)))
    return found


def request(path: str, headers: list[tuple[str, str]]) -> bytes:
    """A WebSocket upgrade for ``path`` with ``headers`` (in this order, duplicates kept)."""
    lines = [f"GET {path} HTTP/1.1", *(f"{k}: {v}" for k, v in headers)]
    lines += ["Upgrade: websocket", "Connection: Upgrade", f"Sec-WebSocket-Key: {KEY}", "Sec-WebSocket-Version: 13"]
    lines.append(f"Sec-WebSocket-Protocol: {SUBPROTOCOLS}")
    return ("\r\n".join(lines) + "\r\n\r\n").encode()


def attacks(path: str, port: int) -> dict[str, bytes]:
    """Handshakes no local server may accept: foreign Origin, foreign Host, duplicates hiding a foreign value first,
    a foreign Host with no Origin, no Host at all, garbage."""
    local, evil = f"localhost:{port}", f"evil.example:{port}"
    origin, evil_origin = f"http://localhost:{port}", "https://evil.example"
    return {
        "foreign Origin": request(path, [("Host", local), ("Origin", evil_origin)]),
        "foreign Host": request(path, [("Host", evil), ("Origin", origin)]),
        "foreign Host, no Origin": request(path, [("Host", evil)]),
        "no Host": request(path, [("Origin", origin)]),
        "duplicate Host": request(path, [("Host", evil), ("Host", local), ("Origin", origin)]),
        "duplicate Origin": request(path, [("Host", local), ("Origin", evil_origin), ("Origin", origin)]),
        "duplicate Host, no Origin": request(path, [("Host", evil), ("Host", local)]),
        "garbage": bytes(range(256)) * 4 + b"\r\n\r\n",
    }


def reply(address: tuple[str, int], data: bytes) -> bytes:
    """Everything the server answers to ``data`` until it closes the connection (or 64 kB)."""
    got = b""
    with socket.create_connection(address, timeout=DEADLINE) as s:
        s.sendall(data)
        with contextlib.suppress(ConnectionError):
            while len(got) < 65536 and (chunk := s.recv(65536)):
                got += chunk
    return got


def masked(opcode: int, payload: bytes) -> bytes:
    """One client frame (masked, as RFC 6455 requires of clients), payload < 126 bytes."""
    mask = b"\x01\x02\x03\x04"
    return bytes([0x80 | opcode, 0x80 | len(payload)]) + mask + bytes(b ^ mask[i & 3] for i, b in enumerate(payload))


@contextlib.contextmanager
def client(address: tuple[str, int], path: str) -> Iterator[tuple[socket.socket, bytes]]:
    """A proper local client: handshake done, yields the socket and the first bytes after the 101 reply."""
    host = f"localhost:{address[1]}"
    with socket.create_connection(address, timeout=DEADLINE) as s:
        s.sendall(request(path, [("Host", host), ("Origin", f"http://{host}")]))
        got = b""
        while b"\r\n\r\n" not in got or len(got.partition(b"\r\n\r\n")[2]) < 2:
            chunk = s.recv(65536)
            assert chunk, f"closed after {got!r}"
            got += chunk
        head, _, rest = got.partition(b"\r\n\r\n")
        assert head.startswith(b"HTTP/1.1 101"), head
        yield s, rest


def first_message(rest: bytes) -> bytes:
    """The payload of the first (short, unmasked) server frame in ``rest``."""
    n = rest[1] & 0x7F
    if n == 126:
        return rest[4 : 4 + struct.unpack("!H", rest[2:4])[0]]
    return rest[2 : 2 + n]


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_listening_socket_refuses_every_attack(command: str) -> None:
    proc, _ = start(command, 120)
    path = COMMANDS[command][1]
    try:
        sockets = listening_sockets(proc.pid)
        assert sockets, "no listening socket found"
        for address in sockets:
            assert address[0] in {"127.0.0.1", "::1"}, address
            for name, attack in attacks(path, address[1]).items():
                answer = reply(address, attack)
                assert not answer.startswith(b"HTTP/1.1 101"), f"{address} accepted {name}"
                assert answer == b"" or answer[9:12] in {b"400", b"403"}, f"{address} answered {name}: {answer!r}"
            with client(address, path) as (_, rest):  # while a proper local client is served
                assert json.loads(first_message(rest))["type" if command == "view" else "op"] in {"hello", "serverInfo"}
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=DEADLINE)
    assert "Traceback" not in err, err


@pytest.mark.slow
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_the_end_is_clean_whatever_the_clients_do(command: str) -> None:
    """Clients connected when ``--seconds`` runs out: one reading, one stalled, one gone mid-message."""
    proc, url = start(command, 6)
    path = COMMANDS[command][1]
    ask = (
        b"next"
        if command == "view"
        else json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 1}]}).encode()
    )
    try:
        address = ("127.0.0.1", int(url.rstrip("/").rsplit(":", 1)[1]))  # the address it printed
        with client(address, path) as (reading, _), client(address, path) as (stalled, _):
            with client(address, path) as (gone, _):
                gone.sendall(masked(0x1, ask)[:5])  # half a frame, then away
            stalled.sendall(masked(0x1, ask))
            reading.sendall(masked(0x1, ask))
            while reading.recv(65536):  # until the server closes it at the end
                if command == "view":
                    reading.sendall(masked(0x1, ask))
        rc = proc.wait(timeout=DEADLINE)
    finally:
        proc.kill()
        _, err = proc.communicate(timeout=DEADLINE)
    assert rc == 0, err
    assert "Traceback" not in err and "Error" not in err, err
    assert err.strip().splitlines()[-1].startswith("published "), err
