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

The server speaks the Foxglove WebSocket protocol itself (``foxglove.sdk.v1`` or ``foxglove.websocket.v1``:
``serverInfo``, ``advertise``, ``subscribe``/``unsubscribe``, binary ``messageData``) from the one socket of its
:class:`~ld19.io.ws_guard.WsGuard`, so every connection passes the guard's Host/Origin checks; the SDK only
encodes the messages (protobuf, with its schema). No other socket is opened.

The sources (:func:`log_scans`, :func:`serial_scans`, defined in :mod:`ld19.io.sources` and re-exported here) yield
``(wall_time_s, scan)`` pairs in real time; the application builds any other source, such as the virtual LD19
(:func:`ld19.apps.virtual.virtual_scans`), and publishes its scans.
"""

from __future__ import annotations

import base64
import json
import math
import struct
from types import TracebackType
from typing import TYPE_CHECKING

from ._extra import missing
from .sources import log_scans, serial_scans
from .ws_frames import BINARY, TEXT, Client
from .ws_guard import WsGuard

try:
    from foxglove.messages import LaserScan as FoxgloveLaserScan
    from foxglove.messages import Pose, Quaternion, Timestamp, Vector3
except ImportError as exc:  # pragma: no cover - exercised by a test that hides foxglove
    raise missing("foxglove-sdk", "Streaming to Foxglove") from exc

if TYPE_CHECKING:
    from ..scan import Direction, LaserScan, Scan

__all__ = ["HOST", "FoxgloveStream", "foxglove_laserscan", "log_scans", "serial_scans"]

HOST = "127.0.0.1"  #: the only address the server binds to
SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")  #: the protocol's names, preferred first
_MESSAGE_DATA = struct.Struct("<BIQ")  # opcode 0x01, subscription id, log time (ns)
_CHANNEL = 1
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
    Use as a context manager; ``port`` is the port actually bound, the only one. Scans published while no client
    is subscribed go nowhere.

    Every client passes a :class:`~ld19.io.ws_guard.WsGuard`: loopback ``Host`` and ``Origin`` only (plus
    ``allow_origins``), at most ``max_clients`` at once, a client whose backlog passes ``max_backlog`` bytes is
    dropped (counted in ``guard.counts``).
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
        self._session = _FoxgloveSession(name, topic)
        self.guard = WsGuard(
            self._session,
            port,
            host=HOST,
            subprotocols=SUBPROTOCOLS,
            allow_origins=allow_origins,
            max_clients=max_clients,
            max_backlog=max_backlog,
        )

    @property
    def port(self) -> int:
        """The TCP port clients connect to (on 127.0.0.1)."""
        return self.guard.port

    @property
    def subscribers(self) -> int:
        """Clients subscribed to the topic now."""
        return self._session.subscribers

    def publish(self, scan: Scan, stamp: float | None = None) -> None:
        """Bin and publish ``scan``, stamped ``stamp`` (wall-clock s; default ``scan.stamp``)."""
        self.published += 1
        if not self._session.subscribers:  # read across threads: at worst one scan more or less is encoded
            return
        fox = foxglove_laserscan(scan.to_laserscan(self.bins, self.angle_min, self.direction), self.frame_id, stamp)
        ns = max(round((scan.stamp if stamp is None else stamp) * 1e9), 0)
        payload = fox.encode()
        self.guard.call_soon(lambda: self._session.deliver(ns, payload))

    def close(self) -> None:
        """Stop the server (clients are disconnected)."""
        self.guard.close()

    def __enter__(self) -> FoxgloveStream:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


class _FoxgloveSession:
    """The Foxglove WebSocket protocol over the guard's clients (run in its loop): one channel, ``topic``."""

    def __init__(self, name: str, topic: str) -> None:
        schema = FoxgloveLaserScan.get_schema()
        self._info = json.dumps({"op": "serverInfo", "name": name, "capabilities": [], "supportedEncodings": []})
        channel = {
            "id": _CHANNEL,
            "topic": topic,
            "encoding": "protobuf",
            "schemaName": schema.name,
            "schema": base64.b64encode(schema.data).decode(),
            "schemaEncoding": schema.encoding,
        }
        self._advertise = json.dumps({"op": "advertise", "channels": [channel]})
        self._clients: set[Client] = set()
        self.subscribers = 0

    def opened(self, client: Client) -> None:
        """Greet ``client``: the server's info and its one channel."""
        self._clients.add(client)
        client.send(TEXT, self._info.encode())
        client.send(TEXT, self._advertise.encode())

    def received(self, client: Client, text: str) -> None:
        """A ``subscribe`` or ``unsubscribe`` from ``client``; anything else is ignored, as the protocol says."""
        try:
            msg = json.loads(text)
            if msg.get("op") == "subscribe":
                for sub in msg["subscriptions"]:
                    sub_id = int(sub["id"])
                    if sub["channelId"] == _CHANNEL and 0 <= sub_id < 1 << 32:
                        client.subscriptions[sub_id] = _CHANNEL
            elif msg.get("op") == "unsubscribe":
                for sub_id in msg["subscriptionIds"]:
                    client.subscriptions.pop(int(sub_id), None)
        except (ValueError, TypeError, KeyError, AttributeError):
            return
        self._count()

    def closed(self, client: Client) -> None:
        """``client`` is gone."""
        self._clients.discard(client)
        self._count()

    def deliver(self, log_time: int, payload: bytes) -> None:
        """One message (log time in ns since the epoch) to every subscription."""
        for client in list(self._clients):
            for sub_id in client.subscriptions:
                client.send(BINARY, _MESSAGE_DATA.pack(0x01, sub_id, log_time) + payload)
        self._count()

    def _count(self) -> None:
        self.subscribers = sum(1 for c in self._clients if c.open and c.subscriptions)
