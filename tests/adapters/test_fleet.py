"""ld19.fleet: 20 generated logs to Parquet in this process, on a 2-process LocalCluster, with a worker killed.

The in-process run is held to an independent reading of the same logs (``read_log`` into ``Stream``), and every
distributed run to the in-process one, row for row. The cluster listens on 127.0.0.1 only and is closed by its
fixture whatever the tests do.
"""

from __future__ import annotations

import datetime as dt
import math
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest

import ld19
import ld19.fleet as fleet
from ld19.apps.cli import main
from ld19.io import read_log
from support.fleet_logs import MIDNIGHT, FleetLog, make_fleet

if TYPE_CHECKING:  # dask and distributed take over a second to import: only the workers that run these tests pay it
    from distributed import Client


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> list[FleetLog]:
    return make_fleet(tmp_path_factory.mktemp("fleet") / "logs")


@pytest.fixture(scope="module")
def local(logs: list[FleetLog], tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, pa.Table]:
    """The in-process conversion of every log: the output directory and the summary."""
    out = tmp_path_factory.mktemp("fleet") / "local"
    return out, fleet.convert([f.path for f in logs], out)


@pytest.fixture(scope="module")
def client() -> Iterator[Client]:
    """Two worker processes (one thread each) on loopback; closed after the module, also on failure."""
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0"
    )
    try:
        with Client(cluster) as c:
            yield c
    finally:
        cluster.close()


def _scans(out: Path) -> pa.Table:
    """Every scan row under ``out``, sorted by robot, log and scan index."""
    table = ds.dataset(out / "scans", format="parquet").to_table()
    table = table.cast(pa.schema([f.with_type(pa.string()) if f.name in ("robot", "log") else f for f in table.schema]))
    return table.sort_by([("robot", "ascending"), ("log", "ascending"), ("scan", "ascending")])


def _same(a: pa.Table, b: pa.Table) -> bool:
    """Row-for-row equality of scan tables, NaN equal to NaN in the bins (``Table.equals`` has NaN != NaN)."""
    if a.schema != b.schema or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        if name in ("ranges", "intensities"):
            x, y = (t[name].combine_chunks() for t in (a, b))
            same = x.offsets.equals(y.offsets) and np.array_equal(x.values, y.values, equal_nan=True)
        else:
            same = a[name].to_pylist() == b[name].to_pylist()
        if not same:
            return False
    return True


def _oracle(path: Path) -> dict[str, Any]:
    """The scans of one log read independently: whole reads into ``Stream.feed`` (Scan objects)."""
    stream = ld19.Stream("LD19")
    scans: list[ld19.Scan] = []
    try:
        for chunk in read_log(path):
            scans += stream.feed(chunk.data, host_time=chunk.host_time)
    except ld19.io.LogFormatError:
        pass
    bins = [s.to_laserscan(360) for s in scans]
    return {
        "stamp": [b.stamp for b in bins],  # a LaserScan's stamp: the time of bin 0
        "lost": [s.lost_packets for s in scans],
        "frequency": [s.frequency for s in scans],
        "ranges": np.array([b.ranges for b in bins]).reshape(len(bins), 360),
        "intensities": np.array([b.intensities for b in bins]).reshape(len(bins), 360),
        "stats": stream.stats,
    }


def test_rows_are_the_streams_scans(logs: list[FleetLog], local: tuple[Path, pa.Table]) -> None:
    out, _ = local
    for log in logs:
        if log.kind == "text":
            continue
        table = pq.read_table(out / "scans" / log.robot / f"{log.log}.parquet")
        want = _oracle(log.path)
        assert table.num_rows == len(want["stamp"]) > 10, log
        assert table["scan"].to_pylist() == list(range(table.num_rows))
        assert table["stamp"].to_pylist() == want["stamp"]
        assert table["lost_packets"].to_pylist() == want["lost"]
        np.testing.assert_allclose(table["frequency"].to_numpy(), want["frequency"], rtol=1e-12)
        for name in ("ranges", "intensities"):
            got = table[name].combine_chunks().values.to_numpy().reshape(-1, 360)
            np.testing.assert_array_equal(got, want[name])
        assert sum(want["lost"]) == want["stats"].lost_packets


def test_summary_counts_every_log(logs: list[FleetLog], local: tuple[Path, pa.Table]) -> None:
    out, summary = local
    assert summary.schema.equals(fleet.SUMMARY_SCHEMA)
    assert pq.read_table(out / "summary.parquet").to_pylist() == summary.to_pylist()
    rows = summary.to_pylist()
    assert [(r["robot"], r["log"]) for r in rows] == [(f.robot, f.log) for f in logs]
    for log, row in zip(logs, rows, strict=True):
        want = _oracle(log.path)["stats"]
        assert (row["bytes"], row["packets"], row["crc_failures"], row["rejected"]) == (
            want.bytes_fed,
            want.packets,
            want.crc_errors,
            want.rejected,
        )
        assert (row["scans"], row["partial_scans"], row["lost_packets"]) == (
            want.scans,
            want.partial_scans,
            want.lost_packets,
        )
        assert row["clock"] == {"log": "host", "cut": "host", "raw": "sensor", "text": "sensor"}[log.kind]
        if log.kind == "cut":
            assert "cut short" in row["error"] and row["scans"] > 0
        elif log.kind == "text":
            assert "holds no LD19-family packets" in row["error"] and row["scans"] == 0
        else:
            assert row["error"] is None
            assert 1.0 < row["duration"] <= 2.5  # complete scans only: damage costs some
    assert sum(r["crc_failures"] for r in rows) > 0 and sum(r["lost_packets"] for r in rows) > 0


def test_schema_is_documented_and_read_back_by_pyarrow_and_dask(local: tuple[Path, pa.Table]) -> None:
    out, _ = local
    files = sorted((out / "scans").rglob("*.parquet"))
    assert len(files) == 19 and not list((out / "scans").rglob(".*"))  # 20 logs: the text one has no packets, no file
    for path in files:
        file = pq.ParquetFile(path)
        assert file.schema_arrow.remove_metadata().equals(fleet.SCAN_SCHEMA.remove_metadata())
        meta = file.schema_arrow.metadata
        assert meta[b"ld19.bins"] == b"360" and float(meta[b"ld19.angle_min"]) == -math.pi
        assert float(meta[b"ld19.angle_increment"]) == 2 * math.pi / 360
        assert Path(meta[b"ld19.source"].decode()).stem == path.stem and meta[b"ld19.model"] == b"LD19"
    for schema in (fleet.SCAN_SCHEMA, fleet.SUMMARY_SCHEMA, fleet.DAY_SCHEMA):
        for field in schema:
            assert field.name in (fleet.schema.__doc__ or "") + str(schema) and field.name.isidentifier()
    assert all(b"doc" in (f.metadata or {}) for f in fleet.SCAN_SCHEMA)
    by_arrow = _scans(out)
    import dask.dataframe as dd

    by_dask = dd.read_parquet(str(out / "scans")).compute()
    by_dask = by_dask.astype({"robot": str, "log": str}).sort_values(["robot", "log", "scan"])
    assert len(by_dask) == by_arrow.num_rows
    assert by_dask["stamp"].tolist() == by_arrow["stamp"].to_pylist()
    first = by_arrow["ranges"][0].values.to_numpy()
    np.testing.assert_array_equal(np.asarray(by_dask["ranges"].iloc[0], np.float32), first)


def test_memory_urls(logs: list[FleetLog], local: tuple[Path, pa.Table]) -> None:
    import fsspec

    memory = fsspec.filesystem("memory")
    sources = []
    for log in logs[:4]:
        url = f"memory://fleet-in/{log.robot}/{log.path.name}"
        memory.pipe(url, log.path.read_bytes())
        sources.append(url)
    summary = fleet.convert(sources, "memory://fleet-out")
    want = local[1].slice(0, 4).drop_columns(["source"])
    assert summary.drop_columns(["source"]).to_pylist() == want.to_pylist()
    with memory.open("memory://fleet-out/scans/r0/log0.parquet", "rb") as f:
        got = pq.read_table(f)
    assert _same(got, pq.read_table(local[0] / "scans/r0/log0.parquet"))
    memory.rm("memory://fleet-in", recursive=True)
    memory.rm("memory://fleet-out", recursive=True)


def test_local_cluster_gives_the_same_rows(
    logs: list[FleetLog], local: tuple[Path, pa.Table], client: Client, tmp_path: Path
) -> None:
    events: list[tuple[str, float, float]] = []
    summary = fleet.convert([f.path for f in logs], tmp_path, client=client, progress=lambda *e: events.append(e))
    assert summary.to_pylist() == local[1].to_pylist()
    assert _same(_scans(tmp_path), _scans(local[0]))
    assert [e for e in events if e[0] == "all logs"] == [("all logs", k, 20) for k in range(1, 21)]
    per_log = {label for label, _, _ in events} - {"all logs"}  # sent by the workers as Dask events
    assert per_log and per_log <= {f"{f.robot}/{f.log}" for f in logs}


def test_a_worker_killed_mid_run(
    logs: list[FleetLog], local: tuple[Path, pa.Table], client: Client, tmp_path: Path
) -> None:
    before = client.run(os.getpid)
    killed: list[int] = []

    def kill_on_first(label: str, done: float, total: float) -> None:
        if label == "all logs" and not killed:  # the first log is back; the others are queued or running
            pid = sorted(before.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    summary = fleet.convert([f.path for f in logs], tmp_path, client=client, progress=kill_on_first)
    client.wait_for_workers(2, timeout=60)
    assert killed and killed[0] not in client.run(os.getpid).values()  # the worker died and was replaced
    assert summary.to_pylist() == local[1].to_pylist()
    rows = _scans(tmp_path)
    keys = list(zip(rows["robot"].to_pylist(), rows["log"].to_pylist(), rows["scan"].to_pylist(), strict=True))
    assert len(keys) == len(set(keys))
    assert _same(rows, _scans(local[0]))
    assert not [p for p in tmp_path.rglob("*") if p.name.startswith(".")]


def test_summarise_per_robot_and_day(local: tuple[Path, pa.Table], client: Client) -> None:
    out, summary = local
    days = fleet.summarise(str(out))
    assert days.schema.equals(fleet.DAY_SCHEMA)
    assert fleet.summarise(str(out), client=client).equals(days)
    scans = _scans(out).to_pandas()
    stamp = scans["stamp"].to_numpy()
    scans["day"] = [dt.datetime.fromtimestamp(s, dt.UTC).date() if s > 1e9 else None for s in stamp]
    nearest = np.array([np.fmin.reduce(np.asarray(r, np.float64)) for r in scans["ranges"]])
    scans["nearest"] = nearest
    assert days.num_rows == scans.groupby(["robot", "day"], dropna=False).ngroups
    for row in days.to_pylist():
        day = row["day"]
        mine = scans[(scans["robot"] == row["robot"]) & (scans["day"].isna() if day is None else scans["day"] == day)]
        assert row["scans"] == len(mine)
        assert row["hours"] == pytest.approx(mine["scan_time"].sum() / 3600, rel=1e-9)
        assert row["lost_packets"] == mine["lost_packets"].sum()
        assert row["nearest_p50"] == pytest.approx(float(np.percentile(mine["nearest"], 50)))
    r0 = {row["day"]: row for row in days.to_pylist() if row["robot"] == "r0"}
    midnight = dt.datetime.fromtimestamp(MIDNIGHT, dt.UTC).date()
    assert r0[midnight - dt.timedelta(days=1)]["scans"] == pytest.approx(10, abs=1)  # 1 s before midnight
    assert r0[None]["logs"] == 1 and r0[None]["hours"] > 0  # the raw capture: sensor clock, no day
    r1 = {row["day"]: row for row in days.to_pylist() if row["robot"] == "r1"}
    logs_r1 = [r for r in summary.to_pylist() if r["robot"] == "r1" and r["first_stamp"] and r["first_stamp"] > 1e9]
    day = r1[midnight]  # its three ld19 logs start 4 to 7 hours after midnight
    assert day["logs"] == len(logs_r1) == 3
    crc, packets = sum(r["crc_failures"] for r in logs_r1), sum(r["packets"] for r in logs_r1)
    assert crc > 0 and day["crc_failure_rate"] == pytest.approx(crc / (packets + crc), rel=1e-12)


def test_cli_convert_reports_the_bad_logs(
    logs: list[FleetLog], local: tuple[Path, pa.Table], client: Client, tmp_path: Path, capsys: Any
) -> None:
    paths = [str(f.path) for f in logs]
    status = main(["convert", *paths, "--out", str(tmp_path), "--scheduler", client.scheduler.address])
    out = capsys.readouterr()
    assert status == 1
    assert "20 logs (2 with errors)" in out.out and "r1/log2: " in out.out and "ERROR" in out.out
    assert "all logs: 100%" in out.err
    assert _same(_scans(tmp_path), _scans(local[0]))


def test_bad_arguments_are_refused(logs: list[FleetLog], tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="would both be robot 'r0' log 'log0'"):
        fleet.plan([logs[0].path, logs[0].path.with_suffix(".bin")], tmp_path)
    with pytest.raises(ValueError, match="clock='wall'"):
        fleet.plan([logs[0].path], tmp_path, clock="wall")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="complete scans only"):
        fleet.plan([logs[0].path], tmp_path, config=ld19.ScanConfig(include_incomplete=True))
    with pytest.raises(ValueError, match="bins=0"):
        fleet.plan([logs[0].path], tmp_path, bins=0)
    with pytest.raises(ValueError, match="compression='brotli'"):
        fleet.plan([logs[0].path], tmp_path, compression="brotli")


def test_compression(logs: list[FleetLog], local: tuple[Path, pa.Table], tmp_path: Path) -> None:
    fleet.convert([logs[0].path], tmp_path, compression="lz4")
    path = tmp_path / "scans/r0/log0.parquet"
    assert pq.ParquetFile(path).metadata.row_group(0).column(8).compression == "LZ4"
    assert pq.ParquetFile(local[0] / "scans/r0/log0.parquet").metadata.row_group(0).column(8).compression == "ZSTD"
    assert _same(pq.read_table(path), pq.read_table(local[0] / "scans/r0/log0.parquet"))


def test_clocks(logs: list[FleetLog], tmp_path: Path) -> None:
    log, raw = logs[0], logs[1]
    summary = fleet.convert([log.path, raw.path], tmp_path, clock="sensor").to_pylist()
    assert [r["clock"] for r in summary] == ["sensor", "sensor"] and summary[0]["first_stamp"] < 1.0
    summary = fleet.convert([log.path, raw.path], tmp_path / "host", clock="host").to_pylist()
    assert summary[0]["first_stamp"] > MIDNIGHT - 2 and "raw capture" in summary[1]["error"]


def test_import_ld19_does_not_import_the_fleet_extra() -> None:
    code = "import sys, ld19, ld19.io; ld19.Stream; print(sorted({'dask', 'pyarrow', 'fsspec'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_cli_convert_on_local_workers(logs: list[FleetLog], local: tuple[Path, pa.Table], tmp_path: Path) -> None:
    paths = [str(f.path) for f in logs[:2]]
    assert main(["convert", *paths, "--out", str(tmp_path), "--workers", "1", "--bins", "360"]) == 0
    want = ds.dataset([local[0] / "scans/r0/log0.parquet", local[0] / "scans/r0/log1.parquet"]).to_table()
    assert _same(ds.dataset(tmp_path / "scans").to_table(), want)


def test_cli_convert_without_the_extra(
    logs: list[FleetLog], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: Any
) -> None:
    import importlib.util

    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    assert main(["convert", str(logs[0].path), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "pip install pyarrow" in err and "'fleet' extra" in err
    assert not (tmp_path / "scans").exists()
