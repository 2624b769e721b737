"""Lazy package exports (PEP 562): a package names its exports once, in a table, and loads each on first access.

``ld19`` and ``ld19.testing`` use it so that importing them costs a few milliseconds: numpy, numba and hypothesis
load only when a name that needs them is first read. The table is the one list of exports; ``__all__`` and
``dir()`` derive from it. A package may also name submodules (``ld19.io``, ``ld19.aio``...) that are imported on
first access as attributes, so ``import ld19; ld19.io.read_log(...)`` works without ``import ld19.io``; they are in
``dir()`` but not in ``__all__``, so ``from ld19 import *`` loads none.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping
from importlib import import_module
from types import ModuleType
from typing import Any


def exports(table: Mapping[str, tuple[str, ...]]) -> dict[str, str]:
    """``{name: module}`` from ``{module: names}`` (modules relative to the package, e.g. ``"io.serial"``)."""
    out: dict[str, str] = {}
    for module, names in table.items():
        for name in names:
            if name in out:
                from .errors import LD19ValueError  # here, so that ``import ld19`` loads only this module

                raise LD19ValueError(f"{name!r} is exported by both {out[name]!r} and {module!r}")
            out[name] = module
    return out


def lazy_module(
    package: str,
    namespace: dict[str, Any],
    table: Mapping[str, str],
    on_load: Callable[[str], None] | None = None,
    submodules: Collection[str] = (),
    unlisted: Mapping[str, str] | None = None,
) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """``(__all__, __getattr__, __dir__)`` for ``package`` whose globals are ``namespace`` and exports ``table``.

    A name is imported from its module on first access and then stored in ``namespace``, so later reads are plain
    attribute reads as after an eager import. ``on_load(module)`` runs after each first load (``ld19.testing``
    registers its hypothesis profiles there). Each of ``submodules`` is imported on first access as an attribute.
    ``dir()`` lists the exports, the subpackages and the dunder names: not what the ``__init__`` itself imports
    (``TYPE_CHECKING``, this module's functions). The names of ``unlisted`` (``{name: module}`` as ``table``) load
    the same way but are in neither ``__all__`` nor ``dir()``: names kept working for code that already uses them,
    documented in their own modules.
    """
    listed = sorted(table)
    table = {**(unlisted or {}), **table}

    def __getattr__(name: str) -> Any:
        if name in submodules:
            return import_module(f".{name}", package)  # the import binds it in namespace too
        module = table.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f".{module}", package), name)
        if on_load is not None:
            on_load(module)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        loaded = {n for n, v in namespace.items() if isinstance(v, ModuleType) and not n.startswith("_")}
        dunders = {n for n in namespace if n.startswith("__") and n.endswith("__")}
        return sorted({*listed, *submodules, *loaded, *dunders} - {"__builtins__"})

    return listed, __getattr__, __dir__
