"""Tests written for the mutants that survived ``tests/mutate.py`` (docs/testing.md, "Mutation testing of the
project"): each names the mutation it kills, and passes on the unmutated code."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ld19
from ld19.filters import MASKED
from ld19.validation import real
from test_scan_config import full_scan


def test_an_open_end_rejects_only_the_end() -> None:
    # validation.real: ``(lo_open and v == lo)`` or ``(hi_open and v == hi)`` with ``!=`` rejected all but the end
    assert real("x", 0.5, 0, 1, lo_open=True, hi_open=True) == 0.5
    assert real("x", 0.0, 0, 1) == 0.0 and real("x", 1.0, 0, 1) == 1.0
    for value, end in ((0.0, "lo_open"), (1.0, "hi_open")):
        with pytest.raises(ld19.LD19ValueError, match=r"x=.* is out of range: expected [\[(]0, 1[\])] \(m\)$"):
            real("x", value, 0, 1, "m", **{end: True})
    with pytest.raises(ld19.LD19ValueError, match=r"expected \[0, 1\] \(m\)$"):  # a closed end: a square bracket
        real("x", 2.0, 0, 1, "m")


def test_range_max_alone_must_exceed_the_widest_range_min() -> None:
    # scan_config: range_max's lower bound 0 -> -1 let a negative range_max reach the comparison instead
    with pytest.raises(ld19.LD19ValueError, match=r"range_max=-0.5 is out of range: expected \[0, 1000\] \(m\)"):
        ld19.ScanConfig(range_max=-0.5)
    with pytest.raises(ld19.LD19ValueError, match=r"range_max=0.0 must be greater than range_min=0.0"):
        ld19.ScanConfig(range_max=0.0)
    assert ld19.ScanConfig(range_max=0.01).range_max == 0.01


def test_a_masked_sector_wider_than_two_over_pi() -> None:
    # scan_config._sectors: ``(e - s) % (2 * math.pi)`` -> ``% (2 / math.pi)`` cut every width above 0.64 rad
    for start, end in ((-1.0, 1.0), (1.0, 0.5)):  # 2 rad, and all but 0.5 rad (wrapping across +-pi)
        scan = full_scan(masked_sectors=[(start, end)])
        inside = (scan.angle - start) % (2 * math.pi) <= (end - start) % (2 * math.pi)
        assert inside.sum() > 100
        np.testing.assert_array_equal((scan.flags & MASKED) != 0, inside)


def test_a_resolved_config_cannot_be_changed() -> None:
    # scan_config.ResolvedConfig ``frozen=True`` -> ``False``: the values both backends receive stay as checked.
    # (``slots=True`` -> ``False`` on the same line is equivalent: a frozen instance refuses every new attribute.)
    resolved = ld19.ScanConfig().resolve(ld19.get_model("LD19"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        resolved.max_gap_ms = 1.0  # type: ignore[misc]
