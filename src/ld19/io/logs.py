"""Byte logs of a lidar stream: the bytes exactly as read, with the host times at which each read returned.

Two formats are read everywhere a log is accepted:

- an ld19 log (``.ld19``, written by :class:`LogWriter` and ``ld19 record``): a 16-byte header
  (``b"LD19LOG\\x00"``, format version u16, model-name length u16, 4 reserved bytes), the model name in ASCII,
  then records, little-endian. Version 2 (written now): ``host_time`` (f64 s, the reader's monotonic clock),
  ``wall_time`` (f64 s since the Unix epoch, ``time.time()``; NaN if unknown), ``length`` (u32), ``length`` bytes.
  Version 1 (still read): ``host_time``, ``length``, bytes, with no wall-clock time;
- a plain raw capture (any other file, e.g. ``.bin`` from another tool): just the bytes, with no times.

Reading checks the header and each record and says exactly what is wrong with a damaged file.
"""

from __future__ import annotations

import math
import os
import struct
from collections.abc import Iterator
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import BinaryIO, Final

from ..errors import LD19ValueError, LogFormatError
from ..protocol import LOG_MAGIC

__all__ = [
    "LOG_MAGIC",
    "Chunk",
    "LogFormatError",
    "LogWriter",
    "log_model",
    "no_lidar_data",
    "read_log",
    "read_log_bytes",
    "read_log_model",
]

LOG_VERSION: Final = 2
_HEADER = struct.Struct("<8sHH4x")
_RECORDS: Final = {1: struct.Struct("<dI"), 2: struct.Struct("<ddI")}  # format version -> record header
_RAW_BLOCK = 1 << 16  # raw captures are returned in reads of this size, like a serial port would
_MAX_RECORD = 1 << 26


@dataclass(frozen=True, slots=True)
class Chunk:
    """One read as logged: ``data``, the host's monotonic time (s) when it arrived (``None`` for raw captures) and
    the wall-clock time (s since the Unix epoch) of that moment (``None`` when not logged: version-1 logs, raw)."""

    host_time: float | None
    data: bytes
    wall_time: float | None = None


class LogWriter:
    """Write an ld19 log (format version 2). Use as a context manager; ``write(data, host_time, wall_time)``
    appends one read. With ``exclusive`` the file is created with ``O_CREAT | O_EXCL``: an existing ``path`` (another
    writer's, even one that began a moment ago) raises ``FileExistsError`` and is left untouched."""

    def __init__(self, path: str | Path, model: str = "LD19", *, exclusive: bool = False) -> None:
        name = model.encode("ascii")
        self.path = Path(path)
        self._file: BinaryIO = open(self.path, "xb" if exclusive else "wb")  # noqa: SIM115 - closed by close()
        self._file.write(_HEADER.pack(LOG_MAGIC, LOG_VERSION, len(name)) + name)
        self.bytes_written = 0
        self.records = 0

    def write(self, data: bytes | bytearray | memoryview, host_time: float, wall_time: float = math.nan) -> None:
        """Append one read of ``data`` that arrived at ``host_time`` (s, a monotonic clock, e.g. ``time.monotonic()``)
        and ``wall_time`` (s since the Unix epoch, ``time.time()``; NaN: unknown)."""
        payload = bytes(data)
        t, wall = float(host_time), float(wall_time)
        if not math.isfinite(t) or math.isinf(wall):
            raise LD19ValueError(
                f"host_time={host_time!r} must be a finite number of seconds, wall_time={wall_time!r} finite or NaN"
            )
        self._file.write(_RECORDS[LOG_VERSION].pack(t, wall, len(payload)) + payload)
        self.bytes_written += len(payload)
        self.records += 1

    def flush(self) -> None:
        """Hand what was written to the operating system: from here it survives the process being killed."""
        self._file.flush()

    def sync(self) -> None:
        """Flush, then wait until the operating system has it on the storage device (``fsync``)."""
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        """Flush and close the file (a failing flush still closes it, then raises)."""
        self._file.close()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


#: A file whose first 8 bytes differ from ``LOG_MAGIC`` in at most this many bits is an ld19 log, a damaged one
#: unless they are equal (a raw capture or another file comes this close by chance with odds below 1e-13).
MAGIC_TOLERANCE: Final = 4


def magic_distance(head: bytes) -> int | None:
    """How many bits the first 8 bytes of a file differ from ``LOG_MAGIC`` by (``None``: shorter than 8 bytes)."""
    if len(head) < len(LOG_MAGIC):
        return None
    return sum((a ^ b).bit_count() for a, b in zip(head, LOG_MAGIC, strict=False))


def _is_ld19_log(head: bytes) -> bool:
    """Whether a file starting with ``head`` is an ld19 log, damaged or not (the one rule of the readers)."""
    distance = magic_distance(head)
    return distance is not None and distance <= MAGIC_TOLERANCE


def _check_magic(head: bytes, path: str | Path) -> None:
    """Refuse an ld19 log whose header's first 8 bytes are damaged: it is no raw capture, and is not read."""
    distance = magic_distance(head)
    if distance:
        raise LogFormatError(
            f"{path}: damaged ld19 log header (its first 8 bytes {head[:8]!r} differ from {LOG_MAGIC!r} in "
            f"{distance} bits); the file is not read as a raw capture"
        )


def _binary(source: str | Path | BinaryIO) -> AbstractContextManager[BinaryIO]:
    """``source`` opened for reading, or an already open binary file as is (left open for its owner)."""
    return nullcontext(source) if hasattr(source, "read") else open(source, "rb")  # type: ignore[arg-type]


def _name(source: str | Path | BinaryIO) -> str | Path:
    """What error messages call ``source``: its path, or an open file's own path or name."""
    if not hasattr(source, "read"):
        return Path(source)
    return str(getattr(source, "path", None) or getattr(source, "name", None) or "<log file>")


def read_log(path: str | Path | BinaryIO) -> Iterator[Chunk]:
    """Iterate the reads of a log file in order (an ld19 log or a raw capture; see the module docstring).

    ``path`` may also be a binary file open at its start (e.g. from ``fsspec.open``): it is read, not closed.
    Raises ``FileNotFoundError`` for a missing file and :class:`LogFormatError` for a damaged ld19 log.
    """
    with _binary(path) as f:
        path = _name(path)
        head = f.read(_HEADER.size)
        if not _is_ld19_log(head):
            data = head
            while True:
                if data:
                    yield Chunk(None, data)
                data = f.read(_RAW_BLOCK)
                if not data:
                    return
        if len(head) < _HEADER.size:
            raise LogFormatError(f"{path}: truncated ld19 log header ({len(head)} of {_HEADER.size} bytes)")
        _check_magic(head, path)
        _, version, name_len = _HEADER.unpack(head)
        record = _RECORDS.get(version)
        if record is None:
            raise LogFormatError(
                f"{path}: ld19 log format version {version} is not supported (this ld19 reads versions "
                f"{', '.join(map(str, _RECORDS))}); upgrade ld19 or re-record the log"
            )
        f.read(name_len)
        offset = _HEADER.size + name_len
        while True:
            rec = f.read(record.size)
            if not rec:
                return
            if len(rec) < record.size:
                raise LogFormatError(f"{path}: truncated record header at byte {offset} (the file was cut short)")
            host_time, *wall, length = record.unpack(rec)
            if not math.isfinite(host_time) or any(math.isinf(t) for t in wall):  # a NaN wall time: not known
                raise LogFormatError(
                    f"{path}: record at byte {offset} has host time {host_time}, wall time {wall}; the file is damaged"
                )
            if length > _MAX_RECORD:
                raise LogFormatError(f"{path}: record at byte {offset} claims {length} bytes; the file is damaged")
            data = f.read(length)
            if len(data) < length:
                raise LogFormatError(
                    f"{path}: record at byte {offset} holds {len(data)} of {length} bytes (the file was cut short)"
                )
            yield Chunk(host_time, data, wall[0] if wall and math.isfinite(wall[0]) else None)
            offset += record.size + length


def no_lidar_data(path: str | Path, bytes_read: int, damage: LogFormatError | None = None) -> LogFormatError:
    """The error of a log or capture that gave no LD19-family packet: its ``damage`` when it has one (a damaged
    header stops the reading at once), else one line naming the file."""
    if damage is not None:
        return damage
    return LogFormatError(
        f"{path} holds no LD19-family packets ({bytes_read} bytes read): it is no log or capture of an LD19-family "
        "lidar"
    )


def read_log_model(path: str | Path | BinaryIO) -> str | None:
    """The model name stored in an ld19 log, or ``None`` for a raw capture (an open file is read from where it is)."""
    with _binary(path) as f:
        head = f.read(_HEADER.size)
        if not _is_ld19_log(head) or len(head) < _HEADER.size:
            return None
        _, _, name_len = _HEADER.unpack(head)
        return f.read(name_len).decode("ascii", errors="replace")


def log_model(path: str | Path, requested: str | None = None) -> str:
    """The model to decode a log with: ``requested`` when given (``None``: not given), else the model an ld19 log
    names (if this ld19 knows it), else ``"LD19"`` (raw captures name no model)."""
    from ..protocol import MODELS

    if requested is not None:
        return requested
    stored = read_log_model(path)
    return stored if stored is not None and stored in MODELS else "LD19"


def read_log_bytes(path: str | Path) -> bytes:
    """All the stream bytes of a log (either format), concatenated, without the times."""
    return b"".join(chunk.data for chunk in read_log(path))
