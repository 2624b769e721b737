"""Params: the seed's defaults and the validation (field named, allowed range, the seed's order)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from behaviours import Gains, Params


def test_defaults_are_the_seeds_values() -> None:
    p = Params()
    assert (p.threshold, p.scan_angle, p.speed) == (0.6, math.pi / 2, 0.2)
    assert p.yaw_gains == Gains(1.6, 0.0, 0.16) and p.dist_gains == Gains(1.7, 0.0, 0.16)
    assert p.half_angle == math.radians(120) and p.turn_rate_factor == 6.0 and p.turn_speed_divisor == 6.0
    assert p.side_turn_angle == math.pi / 2 and p.both_turn_angle == math.pi and p.turn_duration_divisor == 2.0
    assert p.yaw_deadband == math.radians(5) and p.dist_setpoint == 0.2 and p.dist_band == 0.02
    assert (p.z_zero, p.x_zero, p.integral_limit) == (0.008, 0.05, 20.0)
    assert p.turn_rate == 6.0 * 0.2


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"threshold": 0.29, "scan_angle": 9.0, "speed": -1.0}, "threshold"),
        ({"threshold": 1.51}, "threshold"),
        ({"threshold": math.nan}, "threshold"),
        ({"scan_angle": -0.01, "speed": 0.0}, "scan_angle"),
        ({"scan_angle": math.pi / 2 + 1e-9}, "scan_angle"),
        ({"speed": 0.0}, "speed"),
        ({"speed": math.inf}, "speed"),
        ({"yaw_gains": (1.0, math.nan, 0.0)}, "yaw_gains"),
        ({"half_angle": 0.0}, "half_angle"),
        ({"turn_rate_factor": 0.0}, "turn_rate_factor"),
        ({"turn_duration_divisor": -1.0}, "turn_duration_divisor"),
        ({"dist_band": -0.1}, "dist_band"),
        ({"z_zero": math.nan}, "z_zero"),
    ],
)
def test_invalid_values_raise_naming_the_field(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ValueError, match=rf"^{field} must be"):
        Params(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"threshold": "0.5"}, "threshold"),
        ({"speed": True}, "speed"),
        ({"dist_band": None}, "dist_band"),
        ({"yaw_gains": "abc"}, "yaw_gains"),
        ({"dist_gains": (1.0, 2.0)}, "dist_gains"),
        ({"dist_gains": (1.0, "2", 0.0)}, r"dist_gains\[1\]"),
    ],
)
def test_wrong_types_raise_type_errors_naming_the_field(kwargs: dict[str, object], field: str) -> None:
    """The one rule (as ld19's): a wrong type is a TypeError, a wrong value a ValueError."""
    with pytest.raises(TypeError, match=rf"^{field} must be"):
        Params(**kwargs)  # type: ignore[arg-type]


def test_range_message_and_boundaries() -> None:
    with pytest.raises(ValueError, match=r"threshold must be in \[0\.3, 1\.5\] m, got 0\.2"):
        Params(threshold=0.2)
    with pytest.raises(ValueError, match=r"scan_angle must be in \[0, pi/2\] rad"):
        Params(scan_angle=2.0)
    for ok in (Params(threshold=0.3), Params(threshold=1.5), Params(scan_angle=0.0), Params(scan_angle=math.pi / 2)):
        assert isinstance(ok, Params)


def test_ints_and_gain_tuples_are_normalised_and_replace_revalidates() -> None:
    p = Params(threshold=1, yaw_gains=(2, 0, 1))  # type: ignore[arg-type]
    assert type(p.threshold) is float and p.yaw_gains == Gains(2.0, 0.0, 1.0)
    assert isinstance(p.yaw_gains, Gains)
    with pytest.raises(ValueError, match=r"^speed"):
        dataclasses.replace(p, speed=-0.1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.speed = 1.0  # type: ignore[misc]
