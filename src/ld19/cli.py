"""The ``ld19`` command (also ``python -m ld19``): demo, live status, record, replay, plot, emulate, motor, convert.

Every subcommand has ``--help``. Errors from the lidar or from files are printed as one clear line and give exit
status 2; ``Ctrl-C`` ends the long-running ones cleanly (status 130 is not used: stopping is the normal end).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from . import __version__
from ._cli_safety import baud_rate, client_count, damage_status, port_number, run_guarded, safe_output
from .cli_options import add_config_options, add_layout_options, layout, scan_config, warn_empty_bins
from .protocol import MODELS, get_model
from .sim.world import ROOMS

if TYPE_CHECKING:
    from collections.abc import Iterator

    from .io.salvage import GoodChunks
    from .scan import Scan
    from .sim.pty import PtyLidar
    from .stream import Stream

__all__ = ["main"]


class _Progress:
    """A progress bar on stderr: redrawn in place on a terminal, one line per quarter otherwise (logs, CI)."""

    def __init__(self, width: int = 30) -> None:
        self.width = width
        self.quarter: dict[str, int] = {}

    def __call__(self, done: float, total: float, label: str) -> None:
        frac = 0.0 if total <= 0 else min(1.0, done / total)
        if sys.stderr.isatty():
            filled = int(frac * self.width)
            # \x1b[K clears what a longer line drawn before left behind
            sys.stderr.write(f"\r{label} [{'#' * filled}{'.' * (self.width - filled)}] {100 * frac:5.1f}%\x1b[K")
            if frac >= 1.0:
                sys.stderr.write("\n")
        elif int(frac * 4) > self.quarter.get(label, 0):
            self.quarter[label] = int(frac * 4)
            sys.stderr.write(f"{label}: {25 * int(frac * 4)}%\n")
        sys.stderr.flush()


def _model_name(text: str) -> str:
    """``--model``: any spelling :func:`ld19.get_model` accepts, turned into the model's own name."""
    try:
        return get_model(text).name
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from exc


class _GivenModel(argparse.Action):
    """``--model`` stores the name and records that it was given, so that a log's own model wins only by default."""

    def __call__(self, parser: argparse.ArgumentParser, ns: argparse.Namespace, value: Any, opt: Any = None) -> None:
        ns.model, ns.model_given = value, True


def _add_model(p: argparse.ArgumentParser, default: str = "LD19") -> None:
    p.add_argument(
        "--model",
        default=default,
        type=_model_name,
        action=_GivenModel,
        metavar="MODEL",
        help=f"sensor model: {', '.join(MODELS)} (any case, 'LDROBOT-' prefix allowed; default: {default})",
    )
    p.set_defaults(model_given=False)


def _requested_model(args: argparse.Namespace) -> str | None:
    """``--model`` if given, else ``None``: an ld19 log is then decoded with the model it names."""
    return str(args.model) if args.model_given else None


def _epoch(text: str) -> float:
    """``--start-time``: seconds since the Unix epoch, or an ISO 8601 date and time (UTC unless it says)."""
    import datetime

    try:
        return float(text)
    except ValueError:
        pass
    try:
        when = datetime.datetime.fromisoformat(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected seconds since the epoch or ISO 8601") from None
    return (when if when.tzinfo else when.replace(tzinfo=datetime.UTC)).timestamp()


def _add_port_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("port", help="serial port of the lidar, e.g. /dev/ttyUSB0 (or a path from `ld19 emulate`)")
    _add_model(p)
    p.add_argument("--baud", type=baud_rate, default=None, help="baud rate (default: the model's, 230400 for the LD19)")
    p.add_argument("--seconds", type=float, default=None, help="stop after this many seconds (default: until Ctrl-C)")


def _add_source_options(p: argparse.ArgumentParser, serial: str) -> None:
    """The options of the live scan sources (``serve``, ``view``); ``serial`` names the serial port's argument."""
    p.add_argument("--seconds", type=float, default=None, help="stop after this many seconds (default: Ctrl-C)")
    p.add_argument("--room", default="default", help="--virtual: built-in room (default: default)")
    p.add_argument("--hz", type=float, default=10.0, help="--virtual: rotation rate, 5..13 Hz (default: 10)")
    p.add_argument("--speed", type=float, default=1.0, help="--log: replay speed factor (default: 1)")
    p.add_argument("--baud", type=baud_rate, default=None, help=f"{serial}: baud rate (default: the model's)")
    _add_model(p)


def _add_force(p: argparse.ArgumentParser) -> None:
    p.add_argument("--force", action="store_true", help="overwrite the output if it exists (default: refuse)")


def _add_strict(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--strict",
        action="store_true",
        help="a damaged log (cut short, impossible record) is an error: exit 2 (default: use the good part, warn)",
    )


def _cmd_demo(args: argparse.Namespace) -> int:
    from .sim.demo import run_demo

    return run_demo(
        behaviour=args.behaviour,
        room_name=args.room,
        seconds=args.seconds,
        seed=args.seed,
        out_png=Path(args.out),
        out_json=Path(args.json) if args.json else None,
        progress=_Progress(),
    )


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from .sim.evaluate import run_evaluation

    return run_evaluation(
        rooms=args.rooms, seed=args.seed, out_json=Path(args.json), progress=_Progress(), family=args.family
    )


def _cmd_scan(args: argparse.Namespace) -> int:
    import numpy as np

    from .io.serial import Lidar
    from .scan_config import ScanConfig

    deadline = None if args.seconds is None else time.monotonic() + args.seconds
    last_print = 0.0
    with Lidar(args.port, args.model, baudrate=args.baud, config=ScanConfig(**scan_config(args))) as lidar:
        print(f"reading {args.model} on {args.port} at {lidar.baudrate} baud (Ctrl-C to stop)")
        try:
            while deadline is None or time.monotonic() < deadline:
                for scan in lidar.read_scans():
                    now = time.monotonic()
                    if now - last_print < 0.25:
                        continue
                    last_print = now
                    valid = scan.valid
                    nearest = float(np.min(scan.range[valid])) if valid.any() else math.nan
                    bearing = float(np.degrees(scan.angle[valid][np.argmin(scan.range[valid])])) if valid.any() else 0
                    s = lidar.stream.stats
                    print(
                        f"{scan.frequency:5.2f} Hz  {len(scan):4d} points ({int(valid.sum()):4d} valid)  "
                        f"lost packets {scan.lost_packets}  CRC errors {s.crc_errors}  "
                        f"nearest {nearest:5.2f} m at {bearing:+6.1f} deg",
                        flush=True,
                    )
        except KeyboardInterrupt:
            pass
    return 0


def _cmd_record(args: argparse.Namespace) -> int:
    from .io.serial import open_serial
    from .scan_config import ScanConfig
    from .stream import Stream

    model = MODELS[args.model]
    baud = args.baud or model.baud
    if baud is None:
        raise SystemExit(f"ld19: the {model.name} has no published baud rate: pass --baud")
    started = time.monotonic()
    deadline = None if args.seconds is None else started + args.seconds
    status = _RecordStatus(Stream(model, ScanConfig.from_kwargs(scan_config(args))), args.seconds)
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

    from .io.logs import LogWriter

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


def _log_scans(
    chunks: GoodChunks, model: str | None, include_incomplete: bool = False
) -> tuple[Iterator[Scan], Stream]:
    """The scans of a log, decoded as they are read (memory does not grow with the log), and the stream whose
    ``stats`` count them; a model stored in an ld19 log wins over the default ``--model``."""
    from .io.logs import log_model
    from .scan_config import ScanConfig
    from .stream import Stream

    stream = Stream(log_model(chunks.path, model), ScanConfig(include_incomplete=include_incomplete))

    def scans() -> Iterator[Scan]:
        for chunk in chunks:
            yield from stream.feed(chunk.data, host_time=chunk.host_time)
        yield from stream.flush()

    return scans(), stream


def _cmd_replay(args: argparse.Namespace) -> int:
    from array import array

    import numpy as np

    from .io.salvage import GoodChunks

    chunks = GoodChunks(args.file)
    scans, stream = _log_scans(chunks, _requested_model(args), include_incomplete=True)
    freqs = array("d")  # complete scans' rates (8 bytes each: an hour at 10 Hz is 288 kB)
    partial = 0
    for k, s in enumerate(scans):
        if s.complete:
            freqs.append(s.frequency)
        else:
            partial += 1
        if args.verbose:
            print(
                f"scan {k:5d}  t={s.start_time:9.3f} s  {s.frequency:5.2f} Hz  {len(s):4d} points  "
                f"lost {s.lost_packets}  {'complete' if s.complete else 'partial'}"
            )
    stats = stream.stats
    freq = float(np.median(freqs)) if freqs else math.nan
    print(
        f"{args.file}: {stats.bytes_fed} bytes, {stats.packets} packets, {stats.crc_errors} CRC errors, "
        f"{stats.rejected} impossible packets rejected, {stats.bytes_skipped} bytes skipped; "
        f"{len(freqs)} complete scans ({partial} partial), "
        f"median {freq:.2f} Hz, {stats.lost_packets} packets lost"
    )
    return damage_status(chunks, args.strict)


def _pick_scan(scans: Iterator[Scan], index: int | None, path: str) -> Scan:
    """The complete scan number ``index`` (negative: from the end; ``None``: the last), keeping at most
    ``-index`` scans in memory; a clear ``ValueError`` when the log holds fewer."""
    from collections import deque

    keep: deque[Scan] = deque(maxlen=1 if index is None or index >= 0 else -index)
    count = 0
    for scan in scans:
        if index is None or index < 0 or count == index:
            keep.append(scan)
        count += 1
    if count == 0:
        raise ValueError(f"{path} holds no complete scan (is it a capture of an LD19-family lidar?)")
    if len(keep) < (keep.maxlen or 1):
        raise ValueError(f"--scan {index}: {path} holds {count} complete scans (pick one of -{count}..{count - 1})")
    return keep[0]


def _cmd_plot(args: argparse.Namespace) -> int:
    from .io.salvage import GoodChunks
    from .plot import plot_scans

    out = Path(args.out)
    out = out if out.suffix else out.with_name(out.name + ".png")  # what matplotlib would write
    chunks = GoodChunks(args.file)
    scans, _ = _log_scans(chunks, _requested_model(args))
    chosen = _pick_scan(scans, args.scan, args.file)
    with safe_output(out, force=args.force) as tmp:
        plot_scans([chosen], tmp, title=f"{Path(args.file).name}: scan at t = {chosen.start_time:.2f} s")
    print(f"wrote {out}")
    return damage_status(chunks, args.strict)


def _cmd_emulate(args: argparse.Namespace) -> int:
    from .sim import VirtualLD19, room
    from .sim.drive import DrivenLD19, parse_drive
    from .sim.pty import PtyLidar

    world = room(args.room)
    options = {"model": args.model, "scan_hz": args.hz, "seed": args.seed, "keep_truth": False}
    drive = None if args.drive is None else parse_drive(args.drive)
    sensor = VirtualLD19(world, **options) if drive is None else DrivenLD19(world, drive, **options)
    with PtyLidar(sensor, link=args.link) as pty:
        try:  # from the first line on, a stop (Ctrl-C, SIGTERM, SIGHUP) is the normal end, link removed
            print(pty.path, flush=True)
            moving = "" if args.drive is None else f", robot driven by {args.drive}"
            print(
                f"virtual {args.model} in room {args.room!r} at {sensor.scan_hz:g} Hz{moving} on {pty.path} -> "
                f"{pty.slave_path} (Ctrl-C to stop)",
                file=sys.stderr,
            )
            _emulate_until(pty, args.seconds, args.drive is not None)
        except KeyboardInterrupt:
            pass
    return 0


def _emulate_until(pty: PtyLidar, seconds: float | None, report: bool) -> None:
    """Wait ``seconds`` (``None``: forever); with a moving robot print its pose on stderr once a second."""
    end = math.inf if seconds is None else time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        time.sleep(min(left, 1.0))
        if report:
            with pty.lock:
                t, (x, y, yaw) = pty.sensor.time, pty.sensor.pose
            print(f"t={t:.1f} s pose x={x:+.3f} m y={y:+.3f} m yaw={math.degrees(yaw):+.1f} deg", file=sys.stderr)
            sys.stderr.flush()


def _cmd_motor(args: argparse.Namespace) -> int:
    from .commands import encode_scan_hz, encode_start, encode_stop, require_commands
    from .io.serial import send_frame

    model = require_commands(args.model)  # before touching the port: the error says how that model is driven
    if (args.action == "hz") != (args.value is not None):
        raise ValueError("`motor PORT hz N` takes the rate N in Hz; `start` and `stop` take no value")
    if args.action == "hz":
        frame = encode_scan_hz(args.value, model)
    else:
        frame = encode_start(model) if args.action == "start" else encode_stop(model)
    baud = args.baud or model.baud
    if baud is None:
        raise ValueError(f"the {model.name} has no published baud rate: pass --baud")
    send_frame(args.port, frame, baud)
    what = f"hz {args.value:g}" if args.action == "hz" else args.action
    print(f"sent {what} to the {model.name} on {args.port}: {frame.hex(' ').upper()}")
    return 0


_EXPORT_STORAGE = {"rosbag2": "sqlite3", "mcap": "mcap"}


def _cmd_export(args: argparse.Namespace) -> int:
    try:
        from .io.ros import export_log
        from .scan_config import ScanConfig
    except ImportError as exc:  # MissingExtraError: the message names the pip command
        print(f"ld19: {exc}", file=sys.stderr)
        return 2
    import shutil

    bar = _Progress()
    bins, angle_min, direction = layout(args)
    warn_empty_bins(bins, MODELS[args.model])
    existed = os.path.lexists(args.out)
    try:
        stats = export_log(
            args.log,
            args.out,
            storage=_EXPORT_STORAGE[args.format],  # type: ignore[arg-type]
            frame_id=args.frame_id,
            bins=bins,
            angle_min=angle_min,
            direction=direction,
            scan_topic=args.topic_name,
            clock=args.clock,
            start_time=args.start_time,
            behaviour=args.behaviour,
            model=_requested_model(args),
            progress=lambda done, total: bar(done, total, "export"),
            config=ScanConfig(**scan_config(args)),
            strict=False,
        )
    except BaseException:
        if not existed:  # never leave a partial bag behind: the re-run would find it "exists already"
            shutil.rmtree(args.out, ignore_errors=True)
        raise
    topics = f"{stats.scans} LaserScan on {args.topic_name}" + (
        f", {stats.twists} Twist on /cmd_vel" if args.behaviour else ""
    )
    print(f"wrote {topics} to {stats.storage_file} in {stats.seconds:.1f} s")
    return damage_status(stats.log, args.strict) if stats.log is not None else 0


def _cmd_serve(args: argparse.Namespace) -> int:
    try:
        from .io.foxglove import HOST, FoxgloveStream, log_scans, serial_scans, virtual_scans
        from .scan_config import ScanConfig
    except ImportError as exc:  # MissingExtraError: the message names the pip command
        print(f"ld19: {exc}", file=sys.stderr)
        return 2
    until = None if args.seconds is None else time.monotonic() + args.seconds
    config = ScanConfig(**scan_config(args))
    if args.log is not None:
        source = log_scans(args.log, model=_requested_model(args), speed=args.speed, until=until, config=config)
        what = args.log
    elif args.serial is not None:
        source = serial_scans(args.serial, model=args.model, baudrate=args.baud, until=until, config=config)
        what = args.serial
    else:
        source = virtual_scans(args.room, model=args.model, scan_hz=args.hz, until=until, config=config)
        what = f"the virtual {args.model} in room {args.room!r}"
    bins, angle_min, direction = layout(args)
    warn_empty_bins(bins, MODELS[args.model], args.hz if args.virtual else None)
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
            f"{c['full']} over --max-clients",
            file=sys.stderr,
        )
    return 0


def _view_source(
    args: argparse.Namespace, until: float | None, watch: Callable[[Stream], None]
) -> tuple[Iterator[tuple[float, Scan]], str]:
    """``ld19 view``'s scans (a log, a serial port or the virtual LD19) and a description of them."""
    from .io.sources import log_scans, serial_scans, virtual_scans

    if args.log is not None:
        return log_scans(args.log, model=_requested_model(args), speed=args.speed, until=until, watch=watch), args.log
    if args.port is not None:
        return serial_scans(args.port, model=args.model, baudrate=args.baud, until=until, watch=watch), args.port
    scans = virtual_scans(args.room, model=args.model, scan_hz=args.hz, until=until, watch=watch)
    return scans, f"virtual {args.model}, room {args.room}"


def _cmd_view(args: argparse.Namespace) -> int:
    try:
        from .io.view import BehaviourRunner, ViewServer
    except ImportError as exc:  # MissingExtraError: the message names the pip command
        print(f"ld19: {exc}", file=sys.stderr)
        return 2
    import webbrowser

    streams: list[Stream] = []  # the source's stream, for its counters (a serial source renews it on reconnecting)
    until = None if args.seconds is None else time.monotonic() + args.seconds
    source, what = _view_source(args, until, streams.append)
    behaviour = BehaviourRunner(args.behaviour) if args.behaviour else None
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


def _cmd_convert(args: argparse.Namespace) -> int:
    from importlib.util import find_spec

    from .io._extra import missing

    absent = [name for name in ("pyarrow", "fsspec") if find_spec(name) is None]
    if absent:  # the message names the pip command
        print(f"ld19: {missing(absent[0], 'ld19 convert', extra='fleet')}", file=sys.stderr)
        return 2
    from .fleet.command import run_convert

    bar = _Progress()
    return run_convert(
        args.logs,
        args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        bins=args.bins,
        clock=args.clock,
        model=args.model,
        progress=lambda label, done, total: bar(done, total, label),
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``ld19`` command."""
    parser = argparse.ArgumentParser(prog="ld19", description=__doc__.split("\n")[0] if __doc__ else None)
    parser.add_argument("--version", action="version", version=f"ld19 {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("demo", help="closed-loop demo on the virtual LD19 (no hardware needed)")
    p.add_argument(
        "--behaviour",
        "--behavior",
        default="avoid",
        choices=["avoid", "follow", "guard"],
        help="the behaviour driving the robot: avoid obstacles, follow the nearest object, or guard (turn to face "
        "it) (default: avoid)",
    )
    p.add_argument(
        "--room", default="default", choices=list(ROOMS), help=f"built-in room: {', '.join(ROOMS)} (default: default)"
    )
    p.add_argument("--seconds", type=float, default=60.0, help="simulated seconds (default: 60)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    p.add_argument("--out", default="ld19-demo.png", help="PNG picture to write (default: ld19-demo.png)")
    p.add_argument("--json", default=None, help="also write the summary as JSON to this file")
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser(
        "evaluate",
        help="evaluate the behaviours over many random rooms and named scenarios (default 100 rooms: minutes)",
        description="Run avoid, follow and guard in closed loop in --rooms random rooms each, and the named "
        "scenarios, and write the results as JSON. The default of 100 rooms takes about 8 minutes per family on "
        "2 cores; the time grows with --rooms.",
    )
    p.add_argument("--rooms", type=int, default=100, help="random rooms per behaviour (default: 100, ~8 min)")
    p.add_argument("--seed", type=int, default=0, help="first room seed (default: 0)")
    p.add_argument(
        "--json",
        default="ld19-evaluation.json",
        help="JSON file to write the results to (default: ld19-evaluation.json in the current directory)",
    )
    p.add_argument(
        "--family",
        default="seed",
        choices=["seed", "improved", "both"],
        help="behaviour family: the seed's exact behaviours, behaviours.improved, or both side by side (default: seed)",
    )
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("scan", help="live status of a real sensor on a serial port")
    _add_port_options(p)
    add_config_options(p)
    p.set_defaults(func=_cmd_scan)

    p = sub.add_parser(
        "record",
        help="record the bytes of a serial port, with monotonic and wall-clock arrival times, to a log",
        description="Record the bytes exactly as read (the scan options only shape the status line printed each "
        "second; `ld19 export` applies them to the log).",
    )
    _add_port_options(p)
    p.add_argument("file", help="log file to write (ld19 log format 2; `ld19 replay` and `ld19 export` read it)")
    add_config_options(p)
    _add_force(p)
    p.set_defaults(func=_cmd_record)

    p = sub.add_parser("replay", help="decode a log (ld19 log or raw .bin capture) into scans and summarise")
    p.add_argument("file", help="log file or raw capture")
    _add_model(p)
    p.add_argument("-v", "--verbose", action="store_true", help="print one line per scan")
    _add_strict(p)
    p.set_defaults(func=_cmd_replay)

    p = sub.add_parser("plot", help="draw a scan of a log as a top-down picture (PNG)")
    p.add_argument("file", help="log file or raw capture")
    _add_model(p)
    p.add_argument("--out", default="scan.png", help="PNG to write (default: scan.png)")
    p.add_argument(
        "--scan", type=int, default=None, help="index of the complete scan to draw, negative from the end (default: -1)"
    )
    _add_force(p)
    _add_strict(p)
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("emulate", help="run the virtual LD19 on a pseudo-terminal and print its path")
    _add_model(p)
    p.add_argument(
        "--room", default="default", choices=list(ROOMS), help=f"built-in room: {', '.join(ROOMS)} (default: default)"
    )
    p.add_argument(
        "--hz", type=float, default=None, help="rotation rate within the model's range (default: its own, LD19: 10)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor's noise and dropouts (default: 0)")
    p.add_argument(
        "--drive",
        default=None,
        metavar="avoid|follow|guard|path:FILE",
        help="move the robot the sensor sits on: closed loop on a behaviour (its commands drive a simulated base "
        "from the scans the sensor sends), or path:FILE, lines of 'time_s x_m y_m yaw_rad' (world frame) followed "
        "exactly; the pose is printed on stderr each second (default: the robot stands still)",
    )
    p.add_argument("--link", default=None, help="path of the symlink to create (default: a temporary ttyLD19)")
    p.add_argument("--seconds", type=float, default=None, help="stop after this many seconds (default: Ctrl-C)")
    p.set_defaults(func=_cmd_emulate)

    p = sub.add_parser("motor", help="start or stop a sensor that takes commands (LD14P), or set its rotation rate")
    p.add_argument(
        "port", help="serial port of the lidar, e.g. /dev/ttyUSB0 (its RX must be wired to the adapter's TX)"
    )
    p.add_argument("action", choices=["start", "stop", "hz"], help="start, stop, or hz N: set the rate to N Hz")
    p.add_argument("value", nargs="?", type=float, default=None, help="the rate in Hz, for `hz` (LD14P: 2..8)")
    _add_model(p, default="LD14P")
    p.add_argument("--baud", type=baud_rate, default=None, help="baud rate (default: the model's: 230400)")
    p.set_defaults(func=_cmd_motor)

    p = sub.add_parser("export", help="export a log's scans to a ROS 2 bag (rosbag2 sqlite3 or MCAP; needs rosbags)")
    p.add_argument("log", help="log file (ld19 log or raw .bin capture)")
    p.add_argument("out", help="bag directory to create (it must not exist)")
    p.add_argument(
        "--format",
        default="rosbag2",
        choices=list(_EXPORT_STORAGE),
        help="rosbag2: sqlite3 storage (.db3); mcap: MCAP storage (.mcap, opens in Foxglove) (default: rosbag2)",
    )
    p.add_argument("--frame-id", default="laser", help="vendor frame_id: header.frame_id of the scans (default: laser)")
    p.add_argument(
        "--clock",
        default="wall",
        choices=["wall", "monotonic", "sensor"],
        help="stamps: wall = Unix-epoch time of the recording (default), monotonic = the recording host's "
        "time.monotonic, sensor = the sensor's own clock from --start-time",
    )
    p.add_argument(
        "--start-time",
        type=_epoch,
        default=None,
        metavar="TIME",
        help="when the capture began, s since the epoch or ISO 8601 (e.g. 2026-12-15T18:00:00+00:00): anchors "
        "--clock sensor and logs without wall-clock times (raw captures, format-1 logs) (default: the log's first "
        "wall-clock time, else the file's modification time)",
    )
    add_layout_options(p)
    add_config_options(p)
    p.add_argument(
        "--behaviour",
        default=None,
        choices=["avoid", "follow", "guard"],
        help="also write the behaviour's command for each scan to /cmd_vel (geometry_msgs/Twist)",
    )
    _add_model(p)
    _add_strict(p)
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("serve", help="stream live scans to Foxglove over WebSocket on 127.0.0.1 (needs foxglove-sdk)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--virtual", action="store_true", help="the virtual LD19")
    src.add_argument("--log", default=None, help="replay a log (ld19 log or raw capture) in real time")
    src.add_argument("--serial", default=None, help="a real sensor on this serial port, e.g. /dev/ttyUSB0")
    p.add_argument(
        "--port",
        dest="ws_port",
        metavar="PORT",
        type=port_number,
        default=8765,
        help="WebSocket port on 127.0.0.1 (default: 8765; 0: any)",
    )
    p.add_argument("--frame-id", default="laser", help="vendor frame_id: frame_id of the scans (default: laser)")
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
    p.add_argument("--max-clients", type=client_count, default=8, help="clients at once (default: 8)")
    p.add_argument(
        "--max-backlog",
        type=float,
        default=8.0,
        metavar="MB",
        help="a client that falls this many MB behind is dropped, so it cannot stall the rest (default: 8)",
    )
    _add_source_options(p, serial="--serial")
    p.set_defaults(func=_cmd_serve)

    p = sub.add_parser("view", help="show live scans in a browser: a radar page on 127.0.0.1 (needs websockets)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("port", nargs="?", default=None, help="serial port of a real sensor, e.g. /dev/ttyUSB0")
    src.add_argument("--virtual", action="store_true", help="the virtual LD19 (no hardware needed)")
    src.add_argument("--log", default=None, help="replay a log (ld19 log or raw capture) in real time")
    p.add_argument(
        "--http-port", type=int, default=8019, help="port of the page on 127.0.0.1 (default: 8019; 0: any free one)"
    )
    p.add_argument("--open", action="store_true", help="open the page in the default web browser")
    p.add_argument(
        "--behaviour",
        "--behavior",
        default=None,
        choices=["avoid", "follow", "guard"],
        help="also draw this behaviour's window and the twist it computes from each scan",
    )
    _add_source_options(p, serial="PORT")
    p.set_defaults(func=_cmd_view)

    p = sub.add_parser(
        "convert",
        help="convert logs to Parquet, one row per scan, here or on Dask (fleet extra); status 1 if a log failed",
    )
    p.add_argument("logs", nargs="+", metavar="LOG", help="logs or raw captures (paths or fsspec URLs: <robot>/<log>)")
    p.add_argument("--out", required=True, help="output directory or URL (scans/<robot>/<log>.parquet, summary)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786")
    where.add_argument("--workers", type=int, default=None, metavar="N", help="N local worker processes")
    p.add_argument("--bins", type=int, default=360, help="fixed bins per turn (default: 360, 1 degree)")
    p.add_argument(
        "--clock",
        default="auto",
        choices=["auto", "host", "sensor"],
        help="stamps: auto (host times of ld19 logs, sensor clock of raw captures), host, sensor (default: auto)",
    )
    _add_model(p)
    p.set_defaults(func=_cmd_convert)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``ld19`` command with ``argv`` (default: ``sys.argv[1:]``); returns the exit status (2: an error,
    told in one line on stderr; see :func:`ld19._cli_safety.run_guarded`)."""
    args = build_parser().parse_args(argv)
    return run_guarded(args.func, args)
