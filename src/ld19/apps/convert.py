"""The engine of ``ld19 convert``: pick where to run (here, local worker processes, a scheduler), convert, report."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import fsspec
import pyarrow as pa

from ..errors import LD19ValueError, LogFormatError, OutputExistsError
from ..fleet.log import Clock, Job, scans_path
from ..fleet.run import convert, plan
from ..io.publish import exists_message

__all__ = ["run_convert"]


@contextmanager
def _client(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """``None`` (this process), a client of ``scheduler``, or of ``workers`` local processes on 127.0.0.1."""
    if scheduler is None and workers is None:
        yield None
        return
    from ..io._extra import missing

    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise missing("distributed", "ld19 convert --scheduler/--workers", extra="fleet") from exc
    if scheduler is not None:
        with Client(scheduler) as client:  # type: ignore[no-untyped-call]
            yield client
        return
    if workers is None or workers < 1:
        raise LD19ValueError(f"--workers {workers}: expected at least 1")
    options = {"threads_per_worker": 1, "processes": True, "host": "127.0.0.1", "dashboard_address": "127.0.0.1:0"}
    cluster = LocalCluster(n_workers=workers, **options)  # type: ignore[no-untyped-call]
    with cluster, Client(cluster) as client:  # type: ignore[no-untyped-call]
        yield client


def _report(summary: pa.Table) -> int:
    """Print one line per log and the totals; the number of logs that failed or read short."""
    bad = 0
    for row in summary.to_pylist():
        name = f"{row['robot']}/{row['log']}"
        if row["error"]:
            bad += 1
            print(f"{name}: {row['scans']} scans, ERROR {row['error']}")
        else:
            print(
                f"{name}: {row['scans']} scans, {row['duration']:.1f} s, {row['packets']} packets, "
                f"{row['crc_failures']} CRC failures, {row['lost_packets']} lost"
            )
    scans = sum(summary["scans"].to_pylist())
    print(f"{summary.num_rows} logs ({bad} with errors), {scans} scans")
    return bad


def _refuse_existing(jobs: Sequence[Job]) -> None:
    """Refuse, before any work, the logs whose scans file is there from an earlier run (``--force`` replaces)."""
    for job in jobs:
        fs, root = fsspec.core.url_to_fs(job.out)
        path = f"{root.rstrip('/')}/{scans_path(job.robot, job.log)}"
        if fs.exists(path):
            raise OutputExistsError(exists_message(path))


def run_convert(
    logs: Sequence[str],
    out: str,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    bins: int = 360,
    clock: Clock = "auto",
    model: str = "LD19",
    progress: Callable[[str, float, float], None] | None = None,
    force: bool = False,
) -> int:
    """Convert ``logs`` to Parquet under ``out`` (see :func:`ld19.fleet.convert`) and print the summary.

    An existing scans file of one of ``logs`` is refused at once unless ``force`` (and, converting, one that
    appears meanwhile is kept: the log's row says so). Returns the exit status: 0 when every log converted whole,
    1 when any log is reported with an error; when no log holds lidar data, raises that log's error (status 2).
    """
    if not force:
        _refuse_existing(plan(logs, out, bins=bins, clock=clock, model=model))
    with _client(scheduler, workers) as client:
        options = {"bins": bins, "clock": clock, "model": model, "progress": progress}
        summary = convert(logs, out, client=client, replace=force, **options)  # type: ignore[arg-type]
    bad = _report(summary)
    rows = summary.to_pylist()
    if rows and all(row["packets"] == 0 for row in rows):
        raise LogFormatError(rows[0]["error"])  # no log to convert: each row says why (no packets, damage, ...)
    print(f"wrote {out}/scans and {out}/summary.parquet", file=sys.stderr)
    return 1 if bad else 0
