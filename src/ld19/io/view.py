"""Live scans in a browser: one self-contained page and a WebSocket on 127.0.0.1 (``ld19 view``).

Needs the ``view`` extra (the ``websockets`` package: ``pip install websockets``, or ``pip install '.[view]'`` in
a checkout); importing this module without it raises :class:`~ld19.io._extra.MissingExtraError` naming that
command. The page (``view_page/``: HTML, CSS and JavaScript, no framework, nothing fetched from elsewhere) ships
inside the package.

Serving: :class:`ViewServer` binds 127.0.0.1 only. ``GET /`` is the page, ``/view.js`` and ``/view.css`` its parts,
``/ws`` the WebSocket. Every request must name the server in ``Host`` (``127.0.0.1:PORT`` or ``localhost:PORT``,
against DNS rebinding); a WebSocket ``Origin``, when sent, must be the page's own (``http://127.0.0.1:PORT`` or
``http://localhost:PORT``). Anything else gets 403; two ``Host`` or two ``Origin`` headers get 400.

Flow control: the server keeps only the newest scan. The page asks for each scan: it sends the text ``next`` when
it opens and again after drawing each scan; the server answers with the newest scan newer than the last one sent
to that page, as soon as there is one. A slow page therefore skips to the latest scan, and a stalled one is sent
nothing more: a page holds at most one message in the server (plus the ``websockets`` write buffer, bounded by
``WRITE_LIMIT``), whatever the scan rate. Incoming messages are limited to ``MAX_MESSAGE`` bytes and
``MAX_QUEUE`` frames.

Messages, server to page:

- on connecting, one text message, JSON: ``{"type": "hello", "format": 1, "header_bytes": 64, "source": str,
  "behaviour": null | {"name": str, "threshold": m, "scan_angle": rad, "half_angle": rad}}`` (the last three
  only for a behaviour whose registry entry draws a window);
- then, per scan asked for, one binary message, little-endian: a 64-byte header, then ``n`` float32 angles (rad,
  robot frame, REP-103: counter-clockwise, 0 = forward, [-pi, pi)), ``n`` float32 ranges (m, NaN = no valid
  return) and ``n`` uint8 intensities (0..255), in acquisition order. The header (byte offset, type, field):

  ====== ======= =====================================================================================
  0      4 bytes magic ``b"LD19"``
  4      uint16  format, 1
  6      uint16  header size in bytes, 64
  8      uint32  sequence number of the scan (1, 2, ...; a gap = scans skipped for this page)
  12     float64 stamp: the scan's first point, s since the epoch (wall clock)
  20     float64 completed: when the pipeline returned the scan, s since the epoch (wall clock)
  28     float32 frequency, Hz (the sensor's rotation rate over this scan)
  32     uint32  n, points
  36     uint32  packets lost inside this scan
  40     uint32  packets lost since the start (``StreamStats.lost_packets``)
  44     uint32  CRC failures since the start (``StreamStats.crc_errors``)
  48     uint32  impossible packets rejected since the start (``StreamStats.rejected``)
  52     float32 twist linear_x, m/s, of the behaviour on this scan (NaN without ``--behaviour``)
  56     float32 twist angular_z, rad/s (+ = left; NaN without ``--behaviour``)
  60     uint32  flags: bit 0 = a behaviour ran, bit 1 = it published this twist (``state.published``)
  ====== ======= =====================================================================================

This table is the one description of the format; ``view_page/view.js`` decodes it in its ``decode`` function.
"""

from __future__ import annotations

import asyncio
import json
import math
import struct
import threading
from dataclasses import dataclass
from http import HTTPStatus
from importlib import resources
from types import TracebackType
from typing import TYPE_CHECKING, Any, Final

from ._extra import missing

try:
    from websockets.asyncio.server import Server, ServerConnection, serve
    from websockets.datastructures import Headers
    from websockets.exceptions import ConnectionClosed
    from websockets.http11 import Request, Response
except ImportError as exc:  # pragma: no cover - exercised by a test that hides websockets
    raise missing("websockets", "The browser view", extra="view") from exc

if TYPE_CHECKING:
    from behaviours import Twist

    from ..scan import Scan
    from ..sim.registry import BehaviourEntry
    from ..stream import StreamStats

__all__ = [
    "FORMAT",
    "HEADER",
    "HOST",
    "MAX_MESSAGE",
    "MAX_QUEUE",
    "WRITE_LIMIT",
    "BehaviourRunner",
    "ViewServer",
    "encode_scan",
]

HOST: Final = "127.0.0.1"  #: the only address the server binds to
FORMAT: Final = 1  #: the binary message format (see the module docstring)
HEADER: Final = struct.Struct("<4sHHIddfIIIIIffI")  #: the 64-byte header of a scan message
MAX_MESSAGE: Final = 64  #: bytes: the largest message a page may send (it sends only ``next``)
MAX_QUEUE: Final = 4  #: incoming frames buffered per page before the server stops reading from it
WRITE_LIMIT: Final = 1 << 16  #: bytes: a page's send buffer high-water mark (a send waits while it is above)
_PAGES: Final = {
    "/": ("index.html", "text/html; charset=utf-8"),
    "/view.js": ("view.js", "text/javascript; charset=utf-8"),
    "/view.css": ("view.css", "text/css; charset=utf-8"),
}
_CSP: Final = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'"


def encode_scan(
    seq: int,
    scan: Scan,
    stats: StreamStats | None,
    completed: float,
    twist: Twist | None = None,
    published: bool = False,
) -> bytes:
    """One scan message (see the module docstring): sequence ``seq``, ``completed`` (s since the epoch), the stream's
    counters ``stats`` (zeros when ``None``) and the behaviour's ``twist`` (NaN when ``None``)."""
    lost = crc = rejected = 0
    if stats is not None:
        lost, crc, rejected = stats.lost_packets, stats.crc_errors, stats.rejected
    x, z = (math.nan, math.nan) if twist is None else (twist.linear_x, twist.angular_z)
    flags = (twist is not None) | (bool(published) << 1)
    n = len(scan)
    header = HEADER.pack(
        b"LD19", FORMAT, HEADER.size, seq, scan.stamp, completed, scan.frequency, n, scan.lost_packets, lost, crc,
        rejected, x, z, flags,
    )  # fmt: skip
    return b"".join(
        (header, scan.angle.astype("<f4").tobytes(), scan.range.astype("<f4").tobytes(), scan.intensity.tobytes())
    )


class BehaviourRunner:
    """A behaviour (a name of the registry, :mod:`ld19.sim.registry`: the seed family's for the library's, or a
    plug-in's; or an entry) with its default parameters, stepped on each scan, its state kept here; ``window``
    describes it for the page (its name, and the sector it looks at when its entry has one: m, rad)."""

    def __init__(self, behaviour: str | BehaviourEntry) -> None:
        from ..sim.registry import resolve

        self.entry = resolve(behaviour)
        self.name = self.entry.name
        self.params = self.entry.defaults()
        self._state: Any = self.entry.initial_state

    @property
    def window(self) -> dict[str, Any]:
        """The behaviour's name and, if its entry draws one, ``threshold`` (m), ``scan_angle`` and ``half_angle``
        (rad), as the page reads them."""
        sector = {} if self.entry.window is None else dict(self.entry.window(self.params))
        return {"name": self.name, **sector}

    def step(self, scan: Scan) -> tuple[Twist, bool]:
        """The behaviour's twist for ``scan`` (binned to 360 bins, ``now`` = its stamp) and whether it published
        (``state.published``; a state without that field: always)."""
        twist, self._state = self.entry.step(scan.to_laserscan(), self._state, scan.stamp, self.params)
        return twist, bool(getattr(self._state, "published", True))


@dataclass(slots=True)
class _Latest:
    """The newest message and its sequence number, shared by the publishing thread and the server's loop."""

    seq: int = 0
    data: bytes = b""
    wake_pending: bool = False


class ViewServer:
    """The page and its WebSocket on ``127.0.0.1:port`` (0 = any free port), served from a background thread.

    Use as a context manager; ``port`` and ``url`` are the bound ones. :meth:`publish` hands it each scan (from any
    one thread); pages are sent the newest scan they have not had, when they ask (see the module docstring).
    ``hello`` is merged into the page's hello message (``source``: what is shown; ``behaviour``: its window).
    """

    def __init__(self, port: int = 8019, *, hello: dict[str, Any] | None = None) -> None:
        self.requested_port = port
        self.port = 0
        self.published = 0  #: scans handed to :meth:`publish`
        self.sent = 0  #: scan messages sent, all pages together
        self.pages = 0  #: pages connected now
        self._hello = json.dumps({"type": "hello", "format": FORMAT, "header_bytes": HEADER.size, **(hello or {})})
        page = resources.files(__package__).joinpath("view_page")
        self._files = {path: page.joinpath(name).read_bytes() for path, (name, _) in _PAGES.items()}
        self._latest = _Latest()
        self._lock = threading.Lock()
        self._loop = asyncio.new_event_loop()
        self._fresh = asyncio.Event()
        self._closing = False
        self._server: Server | None = None
        self._thread = threading.Thread(target=self._loop.run_forever, name="ld19-view", daemon=True)

    @property
    def url(self) -> str:
        """The page's address, ``http://127.0.0.1:PORT/``."""
        return f"http://{HOST}:{self.port}/"

    @property
    def addresses(self) -> list[tuple[str, int]]:
        """The (address, port) pairs the server listens on: only ``127.0.0.1``."""
        if self._server is None:
            return []
        return [tuple(sock.getsockname()[:2]) for sock in self._server.sockets]

    def start(self) -> ViewServer:
        """Bind and start serving (raises ``OSError`` when the port is taken); returns ``self``."""
        self._thread.start()
        try:
            self._server = asyncio.run_coroutine_threadsafe(self._serve(), self._loop).result(timeout=30)
        except BaseException:
            self._stop_loop()
            raise
        self.port = int(self._server.sockets[0].getsockname()[1])
        return self

    def publish(
        self,
        scan: Scan,
        stats: StreamStats | None = None,
        *,
        completed: float,
        behaviour: BehaviourRunner | None = None,
    ) -> None:
        """Make ``scan`` the newest (``completed``: s since the epoch when the pipeline returned it; ``stats``: the
        stream's counters; ``behaviour``: stepped on it, its twist sent along)."""
        twist, published = behaviour.step(scan) if behaviour is not None else (None, False)
        with self._lock:
            seq = self._latest.seq + 1
            self._latest.data = encode_scan(seq, scan, stats, completed, twist, published)
            self._latest.seq = seq
            wake = not self._latest.wake_pending
            self._latest.wake_pending = True
        self.published += 1
        if wake:  # one wake-up scheduled at a time, however fast scans come: the loop's queue cannot grow
            self._loop.call_soon_threadsafe(self._wake)

    def close(self) -> None:
        """Disconnect the pages and stop the server and its thread."""
        if self._server is not None:
            asyncio.run_coroutine_threadsafe(self._shutdown(self._server), self._loop).result(timeout=30)
            self._server = None
        self._stop_loop()

    def __enter__(self) -> ViewServer:
        return self.start()

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    # -- the loop's side ------------------------------------------------------------------------------------------
    async def _serve(self) -> Server:
        return await serve(
            self._page,
            HOST,
            self.requested_port,
            process_request=self._http,
            compression=None,
            max_size=MAX_MESSAGE,
            max_queue=MAX_QUEUE,
            write_limit=WRITE_LIMIT,
        )

    async def _shutdown(self, server: Server) -> None:
        self._closing = True
        self._fresh.set()
        server.close()
        await server.wait_closed()

    def _stop_loop(self) -> None:
        if self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._loop.stop)
            self._thread.join(timeout=30)
        self._loop.close()

    def _wake(self) -> None:
        with self._lock:
            self._latest.wake_pending = False
        self._fresh.set()
        self._fresh = asyncio.Event()

    async def _newer(self, seq: int) -> tuple[int, bytes] | None:
        """The newest message newer than ``seq``, waiting for one; ``None`` when the server is closing."""
        while not self._closing:
            with self._lock:
                if self._latest.seq > seq:
                    return self._latest.seq, self._latest.data
            await self._fresh.wait()
        return None

    async def _page(self, ws: ServerConnection) -> None:
        self.pages += 1
        try:
            await ws.send(self._hello)
            sent = 0
            async for _ in ws:  # each message from the page asks for one more scan
                newest = await self._newer(sent)
                if newest is None:
                    return
                sent, data = newest
                await ws.send(data)
                self.sent += 1
        except ConnectionClosed:
            pass
        finally:
            self.pages -= 1

    def _http(self, connection: ServerConnection, request: Request) -> Response | None:
        """Check ``Host`` (and ``Origin`` for ``/ws``); serve the page's files; ``None`` lets ``/ws`` upgrade."""
        ours = {f"{HOST}:{self.port}", f"localhost:{self.port}"}
        hosts, origins = request.headers.get_all("Host"), request.headers.get_all("Origin")
        if len(hosts) > 1 or len(origins) > 1:  # a foreign value must not hide behind a local one
            return connection.respond(HTTPStatus.BAD_REQUEST, "400 Bad Request: duplicate Host or Origin\n")
        if not hosts or hosts[0] not in ours:
            return connection.respond(HTTPStatus.FORBIDDEN, "403 Forbidden: this server answers only to its own Host\n")
        path = request.path.partition("?")[0]
        if path == "/ws":
            if origins and origins[0] not in {f"http://{name}" for name in ours}:
                return connection.respond(HTTPStatus.FORBIDDEN, "403 Forbidden: foreign Origin\n")
            return None
        if path not in _PAGES:
            return connection.respond(HTTPStatus.NOT_FOUND, "404 Not Found\n")
        headers = Headers(
            [
                ("Content-Type", _PAGES[path][1]),
                ("Content-Length", str(len(self._files[path]))),
                ("Cache-Control", "no-store"),
                ("Content-Security-Policy", _CSP),
                ("X-Content-Type-Options", "nosniff"),
                ("Connection", "close"),
            ]
        )
        return Response(HTTPStatus.OK.value, HTTPStatus.OK.phrase, headers, self._files[path])
