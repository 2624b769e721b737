"""The commands of a real sensor on a serial port: ``scan`` (live status), ``record`` (a log) and ``motor``.

Ranges in metres, bearings in degrees counter-clockwise in the robot frame (REP-103), rates in Hz, times in
seconds of the host's monotonic clock.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
import time
from typing import TYPE_CHECKING, Any, NoReturn

from ...errors import LD19ValueError, OutputExistsError, OutputWriteError
from .options import add_baud, add_config_options, add_force, add_model, add_port, add_port_options, number, scan_config
from .parser import Command
from .safety import GrowingOutput

if TYPE_CHECKING:
    from ...io.logs import LogWriter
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
    out = GrowingOutput(args.file, force=args.force)
    log = _create_log(out, model.name)
    try:
        port = open_serial(args.port, baud, 0.05)
    except BaseException:
        log.close()
        out.abandon()  # it holds only the header this run wrote
        raise
    try:
        print(f"recording {args.port} at {baud} baud to {args.file}{_replacing(out)} (Ctrl-C to stop)", file=sys.stderr)
        _record_to(log, out, port, args.port, deadline, status)
    finally:
        port.close()
    return 0


def _create_log(out: GrowingOutput, model: str) -> LogWriter:
    """The log at ``out.path``, created exclusively: a file made there meanwhile is refused, never replaced."""
    from ...io.logs import LogWriter
    from ...io.publish import exists_message

    try:
        return LogWriter(out.path, model=model, exclusive=True)
    except FileExistsError:
        raise OutputExistsError(exists_message(out.target)) from None


def _replacing(out: GrowingOutput) -> str:
    if not out.replacing:
        return ""
    return f" (written as {out.path.name} until it has data on disk, then moved over the old {out.target.name})"


def _record_to(
    log: LogWriter, out: GrowingOutput, port: Any, name: str, deadline: float | None, status: _RecordStatus
) -> None:
    """Copy the port's reads (with their monotonic and wall-clock times) to ``log`` until the deadline, Ctrl-C,
    SIGTERM/SIGHUP (the CLI turns both into ``KeyboardInterrupt``) or the port going away, handing the data to the
    operating system at least every :data:`FLUSH_PERIOD`; then sync, close and print the summary. A failing write
    (a full disk, an I/O error) stops the recording: :func:`_write_failed` says what the file keeps."""
    import serial

    flushed = time.monotonic()
    try:
        while deadline is None or time.monotonic() < deadline:
            try:
                data = port.read(max(1, port.in_waiting))
            except (serial.SerialException, OSError) as exc:
                print(f"ld19: {name} went away ({exc}); the log so far is kept", file=sys.stderr)
                break
            now = time.monotonic()
            if data:
                log.write(data, now, time.time())
            if now - flushed >= FLUSH_PERIOD:
                _flush(log, out)
                flushed = now
            status.update(data, now, log.bytes_written)
    except KeyboardInterrupt:
        pass
    except OSError as exc:
        _write_failed(log, out, exc)
    try:
        log.sync()
        log.close()
    except OSError as exc:
        _write_failed(log, out, exc)
    _settle(log, out)


#: s: the longest the recorder keeps read data in its own buffer (a ``kill -KILL`` loses at most this much).
FLUSH_PERIOD = 0.5


def _flush(log: LogWriter, out: GrowingOutput) -> None:
    log.flush()
    if log.records:
        out.settle()


def _settle(log: LogWriter, out: GrowingOutput) -> None:
    """The recording ended normally: publish it (or, with nothing read over an old file, leave that file be)."""
    end = "\n" if sys.stderr.isatty() else ""
    if out.replacing and not log.records:
        out.abandon()
        print(f"{end}read nothing: {out.target} left as it was", file=sys.stderr)
        return
    out.settle()
    print(f"{end}wrote {log.bytes_written} bytes in {log.records} reads to {out.target}", file=sys.stderr)


def _write_failed(log: LogWriter, out: GrowingOutput, exc: OSError) -> NoReturn:
    """Stop after a failed write: close what is open, keep what the file holds, and raise the one line that says
    truthfully what that is (read back from the disk, not counted from what was meant to be written)."""
    from ...io.salvage import GoodChunks

    with contextlib.suppress(OSError):
        log.close()  # its flush fails again; the file is closed all the same
    good = GoodChunks(out.path)
    kept = sum(len(chunk.data) for chunk in good)
    if good.records:
        out.settle()
        what = f"{out.target} keeps the first {good.records} reads ({kept} bytes) of the {log.records} read"
    else:
        out.abandon()
        what = f"{out.target} left as it was" if out.replacing else f"no read was kept ({out.target} removed)"
    reason = exc.strerror or str(exc)
    raise OutputWriteError(exc.errno, f"cannot write {out.target}: {reason}; recording stopped, {what}") from None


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
