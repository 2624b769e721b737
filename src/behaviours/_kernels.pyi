"""Types of the compiled kernels (``src/behaviours/_c/kernels.c``; :mod:`behaviours.kernels` says what each is)."""

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]

def sort_wrapped(angle: _F64, /) -> tuple[_F64, npt.NDArray[np.intp]] | None: ...
def returns(
    angle: _F64,
    order: npt.NDArray[np.intp] | None,
    range: _F64,
    range_min: float,
    range_max: float,
    cos: _F64 = ...,
    sin: _F64 = ...,
    /,
) -> tuple[_F64, _F64]: ...
def runs(
    rows: _F64, gap: float, /
) -> tuple[list[int], list[int], list[float], list[float], list[float], list[float], list[float]] | None: ...
def around(
    x: _F64, y: _F64, angle: _F64, range: _F64, cos: _F64, sin: _F64, widths: tuple[float, ...], margin: float, /
) -> _F64 | None: ...
def offsets(headings: _F64, heading: float, /) -> _F64: ...
def polar(angle: _F64, rows: _F64, /) -> None: ...
def ahead_of(x: _F64, y: _F64, half_width: float, without: npt.NDArray[np.intp], /) -> tuple[float, float] | None: ...
def bin_count(angle: _F64, max_bins: int, /) -> int: ...
