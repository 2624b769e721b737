"""Live scans to Foxglove over its WebSocket protocol, with ``foxglove-sdk`` (no ROS needed).

Needs the ``ros`` extra (``pip install rosbags foxglove-sdk``, or ``pip install '.[ros]'`` in a checkout); importing
this module without it raises :class:`~ld19.io._extra.MissingExtraError` naming that command. ``import ld19`` never
imports it.

:class:`FoxgloveStream` serves ``foxglove.LaserScan`` messages on one topic (default ``/scan``) from a WebSocket
server bound to 127.0.0.1 only (open Foxglove, "Open connection", ``ws://localhost:8765``). Each message is the
fixed-bin :meth:`ld19.Scan.to_laserscan` of a scan: ``start_angle`` = ``angle_min`` and ``end_angle`` =
``angle_max`` (rad, counter-clockwise, the bins evenly spread over that closed range, as Foxglove reads them),
``ranges`` in metres (NaN = empty bin), ``intensities`` 0..255, in frame ``frame_id`` with an identity ``pose``,
``timestamp`` = the scan's first point on the wall clock (``time.time``).

The sources (:func:`log_scans`, :func:`serial_scans`, defined in :mod:`ld19.io.sources` and re-exported here) yield
``(wall_time_s, scan)`` pairs in real time; the application builds any other source, such as the virtual LD19
(:func:`ld19.apps.virtual.virtual_scans`), and publishes its scans.
"""

from __future__ import annotations

import math
from types import TracebackType
from typing import TYPE_CHECKING

from ._extra import missing
from .sources import log_scans, serial_scans
from .ws_guard import WsGuard

try:
    import foxglove
    from foxglove.channels import LaserScanChannel
    from foxglove.messages import LaserScan as FoxgloveLaserScan
    from foxglove.messages import Pose, Quaternion, Timestamp, Vector3
except ImportError as exc:  # pragma: no cover - exercised by a test that hides foxglove
    raise missing("foxglove-sdk", "Streaming to Foxglove") from exc

if TYPE_CHECKING:
    from ..scan import Direction, LaserScan, Scan

__all__ = ["HOST", "FoxgloveStream", "foxglove_laserscan", "log_scans", "serial_scans"]

HOST = "127.0.0.1"  #: the only address the server binds to
_IDENTITY = Pose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))


def foxglove_laserscan(ls: LaserScan, frame_id: str = "laser", stamp: float | None = None) -> FoxgloveLaserScan:
    """An ld19 ``LaserScan`` as a ``foxglove.LaserScan`` stamped ``stamp`` (s since the epoch, default ``ls.stamp``)."""
    ns = round((ls.stamp if stamp is None else stamp) * 1e9)
    sec, nsec = divmod(max(ns, 0), 1_000_000_000)
    return FoxgloveLaserScan(
        timestamp=Timestamp(sec, nsec),
        frame_id=frame_id,
        pose=_IDENTITY,
        start_angle=ls.angle_min,
        end_angle=ls.angle_max,
        ranges=ls.ranges.tolist(),
        intensities=ls.intensities.tolist(),
    )


class FoxgloveStream:
    """A Foxglove WebSocket server on ``127.0.0.1:port`` (0 = any free port) publishing scans on ``topic``.

    ``bins``, ``angle_min`` (rad) and ``direction`` (``"ccw"``/``"cw"``) are passed to ``Scan.to_laserscan``.
    Use as a context manager; ``port`` is
    the port actually bound. Messages logged while no client is subscribed are dropped by the SDK.

    Clients reach the SDK's server (on another, private loopback port) only through a :class:`~ld19.io.ws_guard.
    WsGuard`: loopback ``Host`` and ``Origin`` only (plus ``allow_origins``), at most ``max_clients`` at once, a
    client whose backlog passes ``max_backlog`` bytes is dropped (counted in ``guard.counts``).
    """

    def __init__(
        self,
        port: int = 8765,
        *,
        topic: str = "/scan",
        frame_id: str = "laser",
        bins: int = 360,
        angle_min: float = -math.pi,
        direction: Direction = "ccw",
        name: str = "ld19",
        allow_origins: tuple[str, ...] = (),
        max_clients: int = 8,
        max_backlog: int = 8 << 20,
    ) -> None:
        self.frame_id = frame_id
        self.bins = bins
        self.angle_min = angle_min
        self.direction: Direction = direction
        self.published = 0  #: scans published so far
        self._context = foxglove.Context()
        self._server = foxglove.start_server(name=name, host=HOST, port=0, context=self._context)
        try:
            self.guard = WsGuard(
                int(self._server.port),
                port,
                host=HOST,
                allow_origins=allow_origins,
                max_clients=max_clients,
                max_backlog=max_backlog,
            )
        except BaseException:
            self._server.stop()
            raise
        self._channel = LaserScanChannel(topic, context=self._context)

    @property
    def port(self) -> int:
        """The TCP port clients connect to (on 127.0.0.1)."""
        return self.guard.port

    def publish(self, scan: Scan, stamp: float | None = None) -> None:
        """Bin and publish ``scan``, stamped ``stamp`` (wall-clock s; default ``scan.stamp``)."""
        fox = foxglove_laserscan(scan.to_laserscan(self.bins, self.angle_min, self.direction), self.frame_id, stamp)
        ns = round((scan.stamp if stamp is None else stamp) * 1e9)
        self._channel.log(fox, log_time=max(ns, 0))
        self.published += 1

    def close(self) -> None:
        """Stop the server (clients are disconnected)."""
        self._channel.close()
        self.guard.close()
        self._server.stop()

    def __enter__(self) -> FoxgloveStream:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
