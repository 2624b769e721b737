"""A guarded loopback WebSocket server: every handshake is checked before a client is answered.

Browsers let any web page open a WebSocket to ``localhost``; what stops a page from reading the live stream
(cross-site WebSocket hijacking) is the server checking the handshake's ``Origin``, and what stops DNS rebinding
(``evil.example`` resolving to 127.0.0.1) is checking ``Host``. :class:`WsGuard` is the only socket ``ld19 serve``
listens on, and it checks, before it answers anything:

- the request is one WebSocket upgrade (``GET``, ``Upgrade: websocket``, a key, version 13, a subprotocol it
  speaks), with at most one ``Host`` and one ``Origin`` (duplicates would let a foreign value hide behind a local
  one), else HTTP 400;
- ``Host`` must name the loopback (``localhost``, ``127.0.0.1``, ``[::1]``, any port), else HTTP 403;
- ``Origin``, when sent (browsers always send it), must be a loopback origin or one of ``allow_origins``
  (``"*"`` allows any), else HTTP 403;
- at most ``max_clients`` at once, else HTTP 503;
- each client's backlog (bytes sent that the client has not taken yet) is bounded by ``max_backlog`` bytes: a
  client that stalls past it is dropped, and the others keep their rate, since sending never waits on a client.

Every refusal and drop is counted (:attr:`WsGuard.counts`). The guard runs an asyncio loop in its own thread and
hands each accepted client to a :class:`Session` (the protocol spoken over it, e.g. Foxglove's), through
:class:`Client`; the WebSocket frames themselves are in :mod:`ld19.io.ws_frames`.
"""

from __future__ import annotations

import asyncio
import base64
import contextlib
import hashlib
import threading
from collections.abc import Callable, Iterable
from typing import Final, Protocol

from ..errors import LD19ValueError
from .ws_frames import CLOSE, PING, PONG, TEXT, Client, read_frame

__all__ = ["LOCAL_HOSTS", "Client", "Session", "WsGuard"]

#: The ``Host`` header values a local WebSocket server accepts (anything else is refused).
LOCAL_HOSTS: Final = frozenset({"localhost", "127.0.0.1", "[::1]", "::1"})
_HANDSHAKE_LIMIT = 16384  # bytes of request headers at most
_HANDSHAKE_TIMEOUT = 10.0  # s for a client to send its request
_READ = 65536
_ACCEPT_GUID = b"258EAFA5-E914-47DA-95CA-C5AB0DC85B11"  # RFC 6455, section 1.3
_SINGLE = ("host", "origin", "upgrade", "sec-websocket-key", "sec-websocket-version")


class Session(Protocol):
    """What speaks over the guarded clients: told of each one opening, each text message, and each closing."""

    def opened(self, client: Client) -> None:
        """``client`` was accepted (called in the guard's loop)."""

    def received(self, client: Client, text: str) -> None:
        """``client`` sent the text message ``text``."""

    def closed(self, client: Client) -> None:
        """``client`` is gone."""


def _host_of(authority: str) -> str:
    """``localhost:8765`` -> ``localhost``; ``[::1]:8765`` -> ``[::1]``."""
    authority = authority.strip().lower()
    if authority.startswith("["):
        return authority[: authority.find("]") + 1]
    return authority.rsplit(":", 1)[0] if authority.count(":") == 1 else authority


def _headers(request: bytes) -> tuple[str, dict[str, list[str]]]:
    """The request line and every header's values (lower-case names), in order."""
    first, *lines = request.decode("latin-1").split("\r\n")
    out: dict[str, list[str]] = {}
    for line in lines:
        name, sep, value = line.partition(":")
        if sep:
            out.setdefault(name.strip().lower(), []).append(value.strip())
    return first, out


class WsGuard:
    """Listen on ``host:port`` (0: any free port) and give checked WebSocket clients to ``session``.

    ``subprotocols``: those spoken, preferred first; ``allow_origins``: origins allowed besides the loopback ones
    (exact ``scheme://host[:port]``, or ``"*"``); ``max_clients``: clients at once; ``max_backlog``: bytes kept for
    one client before it is dropped.
    """

    def __init__(
        self,
        session: Session,
        port: int = 0,
        *,
        host: str = "127.0.0.1",
        subprotocols: tuple[str, ...],
        allow_origins: Iterable[str] = (),
        max_clients: int = 8,
        max_backlog: int = 8 << 20,
    ) -> None:
        if max_clients < 1 or max_backlog < _READ:
            raise LD19ValueError(
                f"max_clients={max_clients} must be >= 1 and max_backlog={max_backlog} >= {_READ} bytes"
            )
        self.session = session
        self.subprotocols = subprotocols
        self.allow_origins = frozenset(o.rstrip("/").lower() for o in allow_origins)
        self.max_clients = max_clients
        self.max_backlog = max_backlog
        self.active = 0  #: clients accepted and connected now
        self.counts = {"accepted": 0, "bad_request": 0, "bad_host": 0, "bad_origin": 0, "full": 0}
        self.counts["dropped_stalled"] = 0
        self._loop = asyncio.new_event_loop()
        self._server = self._loop.run_until_complete(
            asyncio.start_server(self._client, host, port, limit=_HANDSHAKE_LIMIT)
        )
        self.port: int = self._server.sockets[0].getsockname()[1]  #: the port clients connect to
        self._thread = threading.Thread(target=self._loop.run_forever, name="ld19-ws-guard", daemon=True)
        self._thread.start()

    def call_soon(self, fn: Callable[[], None]) -> None:
        """Run ``fn`` in the guard's loop (from any thread), where :class:`Client` may be used."""
        self._loop.call_soon_threadsafe(fn)

    def close(self) -> None:
        """Stop listening and disconnect every client."""
        if self._thread.is_alive():
            asyncio.run_coroutine_threadsafe(self._shutdown(), self._loop).result(timeout=30)
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(timeout=30)
        if not self._loop.is_running():
            self._loop.close()

    async def _shutdown(self) -> None:
        self._server.close()
        tasks = [t for t in asyncio.all_tasks() if t is not asyncio.current_task()]
        for t in tasks:
            t.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)

    def refusal(self, request: bytes) -> tuple[int, str] | None:
        """Why the handshake ``request`` is refused (HTTP status, reason), or ``None`` when it may pass."""
        first, h = _headers(request)
        if any(len(h.get(name, ())) > 1 for name in _SINGLE) or not self._upgrade(first, h):
            return 400, "bad_request"
        if _host_of(h["host"][0]) not in LOCAL_HOSTS:
            return 403, "bad_host"
        origin = h.get("origin")
        if origin is not None and "*" not in self.allow_origins:
            o = origin[0].rstrip("/").lower()
            _, sep, rest = o.partition("://")
            if o not in self.allow_origins and not (sep and _host_of(rest) in LOCAL_HOSTS):
                return 403, "bad_origin"
        if self.active >= self.max_clients:
            return 503, "full"
        return None

    def _upgrade(self, first: str, h: dict[str, list[str]]) -> bool:
        """A well-formed WebSocket upgrade naming a Host and one of our subprotocols."""
        method, _, version = first.partition(" ")
        return (
            method == "GET"
            and version.endswith(" HTTP/1.1")
            and bool(h.get("host"))
            and h.get("upgrade", [""])[0].lower() == "websocket"
            and h.get("sec-websocket-version", [""])[0] == "13"
            and len(h.get("sec-websocket-key", [""])[0]) == 24
            and self._subprotocol(h) is not None
        )

    def _subprotocol(self, h: dict[str, list[str]]) -> str | None:
        offered = {p.strip() for v in h.get("sec-websocket-protocol", []) for p in v.split(",")}
        return next((p for p in self.subprotocols if p in offered), None)

    async def _client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            with contextlib.suppress(OSError, EOFError, asyncio.LimitOverrunError, TimeoutError, LD19ValueError):
                request = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), _HANDSHAKE_TIMEOUT)
                refused = self.refusal(request)
                if refused is not None:
                    await self._refuse(writer, *refused)
                    return
                await self._accept(request, reader, writer)
        except asyncio.CancelledError:
            pass  # the guard is closing: the client is disconnected below
        finally:
            writer.transport.abort()

    async def _refuse(self, writer: asyncio.StreamWriter, status: int, why: str) -> None:
        self.counts[why] += 1
        text = f"refused by ld19: {why.replace('_', ' ')} (see `ld19 serve --help`: --allow-origin)\n".encode()
        writer.write(f"HTTP/1.1 {status} Refused\r\nContent-Length: {len(text)}\r\n\r\n".encode() + text)
        await writer.drain()

    async def _accept(self, request: bytes, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        _, h = _headers(request)
        key = h["sec-websocket-key"][0].encode()
        accept = base64.b64encode(hashlib.sha1(key + _ACCEPT_GUID).digest()).decode()
        writer.write(
            "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            f"Sec-WebSocket-Accept: {accept}\r\nSec-WebSocket-Protocol: {self._subprotocol(h)}\r\n\r\n".encode()
        )
        client = Client(writer, self.max_backlog, self._stalled)
        self.active += 1
        self.counts["accepted"] += 1
        self.session.opened(client)
        try:
            await self._serve(client, reader)
        finally:
            self.active -= 1
            client.open = False
            self.session.closed(client)

    def _stalled(self) -> None:
        self.counts["dropped_stalled"] += 1

    async def _serve(self, client: Client, reader: asyncio.StreamReader) -> None:
        """Read the client's frames until it closes: text to the session, pings answered."""
        while client.open:
            opcode, payload = await read_frame(reader)
            if opcode == TEXT:
                self.session.received(client, payload.decode("utf-8", "replace"))
            elif opcode == PING:
                client.send(PONG, payload)
            elif opcode == CLOSE:
                client.send(CLOSE, payload[:2])
                await client.writer.drain()
                return
