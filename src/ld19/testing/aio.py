"""An async virtual sensor for tests of asyncio robot code: the virtual LD19 on a pty, read with :mod:`ld19.aio`.

Tests need no asyncio plugin: :meth:`AsyncVirtualLidar.run` runs a coroutine in a fresh event loop
(``asyncio.run``) with the lidar open, or a test calls ``asyncio.run`` itself and opens
:meth:`AsyncVirtualLidar.open` inside.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from ..aio import AsyncLidar
    from ..io.pty import PtyLidar

__all__ = ["AsyncVirtualLidar"]

T = TypeVar("T")


class AsyncVirtualLidar:
    """The virtual LD19 streaming behind a pty (:attr:`device`, a started :class:`ld19.io.pty.PtyLidar`), for
    :mod:`ld19.aio` readers; the ``async_virtual_lidar`` fixture of the ld19 pytest plugin.

    Fault injection goes through :attr:`device` (``set_mode("silent")``, ``disappear()``, ``reappear()``, ...).
    """

    def __init__(self, device: PtyLidar) -> None:
        self.device = device  #: the started PtyLidar
        self.path = device.path  #: the port to open (a symlink that survives unplugging)

    def open(self, **options: Any) -> AsyncLidar:
        """``ld19.aio.open`` of :attr:`path` with the sensor's model and ``options`` (those of ``ld19.aio.open``:
        ``config``, ``keep``, ``reader``, timeouts in s...); call it inside a coroutine, use ``async with``."""
        from ..aio import open as aio_open

        return aio_open(self.path, self.device.sensor.model, **options)

    def run(self, main: Callable[[AsyncLidar], Awaitable[T]], **options: Any) -> T:
        """Run ``main(lidar)`` in a fresh event loop with the lidar open (``options`` as for :meth:`open`) and
        return its result; the lidar is closed afterwards, whatever happens."""

        async def session() -> T:
            async with self.open(**options) as lidar:
                return await main(lidar)

        return asyncio.run(session())
