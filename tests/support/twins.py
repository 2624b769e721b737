"""The behaviours' compiled kernels, if built: what ``tests/behaviour`` compares their numpy twins with."""

from __future__ import annotations

import importlib
from types import ModuleType


def built() -> ModuleType | None:
    """``behaviours._kernels`` if it was built (whatever ``LD19_PURE_PYTHON`` says), else None."""
    try:
        return importlib.import_module("behaviours._kernels")
    except ImportError:
        return None
