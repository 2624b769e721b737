"""ROS 2 bags of ld19 scans, written with ``rosbags`` (pure Python: no ROS installation needed).

Needs the ``ros`` extra (``pip install rosbags foxglove-sdk``, or ``pip install '.[ros]'`` in a checkout); importing
this module without it raises :class:`~ld19.io._extra.MissingExtraError` naming that command. ``import ld19`` never
imports it.

A bag is a rosbag2 directory (format version 8, read by ROS 2 Iron and later, ``ros2 bag``, rosbags and Foxglove)
holding ``metadata.yaml`` and one storage file: ``NAME.db3`` (``storage="sqlite3"``, ``--format rosbag2``) or
``NAME.mcap`` (``storage="mcap"``, ``--format mcap``; Foxglove opens the ``.mcap`` file directly, its schemas being
the full ``ros2msg`` definitions). Topics:

- ``/scan`` (``scan_topic``), ``sensor_msgs/msg/LaserScan``: one message per complete scan, the fixed bins of
  :meth:`ld19.Scan.to_laserscan` (``bins`` equal bins of one turn from ``angle_min``, radians, ``direction``
  ``"ccw"`` (REP-103) or ``"cw"`` (the sensor's own order), in the frame ``frame_id``: the assembler's robot frame,
  which is the sensor's own REP-103 frame when no mounting is configured). ``header.stamp`` is when bin 0 was
  swept and ``time_increment`` (s, negative for ``"ccw"`` bins of the clockwise LD19) the time from one bin to the
  next, so ``stamp + i*time_increment`` is bin ``i``'s time (see :class:`ld19.LaserScan` for where that holds).
  The clock (``clock``): ``"wall"`` (default) stamps with Unix-epoch time: ``ld19 record`` logs (format 2) hold the
  wall-clock time of each read, and the scans' monotonic stamps are moved onto it by the offset of the first read
  (so a wall-clock step during the recording does not tear the bag); ``"monotonic"`` keeps the recording host's
  ``time.monotonic``; ``"sensor"`` uses the sensor's own millisecond clock (no host jitter) from ``start_time``.
  Logs without wall-clock times (format 1, raw captures) are anchored at ``start_time`` (s since the epoch;
  default: the file's modification time, about when the recording ended). ``ranges`` (m) and ``intensities``
  (0..255) are float32, NaN in empty bins (ROS consumers discard NaN, as they discard ranges outside
  ``[range_min, range_max]``). ``scan_time`` is one turn (s), from the device clock.
- ``/cmd_vel``, ``geometry_msgs/msg/Twist`` (only with a behaviour): the command the behaviour returns for each
  scan (``linear.x`` m/s, ``angular.z`` rad/s), at the same timestamp as that scan.

Bag timestamps are the header stamps in nanoseconds, strictly increasing per topic (a stamp that would not
increase is moved 1 ns past the previous one, in the header too).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any, Final, Literal, get_args

import numpy as np

from ..errors import LD19ValueError, OutputExistsError
from ..stamp_clocks import BAG_CLOCKS, BagClock
from ._extra import missing

try:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
except ImportError as exc:  # pragma: no cover - exercised by a test that hides rosbags
    raise missing("rosbags", "ROS 2 bag export") from exc

if TYPE_CHECKING:
    from behaviours import Twist

    from ..scan import Direction, LaserScan, Scan
    from ..scan_config import ScanConfig
    from ..sim.registry import BehaviourEntry
    from ..stream import Stream
    from .logs import Chunk
    from .salvage import GoodChunks

__all__ = [
    "BAG_VERSION",
    "CLOCKS",
    "STORAGES",
    "BagWriter",
    "Clock",
    "ExportStats",
    "Storage",
    "export_log",
    "typestore",
]

#: A bag's storage: ``sqlite3`` (rosbag2's default) or ``mcap``.
Storage = Literal["sqlite3", "mcap"]
#: The storages :class:`BagWriter` writes.
STORAGES: Final[tuple[Storage, ...]] = get_args(Storage)
#: The clock scans are stamped on (what each means: :data:`ld19.stamp_clocks.BAG_CLOCKS`).
Clock = BagClock
#: The clock names.
CLOCKS: Final = BAG_CLOCKS
#: rosbag2 metadata version 8: ROS 2 Iron and later.
BAG_VERSION: Final = 8
SCAN_TYPE: Final = "sensor_msgs/msg/LaserScan"
TWIST_TYPE: Final = "geometry_msgs/msg/Twist"

_PLUGINS: Final = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}
_SUFFIX: Final = {"sqlite3": ".db3", "mcap": ".mcap"}
#: The sensor_msgs/LaserScan fields an ld19 LaserScan holds under the same names and units (rad, s, m).
_FIELDS: Final = ("angle_min", "angle_max", "angle_increment", "time_increment", "scan_time", "range_min", "range_max")


@functools.cache  # built once, on first use: the definitions are immutable
def typestore() -> Any:
    """The rosbags type store used for the bags (ROS 2 Jazzy message definitions; LaserScan and Twist are the
    same in every ROS 2 distribution)."""
    return get_typestore(Stores.ROS2_JAZZY)


class BagWriter:
    """Write scans (and optionally velocity commands) to a new rosbag2 bag; see the module docstring.

    ``path`` is the bag directory to create (it must not exist); ``storage`` is ``"sqlite3"`` or ``"mcap"``.
    ``frame_id`` names the scans' frame; ``bins``, ``angle_min`` (rad) and ``direction`` are passed to
    ``Scan.to_laserscan``; ``scan_topic`` names the LaserScan topic.
    ``cmd_vel_topic`` adds a ``geometry_msgs/msg/Twist`` topic for :meth:`write_twist`. Use as a context manager.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        storage: Storage = "sqlite3",
        *,
        frame_id: str = "laser",
        bins: int = 360,
        angle_min: float = -math.pi,
        direction: Direction = "ccw",
        scan_topic: str = "/scan",
        cmd_vel_topic: str | None = None,
    ) -> None:
        if storage not in _PLUGINS:
            raise LD19ValueError(f"storage={storage!r}: expected one of {', '.join(STORAGES)}")
        if not isinstance(frame_id, str) or not frame_id.isascii():
            raise LD19ValueError(f"frame_id={frame_id!r} must be an ASCII string")
        if isinstance(bins, bool) or not isinstance(bins, int) or not 1 <= bins <= 1 << 20:
            raise LD19ValueError(f"bins={bins!r} is out of range: expected an integer 1..{1 << 20}")
        self.path = Path(path)
        if self.path.exists():
            raise OutputExistsError(
                f"{self.path} exists already: a bag is never overwritten (remove it or pick a name)"
            )
        self.storage: Storage = storage
        self.frame_id = frame_id
        self.bins = bins
        self.angle_min = angle_min
        self.direction: Direction = direction
        self.scans_written = 0  #: LaserScan messages written
        self.twists_written = 0  #: Twist messages written
        self.first_ns: int | None = None  #: bag timestamp (ns) of the first scan
        self.last_ns: int | None = None  #: bag timestamp (ns) of the last scan
        store = typestore()
        self._serialize = store.serialize_cdr
        self._scan_cls = store.types[SCAN_TYPE]
        self._header_cls = store.types["std_msgs/msg/Header"]
        self._time_cls = store.types["builtin_interfaces/msg/Time"]
        self._twist_cls = store.types[TWIST_TYPE]
        self._vector_cls = store.types["geometry_msgs/msg/Vector3"]
        self._last_twist_ns = -1
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=_PLUGINS[storage])
        self._writer.open()
        try:
            self._scan_conn = self._writer.add_connection(scan_topic, SCAN_TYPE, typestore=store)
            self._twist_conn = None
            if cmd_vel_topic is not None:
                self._twist_conn = self._writer.add_connection(cmd_vel_topic, TWIST_TYPE, typestore=store)
        except BaseException:
            self._writer.close()
            raise

    @property
    def storage_file(self) -> Path:
        """The bag's storage file (``PATH/NAME.db3`` or ``PATH/NAME.mcap``; the ``.mcap`` is what Foxglove opens)."""
        return self.path / f"{self.path.name}{_SUFFIX[self.storage]}"

    def write_scan(self, scan: Scan) -> tuple[int, LaserScan]:
        """Bin ``scan`` and write it; return the bag timestamp (ns, = header.stamp) and the ``LaserScan`` written."""
        ls = scan.to_laserscan(self.bins, self.angle_min, self.direction)
        return self.write_laserscan(ls), ls

    def write_laserscan(self, ls: LaserScan) -> int:
        """Write an ld19 ``LaserScan`` stamped ``ls.stamp`` (s); return its bag timestamp (ns, = header.stamp)."""
        if not (math.isfinite(ls.stamp) and ls.stamp >= 0):
            raise LD19ValueError(f"scan stamp {ls.stamp!r} s cannot be a ROS time (it must be finite and >= 0)")
        ns = round(ls.stamp * 1e9)
        if self.last_ns is not None and ns <= self.last_ns:
            ns = self.last_ns + 1
        sec, nanosec = divmod(ns, 1_000_000_000)
        msg = self._scan_cls(
            header=self._header_cls(stamp=self._time_cls(sec=sec, nanosec=nanosec), frame_id=self.frame_id),
            **{name: getattr(ls, name) for name in _FIELDS},
            ranges=np.ascontiguousarray(ls.ranges, np.float32),
            intensities=np.ascontiguousarray(ls.intensities, np.float32),
        )
        self._writer.write(self._scan_conn, ns, self._serialize(msg, SCAN_TYPE))
        if self.first_ns is None:
            self.first_ns = ns
        self.last_ns = ns
        self.scans_written += 1
        return ns

    def write_twist(self, twist: Twist, timestamp_ns: int) -> None:
        """Write a velocity command (``linear_x`` m/s, ``angular_z`` rad/s, robot frame) at ``timestamp_ns``."""
        if self._twist_conn is None:
            raise LD19ValueError("this BagWriter has no cmd_vel topic: pass cmd_vel_topic='/cmd_vel'")
        ns = max(int(timestamp_ns), self._last_twist_ns + 1)
        msg = self._twist_cls(
            linear=self._vector_cls(x=float(twist.linear_x), y=0.0, z=0.0),
            angular=self._vector_cls(x=0.0, y=0.0, z=float(twist.angular_z)),
        )
        self._writer.write(self._twist_conn, ns, self._serialize(msg, TWIST_TYPE))
        self._last_twist_ns = ns
        self.twists_written += 1

    def close(self) -> None:
        """Finish the bag (writes ``metadata.yaml`` and the storage file's index)."""
        self._writer.close()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


@dataclass(frozen=True, slots=True)
class ExportStats:
    """What :func:`export_log` wrote: the bag directory and storage file, message counts, stamps (ns), time (s)."""

    path: Path
    storage_file: Path
    scans: int
    twists: int
    first_ns: int | None
    last_ns: int | None
    seconds: float
    log: GoodChunks | None = None  #: the log's good reads, with ``log.damage`` when it stopped at damage

    @classmethod
    def _from_bag(cls, bag: BagWriter, seconds: float, log: GoodChunks | None = None) -> ExportStats:
        """What the closed ``bag`` holds, written in ``seconds`` (s) from ``log``."""
        return cls(
            bag.path, bag.storage_file, bag.scans_written, bag.twists_written, bag.first_ns, bag.last_ns, seconds, log
        )


_Step = Callable[[Any, Any, float], tuple["Twist", Any]]


def _behaviour(behaviour: str | BehaviourEntry) -> _Step:
    """The registry's entry of ``behaviour`` (:func:`ld19.sim.registry.resolve`) as a step with its defaults."""
    from ..sim.registry import resolve

    entry = resolve(behaviour)
    params = entry.defaults()

    def step(ls: Any, state: Any, now: float) -> tuple[Twist, Any]:
        return entry.step(ls, entry.initial_state if state is None else state, now, params)

    return step


class _Stamper:
    """Moves the stream's stamps onto the bag's clock (see the module docstring): ``host(chunk)`` is the host time
    to feed with each read, ``shift(scan)`` the seconds added to every stamp (fixed by the first read or scan)."""

    def __init__(self, clock: str, start_time: float | None, log: Path) -> None:
        if clock not in CLOCKS:
            raise LD19ValueError(f"clock={clock!r}: expected one of {', '.join(CLOCKS)}")
        if start_time is not None and not math.isfinite(start_time):
            raise LD19ValueError(f"start_time={start_time!r} must be a finite time in seconds since the epoch")
        self.clock, self.log = clock, log
        self.anchor = start_time  # s since the epoch, or None: the first read's wall time, else the file's mtime
        self._feed_host: bool | None = None
        self._shift: float | None = None

    def host(self, chunk: Chunk) -> float | None:
        if self._feed_host is None:
            self._first(chunk)
        return chunk.host_time if self._feed_host else None

    def _first(self, chunk: Chunk) -> None:
        if self.clock == "monotonic" and chunk.host_time is None:
            raise LD19ValueError(f"{self.log} is a raw capture with no host times: use clock 'wall' or 'sensor'")
        self._feed_host = self.clock != "sensor" and chunk.host_time is not None
        if self.clock == "monotonic":
            self._shift = 0.0
        elif self.clock == "wall" and chunk.wall_time is not None and chunk.host_time is not None:
            self._shift = chunk.wall_time - chunk.host_time
        elif self.anchor is None:
            self.anchor = chunk.wall_time if chunk.wall_time is not None else os.path.getmtime(self.log)
        if self._shift is None and self._feed_host:
            assert chunk.host_time is not None and self.anchor is not None
            self._shift = self.anchor - chunk.host_time  # a format-1 log: its first read at the anchor

    def shift(self, scan: Scan) -> float:
        if self._shift is None:  # the sensor clock: the first scan's first point at the anchor
            assert self.anchor is not None
            self._shift = self.anchor - scan.start_time
        return self._shift


def export_log(
    log: str | Path,
    out: str | Path,
    *,
    storage: Storage = "sqlite3",
    frame_id: str = "laser",
    bins: int = 360,
    angle_min: float = -math.pi,
    direction: Direction = "ccw",
    scan_topic: str = "/scan",
    clock: Clock = "wall",
    start_time: float | None = None,
    behaviour: str | BehaviourEntry | None = None,
    model: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    strict: bool = True,
    config: ScanConfig | None = None,
) -> ExportStats:
    """Export the complete scans of a log (ld19 log or raw capture) to a new bag at ``out``; see the module doc.

    ``bins``, ``angle_min`` (rad) and ``direction`` shape the LaserScans on ``scan_topic``; ``clock`` (:data:`CLOCKS`)
    and ``start_time`` (s since the epoch) choose the stamps. ``model`` decodes the log (``None``: the model an ld19 log
    names, else LD19); ``config`` (a :class:`ld19.ScanConfig`) shapes the scans. A ``behaviour`` (a name of the
    registry, :mod:`ld19.sim.registry`, or an entry; default parameters) writes its command for each scan (``now`` = its
    stamp, s) to ``/cmd_vel``. ``progress(bytes_done, bytes_total)`` is called now and then. The log is streamed (memory
    does not grow with it). No complete scan raises ``ValueError`` and leaves no bag. A damaged log is exported up to
    the damage; then ``strict`` raises its :class:`~ld19.io.logs.LogFormatError` (the bag complete and closed), else the
    returned ``log.damage`` holds it.
    """
    from .logs import no_lidar_data

    step = _behaviour(behaviour) if behaviour is not None else None
    stream = _log_stream(Path(log), model, config)
    stamper = _Stamper(clock, start_time, Path(log))
    started = time.perf_counter()
    bag = BagWriter(
        out,
        storage,
        frame_id=frame_id,
        bins=bins,
        angle_min=angle_min,
        direction=direction,
        scan_topic=scan_topic,
        cmd_vel_topic="/cmd_vel" if step is not None else None,
    )
    try:
        with bag:
            reads = _copy(Path(log), stream, stamper, bag, step, progress)
        if stream.stats.packets == 0:
            raise no_lidar_data(log, stream.stats.bytes_fed, reads.damage)
        if bag.scans_written == 0:
            raise LD19ValueError(
                f"{log} holds no complete scan (is it a capture of an LD19-family lidar?); no bag written"
            )
    except BaseException:
        shutil.rmtree(bag.path, ignore_errors=True)  # the bag directory is ours: BagWriter created it
        raise
    if progress is not None:
        progress(os.path.getsize(log), os.path.getsize(log))
    if strict and reads.damage is not None:
        raise reads.damage
    return ExportStats._from_bag(bag, time.perf_counter() - started, reads)


def _log_stream(log: Path, model: str | None, config: ScanConfig | None) -> Stream:
    """A stream for the model ``model`` (``None``: the one ``log`` names, else LD19), shaping scans by ``config``."""
    from ..stream import Stream
    from .logs import log_model

    return Stream(log_model(log, model), config)


def _copy(
    log: Path,
    stream: Stream,
    stamper: _Stamper,
    bag: BagWriter,
    step: _Step | None,
    progress: Callable[[int, int], None] | None,
) -> GoodChunks:
    """Feed the good reads of ``log`` through ``stream`` into ``bag``: each complete scan as a LaserScan stamped on
    the bag's clock, and with a behaviour ``step`` its command; ``progress(bytes_done, bytes_total)`` now and then.
    Returns the reads (with ``damage`` set if the log stopped at damage)."""
    from .salvage import GoodChunks

    reads = GoodChunks(log)
    total = os.path.getsize(reads.path)
    done, next_report, state = 0, 0.0, None
    bins, angle_min, direction = bag.bins, bag.angle_min, bag.direction

    def emit(scans: list[Scan]) -> None:
        nonlocal state
        for scan in scans:
            ls = scan.to_laserscan(bins, angle_min, direction)
            ls = dataclasses.replace(ls, stamp=ls.stamp + stamper.shift(scan))
            ns = bag.write_laserscan(ls)
            if step is not None:
                twist, state = step(ls, state, ls.stamp)
                bag.write_twist(twist, ns)

    for chunk in reads:
        emit(stream.feed(chunk.data, host_time=stamper.host(chunk)))
        done += len(chunk.data)
        if progress is not None and (now := time.perf_counter()) >= next_report:
            next_report = now + 0.1
            progress(done, total)
    emit(stream.flush())
    return reads
