"""The behaviours' validation rule, the same as ld19's (``ld19.validation``; this package imports nothing from ld19).

A value of the wrong type raises ``TypeError``; a value of the right type outside what is allowed raises
``ValueError``. Both messages start with the field's name and say what is expected. These are the plain built-in
errors: ``behaviours`` has no error family of its own (``ld19.errors.LD19Error`` is ld19's).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable

__all__ = ["real", "three_reals"]


def real(name: str, value: object) -> float:
    """``value`` as a float if it is a real number (Python or numpy; not a bool, not a string), else a
    ``TypeError`` naming ``name``. The value keeps the units of its field; the range is the caller's to check (a
    ``ValueError``)."""
    if type(value).__name__ in ("bool", "bool_") or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    return float(value)


def three_reals(name: str, value: object, what: str) -> tuple[float, float, float]:
    """``value`` as three finite floats (e.g. PID gains ``kp, ki, kd``, in the units of their field): a ``TypeError``
    unless it is an iterable of three real numbers, a ``ValueError`` if one is not finite."""
    if not isinstance(value, Iterable) or isinstance(value, str):
        raise TypeError(f"{name} must be three real numbers ({what}), got {type(value).__name__} {value!r}")
    items = [real(f"{name}[{k}]", v) for k, v in enumerate(value)]
    if len(items) != 3:
        raise TypeError(f"{name} must be three real numbers ({what}), got {len(items)}: {value!r}")
    if not all(math.isfinite(v) for v in items):
        raise ValueError(f"{name} must be three finite numbers ({what}), got {value!r}")
    return (items[0], items[1], items[2])
