"""The library's behaviours in the registry (:mod:`ld19.sim.registry`): every family of
:data:`behaviours.FAMILIES`, each behaviour with what the toolchain knows of it.

A behaviour added to ``behaviours.registry.FAMILIES`` is in every command at once, with the generic evaluation
(contacts, distance; 20 s per random room, no target); a line in :data:`TOOLS` gives it its own runs, metrics,
report, demo target or view window. World frame REP-103 (m, rad); simulated seconds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Final

import behaviours
from behaviours import improved

from . import tables
from .loop import TargetMotion
from .metrics import avoid_metrics, follow_metrics, guard_metrics
from .registry import BehaviourEntry, Record, Report, Trials
from .world import World

__all__ = ["ENTRIES", "TOOLS", "Tools", "entries"]


@dataclass(frozen=True, slots=True)
class Tools:
    """What the toolchain knows of one behaviour beyond its policy (see :class:`~ld19.sim.registry.BehaviourEntry`;
    seconds, metres and radians as it says)."""

    trials: Trials = field(default_factory=Trials)
    metrics: Callable[[Any], Record] | None = None
    report: Report = field(default_factory=Report)
    demo_target: Callable[[World], TargetMotion | None] | None = None
    window: Callable[[Any], Mapping[str, float]] | None = None


def _window(p: Any) -> Mapping[str, float]:
    """The seed's window: ``threshold`` m, ``scan_angle`` and ``half_angle`` rad (the improved family's has none)."""
    return {"threshold": p.threshold, "scan_angle": p.scan_angle, "half_angle": p.half_angle}


def _ahead(gap: float, bearing: float) -> Callable[[World], TargetMotion]:
    """A leg (r = 0.1 m) ``gap`` m from the start pose at ``bearing`` rad (CCW, 0 = ahead)."""
    return lambda world: TargetMotion.relative(world.start_pose, gap, bearing, radius=0.1)


#: Per behaviour name: its random-room runs, metrics, report, the demo's target (follow: 0.4 m ahead; guard:
#: 0.3 m away at 30 deg left) and the view's window.
TOOLS: Final[Mapping[str, Tools]] = {
    "avoid": Tools(
        Trials(60.0, (0.10, 0.30, 0.45), None, poles=True),
        avoid_metrics,
        Report(tables.avoid_table, tables.avoid_outcome),
        window=_window,
    ),
    "follow": Tools(
        Trials(20.0, (0.10,), ((0.1, 0.6), 120.0)),
        follow_metrics,
        Report(tables.follow_table, tables.follow_outcome),
        _ahead(0.4, 0.0),
        _window,
    ),
    "guard": Tools(
        Trials(10.0, (0.10,), ((0.2, 0.5), 180.0)),
        guard_metrics,
        Report(tables.guard_table, tables.guard_outcome),
        _ahead(0.3, math.radians(30)),
        _window,
    ),
}

_STATES: Final = {
    behaviours.avoid: behaviours.AvoidState,
    behaviours.follow: behaviours.FollowState,
    behaviours.guard: behaviours.GuardState,
    improved.avoid: improved.AvoidState,
    improved.follow: improved.FollowState,
    improved.guard: improved.GuardState,
}


def _entry(family: str, name: str, policy: Any, params: type) -> BehaviourEntry:
    tools = TOOLS.get(name, Tools())
    window = tools.window if tools.window is not _window or hasattr(params(), "scan_angle") else None
    return BehaviourEntry(
        name, family, policy, params, _STATES.get(policy), None, tools.trials, tools.metrics, tools.report,
        tools.demo_target, window,
    )  # fmt: skip


def entries(
    families: Mapping[str, Mapping[str, Any]] = behaviours.FAMILIES,
    params: Mapping[str, type] = behaviours.registry.PARAMS,
) -> tuple[BehaviourEntry, ...]:
    """An entry per behaviour of each family of ``families`` (``family -> name -> policy``, default
    :data:`behaviours.FAMILIES`), its parameter class ``params[family]``, and its :data:`TOOLS` line or the
    defaults (names only: unitless)."""
    return tuple(
        _entry(family, name, policy, params[family])
        for family, members in families.items()
        for name, policy in members.items()
    )


#: Every family's behaviours, the seed family first (a name's first entry is the one taken without a family).
ENTRIES: Final = entries()
