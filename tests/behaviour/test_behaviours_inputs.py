"""One input rule for both behaviour families (``behaviours/checks.py``): the other family's parameters or state,
a clock that is not a finite real number, a scan whose fields are not what a scan holds, and parameters beyond
their upper bounds are refused, a ``TypeError`` for a wrong type and a ``ValueError`` for a wrong value, naming
what was expected. Each finding of issues 23 and 24 (item 7) is here; all of them passed on ``5cf937a``."""

from __future__ import annotations

import math
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import behaviours
from behaviours import improved
from behaviours.registry import FAMILIES, PARAMS

Behaviour = Callable[..., tuple[behaviours.Twist, Any]]
ALL = [(family, name, fn) for family, table in FAMILIES.items() for name, fn in table.items()]
IDS = [f"{family}-{name}" for family, name, _ in ALL]


def room(n: int = 360) -> SimpleNamespace:
    """A LaserScan of a round room 1 m away, with a post 0.4 m ahead."""
    r = np.full(n, 1.0)
    r[:3] = r[-3:] = 0.4
    return SimpleNamespace(ranges=r, angle_increment=2 * math.pi / n, angle_min=0.0)


@pytest.mark.parametrize(("family", "name", "fn"), ALL, ids=IDS)
def test_the_other_familys_params_are_a_type_error(family: str, name: str, fn: Behaviour) -> None:
    other = PARAMS["improved" if family == "seed" else "seed"]()
    want = "behaviours.Params" if family == "seed" else "behaviours.improved.Params"
    with pytest.raises(TypeError, match=rf"^params must be a {want}\b"):
        fn(room(), None, now=0.0, params=other)
    with pytest.raises(TypeError, match=r"^params must be"):
        fn(room(), None, now=0.0, params={"speed": 0.2})


@pytest.mark.parametrize(("family", "name", "fn"), ALL, ids=IDS)
def test_a_state_of_another_behaviour_or_family_is_a_type_error(family: str, name: str, fn: Behaviour) -> None:
    params = PARAMS[family]()
    _, own = fn(room(), None, now=0.0, params=params)
    foreign = [behaviours.AvoidState(), behaviours.FollowState(), improved.AvoidState(), improved.FollowState(), 3]
    for state in foreign:
        if type(state) is type(own):
            continue
        with pytest.raises(TypeError, match=r"^state must be a "):
            fn(room(), state, now=0.1, params=params)


@pytest.mark.parametrize(("family", "name", "fn"), ALL, ids=IDS)
@pytest.mark.parametrize("now", ["12.5", None, True, b"1", [1.0]])
def test_a_clock_that_is_not_a_real_number_is_a_type_error(family: str, name: str, fn: Behaviour, now: object) -> None:
    with pytest.raises(TypeError, match=r"^now must be a real number"):
        fn(room(), None, now=now, params=PARAMS[family]())


@pytest.mark.parametrize(("family", "name", "fn"), ALL, ids=IDS)
@pytest.mark.parametrize("now", [math.nan, math.inf, -math.inf, np.float32("nan")])
def test_a_clock_that_is_not_finite_is_a_value_error(family: str, name: str, fn: Behaviour, now: float) -> None:
    with pytest.raises(ValueError, match=r"^now must be a finite number of seconds"):
        fn(room(), None, now=now, params=PARAMS[family]())


BAD_SCANS = [
    ("zero increment", {"angle_increment": 0.0}, ValueError, r"^angle_increment must be a finite non-zero"),
    ("nan increment", {"angle_increment": math.nan}, ValueError, r"^angle_increment must be a finite non-zero"),
    ("string increment", {"angle_increment": "0.01"}, TypeError, r"^angle_increment must be a real number"),
    ("2-D ranges", {"ranges": np.ones((2, 180))}, ValueError, r"^ranges must be 1-D"),
    ("0-D ranges", {"ranges": np.float64(1.0)}, ValueError, r"^ranges must be 1-D"),
    ("no ranges", {"ranges": None}, TypeError, r"^ranges must be an array of real numbers"),
    ("text ranges", {"ranges": ["1.0"] * 360}, TypeError, r"^ranges must be an array of real numbers"),
    ("nan angle_min", {"angle_min": math.nan}, ValueError, r"^angle_min must be a finite"),
]


@pytest.mark.parametrize(("family", "name", "fn"), ALL, ids=IDS)
@pytest.mark.parametrize(("what", "change", "error", "message"), BAD_SCANS, ids=[b[0] for b in BAD_SCANS])
def test_a_scan_whose_fields_are_wrong_is_refused_by_both_families(
    family: str, name: str, fn: Behaviour, what: str, change: dict[str, object], error: type, message: str
) -> None:
    scan = SimpleNamespace(**{**vars(room()), **change})
    with pytest.raises(error, match=message):
        fn(scan, None, now=0.0, params=PARAMS[family]())


@pytest.mark.parametrize(("family", "name", "fn"), ALL, ids=IDS)
def test_a_point_scan_of_two_dimensional_arrays_is_refused(family: str, name: str, fn: Behaviour) -> None:
    scan = SimpleNamespace(angle=np.zeros((2, 3)), range=np.ones((2, 3)))
    with pytest.raises(ValueError, match=r"^angle must be 1-D"):
        fn(scan, None, now=0.0, params=PARAMS[family]())


SPEEDS = [("seed", "speed"), ("seed", "turn_rate_factor"), ("seed", "x_zero"), ("seed", "z_zero")] + [
    ("improved", f) for f in ("speed", "max_speed", "max_turn_rate", "linear_accel", "angular_accel")
]


@pytest.mark.parametrize(("family", "field"), SPEEDS)
def test_speeds_have_upper_bounds(family: str, field: str) -> None:
    with pytest.raises(ValueError, match=rf"^{field} must be in "):
        PARAMS[family](**{field: 1e308})


def test_the_fastest_seed_avoid_turns_at_a_finite_rate() -> None:
    """``Params(speed=1e308)`` made seed avoid return ``angular_z=inf``; the fastest allowed turns finitely."""
    with pytest.raises(ValueError, match=r"^speed must be in \(0, 5\] m/s, got 1e\+308"):
        behaviours.Params(speed=1e308)
    fastest = behaviours.Params(speed=5.0, turn_rate_factor=50.0)
    twist, state = behaviours.avoid(room(), None, now=0.0, params=fastest)
    assert state.published and twist.angular_z != 0.0
    assert all(math.isfinite(v) for v in (*twist, state.turn_until))
