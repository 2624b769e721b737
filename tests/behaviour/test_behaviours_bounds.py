"""Every bound of both families' ``Params``, at, just inside and just outside, generated from the one table of the
fields' limits that the validation itself uses (``LIMITS``): a field added without an entry fails
``test_every_field_has_a_limit``, and an entry's bounds are then tried here (issue 30)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest

from behaviours import improved, params
from behaviours.checks import Limit
from behaviours.registry import PARAMS

TABLES = {"seed": params.LIMITS, "improved": improved.params.LIMITS}


def cases() -> list[tuple[str, str, float, bool]]:
    """(family, field, value, accepted) for each end of each limit: at it, one float inside, one float outside."""
    out = []
    for family, table in TABLES.items():
        for field, limit in table.items():
            for end, open_, inward in ((limit.lo, limit.lo_open, math.inf), (limit.hi, limit.hi_open, -math.inf)):
                out.append((family, field, end, not open_))
                out.append((family, field, math.nextafter(end, inward), True))
                out.append((family, field, math.nextafter(end, -inward), False))
            out += [(family, field, v, False) for v in (math.nan, math.inf, -math.inf)]
    return out


def build(family: str, field: str, value: float) -> Any:
    """``PARAMS[family]`` with ``field`` set to ``value`` (a gain: its ``kp``), the rest at defaults, except that
    the improved family's ``speed`` and ``max_speed`` keep ``speed <= max_speed`` (their own cross-rule)."""
    cls = PARAMS[family]
    kwargs: dict[str, object] = {field: value}
    if field.endswith("_gains"):
        kwargs[field] = (value, *getattr(cls(), field)[1:])
    if family == "improved" and field == "speed" and value > 0.35:
        kwargs["max_speed"] = 5.0
    if family == "improved" and field == "max_speed" and 0.0 < value < 0.2:
        kwargs["speed"] = value
    return cls(**kwargs)


@pytest.mark.parametrize(("family", "field", "value", "accepted"), cases())
def test_each_bound_at_inside_and_outside(family: str, field: str, value: float, accepted: bool) -> None:
    if accepted:
        got = build(family, field, value)
        stored = getattr(got, field)
        assert (stored[0] if field.endswith("_gains") else stored) == value
    else:
        with pytest.raises(ValueError, match=rf"^{field}(\[0\])? must be "):
            build(family, field, value)


@pytest.mark.parametrize("family", list(TABLES))
def test_every_field_has_a_limit(family: str) -> None:
    fields = [f.name for f in dataclasses.fields(PARAMS[family])]
    assert sorted(fields) == sorted(TABLES[family])
    assert all(isinstance(limit, Limit) and limit.lo < limit.hi for limit in TABLES[family].values())


@pytest.mark.parametrize("family", list(TABLES))
def test_the_defaults_lie_within_the_limits(family: str) -> None:
    defaults = PARAMS[family]()
    for field, limit in TABLES[family].items():
        value = getattr(defaults, field)
        assert all(limit.admits(v) for v in (value if field.endswith("_gains") else (value,))), field


def test_a_limit_message_names_the_range_and_its_units() -> None:
    with pytest.raises(ValueError, match=r"^threshold must be in \[0\.3, 1\.5\] m, got 0\.2$"):
        params.Params(threshold=0.2)
    with pytest.raises(ValueError, match=r"^max_turn_rate must be in \(0, 20\] rad/s, got 0\.0$"):
        improved.Params(max_turn_rate=0.0)
