"""The compiled kernels of the behaviours (``behaviours._kernels``, C: ``src/behaviours/_c/kernels.c``) or None.

Seven numpy steps have a compiled twin that gives the same bits (IEEE additions, subtractions, multiplications,
square roots and comparisons in the same order; no other libm call, so every cosine, sine, arcsine and hypot stays
numpy's or Python's): the sort of a point scan's angles (:func:`behaviours.inputs.sorted_points`), the cloud's
returns (:func:`behaviours.improved.geometry.cloud`), the runs' figures (:func:`behaviours.improved.geometry.runs`),
the pairs of points and headings of :func:`behaviours.improved.geometry.free_travel_around` and the two free
travels ahead of :func:`behaviours.improved.geometry.free_travel_ahead_of`, the improved goto's detours
(:func:`behaviours.improved.goto_gaps.detours`), and the seed's bin width of a point scan when no gap is a hole
(:func:`behaviours.window.nominal_increment`).
Where a twin's result hangs on what the kernel does not reproduce, the kernel returns None and the numpy code
runs. One kernel more calls libm: ``polar``, a point scan's ``x`` and ``y`` (``range * cos``, ``range * sin``) by
libm's ``cos`` and ``sin``, which are numpy's float64 ones on most builds; it is used only where :data:`POLAR`
says they agree (else numpy's trig runs). The numpy code is the reference and always present: the extension is
optional (a build without a compiler installs without it), and ``LD19_PURE_PYTHON=1`` (as for ld19's decoder)
leaves it unloaded.

:data:`KERNELS` is read once, when this module is first imported; a function reads it at each call, so a test may
set it to None to run the numpy twin.
"""

from __future__ import annotations

import importlib
import math
import os
from types import ModuleType

import numpy as np

__all__ = ["KERNELS", "POLAR", "PROBE", "load", "polar_agrees"]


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


def polar_agrees(native: ModuleType | None) -> bool:
    """Whether ``native.polar`` (libm's ``cos`` and ``sin``) gives numpy's bits, ``range * np.cos(angle)`` and
    ``range * np.sin(angle)``, on the angles of :data:`PROBE` (rad; a range of 3.7 m); False for None."""
    if native is None:
        return False
    rows = np.full((3, PROBE.size), 3.7)
    native.polar(PROBE, rows)
    with np.errstate(invalid="ignore"):
        want = np.stack((rows[0] * np.cos(PROBE), rows[0] * np.sin(PROBE)))
    return bool(rows[1:].tobytes() == want.tobytes())


PROBE = np.concatenate(
    (np.linspace(-4.0, 4.0, 801), [0.0, -0.0, math.pi, -math.pi, math.pi / 2, 1e-9, 1e6, 1e22, 1e300, math.nan])
)
"""The angles (rad) on which :func:`polar_agrees` compares the kernel's trig with numpy's: every 10 mrad over
[-4, 4] rad (a scan's bearings and more), and a few edges (a tenth of a millisecond at import)."""
PROBE.flags.writeable = False  # a constant

KERNELS: ModuleType | None = load()
"""The kernels this process uses (None: the numpy twins)."""
POLAR: bool = polar_agrees(KERNELS)
"""Whether :func:`behaviours.improved.geometry.cloud` takes ``KERNELS.polar`` for a point scan's x and y: they
agree with numpy's on :data:`PROBE` (read once, when this module is first imported)."""
