"""Hypothesis strategies of the scans a behaviour is given, in both of its input forms."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
from hypothesis import strategies as st


@st.composite
def scans(
    draw: st.DrawFn, reading: st.SearchStrategy[float], n: int | None = None, max_n: int = 200
) -> SimpleNamespace:
    """A LaserScan (``n`` fixed bins from -pi) or a point scan (angle/range, uneven, in any order), each range (m)
    drawn from ``reading``; ``n`` drawn from 8..``max_n`` unless given."""
    n = draw(st.integers(8, max_n)) if n is None else n
    r = np.array(draw(st.lists(reading, min_size=n, max_size=n)))
    if draw(st.booleans()):
        return SimpleNamespace(ranges=r, angle_increment=2 * math.pi / n, angle_min=-math.pi, scan_time=0.1)
    angle = np.array(draw(st.lists(st.floats(-math.pi, math.pi, exclude_max=True), min_size=n, max_size=n)))
    return SimpleNamespace(angle=angle, range=r)


def blocked_ahead(s: Any, clearance: float) -> bool:
    """A return (finite, > 0) at (x, y) with x > 0 and x^2 + y^2 < clearance^2 (m), in either input form."""
    if hasattr(s, "ranges"):
        r = np.asarray(s.ranges, dtype=float)
        a = s.angle_min + s.angle_increment * np.arange(r.size)
    else:
        r, a = np.asarray(s.range, dtype=float), np.asarray(s.angle, dtype=float)
    ok = np.isfinite(r) & (r > 0)
    return bool(np.any((r[ok] * np.cos(a[ok]) > 0) & (r[ok] < clearance)))
