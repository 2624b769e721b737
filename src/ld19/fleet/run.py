"""Many logs to Parquet: :func:`convert` runs :func:`~ld19.fleet.log.convert_log` per log, here or on Dask."""

from __future__ import annotations

import math
import uuid
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path, PurePosixPath
from typing import Any

import fsspec
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import LD19ValueError
from ..scan import check_bins
from ..scan_config import ScanConfig
from .log import CLOCKS, Clock, Job, convert_log, tmp_name
from .schema import SUMMARY_SCHEMA

__all__ = ["convert", "plan"]

#: ``progress(label, done, total)``: ``label`` is ``robot/log`` (done and total in file bytes) or ``"all logs"``
#: (done and total in logs). Under Dask, per-log calls come from the client's event-loop thread.
Progress = Callable[[str, float, float], None]
OVERALL = "all logs"
CODECS = ("zstd", "lz4", "snappy", "gzip", "none")  # the Parquet codecs pyarrow writes


def _ids(source: str) -> tuple[str, str]:
    """Robot and log ids of a log: its directory's name and its file name without the last extension."""
    path = PurePosixPath(fsspec.core.split_protocol(str(source))[1].rstrip("/"))
    robot, log = path.parent.name, path.stem
    for what, value in (("robot", robot), ("log", log)):
        if not value or value[0] in "._":
            raise LD19ValueError(
                f"{source}: the {what} id {value!r} (from the log's {'directory' if what == 'robot' else 'file'} "
                "name) must be non-empty and not start with '.' or '_': keep each robot's logs in a folder of its name"
            )
    return robot, log


def plan(
    paths: Iterable[str | Path],
    out: str | Path,
    *,
    bins: int = 360,
    clock: Clock = "auto",
    config: ScanConfig | None = None,
    model: str = "LD19",
    compression: str = "zstd",
    replace: bool = True,
) -> list[Job]:
    """The :class:`~ld19.fleet.log.Job` of each log in ``paths``; ``ValueError`` if two would write one file.
    ``replace``: see ``Job.replace``."""
    check_bins(bins, -math.pi)
    if compression not in CODECS:
        raise LD19ValueError(f"compression={compression!r}: expected one of {', '.join(CODECS)}")
    if clock not in CLOCKS:
        raise LD19ValueError(f"clock={clock!r}: expected one of {', '.join(CLOCKS)}")
    if config is not None and config.include_incomplete:
        raise LD19ValueError("ld19.fleet keeps complete scans only: pass a ScanConfig with include_incomplete=False")
    jobs: list[Job] = []
    seen: dict[tuple[str, str], str] = {}
    run = uuid.uuid4().hex[:12]
    for source in map(str, paths):
        robot, log = _ids(source)
        if (robot, log) in seen:
            raise LD19ValueError(
                f"{source} and {seen[robot, log]} would both be robot {robot!r} log {log!r}: rename one"
            )
        seen[robot, log] = source
        jobs.append(Job(source, robot, log, str(out), int(bins), clock, config, model, run, compression, replace))
    return jobs


def _error_row(job: Job, exc: BaseException) -> dict[str, Any]:
    """The summary row of a log whose task failed outright (a worker lost too often, an unexpected error)."""
    row: dict[str, Any] = dict.fromkeys(SUMMARY_SCHEMA.names, 0)
    row.update(robot=job.robot, log=job.log, source=job.source, model=None, clock=None, duration=0.0)
    row.update(first_stamp=None, last_stamp=None, output=None, error=f"{type(exc).__name__}: {exc}")
    return row


def _in_process(jobs: Sequence[Job], progress: Progress | None) -> list[dict[str, Any]]:
    rows = []
    for k, job in enumerate(jobs):
        label = f"{job.robot}/{job.log}"
        tick = None if progress is None else (lambda done, total, label=label: progress(label, done, total))
        try:
            rows.append(convert_log(job, tick))
        except Exception as exc:  # a bug or an unforeseen failure: reported in the summary, the rest go on
            rows.append(_error_row(job, exc))
        if progress is not None:
            progress(OVERALL, k + 1, len(jobs))
    return rows


def _task(job: Job, topic: str | None) -> dict[str, Any]:
    """A Dask task: one log; per-log progress goes to the client as events on ``topic``."""
    if topic is None:
        return convert_log(job)
    from distributed import get_worker

    worker, label = get_worker(), f"{job.robot}/{job.log}"
    return convert_log(job, lambda done, total: worker.log_event(topic, (label, done, total)))


def _on_dask(jobs: Sequence[Job], client: Any, progress: Progress | None) -> list[dict[str, Any]]:
    from distributed import as_completed

    topic = None if progress is None else f"ld19-convert-{uuid.uuid4().hex}"
    if progress is not None:
        client.subscribe_topic(topic, lambda event: progress(*event[1]))
    keys = [f"ld19-convert-{job.run}-{k}" for k, job in enumerate(jobs)]
    futures = client.map(_task, list(jobs), topic=topic, key=keys)
    index = {f.key: k for k, f in enumerate(futures)}
    rows: list[dict[str, Any] | None] = [None] * len(jobs)
    try:
        for done, future in enumerate(as_completed(futures), 1):  # type: ignore[no-untyped-call]
            k = index[future.key]
            try:
                rows[k] = future.result()
            except Exception as exc:  # KilledWorker after too many worker deaths, an unexpected error
                rows[k] = _error_row(jobs[k], exc)
            if progress is not None:
                progress(OVERALL, done, len(jobs))
    finally:
        if progress is not None:
            client.unsubscribe_topic(topic)
    return [row for row in rows if row is not None]


def _clean(jobs: Sequence[Job]) -> None:
    """Remove the temporary files that this run's tasks left behind when their worker died half-way."""
    for job in jobs:
        fs, root = fsspec.core.url_to_fs(job.out)
        for tmp in fs.glob(f"{root.rstrip('/')}/scans/{job.robot}/{tmp_name(job.log, job.run, '*')}"):
            fs.rm(tmp)


def _write_summary(out: str, table: pa.Table) -> None:
    """Write ``out/summary.parquet``: this run's rows, an earlier run's rows of other logs, and a row rebuilt from
    the file for each scans file on disk that no row names (its run was interrupted before its summary, or another
    convert wrote the summary at the same time), so the summary covers what is on disk."""
    fs, root = fsspec.core.url_to_fs(out)
    path = f"{root.rstrip('/')}/summary.parquet"
    if fs.exists(path):
        old = pq.read_table(path, filesystem=fs, schema=SUMMARY_SCHEMA)
        ours = {(r, g) for r, g in zip(table["robot"].to_pylist(), table["log"].to_pylist(), strict=True)}
        keep = [(r, g) not in ours for r, g in zip(old["robot"].to_pylist(), old["log"].to_pylist(), strict=True)]
        table = pa.concat_tables([old.filter(pa.array(keep, pa.bool_())), table])
    named = set(table["output"].to_pylist())
    files = sorted(fs.glob(f"{root.rstrip('/')}/scans/*/*.parquet"))
    rows = [_file_row(fs, file) for file in files if _relative(file) not in named]
    if rows:
        table = pa.concat_tables([table, pa.Table.from_pylist(rows, schema=SUMMARY_SCHEMA)])
    tmp = f"{root.rstrip('/')}/.summary.parquet.{uuid.uuid4().hex}.tmp"
    pq.write_table(table, tmp, filesystem=fs)
    fs.mv(tmp, path)


def _relative(file: str) -> str:
    """A scans file's path relative to the output directory (``scans/<robot>/<log>.parquet``)."""
    return "/".join(file.rstrip("/").split("/")[-3:])


def _file_row(fs: Any, file: str) -> dict[str, Any]:
    """The summary row of a scans file that no row names, rebuilt from the file: its scans, stamps and metadata;
    the stream's counters were not kept, and the row's ``error`` says so."""
    with fs.open(file, "rb") as handle:
        meta = pq.ParquetFile(handle).schema_arrow.metadata or {}
        times = pq.read_table(handle, columns=["stamp", "scan_time"])
    rel = _relative(file)
    _, robot, name = rel.split("/")
    stamps, turns = times["stamp"].to_pylist(), times["scan_time"].to_pylist()
    row: dict[str, Any] = dict.fromkeys(SUMMARY_SCHEMA.names, 0)
    row.update(robot=robot, log=name.removesuffix(".parquet"), output=rel, scans=len(stamps))
    row.update({k: meta.get(f"ld19.{k}".encode(), b"").decode() or None for k in ("source", "model", "clock")})
    row["source"] = row["source"] or rel
    row.update(first_stamp=stamps[0] if stamps else None, last_stamp=stamps[-1] if stamps else None)
    row["duration"] = stamps[-1] + turns[-1] - stamps[0] if stamps else 0.0
    row["error"] = (
        "no summary row (its run was interrupted, or ran at the same time): rebuilt from the file; counters unknown"
    )
    return row


def convert(
    paths: Iterable[str | Path],
    out: str | Path,
    *,
    client: Any = None,
    bins: int = 360,
    clock: Clock = "auto",
    config: ScanConfig | None = None,
    model: str = "LD19",
    compression: str = "zstd",
    progress: Progress | None = None,
    replace: bool = True,
) -> pa.Table:
    """Convert each log (ld19 log or raw capture, any fsspec URL) in ``paths`` to Parquet under ``out``.

    Each log becomes ``out/scans/<robot>/<log>.parquet`` (``ld19.fleet.SCAN_SCHEMA``: one row per complete scan,
    ``bins`` fixed bins over [-pi, pi)), the robot id being the log's directory name and the log id its file name
    without extension. ``clock`` is the clock of the stamps: ``auto`` (host times of ld19 logs, the sensor's clock
    for raw captures), ``host`` or ``sensor`` (see ``ld19.fleet.log.CLOCKS``). ``config`` (an ``ld19.ScanConfig``)
    applies to every log; ``model`` is that of raw captures; ``compression`` is the Parquet codec (see
    ``Job.compression``). With ``client=None`` the logs are converted here, one after the other; with a
    ``dask.distributed.Client`` each log is one task on its cluster (the workers must reach ``paths`` and ``out``).
    Returns the summary, one row per log in the order given (``SUMMARY_SCHEMA``), also written to
    ``out/summary.parquet``; a log that fails is a row with its ``error``, and the others complete. A log's scans
    file from an earlier run is replaced, or with ``replace=False`` kept (its row's ``error`` says so); the
    summary names the file on disk either way.
    """
    options = {"bins": bins, "clock": clock, "config": config, "model": model, "compression": compression}
    jobs = plan(paths, out, replace=replace, **options)  # type: ignore[arg-type]
    rows = _in_process(jobs, progress) if client is None else _on_dask(jobs, client, progress)
    _clean(jobs)
    table = pa.Table.from_pylist(rows, schema=SUMMARY_SCHEMA)
    _write_summary(str(out), table)
    return table
