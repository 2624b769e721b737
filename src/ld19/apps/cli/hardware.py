"""The commands of a real sensor on a serial port: ``scan`` (live status), ``record`` (a log) and ``motor``.

Ranges in metres, bearings in degrees counter-clockwise in the robot frame (REP-103), rates in Hz, times in
seconds of the host's monotonic clock.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import LD19ValueError
from .options import add_baud, add_config_options, add_force, add_model, add_port, add_port_options, number, scan_config
from .parser import Command
from .safety import safe_output

if TYPE_CHECKING:
    from ...scan import Scan
    from ...stream import Stream

__all__ = ["MOTOR", "RECORD", "SCAN"]


def _scan_options(p: argparse.ArgumentParser) -> None:
    add_port_options(p)
    add_config_options(p)


def _status_line(scan: Scan, stream: Stream) -> str:
    """One scan's rate, points, losses and nearest valid return (m, and its bearing in degrees)."""
    import numpy as np

    valid = scan.valid
    nearest = float(np.min(scan.range[valid])) if valid.any() else math.nan
    bearing = float(np.degrees(scan.angle[valid][np.argmin(scan.range[valid])])) if valid.any() else 0
    return (
        f"{scan.frequency:5.2f} Hz  {len(scan):4d} points ({int(valid.sum()):4d} valid)  "
        f"lost packets {scan.lost_packets}  CRC errors {stream.stats.crc_errors}  "
        f"nearest {nearest:5.2f} m at {bearing:+6.1f} deg"
    )


def _scan(args: argparse.Namespace) -> int:
    from ...io.serial import Lidar

    deadline = None if args.seconds is None else time.monotonic() + args.seconds
    last_print = 0.0
    with Lidar(args.port, args.model, baudrate=args.baud, config=scan_config(args)) as lidar:
        print(f"reading {args.model} on {args.port} at {lidar.baudrate} baud (Ctrl-C to stop)")
        try:
            while deadline is None or time.monotonic() < deadline:
                for scan in lidar.read_scans():
                    now = time.monotonic()
                    if now - last_print < 0.25:
                        continue
                    last_print = now
                    print(_status_line(scan, lidar.stream), flush=True)
        except KeyboardInterrupt:
            pass
    return 0


#: ``ld19 scan PORT``: the live status of a real sensor.
SCAN = Command("scan", "live status of a real sensor on a serial port", _scan_options, _scan)


def _record_options(p: argparse.ArgumentParser) -> None:
    add_port_options(p)
    p.add_argument("file", help="log file to write (ld19 log format 2; `ld19 replay` and `ld19 export` read it)")
    add_config_options(p)
    add_force(p)


def _record(args: argparse.Namespace) -> int:
    from ...io.serial import open_serial
    from ...protocol import MODELS
    from ...stream import Stream

    model = MODELS[args.model]
    baud = args.baud or model.baud
    if baud is None:
        raise SystemExit(f"ld19: the {model.name} has no published baud rate: pass --baud")
    started = time.monotonic()
    deadline = None if args.seconds is None else started + args.seconds
    status = _RecordStatus(Stream(model, scan_config(args)), args.seconds)
    with safe_output(args.file, force=args.force) as tmp:
        port = open_serial(args.port, baud, 0.05)
        try:
            print(f"recording {args.port} at {baud} baud to {args.file} (Ctrl-C to stop)", file=sys.stderr)
            _record_to(tmp, port, args, model.name, deadline, status)
        finally:
            port.close()
    return 0


def _record_to(
    tmp: Path, port: Any, args: argparse.Namespace, model: str, deadline: float | None, status: _RecordStatus
) -> None:
    """Copy the port's reads (with their monotonic and wall-clock times) to a log at ``tmp`` until the deadline,
    Ctrl-C, SIGTERM/SIGHUP (the CLI turns both into ``KeyboardInterrupt``) or the port going away; then flush,
    close and print the summary. The caller renames ``tmp`` to the log's name."""
    import serial

    from ...io.logs import LogWriter

    with LogWriter(tmp, model=model) as log:
        try:
            while deadline is None or time.monotonic() < deadline:
                data = port.read(max(1, port.in_waiting))
                now = time.monotonic()
                if data:
                    log.write(data, now, time.time())
                status.update(data, now, log.bytes_written)
        except KeyboardInterrupt:
            pass
        except (serial.SerialException, OSError) as exc:
            print(f"ld19: {args.port} went away ({exc}); the log so far is kept", file=sys.stderr)
        log.flush()
        end = "\n" if sys.stderr.isatty() else ""
        print(f"{end}wrote {log.bytes_written} bytes in {log.records} reads to {args.file}", file=sys.stderr)


class _RecordStatus:
    """``ld19 record``'s progress on stderr, once a second: time, bytes, and the scans the bytes make so far."""

    def __init__(self, stream: Stream, seconds: float | None) -> None:
        self.stream, self.seconds, self.next = stream, seconds, 1.0
        self.started = time.monotonic()
        self.tty = sys.stderr.isatty()

    def update(self, data: bytes, now: float, written: int) -> None:
        scans = self.stream.feed(data)
        elapsed = now - self.started
        if elapsed < self.next:
            return
        self.next = math.floor(elapsed) + (1.0 if self.tty else 5.0)
        hz = f", {scans[-1].frequency:.1f} Hz" if scans else ""
        total = f" of {self.seconds:g}" if self.seconds is not None else ""
        s = self.stream.stats
        line = f"recording: {elapsed:.0f}{total} s, {written} bytes, {s.scans} scans{hz}, {s.crc_errors} CRC errors"
        sys.stderr.write(f"\r{line}\x1b[K" if self.tty else f"{line}\n")
        sys.stderr.flush()


#: ``ld19 record PORT OUT``: a serial port's bytes to a log, with arrival times (s).
RECORD = Command(
    "record",
    "record the bytes of a serial port, with monotonic and wall-clock arrival times, to a log",
    _record_options,
    _record,
    description="Record the bytes exactly as read (the scan options only shape the status line printed each "
    "second; `ld19 export` applies them to the log).",
)


def _motor_options(p: argparse.ArgumentParser) -> None:
    add_port(p, "(its RX must be wired to the adapter's TX)")
    p.add_argument("action", choices=["start", "stop", "hz"], help="start, stop, or hz N: set the rate to N Hz")
    p.add_argument(
        "value", nargs="?", type=number("value"), default=None, help="the rate in Hz, for `hz` (LD14P: 2..8)"
    )
    add_model(p, default="LD14P")
    add_baud(p)


def _motor(args: argparse.Namespace) -> int:
    from ...commands import encode_scan_hz, encode_start, encode_stop, require_commands
    from ...io.serial import send_frame

    model = require_commands(args.model)  # before touching the port: the error says how that model is driven
    if (args.action == "hz") != (args.value is not None):
        raise LD19ValueError("`motor PORT hz N` takes the rate N in Hz; `start` and `stop` take no value")
    if args.action == "hz":
        frame = encode_scan_hz(args.value, model)
    else:
        frame = encode_start(model) if args.action == "start" else encode_stop(model)
    baud = args.baud or model.baud
    if baud is None:
        raise LD19ValueError(f"the {model.name} has no published baud rate: pass --baud")
    send_frame(args.port, frame, baud)
    what = f"hz {args.value:g}" if args.action == "hz" else args.action
    print(f"sent {what} to the {model.name} on {args.port}: {frame.hex(' ').upper()}")
    return 0


#: ``ld19 motor PORT start|stop|hz N``: drive a sensor that takes commands.
MOTOR = Command(
    "motor",
    "start or stop a sensor that takes commands (LD14P), or set its rotation rate",
    _motor_options,
    _motor,
)
