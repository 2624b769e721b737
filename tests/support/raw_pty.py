"""A bare pseudo-terminal for tests of what ld19 writes to a port: open its path, read the bytes on the other end."""

from __future__ import annotations

import os
import select
import time
import tty
from collections.abc import Callable, Iterator
from contextlib import contextmanager


@contextmanager
def raw_pty() -> Iterator[tuple[str, Callable[[float], bytes]]]:
    """Yield the port path and ``read(seconds)``: every byte written to the port within that time (raw mode)."""
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)

    def read(seconds: float) -> bytes:
        buf = bytearray()
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            ready, _, _ = select.select([master], [], [], 0.02)
            if ready:
                buf += os.read(master, 4096)
        return bytes(buf)

    try:
        yield path, read
    finally:
        os.close(slave)
        os.close(master)
