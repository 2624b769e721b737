"""The flag bits of ``Scan.flags``: why a point is invalid (a point is valid when its flags are 0).

The rules that set them are written once per backend: ``point_flags`` in ``ld19._py.assemble`` and
``near_filter`` in ``ld19._py.near`` (Python), and in ``_c/assemble.c`` and ``_c/near.c`` (C).
"""

from __future__ import annotations

from typing import Final

__all__ = [
    "BODY",
    "FLAG_NAMES",
    "LOW_INTENSITY",
    "MASKED",
    "NEAR_FILTER",
    "NO_RETURN",
    "OUT_OF_RANGE",
]

#: Flag bits of ``Scan.flags`` (a point is valid when its flags are 0).
NO_RETURN: Final = 1  #: distance 0: the sensor saw nothing
OUT_OF_RANGE: Final = 2  #: outside [range_min, range_max]
MASKED: Final = 4  #: inside one of the masked sectors
LOW_INTENSITY: Final = 8  #: intensity below min_intensity
BODY: Final = 16  #: closer than body_radius (the robot itself)
NEAR_FILTER: Final = 32  #: removed by the vendor-equivalent near filter

#: Each flag bit (its value) -> its name, in snake_case.
FLAG_NAMES: Final = {
    NO_RETURN: "no_return",
    OUT_OF_RANGE: "out_of_range",
    MASKED: "masked",
    LOW_INTENSITY: "low_intensity",
    BODY: "body",
    NEAR_FILTER: "near_filter",
}
