"""The configuration both stream cores take is one named structure, ``CoreConfig``, read by field name: the C
binding's list of the fields it reads (``ld19._native.CONFIG_FIELDS``) is held to ``CoreConfig``'s fields, names,
order and kinds, and both cores build the same scans from any object carrying those fields by name."""

from __future__ import annotations

import math
import subprocess
import sys
import typing
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import ld19
from ld19._py.config import CoreConfig
from ld19._py.feed import ReferenceStream
from ld19.stream import _core_config
from support.scan_synth import synth_packets

if "c" in ld19.BACKENDS:
    from ld19 import _native

# As in test_differential.py: without the C extension these are skipped and counted; CI builds it and fails on a skip.
pytestmark = pytest.mark.skipif("c" not in ld19.BACKENDS, reason="the C extension ld19._native is not built")

#: What each kind letter of CONFIG_FIELDS (``_bind/config.c``) reads, as the field's annotation in CoreConfig.
KINDS = {"L": int, "i": int, "d": float, "p": bool, "s": tuple}


def test_the_c_binding_reads_the_fields_of_coreconfig_in_its_order() -> None:
    assert [name for name, _ in _native.CONFIG_FIELDS] == list(CoreConfig._fields)


def test_each_field_is_read_as_its_annotated_kind() -> None:
    hints = typing.get_type_hints(CoreConfig)
    for name, kind in _native.CONFIG_FIELDS:
        assert (typing.get_origin(hints[name]) or hints[name]) is KINDS[kind], name


def test_swapping_two_floats_is_seen() -> None:
    swapped = ["range_max" if n == "range_min" else "range_min" if n == "range_max" else n for n in CoreConfig._fields]
    assert [name for name, _ in _native.CONFIG_FIELDS] != swapped


def _config(**changes: Any) -> CoreConfig:
    return _core_config(ld19.get_model("LD19"), ld19.ScanConfig(**changes), 90, -math.pi, "ccw")


def _data() -> bytes:
    return b"".join(synth_packets(3 * 38, distance=lambda _: 1800))


@pytest.mark.parametrize("backend", ["c", "python"])
def test_a_core_reads_each_field_by_name_not_position(backend: str) -> None:
    config = _config(range_min=0.5, range_max=3.0, body_radius=0.2, near_filter=True, include_incomplete=True)
    by_name = SimpleNamespace(**dict(reversed(config._asdict().items())))  # the same fields, no order at all
    core_type: Any = _native.NativeStream if backend == "c" else ReferenceStream
    data = _data()
    made = [core_type(c, ld19.Scan, ld19.LaserScans, None).feed(data) for c in (config, by_name)]
    assert len(made[0]) == len(made[1]) > 0
    for a, b in zip(*made, strict=True):
        np.testing.assert_array_equal(a.range, b.range)
        np.testing.assert_array_equal(a.flags, b.flags)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_a_missing_field_is_named(backend: str) -> None:
    fields = _config()._asdict()
    del fields["host_window"]
    core_type: Any = _native.NativeStream if backend == "c" else ReferenceStream
    with pytest.raises(AttributeError, match="host_window"):
        core_type(SimpleNamespace(**fields), ld19.Scan, ld19.LaserScans, None)


def test_the_cores_differ_when_two_floats_trade_places() -> None:
    """The fields mean what their names say in both cores: range_min and range_max exchanged change the scans."""
    config = _config(range_min=0.5, range_max=3.0)
    traded = config._replace(range_min=config.range_max, range_max=config.range_min)
    data = _data()
    for core_type in (_native.NativeStream, ReferenceStream):
        kept, flipped = (core_type(c, ld19.Scan, ld19.LaserScans, None).feed(data) for c in (config, traded))
        assert np.isfinite(kept[0].range).all()
        assert not np.isfinite(flipped[0].range).any()


def test_a_stream_on_the_c_backend_loads_no_pure_assembler() -> None:
    code = (
        "import sys, ld19; ld19.Stream(backend='c'); print(sorted(m for m in sys.modules if m.startswith('ld19._py')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["['ld19._py',", "'ld19._py.config',", "'ld19._py.frames']"]
