"""The commands of live scans: ``serve`` (Foxglove over WebSocket) and ``view`` (a radar page in a browser).

Both read one source: the virtual LD19, a log replayed in real time, or a real sensor on a serial port. Servers
bind 127.0.0.1 only; scans are stamped on the wall clock (s since the epoch), in the robot frame (REP-103).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

from .options import (
    add_behaviour,
    add_config_options,
    add_frame_id,
    add_goal,
    add_layout_options,
    add_port,
    add_source_options,
    goal_for,
    layout,
    number,
    requested_model,
    scan_config,
    warn_empty_bins,
)
from .parser import Command

if TYPE_CHECKING:
    from ...scan import Scan
    from ...scan_config import ScanConfig
    from ...stream import Stream

__all__ = ["SERVE", "VIEW"]

_LOG_HELP = "replay a log (ld19 log or raw capture) in real time"


def _source(
    args: argparse.Namespace,
    serial: str | None,
    watch: Callable[[Stream], None] | None,
    config: ScanConfig | None = None,
) -> tuple[Iterator[tuple[float, Scan]], str]:
    """The scans of the source the arguments pick (``args.log``, the serial port ``serial``, else the virtual
    LD19) until ``--seconds`` have passed, and a description of it."""
    from ...io.sources import log_scans, serial_scans
    from ..virtual import virtual_scans

    until = None if args.seconds is None else time.monotonic() + args.seconds
    if args.log is not None:
        model = requested_model(args)
        scans = log_scans(args.log, model=model, speed=args.speed, until=until, watch=watch, config=config)
        return scans, args.log
    if serial is not None:
        scans = serial_scans(serial, model=args.model, baudrate=args.baud, until=until, watch=watch, config=config)
        return scans, serial
    scans = virtual_scans(args.room, model=args.model, scan_hz=args.hz, until=until, watch=watch, config=config)
    return scans, f"the virtual {args.model} in room {args.room!r}"


def _serve_options(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--virtual", action="store_true", help="the virtual LD19")
    src.add_argument("--log", default=None, help=_LOG_HELP)
    src.add_argument("--serial", default=None, help="a real sensor on this serial port, e.g. /dev/ttyUSB0")
    p.add_argument(
        "--port",
        dest="ws_port",
        metavar="PORT",
        type=number("--port"),
        default=8765,
        help="WebSocket port on 127.0.0.1 (default: 8765; 0: any)",
    )
    add_frame_id(p)
    add_layout_options(p)
    add_config_options(p)
    p.add_argument(
        "--allow-origin",
        action="append",
        default=[],
        metavar="ORIGIN",
        help="also let web pages from ORIGIN connect, e.g. https://app.foxglove.dev (repeatable; default: only "
        "pages served from localhost, and clients that send no Origin, such as the Foxglove desktop app)",
    )
    p.add_argument("--max-clients", type=number("--max-clients"), default=8, help="clients at once (default: 8)")
    p.add_argument(
        "--max-backlog",
        type=number("--max-backlog"),
        default=8.0,
        metavar="MB",
        help="a client that falls this many MB behind is dropped, so it cannot stall the rest (default: 8)",
    )
    add_source_options(p, serial="--serial")


def _serve(args: argparse.Namespace) -> int:
    from ...io.foxglove import HOST, FoxgloveStream

    source, what = _source(args, args.serial, None, scan_config(args))
    bins, angle_min, direction = layout(args)
    warn_empty_bins(bins, args.model, args.hz if args.virtual else None)
    with FoxgloveStream(
        args.ws_port,
        topic=args.topic_name,
        frame_id=args.frame_id,
        bins=bins,
        angle_min=angle_min,
        direction=direction,
        allow_origins=tuple(args.allow_origin),
        max_clients=args.max_clients,
        max_backlog=round(args.max_backlog * 1e6),
    ) as stream:
        print(f"ws://{HOST}:{stream.port}", flush=True)
        print(
            f"streaming {what} as foxglove.LaserScan on {args.topic_name} to Foxglove: "
            f"open ws://localhost:{stream.port} (Ctrl-C to stop)",
            file=sys.stderr,
        )
        try:
            for stamp, scan in source:
                stream.publish(scan, stamp)
        except KeyboardInterrupt:
            pass
        c = stream.guard.counts
        print(
            f"published {stream.published} scans; clients: {c['accepted']} accepted, {c['dropped_stalled']} dropped "
            f"for stalling, refused: {c['bad_origin']} foreign Origin, {c['bad_host']} foreign Host, "
            f"{c['bad_request']} malformed, {c['full']} over --max-clients",
            file=sys.stderr,
        )
    return 0


#: ``ld19 serve``: live scans to Foxglove over a local WebSocket.
SERVE = Command(
    "serve", "stream live scans to Foxglove over WebSocket on 127.0.0.1 (needs foxglove-sdk)", _serve_options, _serve
)


def _view_options(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group(required=True)
    add_port(src, "(a real sensor)", nargs="?", default=None)
    src.add_argument("--virtual", action="store_true", help="the virtual LD19 (no hardware needed)")
    src.add_argument("--log", default=None, help=_LOG_HELP)
    p.add_argument(
        "--http-port",
        type=number("--http-port"),
        default=8019,
        help="port of the page on 127.0.0.1 (default: 8019; 0: any free one)",
    )
    p.add_argument("--open", action="store_true", help="open the page in the default web browser")
    add_behaviour(p, "also draw this behaviour's window and the twist it computes from each scan")
    add_goal(
        p,
        "with --virtual in the world frame of the virtual room (--room; the robot stands at its start pose), "
        "else in the sensor's frame (x forward, y left); the same at every scan: the view does not move the robot",
    )
    add_source_options(p, serial="PORT")


def _view(args: argparse.Namespace) -> int:
    import webbrowser

    from ...io.view import BehaviourRunner, ViewServer

    goal = _view_goal(args)
    streams: list[Stream] = []  # the source's stream, for its counters (a serial source renews it on reconnecting)
    source, what = _source(args, args.port, streams.append)
    behaviour = BehaviourRunner(args.behaviour, goal) if args.behaviour else None
    hello = {"source": what, "behaviour": None if behaviour is None else behaviour.window}
    with ViewServer(args.http_port, hello=hello) as server:
        print(server.url, flush=True)
        print(f"showing {what} at {server.url} (Ctrl-C to stop)", file=sys.stderr)
        if args.open:
            webbrowser.open(server.url)
        try:
            for _, scan in source:
                server.publish(scan, streams[-1].stats, completed=time.time(), behaviour=behaviour)
        except KeyboardInterrupt:
            pass
        print(f"published {server.published} scans, sent {server.sent} to pages", file=sys.stderr)
    return 0


def _view_goal(args: argparse.Namespace) -> tuple[float, float] | None:
    """``--goal`` checked against ``--behaviour``, in the robot frame (x, y m): with ``--virtual`` moved from the
    room's world frame to that of the robot standing at its start pose."""
    goal = goal_for(args.behaviour, args.goal)
    if goal is None or not args.virtual:
        return goal
    from ...sim import room
    from ...sim.registry import robot_frame

    return robot_frame(goal, room(args.room).start_pose)


#: ``ld19 view``: live scans on a radar page in a local browser.
VIEW = Command(
    "view", "show live scans in a browser: a radar page on 127.0.0.1 (needs websockets)", _view_options, _view
)
