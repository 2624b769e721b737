"""Inputs taken whole and refused by the library's own errors: iterators, non-byte buffers, angles, field names.

Each test here failed on the tree before these checks (an iterator of masks was consumed by its check and the
stream ran unmasked; numpy object arrays were decoded as the bytes of their pointers; ``angle_min=1e10`` was
taken; a bad port name and an unknown field raised the plain ``ValueError``/``TypeError``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import ld19
from ld19.filters import MASKED
from ld19.sim import RobotConfig, SensorConfig, VirtualLD19, room

MASKS = ((-0.5, 0.5), (2.0, 2.5))  # rad, robot frame: the front and a sector on the left


@pytest.fixture(scope="module")
def capture() -> bytes:
    return VirtualLD19(room("default"), keep_truth=False, seed=2).advance(0.45)


def _masked_fraction(scans: list[ld19.Scan]) -> float:
    flags = np.concatenate([s.flags for s in scans])
    return float(np.count_nonzero(flags & MASKED) / flags.size)


@pytest.mark.parametrize("kind", ["tuple", "zip", "generator", "map"])
def test_masked_sectors_from_any_iterable_are_kept_and_used(kind: str, capture: bytes, backend: str) -> None:
    starts, ends = [s for s, _ in MASKS], [e for _, e in MASKS]
    given = {
        "tuple": MASKS,
        "zip": zip(starts, ends, strict=True),
        "generator": ((s, e) for s, e in MASKS),
        "map": map(lambda s, e: iter((s, e)), starts, ends),
    }[kind]
    config = ld19.ScanConfig(masked_sectors=given)
    assert config.masked_sectors == MASKS  # stored whole, as pairs
    assert config == ld19.ScanConfig(masked_sectors=list(MASKS))
    scans = ld19.Stream("LD19", config, backend=backend).feed(capture)
    assert len(scans) >= 3
    # 1 rad + 0.5 rad of 2*pi: about 24 % of the points are flagged as masked, the same with any iterable
    assert _masked_fraction(scans) == pytest.approx(1.5 / (2 * math.pi), abs=0.02)
    for scan in scans:
        masked = (scan.flags & MASKED) != 0
        inside = ((scan.angle >= -0.5) & (scan.angle <= 0.5)) | ((scan.angle >= 2.0) & (scan.angle <= 2.5))
        assert np.array_equal(
            masked[~np.isclose(np.abs(scan.angle), 0.5) & ~np.isclose(scan.angle, 2.0)],
            inside[~np.isclose(np.abs(scan.angle), 0.5) & ~np.isclose(scan.angle, 2.0)],
        )


@pytest.mark.parametrize("bad", [5, "ab", [5], [(1.0,)], [(1.0, 2.0, 3.0)]])
def test_masked_sectors_that_are_not_pairs_are_a_type_error(bad: object) -> None:
    with pytest.raises(ld19.LD19TypeError, match=r"masked_sectors"):
        ld19.ScanConfig(masked_sectors=bad)  # type: ignore[arg-type]


def test_the_mount_is_taken_whole_from_any_iterable() -> None:
    assert RobotConfig(mount=iter([0.1, 0.0, 0.2])).mount == (0.1, 0.0, 0.2)
    with pytest.raises(ld19.LD19TypeError, match="mount"):
        RobotConfig(mount=(0.1, 0.0))  # type: ignore[arg-type]


BAD_DATA = {
    "object array": np.array([b"\x54\x2c" + bytes(45)] * 3, dtype=object),
    "float array": np.zeros(47, np.float64),
    "uint16 array": np.zeros(47, np.uint16),
    "str": "\x54\x2c",
    "list": [0x54, 0x2C],
}


@pytest.mark.parametrize("name", list(BAD_DATA))
def test_feed_takes_bytes_like_input_only(name: str, backend: str) -> None:
    stream, decoder = ld19.Stream("LD19", backend=backend), ld19.Decoder("LD19", backend=backend)
    for feed in (stream.feed, stream.feed_laserscans, decoder.feed):
        with pytest.raises(ld19.LD19TypeError, match=r"^data must be bytes-like \(bytes, bytearray, memoryview"):
            feed(BAD_DATA[name])
    assert stream.stats.bytes_fed == 0 and decoder.stats.bytes_fed == 0  # nothing was taken


def test_feed_takes_every_byte_buffer(capture: bytes, backend: str) -> None:
    expected = len(ld19.Stream("LD19", backend=backend).feed(capture))
    as_uint8 = np.frombuffer(capture, np.uint8)
    for data in (bytearray(capture), memoryview(capture), as_uint8, as_uint8.view(np.int8)):
        assert len(ld19.Stream("LD19", backend=backend).feed(data)) == expected >= 3


@pytest.mark.parametrize("angle_min", [1e10, -7.0, math.inf, math.nan])
def test_an_angle_min_beyond_a_turn_is_refused(angle_min: float) -> None:
    for make in (lambda: ld19.Stream(angle_min=angle_min), lambda: ld19.ScanAssembler(angle_min=angle_min)):
        with pytest.raises(ld19.LD19ValueError, match=r"^angle_min=.*\(radians, robot frame\)"):
            make()
    ld19.Stream(angle_min=2 * math.pi)  # a whole turn either way is an angle still
    ld19.Stream(angle_min=-2 * math.pi)


def test_a_port_name_with_a_nul_byte_is_an_ld19_error() -> None:
    with pytest.raises(ld19.LD19ValueError, match="port="):
        ld19.open("\x00bad")


@pytest.mark.parametrize("kind", [ld19.ScanConfig, SensorConfig, RobotConfig], ids=lambda k: k.__name__)
def test_unknown_or_extra_config_arguments_are_ld19_type_errors(kind: type) -> None:
    with pytest.raises(ld19.LD19TypeError, match=r"got unknown field\(s\) foo: expected some of"):
        kind(foo=1)
    with pytest.raises(ld19.LD19TypeError, match=r"takes at most \d+ positional arguments"):
        kind(*range(30))
    assert kind() == kind()  # and the defaults still make one
