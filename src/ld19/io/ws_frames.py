"""WebSocket frames (RFC 6455) for :mod:`ld19.io.ws_guard`: what a server sends and reads once the handshake passed.

The server's frames are unmasked and sent whole; a client's must be masked, unfragmented (control frames may come
between) and at most ``MAX_CLIENT_FRAME`` bytes, else the client is disconnected (:class:`~ld19.errors.
LD19ValueError`). Sending never waits: :class:`Client` writes to the transport and drops a client whose backlog
passes its limit.
"""

from __future__ import annotations

import asyncio
import struct
from collections.abc import Callable
from typing import Final

from ..errors import LD19ValueError

__all__ = ["BINARY", "CLOSE", "MAX_CLIENT_FRAME", "PING", "PONG", "TEXT", "Client", "frame", "read_frame"]

TEXT: Final = 0x1  #: opcode of a text frame
BINARY: Final = 0x2  #: opcode of a binary frame
CLOSE: Final = 0x8  #: opcode of a close frame
PING: Final = 0x9  #: opcode of a ping
PONG: Final = 0xA  #: opcode of a pong
MAX_CLIENT_FRAME: Final = 1 << 16  #: bytes: the largest frame a client may send (Foxglove clients send small JSON)


def frame(opcode: int, payload: bytes) -> bytes:
    """One final, unmasked frame (as a server sends it) of ``opcode`` carrying ``payload``."""
    n = len(payload)
    if n < 126:
        head = struct.pack("!BB", 0x80 | opcode, n)
    elif n < 1 << 16:
        head = struct.pack("!BBH", 0x80 | opcode, 126, n)
    else:
        head = struct.pack("!BBQ", 0x80 | opcode, 127, n)
    return head + payload


async def read_frame(reader: asyncio.StreamReader) -> tuple[int, bytes]:
    """The next frame from a client: (opcode, unmasked payload); raises ``LD19ValueError`` on a protocol error and
    ``asyncio.IncompleteReadError`` when the client goes away mid-frame."""
    b0, b1 = await reader.readexactly(2)
    if not b0 & 0x80 or b0 & 0x70 or not b1 & 0x80:
        raise LD19ValueError("client frame: fragmented, with reserved bits, or unmasked")
    n = b1 & 0x7F
    if n == 126:
        (n,) = struct.unpack("!H", await reader.readexactly(2))
    elif n == 127:
        (n,) = struct.unpack("!Q", await reader.readexactly(8))
    if n > MAX_CLIENT_FRAME:
        raise LD19ValueError(f"client frame: {n} bytes, expected at most {MAX_CLIENT_FRAME}")
    mask = await reader.readexactly(4)
    data = await reader.readexactly(n)
    return b0 & 0x0F, bytes(b ^ mask[i & 3] for i, b in enumerate(data))


class Client:
    """One accepted WebSocket client, used in the guard's loop: :meth:`send` frames, never waiting on it; past
    ``max_backlog`` unsent bytes it is dropped (``on_stalled`` is told)."""

    def __init__(self, writer: asyncio.StreamWriter, max_backlog: int, on_stalled: Callable[[], None]) -> None:
        self.writer = writer
        self.max_backlog = max_backlog
        self.open = True  #: False once dropped or gone
        self.subscriptions: dict[int, int] = {}  #: the session's own bookkeeping: subscription id -> channel id
        self._on_stalled = on_stalled

    def send(self, opcode: int, payload: bytes) -> None:
        """Queue one frame; drop the client when its backlog passes ``max_backlog`` bytes."""
        if not self.open or self.writer.transport.is_closing():
            return
        self.writer.write(frame(opcode, payload))
        if self.writer.transport.get_write_buffer_size() > self.max_backlog:
            self.open = False
            self._on_stalled()
            self.writer.transport.abort()
