"""Byte logs: round trip, raw captures, and clear errors for damaged files."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ld19.io import Chunk, LogFormatError, LogWriter, read_log, read_log_bytes, read_log_model

times = st.floats(0, 1e6, allow_nan=False)
reads = st.lists(st.tuples(times, st.none() | st.floats(1.7e9, 2e9), st.binary(max_size=600)), max_size=20)


@given(reads)
def test_round_trip(tmp_path_factory: pytest.TempPathFactory, records: list[tuple[float, float | None, bytes]]) -> None:
    path = tmp_path_factory.mktemp("log") / "a.ld19"
    with LogWriter(path, model="STL-27L") as log:
        for t, wall, data in records:
            log.write(data, t) if wall is None else log.write(data, t, wall)
    assert list(read_log(path)) == [Chunk(t, d, wall) for t, wall, d in records]
    assert read_log_bytes(path) == b"".join(d for _, _, d in records)
    assert read_log_model(path) == "STL-27L"
    assert path.read_bytes()[8:10] == b"\x02\x00"  # format version 2: both clocks


def test_version_1_logs_are_still_read(tmp_path: Path) -> None:
    """A version-1 log, built here byte by byte from its documented layout: host times, no wall-clock times."""
    path = tmp_path / "old.ld19"
    body = struct.pack("<dI", 342.5, 3) + b"abc" + struct.pack("<dI", 342.75, 2) + b"de"
    path.write_bytes(struct.pack("<8sHH4x", b"LD19LOG\x00", 1, 4) + b"LD06" + body)
    assert list(read_log(path)) == [Chunk(342.5, b"abc"), Chunk(342.75, b"de")]
    assert all(c.wall_time is None for c in read_log(path))
    assert read_log_model(path) == "LD06"


def test_raw_capture_is_read_as_bytes_without_times(tmp_path: Path) -> None:
    path = tmp_path / "capture.bin"
    data = bytes(range(256)) * 1000  # larger than one raw block
    path.write_bytes(data)
    chunks = list(read_log(path))
    assert all(c.host_time is None for c in chunks)
    assert len(chunks) > 1
    assert b"".join(c.data for c in chunks) == data
    assert read_log_model(path) is None


def test_empty_raw_capture(tmp_path: Path) -> None:
    path = tmp_path / "empty.bin"
    path.write_bytes(b"")
    assert list(read_log(path)) == []


def test_truncated_log_names_the_offset(tmp_path: Path) -> None:
    path = tmp_path / "cut.ld19"
    with LogWriter(path) as log:
        log.write(b"x" * 100, 1.0)
        log.write(b"y" * 100, 2.0)
    whole = path.read_bytes()
    path.write_bytes(whole[:-10])
    with pytest.raises(LogFormatError, match=r"record at byte 140 holds 90 of 100 bytes \(the file was cut short\)"):
        list(read_log(path))
    path.write_bytes(whole[: 20 + 120 + 5])  # header and name, one 20 + 100 byte record, 5 bytes of the next
    with pytest.raises(LogFormatError, match="truncated record header at byte 140"):
        list(read_log(path))


def test_unknown_version_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "future.ld19"
    with LogWriter(path):
        pass
    raw = bytearray(path.read_bytes())
    raw[8] = 9
    path.write_bytes(bytes(raw))
    with pytest.raises(LogFormatError, match="format version 9 is not supported"):
        list(read_log(path))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        list(read_log(tmp_path / "nope.bin"))


def test_the_model_a_log_is_decoded_with(tmp_path: Path) -> None:
    from ld19.io import log_model

    named = tmp_path / "stl.ld19"
    with LogWriter(named, model="STL-27L"):
        pass
    raw = tmp_path / "raw.bin"
    raw.write_bytes(b"\x54\x2c")
    assert log_model(named) == "STL-27L"  # the log's own model wins over the default
    assert log_model(named, "LD06") == "LD06"  # an explicit request wins over the log
    assert log_model(named, "LD19") == "LD19"  # LD19 too: it is a request like any other, not "not given"
    assert log_model(named, None) == "STL-27L"
    assert log_model(raw) == "LD19" and log_model(raw, "LD14") == "LD14"
