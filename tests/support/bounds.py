"""Tests of a table of limits: for each field, values at, just inside and just outside each end of its range.

Reusable for any table of ``{field name: limits}`` whose limits have ``lo``, ``hi``, ``lo_open``, ``hi_open`` and
``integral`` (``ld19.validation.Bound``, or an object of that shape for another package's parameters), and for any
docstring that states each limit as ``name`` in an interval, e.g. ````max_gap_time`` in (0, 15]``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping
from typing import Any

#: A documented interval: ``name`` in [lo, hi], with ( or ) for an open end; ends are numbers, pi or inf.
_INTERVAL = r"``{name}`` in\s+([\[(])\s*([^,\])]+?),\s*([^\])]+?)\s*([\])])"


def edge_values(bound: Any) -> Iterator[tuple[Any, bool, str]]:
    """``(value, accepted, label)`` at, just inside and just outside each end of ``bound`` (an infinite end: the
    infinity refused and the largest finite value taken), and NaN (refused) for a real field."""
    for end, side in ((bound.lo, -1), (bound.hi, 1)):
        where = "low" if side < 0 else "high"
        if math.isinf(end):
            yield end, False, f"{where} infinity"
            yield -side * -1e308 if not bound.integral else -side * -(2**62), True, f"{where} large finite"
            continue
        is_open = bound.lo_open if side < 0 else bound.hi_open
        if bound.integral:
            inside, outside = int(end) - side, int(end) + side
        else:
            inside, outside = math.nextafter(end, -side * math.inf), math.nextafter(end, side * math.inf)
        yield (int(end) if bound.integral else float(end)), not is_open, f"{where} end"
        yield inside, True, f"just inside the {where} end"
        yield outside, False, f"just outside the {where} end"
    if not bound.integral:
        yield math.nan, False, "nan"


def cases(table: Mapping[str, Any]) -> Iterator[tuple[str, Any, bool, str]]:
    """``(field, value, accepted, label)`` for every field of ``table`` (see :func:`edge_values`)."""
    for name, bound in table.items():
        for value, accepted, label in edge_values(bound):
            yield name, value, accepted, label


def _end(text: str) -> float:
    value: float = eval(text, {"__builtins__": {}}, {"pi": math.pi, "inf": math.inf})  # ends such as -2*pi, 2**63-1
    return value


def limits(bound: Any) -> tuple[float, float, bool, bool]:
    """``(lo, hi, lo_open, hi_open)`` of ``bound``, an infinite end counted as open (no value reaches it)."""
    return bound.lo, bound.hi, bound.lo_open or math.isinf(bound.lo), bound.hi_open or math.isinf(bound.hi)


def documented(doc: str, name: str) -> tuple[float, float, bool, bool]:
    """``(lo, hi, lo_open, hi_open)`` of the interval that ``doc`` states for ``name`` (as :func:`limits` gives)."""
    match = re.search(_INTERVAL.format(name=re.escape(name)), " ".join(doc.split()))
    assert match, f"the docstring states no interval for {name} (write ``{name}`` in [lo, hi])"
    left, lo, hi, right = match.groups()
    return _end(lo), _end(hi), left == "(", right == ")"
