"""The behaviours' input rule, the same as ld19's (``ld19.validation``; this package imports nothing from ld19),
for both families: parameters, states, the clock and the scan's fields.

A value of the wrong type raises ``TypeError``; a value of the right type outside what is allowed raises
``ValueError``. Both messages start with the field's name and say what is expected. These are the plain built-in
errors: ``behaviours`` has no error family of its own (``ld19.errors.LD19Error`` is ld19's).

Each family's ``Params`` keeps its fields' limits in one table of :class:`Limit` (``LIMITS`` in
:mod:`behaviours.params` and :mod:`behaviours.improved.params`): :func:`bounded` checks a field against its entry,
and the bounds tests are generated from the same table.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any, NamedTuple, TypeVar

import numpy as np
import numpy.typing as npt

__all__ = [
    "Limit",
    "bounded",
    "finite_now",
    "increment",
    "instance",
    "one_d",
    "one_d_numbers",
    "point",
    "real",
    "state",
    "three_reals",
]

_T = TypeVar("_T")


def real(name: str, value: object) -> float:
    """``value`` as a float if it is a real number (Python or numpy; not a bool, not a string), else a
    ``TypeError`` naming ``name``. The value keeps the units of its field; the range is the caller's to check (a
    ``ValueError``)."""
    if type(value) is float:  # the common case, ahead of the slower checks of the numeric tower
        return value
    if type(value).__name__ in ("bool", "bool_") or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    return float(value)


def three_reals(name: str, value: object, what: str) -> tuple[float, float, float]:
    """``value`` as three finite floats (e.g. PID gains ``kp, ki, kd``, in the units of their field): a ``TypeError``
    unless it is an iterable of three real numbers, a ``ValueError`` if one is not finite."""
    kp, ki, kd = _finite_reals(name, value, ("three", 3), what)
    return (kp, ki, kd)


def _finite_reals(name: str, value: object, count: tuple[str, int], what: str) -> list[float]:
    """``value`` as ``count`` finite floats (``what`` says their meaning and units, for the message)."""
    word, n = count
    if not isinstance(value, Iterable) or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be {word} real numbers ({what}), got {type(value).__name__} {value!r}")
    items = [real(f"{name}[{k}]", v) for k, v in enumerate(value)]
    if len(items) != n:
        raise TypeError(f"{name} must be {word} real numbers ({what}), got {len(items)}: {value!r}")
    if not all(math.isfinite(v) for v in items):
        raise ValueError(f"{name} must be {word} finite numbers ({what}), got {value!r}")
    return items


class Limit(NamedTuple):
    """The allowed values of a real field: finite, from ``lo`` to ``hi`` in the field's ``unit`` (SI: m, m/s, rad,
    rad/s, s, ...), each end included unless ``lo_open`` / ``hi_open``; ``shown`` writes the range in messages
    when the ends read better as words (``"[0, pi/2]"``)."""

    lo: float
    hi: float
    unit: str
    lo_open: bool = False
    hi_open: bool = False
    shown: str = ""

    def admits(self, value: float) -> bool:
        """Whether ``value`` (in ``unit``) is allowed."""
        above = self.lo < value if self.lo_open else self.lo <= value
        below = value < self.hi if self.hi_open else value <= self.hi
        return math.isfinite(value) and above and below

    def text(self) -> str:
        """The range as messages write it, e.g. ``(0, 5] m/s``."""
        span = self.shown or f"{'(' if self.lo_open else '['}{self.lo:g}, {self.hi:g}{')' if self.hi_open else ']'}"
        return f"{span} {self.unit}".rstrip()


def bounded(name: str, value: float, limit: Limit) -> float:
    """``value`` (a float already, see :func:`real`, in the field's units: m, m/s, rad, s...) if ``limit`` admits
    it, else a ``ValueError`` naming ``name`` and the range with its units."""
    if not limit.admits(value):
        raise ValueError(f"{name} must be in {limit.text()}, got {value!r}")
    return value


def instance(name: str, value: object, cls: type[_T], what: str) -> _T:
    """``value`` if it is a ``cls``, else a ``TypeError`` naming ``name`` and ``what`` is expected (e.g. the other
    family's ``Params``: unitless)."""
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be {what}, got {type(value).__module__}.{type(value).__qualname__}")
    return value


def state(value: object, cls: type[_T]) -> _T:
    """``value`` if it is a ``cls`` (what the behaviour returned last), a fresh ``cls()`` for ``None``; otherwise a
    ``TypeError`` saying what to pass (a state of another behaviour or family, say, instead of an
    ``AttributeError`` later). Unitless: the state's fields keep their own units."""
    if value is None:
        return cls()
    if not isinstance(value, cls):
        got = type(value).__qualname__
        if got == cls.__qualname__:  # the other family's class of the same name
            got = f"{type(value).__module__}.{got}, not {cls.__module__}.{got}"
        raise TypeError(f"state must be a {cls.__qualname__} (the state this behaviour returned) or None, got {got}")
    return value


def finite_now(value: object) -> float:
    """The clock ``now`` (s) as a float: a ``TypeError`` unless a real number (``"12.5"`` is not), a ``ValueError``
    when NaN or infinite (it would become every later step's reference time)."""
    t = real("now", value)
    if not math.isfinite(t):
        raise ValueError(f"now must be a finite number of seconds, got {t!r}")
    return t


def increment(value: object) -> float:
    """A scan's ``angle_increment`` (rad) as a float: a ``TypeError`` unless a real number, a ``ValueError`` unless
    finite and non-zero (negative: a clockwise scan)."""
    inc = real("angle_increment", value)
    if not (math.isfinite(inc) and inc != 0.0):
        raise ValueError(f"angle_increment must be a finite non-zero number of radians, got {inc!r}")
    return inc


def one_d(name: str, value: object) -> npt.NDArray[np.float64]:
    """A scan's array field (``ranges``, ``angle``, ``range``; m or rad) as a 1-D float64 array (no copy when it
    is one): a ``TypeError`` unless numbers (``None``, strings, objects are not), a ``ValueError`` unless 1-D."""
    return one_d_numbers(name, value).astype(np.float64, copy=False)


def one_d_numbers(name: str, value: object) -> npt.NDArray[Any]:
    """:func:`one_d`'s check, the array in its own dtype of real numbers (m or rad): for a caller that reads only a
    part of a long array and converts just that part to float64 (exactly: every such dtype widens exactly, but
    64-bit integers beyond 2**53, which ``astype`` rounds the same way)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be an array of real numbers, got {type(value).__name__} of {arr.dtype}")
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D (one reading per sample), got shape {arr.shape}")
    return arr


def point(name: str, value: object) -> tuple[float, float]:
    """``value`` as two finite floats ``(x, y)`` (m, robot frame: x forward, y left), e.g. goto's goal: a
    ``TypeError`` unless an iterable of two real numbers (a string is not), a ``ValueError`` if one is not finite."""
    x, y = _finite_reals(name, value, ("two", 2), "x, y in m")
    return (x, y)
