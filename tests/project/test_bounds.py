"""Every bound of every validated field, from the one table the validation reads: at, just inside, just outside.

The tables are ``ScanConfig.BOUNDS``, ``SensorConfig.BOUNDS`` and ``RobotConfig.BOUNDS`` (each config's
``__post_init__`` checks its fields with ``ld19.validation.bounded`` over it). A numeric field that is not in its
table fails ``test_every_numeric_field_is_in_the_table``; a table that drifts from the limits the documentation
promises fails ``test_the_table_is_what_the_documentation_promises``; a check that does not enforce the table
fails the edge cases.
"""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

import pytest

import ld19
from ld19.scan_config import SECTOR_BOUND
from ld19.sim import RobotConfig, SensorConfig
from support.bounds import cases, documented, edge_values, limits

CONFIGS = (ld19.ScanConfig, SensorConfig, RobotConfig)
#: Numeric fields whose limits are not a constant: the virtual sensor's rate is checked against its model's range.
#: (Fields holding numbers inside, ``masked_sectors`` and ``mount``, have their own tests below and in test_inputs.)
BY_MODEL = {(SensorConfig, "scan_hz")}


@pytest.mark.parametrize("kind", CONFIGS, ids=lambda k: k.__name__)
def test_every_numeric_field_is_in_the_table(kind: Any) -> None:
    numeric = {f.name for f in dataclasses.fields(kind) if re.fullmatch(r"(float|int)( \| None)?", str(f.type))}
    assert numeric, kind
    assert numeric - {name for k, name in BY_MODEL if k is kind} == set(kind.BOUNDS)


@pytest.mark.parametrize("kind", CONFIGS, ids=lambda k: k.__name__)
def test_the_table_is_what_the_documentation_promises(kind: Any) -> None:
    for name, bound in kind.BOUNDS.items():
        assert documented(kind.__doc__, name) == limits(bound), name


EDGES = [(kind, *case) for kind in CONFIGS for case in cases(kind.BOUNDS)]


@pytest.mark.parametrize(
    ("kind", "name", "value", "accepted", "label"), EDGES, ids=[f"{k.__name__}.{n}-{lab}" for k, n, _, _, lab in EDGES]
)
def test_each_bound_at_inside_and_outside(kind: Any, name: str, value: Any, accepted: bool, label: str) -> None:
    if accepted:
        config = kind(**{name: value})
        assert getattr(config, name) == value
    else:
        with pytest.raises(ld19.LD19ValueError, match=rf"^{name}=") as caught:
            kind(**{name: value})
        assert "\n" not in str(caught.value)


@pytest.mark.parametrize("model", sorted(ld19.MODELS))
def test_the_virtual_sensors_rate_at_the_ends_of_its_models_range(model: str) -> None:
    lo, hi = ld19.MODELS[model].scan_hz
    for value, accepted in ((lo, True), (hi, True), (math.nextafter(lo, 0), False), (math.nextafter(hi, 99), False)):
        if accepted:
            assert SensorConfig(model=model, scan_hz=value).scan_hz == value
        else:
            with pytest.raises(ld19.LD19ValueError, match="scan_hz="):
                SensorConfig(model=model, scan_hz=value)


@pytest.mark.parametrize(("value", "accepted", "label"), list(edge_values(SECTOR_BOUND)))
def test_each_masked_sector_angle_at_inside_and_outside(value: float, accepted: bool, label: str) -> None:
    for k, sector in enumerate([(value, 0.5), (0.25, value)]):
        if accepted:
            assert ld19.ScanConfig(masked_sectors=[sector]).masked_sectors == (sector,)
        else:
            with pytest.raises(ld19.LD19ValueError, match=rf"^masked_sectors\[0\]\[{k}\]="):
                ld19.ScanConfig(masked_sectors=[sector])
