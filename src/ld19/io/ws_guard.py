"""A guard in front of a loopback WebSocket server: the only port clients reach, relaying to the real server.

Browsers let any web page open a WebSocket to ``localhost``; what stops a page from reading the live stream
(cross-site WebSocket hijacking) is the server checking the handshake's ``Origin``, and what stops DNS rebinding
(``evil.example`` resolving to 127.0.0.1) is checking ``Host``. The Foxglove SDK checks neither, so
:class:`WsGuard` does, before a byte reaches it:

- ``Host`` must name the loopback (``localhost``, ``127.0.0.1``, ``[::1]``, any port), else HTTP 403;
- ``Origin``, when sent (browsers always send it), must be a loopback origin or one of ``allow_origins``
  (``"*"`` allows any), else HTTP 403;
- at most ``max_clients`` at once, else HTTP 503;
- each client's backlog (bytes the server sent that the client has not taken yet, kept by the guard) is bounded
  by ``max_backlog`` bytes: a client that stalls past it is dropped, and the others keep their rate, since the
  guard reads the server's output for every client at once and never waits on a slow one.

Every refusal and drop is counted (:attr:`WsGuard.counts`). The guard runs an asyncio loop in its own thread.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Iterable
from typing import Final

from ..errors import LD19ValueError

__all__ = ["LOCAL_HOSTS", "WsGuard"]

#: The ``Host`` header values a local WebSocket server accepts (anything else is refused).
LOCAL_HOSTS: Final = frozenset({"localhost", "127.0.0.1", "[::1]", "::1"})
_HANDSHAKE_LIMIT = 16384  # bytes of request headers at most
_HANDSHAKE_TIMEOUT = 10.0  # s for a client to send its request
_READ = 65536


def _host_of(authority: str) -> str:
    """``localhost:8765`` -> ``localhost``; ``[::1]:8765`` -> ``[::1]``."""
    authority = authority.strip().lower()
    if authority.startswith("["):
        return authority[: authority.find("]") + 1]
    return authority.rsplit(":", 1)[0] if authority.count(":") == 1 else authority


def _headers(request: bytes) -> dict[str, str]:
    lines = request.decode("latin-1").split("\r\n")[1:]
    out: dict[str, str] = {}
    for line in lines:
        name, sep, value = line.partition(":")
        if sep:
            out[name.strip().lower()] = value.strip()
    return out


class WsGuard:
    """Listen on ``host:port`` (0: any free port) and relay checked WebSocket clients to ``127.0.0.1:upstream``.

    ``allow_origins``: origins allowed besides the loopback ones (exact ``scheme://host[:port]``, or ``"*"``);
    ``max_clients``: clients at once; ``max_backlog``: bytes kept for one client before it is dropped.
    """

    def __init__(
        self,
        upstream: int,
        port: int = 0,
        *,
        host: str = "127.0.0.1",
        allow_origins: Iterable[str] = (),
        max_clients: int = 8,
        max_backlog: int = 8 << 20,
    ) -> None:
        if max_clients < 1 or max_backlog < _READ:
            raise LD19ValueError(
                f"max_clients={max_clients} must be >= 1 and max_backlog={max_backlog} >= {_READ} bytes"
            )
        self.upstream = upstream
        self.allow_origins = frozenset(o.rstrip("/").lower() for o in allow_origins)
        self.max_clients = max_clients
        self.max_backlog = max_backlog
        self.active = 0  #: clients relayed now
        self.counts = {"accepted": 0, "bad_host": 0, "bad_origin": 0, "full": 0, "dropped_stalled": 0}
        self._loop = asyncio.new_event_loop()
        self._server = self._loop.run_until_complete(asyncio.start_server(self._client, host, port, limit=_READ))
        self.port: int = self._server.sockets[0].getsockname()[1]  #: the port clients connect to
        self._thread = threading.Thread(target=self._loop.run_forever, name="ld19-ws-guard", daemon=True)
        self._thread.start()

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
        h = _headers(request)
        if _host_of(h.get("host", "")) not in LOCAL_HOSTS:
            return 403, "bad_host"
        origin = h.get("origin")
        if origin is not None and "*" not in self.allow_origins:
            o = origin.rstrip("/").lower()
            _, sep, rest = o.partition("://")
            if o not in self.allow_origins and not (sep and _host_of(rest) in LOCAL_HOSTS):
                return 403, "bad_origin"
        if self.active >= self.max_clients:
            return 503, "full"
        return None

    async def _client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            request = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), _HANDSHAKE_TIMEOUT)
        except (asyncio.IncompleteReadError, asyncio.LimitOverrunError, TimeoutError, OSError):
            writer.close()
            return
        refused = self.refusal(request)
        if refused is not None:
            status, why = refused
            self.counts[why] += 1
            text = f"refused by ld19: {why.replace('_', ' ')} (see `ld19 serve --help`: --allow-origin)\n".encode()
            writer.write(f"HTTP/1.1 {status} Refused\r\nContent-Length: {len(text)}\r\n\r\n".encode() + text)
            with contextlib.suppress(OSError):
                await writer.drain()
            writer.close()
            return
        self.active += 1
        self.counts["accepted"] += 1
        try:
            await self._relay(request, reader, writer)
        finally:
            self.active -= 1
            writer.close()

    async def _relay(self, request: bytes, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        up_reader, up_writer = await asyncio.open_connection("127.0.0.1", self.upstream, limit=_READ)
        up_writer.write(request)
        tasks = [
            asyncio.ensure_future(self._to_server(reader, up_writer)),
            asyncio.ensure_future(self._to_client(up_reader, writer)),
        ]
        try:
            await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        finally:
            for t in tasks:
                t.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)
            up_writer.close()

    @staticmethod
    async def _to_server(reader: asyncio.StreamReader, up: asyncio.StreamWriter) -> None:
        with contextlib.suppress(OSError):
            while data := await reader.read(_READ):
                up.write(data)
                await up.drain()

    async def _to_client(self, up: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        """Pass the server's bytes on without ever waiting for the client; drop it when its backlog is too big."""
        with contextlib.suppress(OSError):
            while data := await up.read(_READ):
                writer.write(data)
                if writer.transport.get_write_buffer_size() > self.max_backlog:
                    self.counts["dropped_stalled"] += 1
                    writer.transport.abort()
                    return
