"""One rule for checking arguments and configuration fields, used by every validated value in ld19.

The rule: a value of the wrong type raises :class:`~ld19.errors.LD19TypeError` (a ``TypeError``), a value of the
right type but outside what is allowed raises :class:`~ld19.errors.LD19ValueError` (a ``ValueError``); both name
the field, and say what is expected (the type, the range with its unit, the choices), which is what to pass
instead. Numbers may be Python or numpy scalars; a bool is never a number. An iterable (a list, ``zip(...)``, a
generator) is taken whole: materialised once by :func:`whole`, then checked and stored, so that checking never
consumes what is kept. A config's constructor refuses unknown or extra arguments by the same rule
(:class:`Checked`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, fields
from typing import Any, TypeVar

from .errors import LD19TypeError, LD19ValueError

__all__ = ["Bound", "Checked", "bounded", "choice", "flag", "integer", "options_config", "real", "whole"]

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
    if type(value) is int and lo <= value <= hi:  # the common case, first: encoders check every field of a packet
        return value
    if _is_bool(value) or not isinstance(value, numbers.Integral):
        raise LD19TypeError(f"{name} must be an integer {lo}..{hi}{_unit(what)}, got {type(value).__name__}")
    v = int(value)
    if not lo <= v <= hi:
        raise LD19ValueError(f"{name}={v} is out of range: expected {lo}..{hi}{_unit(what)}")
    return v


@dataclass(frozen=True, slots=True)
class Bound:
    """The limits of one numeric field, the one statement both the check and the tests read.

    ``lo``..``hi`` (an infinite end: no limit there, but the value must be finite), each end included unless
    ``lo_open``/``hi_open``; ``what`` is the unit or meaning shown in the message; ``integral``: an ``int`` field
    (checked by :func:`integer`), else a real one (:func:`real`).
    """

    lo: float = -math.inf
    hi: float = math.inf
    what: str = ""
    lo_open: bool = False
    hi_open: bool = False
    integral: bool = False

    def check(self, name: str, value: object) -> Any:
        """``value`` checked against these limits by the one rule (an error names ``name``); the value as checked."""
        if self.integral:
            return integer(name, value, int(self.lo), int(self.hi), self.what)
        return real(name, value, self.lo, self.hi, self.what, lo_open=self.lo_open, hi_open=self.hi_open)


def bounded(bounds: Mapping[str, Bound], obj: object) -> dict[str, Any]:
    """Each field of ``obj`` named in ``bounds`` checked against its :class:`Bound`: ``{name: checked value}``; a
    field holding ``None`` (an optional field left unset) is passed through unchecked."""
    out: dict[str, Any] = {}
    for name, bound in bounds.items():
        value = getattr(obj, name)
        out[name] = None if value is None else bound.check(name, value)
    return out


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


def whole(name: str, value: object, what: str, length: int | None = None) -> tuple[Any, ...]:
    """``value``, any iterable of ``what`` (a tuple, a list, ``zip(...)``, a generator, an array), as a tuple made
    once, so that it can be checked and then stored; with ``length``, it must hold exactly that many items."""
    if isinstance(value, str | bytes | bytearray) or not isinstance(value, Iterable):
        raise LD19TypeError(f"{name} must be {what} (an iterable), got {type(value).__name__}")
    items = tuple(value)
    if length is not None and len(items) != length:
        raise LD19ValueError(f"{name} must hold {length} items ({what}), got {len(items)}")
    return items


class Checked:
    """Base of the frozen config dataclasses: their constructor's argument errors (an unknown field name, too many
    positional arguments, a field given twice) are :class:`~ld19.errors.LD19TypeError` naming the fields, not the
    plain ``TypeError`` of the generated ``__init__``."""

    __slots__ = ()

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:
        """Check the arguments' names against the fields (their values are checked by ``__post_init__``)."""
        known = [f for f in fields(cls) if f.init]  # type: ignore[arg-type]
        positional = [f.name for f in known if not f.kw_only]
        label = f"{cls.__name__}()"
        if len(args) > len(positional):
            raise LD19TypeError(
                f"{label} takes at most {len(positional)} positional arguments ({', '.join(positional) or 'none'}), "
                f"got {len(args)}: name the fields"
            )
        unknown = sorted(set(kwargs) - {f.name for f in known})
        if unknown:
            expected = ", ".join(sorted(f.name for f in known))
            raise LD19TypeError(f"{label} got unknown field(s) {', '.join(unknown)}: expected some of {expected}")
        twice = sorted(set(positional[: len(args)]) & set(kwargs))
        if twice:
            raise LD19TypeError(f"{label} got {', '.join(twice)} both by position and by name")
        return super().__new__(cls)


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
