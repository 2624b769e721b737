"""The commands of logs and captures: ``replay`` (summary), ``plot`` (a PNG), ``export`` (a ROS 2 bag) and
``convert`` (Parquet, the fleet extra).

Times in seconds (the log's host clock, or the sensor's), rates in Hz; pictures and bags in the robot frame
(REP-103).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ...errors import LD19ValueError
from ...stamp_clocks import BAG_CLOCKS, TABLE_CLOCKS
from .options import (
    add_behaviour,
    add_bins,
    add_config_options,
    add_force,
    add_frame_id,
    add_layout_options,
    add_model,
    add_strict,
    epoch,
    layout,
    number,
    requested_model,
    scan_config,
    warn_empty_bins,
)
from .parser import Command
from .progress import ProgressBar
from .safety import damage_status, safe_output

if TYPE_CHECKING:
    from ...io.salvage import GoodChunks
    from ...scan import Scan
    from ...stream import Stream

__all__ = ["CONVERT", "EXPORT", "PLOT", "REPLAY"]


def _add_log(p: argparse.ArgumentParser, name: str = "file") -> None:
    p.add_argument(name, help="log file or raw capture")


def log_scans(chunks: GoodChunks, model: str | None, include_incomplete: bool = False) -> tuple[Iterator[Scan], Stream]:
    """The scans of a log, decoded as they are read (memory does not grow with the log), and the stream whose
    ``stats`` count them; a model stored in an ld19 log wins over the default ``--model``."""
    from ...io.logs import log_model
    from ...scan_config import ScanConfig
    from ...stream import Stream

    stream = Stream(log_model(chunks.path, model), ScanConfig(include_incomplete=include_incomplete))

    def scans() -> Iterator[Scan]:
        for chunk in chunks:
            yield from stream.feed(chunk.data, host_time=chunk.host_time)
        yield from stream.flush()

    return scans(), stream


def _replay_options(p: argparse.ArgumentParser) -> None:
    _add_log(p)
    add_model(p)
    p.add_argument("-v", "--verbose", action="store_true", help="print one line per scan")
    add_strict(p)


def _replay(args: argparse.Namespace) -> int:
    from array import array

    import numpy as np

    from ...io.logs import no_lidar_data
    from ...io.salvage import GoodChunks

    chunks = GoodChunks(args.file)
    scans, stream = log_scans(chunks, requested_model(args), include_incomplete=True)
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
    if stats.packets == 0:
        raise no_lidar_data(args.file, stats.bytes_fed, chunks.damage)
    freq = float(np.median(freqs)) if freqs else math.nan
    print(
        f"{args.file}: {stats.bytes_fed} bytes, {stats.packets} packets, {stats.crc_errors} CRC errors, "
        f"{stats.rejected} impossible packets rejected, {stats.bytes_skipped} bytes skipped; "
        f"{len(freqs)} complete scans ({partial} partial), "
        f"median {freq:.2f} Hz, {stats.lost_packets} packets lost"
    )
    return damage_status(chunks, args.strict)


#: ``ld19 replay LOG``: decode a log into scans and summarise it.
REPLAY = Command(
    "replay", "decode a log (ld19 log or raw .bin capture) into scans and summarise", _replay_options, _replay
)


def pick_scan(scans: Iterator[Scan], index: int | None, path: str, stream: Stream | None = None) -> Scan:
    """The complete scan number ``index`` (negative: from the end; ``None``: the last), keeping at most
    ``-index`` scans in memory; a clear ``ValueError`` when the log holds fewer (when ``stream``, the one decoding
    ``scans``, found no packet at all, the error says so)."""
    from collections import deque

    keep: deque[Scan] = deque(maxlen=1 if index is None or index >= 0 else -index)
    count = 0
    for scan in scans:
        if index is None or index < 0 or count == index:
            keep.append(scan)
        count += 1
    if count == 0 and stream is not None and stream.stats.packets == 0:
        from ...io.logs import no_lidar_data

        raise no_lidar_data(path, stream.stats.bytes_fed)
    if count == 0:
        raise LD19ValueError(f"{path} holds no complete scan (is it a capture of an LD19-family lidar?)")
    if len(keep) < (keep.maxlen or 1):
        raise LD19ValueError(f"--scan {index}: {path} holds {count} complete scans (pick one of -{count}..{count - 1})")
    return keep[0]


def _plot_options(p: argparse.ArgumentParser) -> None:
    _add_log(p)
    add_model(p)
    p.add_argument("--out", default="scan.png", help="PNG to write (default: scan.png)")
    p.add_argument(
        "--scan",
        type=number("--scan"),
        default=None,
        help="index of the complete scan to draw, negative from the end (default: -1)",
    )
    add_force(p)
    add_strict(p)


def _plot(args: argparse.Namespace) -> int:
    from ...io.salvage import GoodChunks
    from ..plot import plot_scans

    out = Path(args.out)
    out = out if out.suffix else out.with_name(out.name + ".png")  # what matplotlib would write
    chunks = GoodChunks(args.file)
    scans, stream = log_scans(chunks, requested_model(args))
    try:
        chosen = pick_scan(scans, args.scan, args.file, stream)
    except LD19ValueError:
        if chunks.damage is not None and stream.stats.packets == 0:
            raise chunks.damage from None  # a damaged header: say so, not "no packets"
        raise
    with safe_output(out, force=args.force) as tmp:
        plot_scans([chosen], tmp, title=f"{Path(args.file).name}: scan at t = {chosen.start_time:.2f} s")
    print(f"wrote {out}")
    return damage_status(chunks, args.strict)


#: ``ld19 plot LOG``: one scan of a log drawn top-down to a PNG.
PLOT = Command("plot", "draw a scan of a log as a top-down picture (PNG)", _plot_options, _plot)

_EXPORT_STORAGE = {"rosbag2": "sqlite3", "mcap": "mcap"}


def _export_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("log", help="log file (ld19 log or raw .bin capture)")
    p.add_argument("out", help="bag directory to create (refused if it exists, unless --force)")
    p.add_argument(
        "--format",
        default="rosbag2",
        choices=list(_EXPORT_STORAGE),
        help="rosbag2: sqlite3 storage (.db3); mcap: MCAP storage (.mcap, opens in Foxglove) (default: rosbag2)",
    )
    add_frame_id(p, "header.frame_id")
    p.add_argument(
        "--clock",
        default="wall",
        choices=BAG_CLOCKS,
        help="stamps: wall = Unix-epoch time of the recording (default), monotonic = the recording host's "
        "time.monotonic, sensor = the sensor's own clock from --start-time",
    )
    p.add_argument(
        "--start-time",
        type=epoch,
        default=None,
        metavar="TIME",
        help="when the capture began, s since the epoch or ISO 8601 (e.g. 2026-12-15T18:00:00+00:00): anchors "
        "--clock sensor and logs without wall-clock times (raw captures, format-1 logs) (default: the log's first "
        "wall-clock time, else the file's modification time)",
    )
    add_layout_options(p)
    add_config_options(p)
    add_behaviour(p, "also write the behaviour's command for each scan to /cmd_vel (geometry_msgs/Twist)")
    add_model(p)
    add_force(p)
    add_strict(p)


def _export(args: argparse.Namespace) -> int:
    from ...io.ros import export_log

    bar = ProgressBar()
    bins, angle_min, direction = layout(args)
    warn_empty_bins(bins, args.model)
    with safe_output(args.out, force=args.force, directory=True) as tmp:
        stats = export_log(
            args.log,
            tmp,
            storage=_EXPORT_STORAGE[args.format],  # type: ignore[arg-type]
            frame_id=args.frame_id,
            bins=bins,
            angle_min=angle_min,
            direction=direction,
            scan_topic=args.topic_name,
            clock=args.clock,
            start_time=args.start_time,
            behaviour=args.behaviour,
            model=requested_model(args),
            progress=lambda done, total: bar(done, total, "export"),
            config=scan_config(args),
            strict=False,
        )
    topics = f"{stats.scans} LaserScan on {args.topic_name}" + (
        f", {stats.twists} Twist on /cmd_vel" if args.behaviour else ""
    )
    print(f"wrote {topics} to {Path(args.out) / stats.storage_file.name} in {stats.seconds:.1f} s")
    return damage_status(stats.log, args.strict) if stats.log is not None else 0


#: ``ld19 export LOG``: a log's scans to a ROS 2 bag (sqlite3 or MCAP storage).
EXPORT = Command(
    "export",
    "export a log's scans to a ROS 2 bag (rosbag2 sqlite3 or MCAP; needs rosbags)",
    _export_options,
    _export,
)


def _convert_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("logs", nargs="+", metavar="LOG", help="logs or raw captures (paths or fsspec URLs: <robot>/<log>)")
    p.add_argument("--out", required=True, help="output directory or URL (scans/<robot>/<log>.parquet, summary)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786")
    where.add_argument(
        "--workers", type=number("--workers"), default=None, metavar="N", help="N local worker processes"
    )
    add_bins(p)
    p.add_argument(
        "--clock",
        default="auto",
        choices=TABLE_CLOCKS,
        help="stamps: auto (host times of ld19 logs, sensor clock of raw captures), host, sensor (default: auto)",
    )
    add_model(p)
    add_force(p)


def _convert(args: argparse.Namespace) -> int:
    from importlib.util import find_spec

    from ...io._extra import missing

    absent = [name for name in ("pyarrow", "fsspec") if find_spec(name) is None]
    if absent:
        raise missing(absent[0], "ld19 convert", extra="fleet")
    from ..convert import run_convert

    bar = ProgressBar()
    return run_convert(
        args.logs,
        args.out,
        scheduler=args.scheduler,
        workers=args.workers,
        bins=args.bins,
        clock=args.clock,
        model=args.model,
        progress=lambda label, done, total: bar(done, total, label),
        force=args.force,
    )


#: ``ld19 convert``: logs to Parquet, one row per scan, in this process or on a Dask cluster.
CONVERT = Command(
    "convert",
    "convert logs to Parquet, one row per scan, here or on Dask (fleet extra); status 1 if a log failed, 2 if none "
    "holds lidar data",
    _convert_options,
    _convert,
)
