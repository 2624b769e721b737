"""One log to one Parquet file: the per-log function that ``ld19.fleet.convert`` runs in-process or as a Dask task.

:func:`convert_log` streams the log through :class:`ld19.Stream` read by read and writes the complete scans in
batches of :data:`~ld19.fleet.schema.ROW_GROUP`, so its memory does not grow with the log's length. It depends on
its :class:`Job` alone (no shared state), writes to a temporary name and renames the file into place at the end:
running it twice, or again after a worker died half-way, leaves the same single file.
"""

from __future__ import annotations

import math
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, BinaryIO, Final

import fsspec
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from fsspec.implementations.local import LocalFileSystem

from .. import __version__
from ..errors import LD19ValueError, OutputExistsError
from ..io.logs import LogFormatError, no_lidar_data, read_log, read_log_model
from ..io.publish import exists_message, publish
from ..protocol import MODELS
from ..scan import LaserScans
from ..scan_config import ScanConfig
from ..stamp_clocks import TABLE_CLOCKS, TableClock
from ..stream import Stream
from .schema import ROW_GROUP, SCAN_SCHEMA

__all__ = ["CLOCKS", "Clock", "Job", "convert_log", "scans_path", "tmp_name"]

#: The clock a log's scans are stamped with: ld19.stamp_clocks.TABLE_CLOCKS says what each means.
Clock = TableClock
#: The clock names (ld19.stamp_clocks.TABLE_CLOCKS).
CLOCKS: Final = TABLE_CLOCKS
Progress = Callable[[int, int], None]


@dataclass(frozen=True, slots=True)
class Job:
    """One log to convert: where it is, what to call it, where and how to write it (all picklable)."""

    source: str  #: fsspec URL (or path) of the ld19 log or raw capture
    robot: str  #: robot id (a directory name under ``out/scans``)
    log: str  #: log id, unique per robot (the file name under ``out/scans/<robot>``)
    out: str  #: fsspec URL of the output directory
    bins: int = 360  #: fixed bins per turn over [-pi, pi)
    clock: Clock = "auto"
    config: ScanConfig | None = None  #: mounting, masks, limits; ``include_incomplete`` is refused
    model: str = "LD19"  #: the model of raw captures (an ld19 log's own model wins, as in ``ld19.io.log_model``)
    run: str = ""  #: the run's token, in the temporary file's name (so a run removes only its own leftovers)
    #: Parquet codec: zstd (level 1: the smallest files), lz4 (26 % larger files, CPU about the same), snappy, none
    compression: str = "zstd"
    #: replace an earlier run's scans file of this log; ``False``: one there, even one that appeared while this
    #: log was converted, is kept and the log's row says so (``ld19 convert`` without ``--force``)
    replace: bool = True


def tmp_name(log: str, run: str, attempt: str) -> str:
    """The name a log's file is written under until it is whole (readers skip names that start with a dot)."""
    return f".{log}.parquet.{run}-{attempt}.tmp"


def scans_path(robot: str, log: str) -> str:
    """The scans file of a log, relative to the output directory ``out`` (a ``/``-separated path)."""
    return f"scans/{robot}/{log}.parquet"


@dataclass(slots=True)
class _Batch:
    """Complete scans waiting to be written: the ``LaserScans`` of some reads and each scan's lost packets."""

    parts: list[LaserScans] = field(default_factory=list)
    lost: list[np.ndarray] = field(default_factory=list)
    size: int = 0

    def add(self, scans: LaserScans) -> None:
        """Keep ``scans`` (one read's), with each scan's lost packets."""
        assert scans.lost_packets is not None  # a Stream's LaserScans always count them
        self.parts.append(scans)
        self.lost.append(scans.lost_packets.astype(np.int32))
        self.size += scans.stamp.size

    def table(self, job: Job, first_index: int) -> pa.Table:
        n, parts = self.size, self.parts
        offsets = pa.array(np.arange(0, (n + 1) * job.bins, job.bins, dtype=np.int32))
        scan_time = np.concatenate([p.scan_time for p in parts])
        with np.errstate(divide="ignore"):
            frequency = np.where(scan_time > 0, 1.0 / scan_time, 0.0)

        def text(value: str) -> pa.DictionaryArray:
            return pa.DictionaryArray.from_arrays(pa.array(np.zeros(n, np.int32)), pa.array([value]))

        def lists(name: str) -> pa.ListArray:
            values = np.concatenate([getattr(p, name) for p in parts]).ravel()
            return pa.ListArray.from_arrays(offsets, pa.array(values))

        columns = [
            text(job.robot),
            text(job.log),
            pa.array(np.arange(first_index, first_index + n, dtype=np.int32)),
            pa.array(np.concatenate([p.stamp for p in parts])),
            pa.array(scan_time),
            pa.array(np.concatenate([p.time_increment for p in parts])),
            pa.array(frequency),
            pa.array(np.concatenate(self.lost)),
            lists("ranges"),
            lists("intensities"),
        ]
        return pa.Table.from_arrays(columns, schema=SCAN_SCHEMA)


@dataclass(slots=True)
class _Tally:
    """What the summary row needs besides the stream's counters."""

    scans: int = 0
    first_stamp: float | None = None
    last_stamp: float | None = None
    last_scan_time: float = 0.0
    error: str | None = None
    output: str | None = None
    model: str | None = None
    clock: str | None = None


def _file_metadata(job: Job, model: str, clock: str) -> dict[bytes, bytes]:
    inc = 2 * math.pi / job.bins
    config = job.config or ScanConfig()
    cfg = config.resolve(MODELS[model])
    values = {
        "bins": job.bins,
        "angle_min": -math.pi,
        "angle_increment": inc,
        "range_min": cfg.range_min,
        "range_max": cfg.range_max,
        "model": model,
        "clock": clock,
        "source": job.source,
        "version": __version__,
    }
    return {f"ld19.{k}".encode(): str(v).encode() for k, v in values.items()}  # str(float) round-trips


class _Writer:
    """A Parquet file written batch by batch under a temporary name, renamed into place by :meth:`commit`."""

    def __init__(self, job: Job, model: str, clock: str) -> None:
        self.fs, root = fsspec.core.url_to_fs(job.out)
        rel = scans_path(job.robot, job.log)
        self.final = f"{root.rstrip('/')}/{rel}"
        folder = self.final.rsplit("/", 1)[0]
        self.tmp = f"{folder}/{tmp_name(job.log, job.run, uuid.uuid4().hex)}"
        self.fs.makedirs(folder, exist_ok=True)
        schema = SCAN_SCHEMA.with_metadata(_file_metadata(job, model, clock))
        self._file = self.fs.open(self.tmp, "wb")
        self._pq = pq.ParquetWriter(
            self._file,
            schema,
            compression=job.compression,
            compression_level=1 if job.compression == "zstd" else None,
            use_dictionary=["robot", "log"],
            use_byte_stream_split=["ranges.list.element", "intensities.list.element"],  # faster and smaller
            write_statistics=["robot", "log", "scan", "stamp"],
        )

    def write(self, table: pa.Table) -> None:
        self._pq.write_table(table, row_group_size=ROW_GROUP)

    def commit(self, replace: bool) -> None:
        """Close the file and move it to its final name: replacing an earlier run's file of the same log, or, unless
        ``replace``, refusing it (exclusively on local disks: of two runs the later is refused)."""
        self._pq.close()
        self._file.close()
        try:
            if isinstance(self.fs, LocalFileSystem):
                publish(self.tmp, self.final, replace=replace)
            elif not replace and self.fs.exists(self.final):  # object stores offer no exclusive rename
                raise OutputExistsError(exists_message(self.final))
            else:
                self.fs.mv(self.tmp, self.final)
        except BaseException:
            if self.fs.exists(self.tmp):
                self.fs.rm(self.tmp)
            raise

    def abandon(self) -> None:
        """Close and remove the temporary file (on an unexpected error)."""
        try:
            self._pq.close()
            self._file.close()
        finally:
            self.fs.rm(self.tmp)


def _model_and_clock(f: BinaryIO, job: Job) -> tuple[str, str]:
    """The model to decode with (as ``ld19.io.log_model`` chooses) and the clock of the stamps (host or sensor)."""
    stored = read_log_model(f)
    f.seek(0)
    if stored is None and job.clock == "host":
        raise LD19ValueError(f"{job.source} is a raw capture, which has no host times: use clock='auto' or 'sensor'")
    clock = "host" if stored is not None and job.clock != "sensor" else "sensor"
    return (stored if stored is not None and stored in MODELS and job.model == "LD19" else job.model), clock


def _stream(job: Job, model: str) -> Stream:
    config = job.config or ScanConfig()
    if config.include_incomplete:
        raise LD19ValueError("ld19.fleet keeps complete scans only: pass a ScanConfig with include_incomplete=False")
    return Stream(model, config, bins=job.bins)


def _flush(batch: _Batch, writer: _Writer, job: Job, tally: _Tally) -> _Batch:
    if batch.size:
        table = batch.table(job, tally.scans)
        if tally.first_stamp is None:
            tally.first_stamp = float(batch.parts[0].stamp[0])
        tally.last_stamp, tally.last_scan_time = float(batch.parts[-1].stamp[-1]), float(batch.parts[-1].scan_time[-1])
        writer.write(table)
        tally.scans += batch.size
    return _Batch()


def _pump(job: Job, f: BinaryIO, stream: Stream, writer: _Writer, tally: _Tally, progress: Progress | None) -> None:
    """Feed every read of the log to ``stream`` and write its complete scans; errors of the log end it early."""
    batch, feed, size, host = _Batch(), stream.feed_laserscans, _size(f), tally.clock == "host"
    try:
        for chunk in read_log(f):
            scans = feed(chunk.data, chunk.host_time if host else None)
            if scans.stamp.size:  # (len() would cost a Python call per read)
                batch.add(scans)
                if batch.size >= ROW_GROUP:
                    batch = _flush(batch, writer, job, tally)
                    if progress is not None:
                        progress(f.tell(), size)
    except (LogFormatError, ValueError) as exc:
        tally.error = str(exc)
    _flush(batch, writer, job, tally)
    if progress is not None:
        progress(size, size)


def _size(f: BinaryIO) -> int:
    """The size of an open file in bytes (its position is kept)."""
    here = f.tell()
    end = f.seek(0, 2)
    f.seek(here)
    return end


def _open(url: str) -> BinaryIO:
    """The log at ``url`` opened for reading: local files directly (fsspec's wrapper costs a call per read)."""
    fs, path = fsspec.core.url_to_fs(url)
    if isinstance(fs, LocalFileSystem):
        return open(path, "rb", buffering=1 << 20)
    handle: BinaryIO = fs.open(path, "rb", block_size=8 << 20)
    return handle


def _convert(job: Job, tally: _Tally, progress: Progress | None) -> Stream | None:
    with _open(job.source) as f:
        tally.model, tally.clock = _model_and_clock(f, job)
        stream = _stream(job, tally.model)
        writer = _Writer(job, tally.model, tally.clock)
        try:
            _pump(job, f, stream, writer, tally, progress)
        except BaseException:
            writer.abandon()
            raise
        if stream.stats.packets == 0:  # not lidar data: no scans file, the row says why
            writer.abandon()
            if tally.error is None:
                tally.error = str(no_lidar_data(job.source, stream.stats.bytes_fed))
            return stream
        writer.commit(job.replace)
        tally.output = scans_path(job.robot, job.log)
        return stream


def convert_log(job: Job, progress: Progress | None = None) -> dict[str, Any]:
    """Convert one log (see :class:`Job`); return its summary row (the fields of ``SUMMARY_SCHEMA``).

    A log that cannot be opened or read whole is not an exception: its row's ``error`` says why, and the scans read
    before the damage are kept. ``progress(done, total)`` (file bytes) is called after each row group and at the end.
    """
    tally = _Tally()
    try:
        stream = _convert(job, tally, progress)
    except (OSError, LogFormatError, ValueError) as exc:
        tally.error, stream = f"{type(exc).__name__}: {exc}", None
    if tally.output is None:
        _earlier_file(job, tally)
    return _summary_row(job, tally, stream)


def _earlier_file(job: Job, tally: _Tally) -> None:
    """A log that wrote no file this time may have one from an earlier run: the summary names what is on disk."""
    fs, root = fsspec.core.url_to_fs(job.out)
    rel = scans_path(job.robot, job.log)
    if fs.exists(f"{root.rstrip('/')}/{rel}"):
        tally.output = rel
        tally.error = f"{tally.error}; {rel} is an earlier run's file, kept"


def _summary_row(job: Job, tally: _Tally, stream: Stream | None) -> dict[str, Any]:
    stats = stream.stats if stream is not None else None
    first, last = tally.first_stamp, tally.last_stamp
    row: dict[str, Any] = {
        "robot": job.robot,
        "log": job.log,
        "source": job.source,
        "model": tally.model,
        "clock": tally.clock,
        "bytes": stats.bytes_fed if stats else 0,
        "packets": stats.packets if stats else 0,
        "crc_failures": stats.crc_errors if stats else 0,
        "rejected": stats.rejected if stats else 0,
        "lost_packets": stats.lost_packets if stats else 0,
        "scans": tally.scans,
        "partial_scans": stats.partial_scans if stats else 0,
        "duration": 0.0 if first is None or last is None else last + tally.last_scan_time - first,
        "first_stamp": first,
        "last_stamp": last,
        "error": tally.error,
        "output": tally.output,
    }
    return row
