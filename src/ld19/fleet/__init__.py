"""Fleet scale: many robots' LD19 logs to Parquet, in this process or on a Dask cluster (the ``fleet`` extra).

>>> import ld19.fleet
>>> summary = ld19.fleet.convert(["logs/robot-1/0800.ld19", "logs/robot-2/0800.ld19"], "fleet-parquet")
>>> days = ld19.fleet.summarise("fleet-parquet").to_pandas()

The same on a cluster and a bucket: ``convert(paths, "s3://fleet/parquet", client=dask.distributed.Client(...))``
(any fsspec URL; one task per log).

- :func:`convert`: each log (one Dask task per log with a ``client``) becomes ``out/scans/<robot>/<log>.parquet``,
  one row per complete scan (:data:`SCAN_SCHEMA`), written as it streams; one summary row per log
  (:data:`SUMMARY_SCHEMA`) is returned and written to ``out/summary.parquet``.
- :func:`summarise`: per-robot, per-day table (:data:`DAY_SCHEMA`): hours, scans, nearest-return percentiles,
  lost packets, dropouts, CRC failure rate.
- :func:`~ld19.fleet.log.convert_log`: the per-log function itself, free of shared state (bytes in, a file out).

Paths are fsspec URLs (local files, ``memory://``, ``s3://`` with s3fs). The layout and schemas are documented in
:mod:`ld19.fleet.schema`; scaling figures in ``docs/scaling.md``. ``import ld19`` never imports this package.
"""

from __future__ import annotations

from ..io._extra import missing

try:
    import fsspec  # noqa: F401
    import pyarrow  # noqa: F401
except ImportError as exc:  # the message names the pip command
    raise missing(exc.name or "pyarrow", "ld19.fleet", extra="fleet") from exc

from .log import CLOCKS, Clock, Job, convert_log
from .run import convert, plan
from .schema import DAY_SCHEMA, ROW_GROUP, SCAN_SCHEMA, SUMMARY_SCHEMA
from .summary import summarise

__all__ = [
    "CLOCKS",
    "DAY_SCHEMA",
    "ROW_GROUP",
    "SCAN_SCHEMA",
    "SUMMARY_SCHEMA",
    "Clock",
    "Job",
    "convert",
    "convert_log",
    "plan",
    "summarise",
]
