"""The streaming pipeline: bytes -> complete revolutions in one sans-I/O object, :class:`Stream`.

>>> import math, time, behaviours, ld19
>>> stream = ld19.Stream("LD19", ld19.ScanConfig(yaw_offset=math.pi, body_radius=0.12))
>>> state = None
>>> with open("capture.bin", "rb") as port:                  # a serial port's reads are fed the same way
...     while chunk := port.read(4096):
...         for scan in stream.feed(chunk, host_time=time.monotonic()):
...             twist, state = behaviours.avoid(scan, state, now=time.monotonic())
>>> stream.stats.scans > 0
True

One ``feed`` call decodes the bytes (CRC-8, plausibility), cuts revolutions, computes every point's angle, time,
range and flags (and the near filter, and fixed bins with :meth:`Stream.feed_laserscans`) in one call into the C
backend (``_bind/`` over ``_c/``), or into its pure-Python twin (``_py/``) with ``LD19_PURE_PYTHON=1``
or ``backend="python"``. Nothing is compiled at run time. ``Stream.push`` is the same pipeline fed with decoded
packets instead of bytes (``ScanAssembler``, its former name for that use, is ``Stream``). Every scan depends
only on the byte (or packet) sequence, never on chunking.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np

from ._py.config import CoreConfig
from .decoder import NATIVE, BackendName, DecoderStats, FrameCore, FrameState, backend_name, refuse_log
from .protocol import PACKET_LEN, Model, get_model
from .scan import DEFAULT_BINS, Direction, LaserScans, Scan, check_bins
from .scan_config import ScanConfig
from .validation import options_config

__all__ = ["Stream", "StreamStats", "laserscans", "scans"]  # and ScanAssembler, the former name of Stream

Data = bytes | bytearray | memoryview


class _Core(FrameCore, Protocol):
    """What ``_native.NativeStream`` and ``_py.feed.ReferenceStream`` both provide: the methods below, the
    decoder's counters (``ld19._py.frames.COUNTERS``), ``packets_rejected`` and the :class:`StreamStats` fields
    after the decoder's, each an attribute of the same name."""

    packets_rejected: int
    lost_packets: int
    pending_points: int
    clock_offset: float | None

    def feed(self, data: Data, host_time: float | None = None) -> list[Scan]: ...
    def feed_laserscans(self, data: Data, host_time: float | None = None) -> LaserScans: ...
    def push(self, packets: np.ndarray, host_time: float | None = None) -> list[Scan]: ...
    def push_laserscans(self, packets: np.ndarray, host_time: float | None = None) -> LaserScans: ...
    def flush(self) -> list[Scan]: ...


def _empty_laserscans(bins: int, angle_min: float, sign: float, range_min: float, range_max: float) -> LaserScans:
    inc = sign * (2 * math.pi / bins)
    empty = np.empty(0)
    grid = np.empty((0, bins), np.float32)
    for array in (empty, grid):
        array.flags.writeable = False
    none = np.empty(0, np.int64)
    none.flags.writeable = False
    return LaserScans(
        empty, angle_min, angle_min + (bins - 1) * inc, inc, empty, empty, range_min, range_max, grid, grid, none
    )


def _core_config(model: Model, config: ScanConfig, bins: int, angle_min: float, direction: Direction) -> CoreConfig:
    """What the backend core of ``model`` with ``config`` is configured with (validated here, once, for both)."""
    cfg = config.resolve(model)
    sign = check_bins(bins, angle_min, direction)
    rule = model.plausibility
    return CoreConfig(
        max_speed=rule.max_speed,
        samples_per_second=rule.samples_per_second,
        limit=math.ceil(2 * model.samples_per_second / model.scan_hz[0]),  # the runaway guard: two slowest turns
        max_gap_ms=cfg.max_gap_ms,
        max_gap_units=cfg.max_gap_units,
        mirrored=cfg.mirrored,
        shift=(cfg.yaw_offset + math.pi) % (2 * math.pi),
        masked_sectors=cfg.masked_sectors,
        range_min=cfg.range_min,
        range_max=cfg.range_max,
        body_radius=cfg.body_radius,
        min_intensity=cfg.min_intensity,
        near_filter=cfg.near_filter,
        include_incomplete=cfg.include_incomplete,
        tx_time=0.0 if model.baud is None else PACKET_LEN * 10 / model.baud,  # the packet's wire time
        host_window=cfg.host_window,
        bins=int(bins),
        angle_min=float(angle_min),
        sign=sign,
    )


def _make_core(
    model: Model, config: ScanConfig, bins: int, angle_min: float, direction: Direction, backend: BackendName
) -> _Core:
    """The backend's pipeline object for ``model`` with ``config``."""
    c = _core_config(model, config, bins, angle_min, direction)
    empty = _empty_laserscans(c.bins, c.angle_min, c.sign, c.range_min, c.range_max)
    if backend == "c":
        core: _Core = NATIVE.NativeStream(c, Scan, LaserScans, empty)  # type: ignore[union-attr]
        return core
    from ._py.feed import ReferenceStream  # here: a program on the C backend never loads the pure one

    return ReferenceStream(c, Scan, LaserScans, empty)


def _config(config: ScanConfig | None, options: dict[str, Any]) -> ScanConfig:
    """``config`` (default ``ScanConfig()``), or a ``ScanConfig`` of the keyword ``options`` (not both)."""
    return options_config(ScanConfig, config, options, "config")


@dataclass(frozen=True, slots=True)
class StreamStats(DecoderStats):
    """Counters of a :class:`Stream` since it was made: every byte and every packet
    (the :class:`ld19.DecoderStats` fields, then the assembler's).

    Bytes (the decoder's, see :class:`ld19.DecoderStats`): ``bytes_fed == 47 * packets + 4 * health_frames
    + 23 * info_frames + bytes_skipped + buffered``; ``crc_errors`` and ``rejected`` (CRC-valid packets with
    impossible fields, and impossible packets given to ``Stream.push``) are the candidates slid over.

    Packets and points: ``assembled`` packets went into scans, ``12 * assembled == points_returned + points_dropped
    + pending_points``. ``scans`` complete and ``partial_scans`` incomplete revolutions were closed; incomplete ones
    are returned only with ``ScanConfig(include_incomplete=True)``, otherwise ``partial_dropped`` of them (with
    ``points_dropped`` points) were not. ``lost_packets``: packets missing inside the scans returned. Every field
    is a count (unitless).
    """

    assembled: int
    scans: int
    partial_scans: int
    partial_dropped: int
    lost_packets: int
    points_returned: int
    points_dropped: int
    pending_points: int

    @classmethod
    def of(cls, core: _Core) -> StreamStats:  # type: ignore[override]  # a stream core, not a decoder's
        """The counters of a stream's backend core (the decoder's, then the assembler's), as one snapshot."""
        decoder = dataclasses.asdict(DecoderStats.of(core))
        decoder["rejected"] += core.packets_rejected  # packets pushed whole are checked by the assembler
        own = {f.name: getattr(core, f.name) for f in dataclasses.fields(cls) if f.name not in decoder}
        return cls(**decoder, **own)


class Stream(FrameState):
    """Sans-I/O streaming pipeline for one lidar: bytes (or decoded packets) in, complete revolutions out.

    ``Stream(model="LD19", config=None, *, bins=360, angle_min=-pi, direction="ccw", backend=None, **options)``:
    ``model`` names the sensor (``ld19.MODELS``), ``config`` is a :class:`ld19.ScanConfig` (mounting, masks, limits,
    near filter, whether incomplete revolutions are returned: by default they are not); instead of ``config`` its
    fields may be given as keywords (``Stream(body_radius=0.12)`` is ``Stream(config=ScanConfig(body_radius=0.12))``;
    both at once is a ``TypeError``). ``bins``/``angle_min`` (rad, robot frame)/``direction`` (``"ccw"`` REP-103
    bins, ``"cw"`` the sensor's own order) shape the fixed-bin LaserScans (see :class:`ld19.LaserScan`),
    ``backend`` forces ``"c"`` or ``"python"``.

    - ``feed(data, host_time=None) -> list[Scan]``: add any bytes read from the sensor (any chunking); return the
      revolutions they complete, oldest first. ``host_time`` (s, any host clock, e.g. ``time.monotonic()``) is when
      the bytes arrived; it stamps scans with a robust host-clock offset (:attr:`Scan.clock_offset`).
    - ``push(packets, host_time=None) -> list[Scan]``: the same pipeline fed with decoded packets (``PACKET_DTYPE``
      arrays, from :class:`ld19.Decoder` or :func:`ld19.decode`) instead of bytes. Any packet values are safe: a
      packet with impossible fields (``ld19.Plausibility``) is dropped and counted in ``stats.rejected``.
    - ``feed_laserscans`` and ``push_laserscans``: the same, binned in C into fixed bins (one ``LaserScans``).
    - ``flush()``, ``stats`` (:class:`StreamStats`), ``clock_offset``, ``health``, ``device_info``.

    Scans come in SI units in the robot frame (REP-103: metres, radians counter-clockwise from x forward, seconds).
    The four entries are the backend's own methods (no Python frame in between): a 47-byte read costs well under a
    microsecond. One stream is for one sensor's data, fed from one thread at a time.
    """

    # The entries are the backend's bound methods, set per instance; the slots' docstrings are what help() shows
    # for them on the class (an instance's own methods carry their signature and docstring).
    __slots__ = {
        "_core": "The backend's pipeline object.",
        "angle_min": "Start of the first fixed bin (rad, robot frame).",
        "backend": 'The backend: "c" or "python".',
        "bins": "Fixed bins per turn.",
        "config": "The ScanConfig.",
        "direction": 'The bins\' order: "ccw" (REP-103) or "cw".',
        "feed": "feed(data, host_time=None) -> list[Scan]: bytes read from the sensor (any chunking) in, the "
        "complete revolutions they close out (metres, radians, seconds); host_time: host clock (s) of arrival.",
        "feed_laserscans": "feed_laserscans(data, host_time=None) -> LaserScans: as feed, binned into fixed bins.",
        "model": "The sensor's ld19.Model.",
        "push": "push(packets, host_time=None) -> list[Scan]: decoded packets (PACKET_DTYPE) in, the complete "
        "revolutions they close out (metres, radians, seconds); host_time: host clock (s) of arrival.",
        "push_laserscans": "push_laserscans(packets, host_time=None) -> LaserScans: as push, binned into fixed bins.",
    }
    #: The core's entry points that the stream exposes as its own methods (no Python frame in between).
    _ENTRIES: ClassVar[tuple[str, ...]] = ("feed", "feed_laserscans", "push", "push_laserscans")
    _core: _Core
    feed: Callable[..., list[Scan]]
    feed_laserscans: Callable[..., LaserScans]
    push: Callable[..., list[Scan]]
    push_laserscans: Callable[..., LaserScans]

    def __init__(
        self,
        model: str | Model = "LD19",
        config: ScanConfig | None = None,
        *,
        bins: int = DEFAULT_BINS,
        angle_min: float = -math.pi,
        direction: Direction = "ccw",
        backend: BackendName | None = None,
        **options: Any,
    ) -> None:
        self.model: Model = get_model(model)
        self.config: ScanConfig = _config(config, options)
        self.backend: BackendName = backend_name(backend)
        self.bins, self.angle_min, self.direction = bins, angle_min, direction
        self._core = _make_core(self.model, self.config, bins, angle_min, direction, self.backend)
        for name in self._ENTRIES:
            setattr(self, name, getattr(self._core, name))

    def flush(self) -> list[Scan]:
        """Close the open revolution and start afresh, as at construction (the decoder keeps its bytes).

        The revolution is returned (incomplete) only with ``include_incomplete``; the device clock is unwrapped
        anew from the next packet, so the host-clock estimate is forgotten too.
        """
        return self._core.flush()

    @property
    def stats(self) -> StreamStats:
        """A snapshot of the counters (see :class:`StreamStats`)."""
        return StreamStats.of(self._core)

    @property
    def clock_offset(self) -> float | None:
        """Current estimate of host minus device time (s), ``None`` before any ``host_time``."""
        return self._core.clock_offset

    @property
    def pending_points(self) -> int:
        """Points of the open (not yet returned) revolution."""
        return self._core.pending_points

    @property
    def lost_packets(self) -> int:
        """Packets detected missing inside the scans returned so far."""
        return self._core.lost_packets

    @property
    def packets(self) -> int:
        """Valid packets decoded so far: ``stats.packets`` without building the snapshot (a reader asks per read)."""
        packets: int = getattr(self._core, "packets")  # noqa: B009  (a counter read by name, as StreamStats.of does)
        return packets

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"<{type(self).__name__} {self.model.name} backend={self.backend} scans={s.scans} "
            f"partial={s.partial_scans} lost={s.lost_packets} rejected={s.rejected}>"
        )


#: The former name of :class:`Stream` fed with packets (``push``, ``push_laserscans``), which ``Stream`` now takes
#: itself, with the same options: ``ScanAssembler`` is ``Stream``, kept so that existing code runs unchanged.
ScanAssembler = Stream


def _source(data: Data | np.ndarray) -> tuple[bool, Data | np.ndarray]:
    if isinstance(data, np.ndarray) and data.dtype.names is not None:
        return True, data
    refuse_log(data)
    return False, data


def scans(
    data: Data | np.ndarray,
    model: str | Model = "LD19",
    *,
    flush: bool = True,
    config: ScanConfig | None = None,
    backend: BackendName | None = None,
    **options: Any,
) -> list[Scan]:
    """Every scan of a whole raw capture (bytes) or of decoded packets (a ``PACKET_DTYPE`` array).

    ``config`` or its fields as keywords (``options``), as for :class:`Stream`; ``flush`` also closes the
    trailing partial revolution (returned only with ``include_incomplete=True``). Each scan in metres, radians (robot
    frame, REP-103) and seconds (the device clock). An ld19 log is refused: read it with :func:`ld19.read`.
    """
    is_packets, source = _source(data)
    core = Stream(model, config, backend=backend, **options)._core
    out = core.push(source) if is_packets else core.feed(source)  # type: ignore[arg-type]
    return out + core.flush() if flush else out


def laserscans(
    data: Data | np.ndarray,
    model: str | Model = "LD19",
    *,
    bins: int = DEFAULT_BINS,
    angle_min: float = -math.pi,
    direction: Direction = "ccw",
    config: ScanConfig | None = None,
    backend: BackendName | None = None,
    **options: Any,
) -> LaserScans:
    """Every scan of a whole raw capture (or of packets) binned into fixed bins: the bulk path to LaserScans.

    ``bins`` of one turn from ``angle_min`` (rad, robot frame) in ``direction`` (``"ccw"`` or ``"cw"``); equal, row
    for row, to ``[s.to_laserscan(bins, angle_min, direction) for s in scans(data, ...)]`` (without the trailing
    partial revolution).
    """
    is_packets, source = _source(data)
    stream = Stream(model, config, bins=bins, angle_min=angle_min, direction=direction, backend=backend, **options)
    core = stream._core
    return core.push_laserscans(source) if is_packets else core.feed_laserscans(source)  # type: ignore[arg-type]
