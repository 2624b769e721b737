"""Scan-assembly configuration: mounting, masks, range and intensity limits, filters, gap rules (validated).

All angles are radians in the **robot frame** (REP-103: x forward, y left, counter-clockwise positive), all lengths
metres, all times seconds. A ``ScanConfig`` is checked when it is made (:mod:`ld19.validation`'s rule);
``ScanConfig.resolve(model)`` checks it against the model and fills the model's defaults.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar, Final

from .errors import LD19TypeError, LD19ValueError
from .protocol import Model
from .validation import Bound, Checked, bounded, flag, options_config, whole

__all__ = ["SCAN_BOUNDS", "SECTOR_BOUND", "ResolvedConfig", "ScanConfig"]

_TURN: Final = 2 * math.pi
#: The limits of :class:`ScanConfig`'s numeric fields (radians, metres, seconds; ``min_intensity`` a count): the
#: one statement the check reads (``bounded``) and tests/project/test_bounds.py tests at, inside and outside each end.
SCAN_BOUNDS: Final[Mapping[str, Bound]] = MappingProxyType(
    {
        "yaw_offset": Bound(-_TURN, _TURN, "radians"),
        "body_radius": Bound(0, 1000.0, "metres from the sensor"),
        "range_min": Bound(0, 1000.0, "m", hi_open=True),
        "range_max": Bound(0, 1000.0, "m", lo_open=True),
        "min_intensity": Bound(0, 255, integral=True),
        "max_gap_time": Bound(0, 15.0, "seconds of device time", lo_open=True),
        "max_gap_angle": Bound(0, _TURN, "radians", lo_open=True),
        "host_window": Bound(0, 86400.0, "seconds", lo_open=True),
    }
)
#: The limits of each angle of a masked sector (radians, robot frame).
SECTOR_BOUND: Final = Bound(-_TURN, _TURN, "radians, robot frame")


@dataclass(frozen=True, slots=True)
class ScanConfig(Checked):
    """How packets become scans. Every field is optional; see :class:`ld19.Stream` for how they are used. Every
    field is checked when the config is made (``TypeError`` for a wrong type, ``ValueError`` for a wrong value, both
    :class:`ld19.LD19Error`, naming the field); ``range_max > range_min`` is checked again against the model's
    own range when a stream is made with it. The limits below (``name`` in an interval) are those of
    :data:`SCAN_BOUNDS`, which the check reads.

    - ``mirrored``: the sensor is mounted upside down (its clockwise becomes counter-clockwise seen from above).
    - ``yaw_offset``: rad, rotation of the sensor's 0 deg direction from the robot's +x axis, counter-clockwise;
      ``yaw_offset`` in [-2*pi, 2*pi].
    - ``masked_sectors``: ``(start, end)`` pairs, rad, robot frame, each angle in [-2*pi, 2*pi]; each masks the
      counter-clockwise arc from ``start`` to ``end`` (wrapping allowed: ``(3.0, -3.0)`` masks the 0.28 rad around
      the robot's back). Any iterable of pairs (``zip(starts, ends)``, a generator) is taken once and stored as a
      tuple of pairs.
    - ``body_radius``: m, ``body_radius`` in [0, 1000]; returns closer than this to the sensor hit the robot itself
      and are flagged.
    - ``range_min`` / ``range_max``: m, ``range_min`` in [0, 1000) and ``range_max`` in (0, 1000]; ``None`` means
      the model's datasheet range.
    - ``min_intensity``: ``min_intensity`` in [0, 255] (an integer); weaker returns are flagged.
    - ``near_filter``: apply the vendor-equivalent LD06/LD19 noise filter (filtered points are flagged).
    - ``max_gap_time``: s, ``max_gap_time`` in (0, 15]; a longer silence in device time ends the scan and starts a
      fresh, incomplete one.
    - ``max_gap_angle``: rad, ``max_gap_angle`` in (0, 2*pi]; a larger jump between packets (or any step
      backwards) does the same.
    - ``include_incomplete``: also return partial revolutions (the first turn after start, those cut by gaps and
      resets, a flushed one), marked incomplete; by default only complete revolutions are returned (and the
      others counted in ``StreamStats.partial_dropped``).
    - ``host_window``: s of device time over which the host-clock offset is estimated (windowed minimum),
      ``host_window`` in (0, 86400].
    """

    #: The limits of the numeric fields (:data:`SCAN_BOUNDS`).
    BOUNDS: ClassVar[Mapping[str, Bound]]

    mirrored: bool = False
    yaw_offset: float = 0.0
    masked_sectors: tuple[tuple[float, float], ...] = ()
    body_radius: float = 0.0
    range_min: float | None = None
    range_max: float | None = None
    min_intensity: int = 0
    near_filter: bool = False
    max_gap_time: float = 0.05
    max_gap_angle: float = math.pi / 2
    include_incomplete: bool = False
    host_window: float = 10.0

    def __post_init__(self) -> None:
        # Materialised once, before anything reads it: checking an iterator must not leave an empty one stored.
        sectors = whole("masked_sectors", self.masked_sectors, "(start, end) pairs in radians")
        pairs = tuple(whole(f"masked_sectors[{k}]", p, "a (start, end) pair in radians") for k, p in enumerate(sectors))
        object.__setattr__(self, "masked_sectors", pairs)
        self._checked(None)

    @classmethod
    def from_kwargs(cls, config: dict[str, Any]) -> ScanConfig:
        """Build from keyword arguments, rejecting unknown names with the list of valid ones."""
        return options_config(cls, None, config, "config")

    def _checked(self, model: Model | None) -> ResolvedConfig:
        """Every field checked (``TypeError``/``ValueError`` naming it); ranges filled from ``model`` (``None``: the
        widest any model has, so that a config is checked once it is made)."""
        for name in ("mirrored", "near_filter", "include_incomplete"):
            flag(name, getattr(self, name))
        v = bounded(SCAN_BOUNDS, self)
        default = (0.0, SCAN_BOUNDS["range_max"].hi) if model is None else model.range_m
        rmin = default[0] if v["range_min"] is None else v["range_min"]
        rmax = default[1] if v["range_max"] is None else v["range_max"]
        if rmax <= rmin:
            raise LD19ValueError(f"range_max={rmax} must be greater than range_min={rmin} (metres)")
        return ResolvedConfig(
            mirrored=self.mirrored,
            yaw_offset=v["yaw_offset"],
            masked_sectors=_sectors(self.masked_sectors),
            body_radius=v["body_radius"],
            range_min=rmin,
            range_max=rmax,
            min_intensity=v["min_intensity"],
            near_filter=self.near_filter,
            max_gap_ms=v["max_gap_time"] * 1e3,
            max_gap_units=math.degrees(v["max_gap_angle"]) * 100.0,
            include_incomplete=self.include_incomplete,
            host_window=v["host_window"],
        )

    def resolve(self, model: Model) -> ResolvedConfig:
        """Validate every field (``ValueError``/``TypeError`` naming it) and fill the defaults of ``model``."""
        return self._checked(model)


def _sectors(value: tuple[tuple[float, ...], ...]) -> tuple[tuple[float, float], ...]:
    """The (materialised) masked sectors as ``(start, width)`` pairs (rad), each checked."""
    out = []
    for k, item in enumerate(value):
        if len(item) != 2:
            raise LD19TypeError(f"masked_sectors[{k}] must be a (start, end) pair in radians, got {item!r}")
        start, end = item
        s = SECTOR_BOUND.check(f"masked_sectors[{k}][0]", start)
        e = SECTOR_BOUND.check(f"masked_sectors[{k}][1]", end)
        width = (e - s) % (2 * math.pi)
        if width == 0.0:
            raise LD19ValueError(f"masked_sectors[{k}]=({start}, {end}) has zero width: start and end must differ")
        out.append((s, width))
    return tuple(out)


ScanConfig.BOUNDS = SCAN_BOUNDS


@dataclass(frozen=True, slots=True)
class ResolvedConfig:
    """A validated :class:`ScanConfig` in the units the assembler works in (internal).

    ``masked_sectors`` holds ``(start, width)`` pairs (rad, width in (0, 2*pi)); ``max_gap_ms`` is milliseconds;
    ``max_gap_units`` is 0.01 degree.
    """

    mirrored: bool
    yaw_offset: float
    masked_sectors: tuple[tuple[float, float], ...]
    body_radius: float
    range_min: float
    range_max: float
    min_intensity: int
    near_filter: bool
    max_gap_ms: float
    max_gap_units: float
    include_incomplete: bool
    host_window: float
