"""Hypothesis strategies for whole revolutions: ld19 ``Scan`` objects and ``LaserScan``-like objects.

Every scan is produced the way a robot gets it: packets (from the virtual LD19 in a world, or encoded from
synthetic geometry) run through the real :class:`ld19.Stream` (its ``push``); the first complete revolution is returned.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any, Final, Literal

import numpy as np

from ..errors import LD19ValueError
from ..protocol import ANGLE_MODULO, PACKET_DTYPE, POINTS_PER_PACKET, TIMESTAMP_MODULO, Model, get_model
from ..scan import LaserScan, Scan
from ..stream import Stream
from ._hypothesis import strategies as st

__all__ = ["CONVENTIONS", "SOURCES", "Convention", "Source", "laserscans", "scans", "to_convention"]

#: Where a revolution comes from (see :data:`SOURCES`).
Source = Literal["synthetic", "circles", "room"]
#: A LaserScan convention (see :data:`CONVENTIONS`).
Convention = Literal["ld19", "seed", "vendor"]

#: Where revolutions come from, in the order examples shrink toward.
SOURCES: Final[tuple[Source, ...]] = ("synthetic", "circles", "room")
#: LaserScan conventions (see :func:`laserscans`), in the order examples shrink toward.
CONVENTIONS: Final[tuple[Convention, ...]] = ("ld19", "seed", "vendor")


def _speed(draw: st.DrawFn, m: Model, scan_hz: float | None) -> int:
    if scan_hz is not None:
        lo, hi = m.scan_hz
        if not lo <= scan_hz <= hi:
            raise LD19ValueError(f"scan_hz={scan_hz} is outside the {m.name}'s range {lo:g}-{hi:g} Hz")
        return round(360 * scan_hz)
    # the model's own rate first (10 Hz for the LD19): examples shrink toward it
    own = st.just(round(360 * m.default_hz))
    return draw(st.one_of(own, st.integers(math.ceil(360 * m.scan_hz[0]), math.floor(360 * m.scan_hz[1]))))


def _packet_count(m: Model, speed: int, start_deg: float) -> int:
    """Packets from ``start_deg`` through the next two crossings of 0 degrees, and one more."""
    per_packet = POINTS_PER_PACKET * speed / m.samples_per_second
    return math.ceil((720.0 - start_deg) / per_packet) + 2


@st.composite
def _synthetic(draw: st.DrawFn, m: Model, speed: int, start_deg: float) -> np.ndarray:
    """Packets of a sensor at the centre of piecewise-constant geometry: a base distance and a few sectors."""
    lo, hi = (round(v * 1000) for v in m.range_m)
    dist = st.integers(lo, hi)
    base = draw(st.one_of(st.just(min(2000, hi)), dist, st.just(0)))
    sectors = draw(
        st.lists(st.tuples(st.integers(0, 359), st.integers(1, 120), st.one_of(dist, st.just(0))), max_size=4)
    )
    n = _packet_count(m, speed, start_deg)
    sps = m.samples_per_second
    step = speed / sps
    first = np.arange(n) * POINTS_PER_PACKET
    start = np.rint(100 * (start_deg + first * step)).astype(np.int64) % ANGLE_MODULO
    end = np.rint(100 * (start_deg + (first + POINTS_PER_PACKET - 1) * step)).astype(np.int64) % ANGLE_MODULO
    diff = (end - start) % ANGLE_MODULO
    native = ((start[:, None] + diff[:, None] * np.arange(POINTS_PER_PACKET) / 11) % ANGLE_MODULO) / 100  # as decoded
    d = np.full(native.shape, base, dtype=np.int64)
    for a, width, value in sectors:
        d[(native - a) % 360 < width] = value
    arr = np.zeros(n, PACKET_DTYPE)
    arr["speed"] = speed
    arr["start_angle"] = start
    arr["end_angle"] = end
    arr["timestamp"] = (first * 1000 // sps) % TIMESTAMP_MODULO
    arr["distance"] = d
    arr["intensity"] = np.where(d > 0, 200, 0)
    return arr


@st.composite
def _world_packets(draw: st.DrawFn, m: Model, speed: int, start_deg: float, source: Source) -> np.ndarray:
    from ..decoder import decode
    from ..sim import VirtualLD19, World, random_room

    seed = draw(st.integers(0, 2**16))
    if source == "room":
        world = random_room(seed)
        pose = world.start_pose
    else:
        world = World(name="circles")
        lo_m, hi_m = m.range_m
        room = draw(st.one_of(st.none(), st.floats(1.0, min(hi_m, 11.0))))
        if room is not None:
            world.add_circle(0.0, 0.0, room, 0.9)
        circles = st.tuples(st.floats(-5.0, 5.0), st.floats(-5.0, 5.0), st.floats(0.02, 1.0), st.floats(0.1, 0.95))
        for x, y, r, refl in draw(st.lists(circles, max_size=6)):
            if math.hypot(x, y) > r + lo_m and (room is None or math.hypot(x, y) + r < room):
                world.add_circle(x, y, r, refl)
        pose = (0.0, 0.0, draw(st.floats(-math.pi, math.pi)))
    sensor = VirtualLD19(
        world, pose, model=m, seed=seed, scan_hz=speed / 360, speed_jitter=0.0, start_angle_deg=start_deg,
        caster="numpy",
    )  # fmt: skip
    return decode(sensor.packets(_packet_count(m, speed, start_deg)), m)


def _assemble(arr: np.ndarray, m: Model, config: dict[str, Any]) -> Scan:
    complete = Stream(m, **{**config, "include_incomplete": False}).push(arr)
    if not complete:  # pragma: no cover - the packet count covers a whole turn by construction
        raise AssertionError("no complete revolution was assembled: this is a bug in ld19.testing")
    return complete[0]


@st.composite
def _scans(
    draw: st.DrawFn,
    m: Model,
    sources: tuple[Source, ...],
    scan_hz: float | None,
    max_invalid: int,
    config: dict[str, Any],
) -> Scan:
    source = draw(st.sampled_from(sources))
    speed = _speed(draw, m, scan_hz)
    start_deg = draw(st.integers(0, 35999)) / 100
    if source == "synthetic":
        arr = draw(_synthetic(m, speed, start_deg))
    else:
        arr = draw(_world_packets(m, speed, start_deg, source))
    if max_invalid:
        flat = arr["distance"].reshape(-1)
        idx = draw(st.lists(st.integers(0, flat.size - 1), max_size=max_invalid))
        flat[idx] = 0
        arr["intensity"].reshape(-1)[idx] = 0
    return _assemble(arr, m, config)


def _sources(worlds: Sequence[Source] | Source | None) -> tuple[Source, ...]:
    chosen: tuple[Source, ...] = SOURCES if worlds is None else (worlds,) if isinstance(worlds, str) else tuple(worlds)
    bad = sorted(set(chosen) - set(SOURCES))
    if bad or not chosen:
        raise LD19ValueError(f"worlds must be some of {', '.join(SOURCES)}, got {worlds!r}")
    return chosen


def scans(
    model: str | Model = "LD19",
    *,
    worlds: Sequence[Source] | Source | None = None,
    scan_hz: float | None = None,
    max_invalid: int = 20,
    **config: Any,
) -> st.SearchStrategy[Scan]:
    """Complete revolutions as :class:`ld19.Scan` objects, assembled by the real :class:`ld19.Stream` (its ``push``).

    ``worlds`` picks the sources (default all): ``"synthetic"`` (a sensor in piecewise-constant geometry: a base
    distance, or open space, and up to four sectors at other distances, encoded exactly at the decoded angles),
    ``"circles"`` (the virtual LD19 among up to six random circles, optionally inside a round room, with its noise
    and dropouts) and ``"room"`` (the virtual LD19 at the start pose of ``ld19.sim.random_room(seed)``).
    ``scan_hz`` fixes the rotation rate (default: drawn, the model's own ``default_hz`` first); up to
    ``max_invalid`` points are replaced by no-return readings (range NaN, flags ``NO_RETURN``); ``config`` are
    :class:`ld19.ScanConfig` options (mounting, masked sectors, ...) given to the assembler. The start angle is
    random, so the scan's first point is anywhere just after 0 degrees.

    Shrinks toward synthetic geometry at the model's own rate (10 Hz for the LD19) with a constant 2 m distance, no
    sectors and no invalid points (worlds: toward seed 0, fewer circles).
    """
    m = get_model(model)
    from ..scan_config import ScanConfig

    ScanConfig.from_kwargs(dict(config))  # unknown or invalid options fail here, not inside every example
    return _scans(m, _sources(worlds), scan_hz, max_invalid, dict(config))


def _bin(scan: Scan, n: int, angle_min: float, nominal_min: float) -> LaserScan:
    ls = scan.to_laserscan(bins=n, angle_min=angle_min)
    return dataclasses.replace(ls, angle_min=nominal_min, angle_max=nominal_min + (n - 1) * ls.angle_increment)


def to_convention(scan: Scan, convention: Convention, samples: int) -> LaserScan:
    """A :class:`ld19.LaserScan` of ``samples`` readings of ``scan`` in one of three conventions.

    - ``"ld19"``: ``scan.to_laserscan(samples)``: bins tile ``[-pi, pi)``, ``angle_min = -pi``, ``inc = 2*pi/N``;
    - ``"seed"``: the seed robot's view: index 0 straight ahead, counter-clockwise, ``angle_min = 0``,
      ``inc = 2*pi/N``; reading ``k`` is the minimum over the bin centred on bearing ``k * inc``;
    - ``"vendor"``: the vendor ROS driver's: like ``"seed"`` with ``N - 1`` bins, ``inc = 2*pi/(N-1)`` and the last
      reading repeating the first (at bearing ``2*pi``).
    """
    if convention == "ld19":
        return scan.to_laserscan(bins=samples)
    if convention == "seed":
        return _bin(scan, samples, -math.pi / samples, 0.0)
    if convention == "vendor":
        ls = _bin(scan, samples - 1, -math.pi / (samples - 1), 0.0)
        return dataclasses.replace(
            ls,
            angle_max=2 * math.pi,
            ranges=np.append(ls.ranges, ls.ranges[:1]),
            intensities=np.append(ls.intensities, ls.intensities[:1]),
        )
    raise LD19ValueError(f"unknown convention {convention!r}: expected one of {', '.join(CONVENTIONS)}")


@st.composite
def _laserscans(
    draw: st.DrawFn,
    base: st.SearchStrategy[Scan],
    conventions: tuple[Convention, ...],
    samples: int | None,
    max_invalid: int,
    invalid_values: tuple[float, ...],
) -> LaserScan:
    scan = draw(base)
    convention = draw(st.sampled_from(conventions))
    n = samples if samples is not None else draw(st.one_of(st.just(360), st.integers(8, 1000)))
    ls = to_convention(scan, convention, n)
    if max_invalid and invalid_values:
        spoil = draw(st.lists(st.tuples(st.integers(0, n - 1), st.sampled_from(invalid_values)), max_size=max_invalid))
        ranges = ls.ranges.copy()
        for i, v in spoil:
            ranges[i] = v
        ls = dataclasses.replace(ls, ranges=ranges)
    return ls


def laserscans(
    model: str | Model = "LD19",
    *,
    convention: Convention | Sequence[Convention] | None = None,
    samples: int | None = None,
    worlds: Sequence[Source] | Source | None = None,
    scan_hz: float | None = None,
    max_invalid: int = 20,
    invalid_values: Sequence[float] = (math.nan, 0.0, math.inf),
    **config: Any,
) -> st.SearchStrategy[LaserScan]:
    """``sensor_msgs/LaserScan``-like :class:`ld19.LaserScan` objects from the revolutions of :func:`scans`.

    ``convention`` (default: any) is ``"ld19"`` (``angle_min = -pi``, ``inc = 2*pi/N``), ``"seed"`` (index 0
    straight ahead, counter-clockwise, ``angle_min = 0``, ``inc = 2*pi/N``) or ``"vendor"`` (the same with
    ``inc = 2*pi/(N-1)``, the last reading repeating the first); see :func:`to_convention`. ``samples`` is ``N``
    (default: drawn from 8..1000, 360 first). Empty bins are NaN already; then up to ``max_invalid`` readings are
    replaced by values drawn from ``invalid_values`` (NaN, 0 and inf by default; other drivers report no return so).
    ``worlds``, ``scan_hz`` and ``config`` are as in :func:`scans`, whose ``max_invalid`` no-return points also apply.

    Shrinks toward the ld19 convention with 360 samples, then as :func:`scans`, then fewer spoiled readings.
    """
    if convention is None:
        conventions: tuple[Convention, ...] = CONVENTIONS
    elif isinstance(convention, str):
        conventions = (convention,)
    else:
        conventions = tuple(convention)
    bad = sorted(set(conventions) - set(CONVENTIONS))
    if bad or not conventions:
        raise LD19ValueError(f"convention must be some of {', '.join(CONVENTIONS)}, got {convention!r}")
    if samples is not None and not 2 <= samples <= 1 << 20:
        raise LD19ValueError(f"samples={samples} is out of range: expected 2..{1 << 20}")
    base = scans(model, worlds=worlds, scan_hz=scan_hz, max_invalid=max_invalid, **config)
    return _laserscans(base, conventions, samples, max_invalid, tuple(float(v) for v in invalid_values))
