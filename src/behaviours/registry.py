"""The behaviour families by name: one table for the evaluation, the simulator and the command line.

Every entry is a pure function ``(scan, state or None, *, now, params) -> (Twist, new_state)``; those named in
:data:`GOAL_NAMES` (goto) also take ``goal=(x, y)``, m in the robot frame (x forward, y left), from the caller at
every step.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, Final

from . import improved
from .avoid import avoid
from .follow import follow
from .goto import goto
from .guard import guard
from .params import Params
from .twist import Twist

__all__ = ["BEHAVIOUR_NAMES", "FAMILIES", "GOAL_NAMES", "PARAMS", "Behaviour", "lookup"]

#: The signature every behaviour step has: ``(scan, state, now, params) -> (Twist, new state)``.
Behaviour = Callable[..., tuple[Twist, Any]]

BEHAVIOUR_NAMES: Final = ("avoid", "follow", "guard", "goto")
"""The behaviours every family has."""

GOAL_NAMES: Final = frozenset({"goto"})
"""The behaviours whose step also takes ``goal=(x, y)`` (m, robot frame at this scan): ``policy(scan, state, *,
now, goal, params)``."""

FAMILIES: Final[Mapping[str, Mapping[str, Behaviour]]] = MappingProxyType(
    {
        "seed": MappingProxyType({"avoid": avoid, "follow": follow, "guard": guard, "goto": goto}),
        "improved": MappingProxyType(
            {"avoid": improved.avoid, "follow": improved.follow, "guard": improved.guard, "goto": improved.goto}
        ),
    }
)
"""``FAMILIES[family][behaviour]``: ``seed`` (the seed robot's, exact) and ``improved``."""

PARAMS: Final[Mapping[str, type[Any]]] = MappingProxyType({"seed": Params, "improved": improved.Params})
"""Each family's parameter class; ``PARAMS[family]()`` are its defaults."""


def lookup(family: str, behaviour: str) -> Behaviour:
    """``FAMILIES[family][behaviour]``, or :class:`ValueError` naming the choices (names only: unitless)."""
    if family not in FAMILIES:
        raise ValueError(f"unknown family {family!r}: expected one of {', '.join(FAMILIES)}")
    if behaviour not in FAMILIES[family]:
        raise ValueError(f"unknown behaviour {behaviour!r}: expected one of {', '.join(BEHAVIOUR_NAMES)}")
    return FAMILIES[family][behaviour]
