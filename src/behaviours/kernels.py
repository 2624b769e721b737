"""The compiled kernels of the behaviours (``behaviours._kernels``, C: ``src/behaviours/_c/kernels.c``) or None.

Six numpy steps have a compiled twin that gives the same bits (IEEE additions, subtractions, multiplications,
square roots and comparisons in the same order; no other libm call, so every cosine, sine, arcsine and hypot stays
numpy's or Python's): the sort of a point scan's angles (:func:`behaviours.inputs.sorted_points`), the cloud's
returns (:func:`behaviours.improved.geometry.cloud`), the runs' figures (:func:`behaviours.improved.geometry.runs`),
the pairs of points and headings of :func:`behaviours.improved.geometry.free_travel_around` and the two free
travels ahead of :func:`behaviours.improved.geometry.free_travel_ahead_of`, and the seed's bin width of a point
scan when no gap is a hole (:func:`behaviours.window.nominal_increment`).
Where a twin's result hangs on what the kernel does not reproduce, the kernel returns None and the numpy code
runs. The numpy code is the reference and always present: the extension is optional (a build without a compiler
installs without it), and ``LD19_PURE_PYTHON=1`` (as for ld19's decoder) leaves it unloaded.

:data:`KERNELS` is read once, when this module is first imported; a function reads it at each call, so a test may
set it to None to run the numpy twin.
"""

from __future__ import annotations

import importlib
import os
from types import ModuleType

__all__ = ["KERNELS", "load"]


def load(environ: dict[str, str] | None = None) -> ModuleType | None:
    """``behaviours._kernels``, or None when it was not built or ``LD19_PURE_PYTHON`` (of ``environ``, default
    ``os.environ``) is set to anything but ``""`` or ``"0"``. No quantity: unitless."""
    env = os.environ if environ is None else environ
    if env.get("LD19_PURE_PYTHON", "") not in ("", "0"):
        return None
    try:
        return importlib.import_module("behaviours._kernels")
    except ImportError:
        return None


KERNELS: ModuleType | None = load()
"""The kernels this process uses (None: the numpy twins)."""
