"""One rule for checking arguments and configuration fields, used by every validated value in ld19.

The rule: a value of the wrong type raises :class:`~ld19.errors.LD19TypeError` (a ``TypeError``), a value of the
right type but outside what is allowed raises :class:`~ld19.errors.LD19ValueError` (a ``ValueError``); both name
the field, and say what is expected (the type, the range with its unit, the choices), which is what to pass
instead. Numbers may be Python or numpy scalars; a bool is never a number.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Collection, Mapping
from dataclasses import fields
from typing import Any, TypeVar

from .errors import LD19TypeError, LD19ValueError

__all__ = ["choice", "flag", "integer", "options_config", "real"]

T = TypeVar("T")


def _is_bool(value: object) -> bool:
    return type(value).__name__ in ("bool", "bool_")


def _unit(what: str) -> str:
    return f" ({what})" if what else ""


def real(
    name: str,
    value: object,
    lo: float = -math.inf,
    hi: float = math.inf,
    what: str = "",
    *,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """``value`` as a finite float within ``[lo, hi]`` (an end is excluded with ``lo_open``/``hi_open``).

    ``what`` is the unit or meaning shown in the message, e.g. ``"metres"``.
    """
    if _is_bool(value) or not isinstance(value, numbers.Real):
        raise LD19TypeError(f"{name} must be a real number{_unit(what)}, got {type(value).__name__}")
    v = float(value)
    if lo == -math.inf and hi == math.inf and not (lo_open or hi_open):
        if not math.isfinite(v):
            raise LD19ValueError(f"{name}={value!r} must be a finite number{_unit(what)}")
    elif not math.isfinite(v) or v < lo or v > hi or (lo_open and v == lo) or (hi_open and v == hi):
        left = "(" if lo_open or lo == -math.inf else "["
        right = ")" if hi_open or hi == math.inf else "]"
        finite = "a finite number in " if math.isinf(lo) or math.isinf(hi) else ""
        raise LD19ValueError(
            f"{name}={value!r} is out of range: expected {finite}{left}{lo:g}, {hi:g}{right}{_unit(what)}"
        )
    return v


def integer(name: str, value: object, lo: int, hi: int, what: str = "") -> int:
    """``value`` as an int within ``lo..hi`` (Python or numpy integer; not a bool, not a float)."""
    if _is_bool(value) or not isinstance(value, numbers.Integral):
        raise LD19TypeError(f"{name} must be an integer {lo}..{hi}{_unit(what)}, got {type(value).__name__}")
    v = int(value)
    if not lo <= v <= hi:
        raise LD19ValueError(f"{name}={v} is out of range: expected {lo}..{hi}{_unit(what)}")
    return v


def flag(name: str, value: object) -> bool:
    """``value`` if it is a bool (``True``/``False``; numpy's bool too), else an error naming ``name``."""
    if not _is_bool(value):
        raise LD19TypeError(f"{name} must be a bool (True or False), got {type(value).__name__}")
    return bool(value)


def choice(name: str, value: object, choices: Collection[str]) -> str:
    """``value`` if it is one of the strings ``choices``, else an error listing them."""
    if not isinstance(value, str):
        raise LD19TypeError(f"{name} must be a str, one of {', '.join(choices)}; got {type(value).__name__}")
    if value not in choices:
        raise LD19ValueError(f"{name}={value!r}: expected one of {', '.join(choices)}")
    return value


def options_config(kind: type[T], config: T | None, options: Mapping[str, Any], what: str = "config") -> T:
    """The one path from a config object or keyword options to a config: ``config`` (default ``kind()``), or
    ``kind(**options)``; both together, a ``config`` of another type or an unknown option name is an error."""
    if config is not None and not isinstance(config, kind):
        raise LD19TypeError(
            f"{what} must be an instance of {kind.__module__}.{kind.__name__} or None, got {type(config).__name__}"
        )
    if not options:
        return kind() if config is None else config
    if config is not None:
        raise LD19TypeError(
            f"pass either {what}={kind.__name__}(...) or its fields as keywords, not both "
            f"(got {what} and {', '.join(sorted(options))}): use dataclasses.replace({what}, ...) to change a few"
        )
    names = {f.name for f in fields(kind)}  # type: ignore[arg-type]
    unknown = sorted(set(options) - names)
    if unknown:
        label = kind.__name__.removesuffix("Config").lower()
        expected = ", ".join(sorted(names))
        raise LD19TypeError(f"unknown {label} option(s) {', '.join(unknown)}: expected some of {expected}")
    return kind(**options)
