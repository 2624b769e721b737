"""The goal courses in an evaluation: every behaviour that steers to a goal (goto) on the seeded courses of
:mod:`ld19.sim.courses`, driven by :func:`ld19.sim.goals.drive_to` and tabled by :func:`ld19.sim.goals.table`.

``ld19 evaluate`` runs this part for the entries whose ``goal`` is set (they have no random-room runs); the others
never meet it, so a report without goto has no ``goals`` key. Each family's parameters are
:func:`~ld19.sim.goals.goal_params` (a 0.2 m footprint, 0.3 m/s top speed; a plug-in's family: its defaults told
that footprint); the base :data:`~ld19.sim.goals.ROBOT`; every course's full time limit (s), also under ``--quick``,
which only picks fewer courses (:data:`QUICK_COURSES`). World frame REP-103, metres, seconds.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any, Final

from ..errors import LD19ValueError
from ..sim import courses, goals
from ..sim.courses import Course
from ..sim.registry import BehaviourEntry

__all__ = ["QUICK_COURSES", "chosen_courses", "goal_report"]

QUICK_COURSES: Final = tuple(f"{family}-0" for family in courses.FAMILIES)
"""``--quick``: the first course (seed 0) of each course family."""

Record = dict[str, Any]


def chosen_courses(names: Sequence[str] | None) -> list[Course]:
    """The courses named ``FAMILY-SEED`` (``None``: all of :func:`ld19.sim.courses.courses`); a name that is none
    raises :class:`~ld19.errors.LD19ValueError`."""
    if names is None:
        return courses.courses()
    out = []
    for name in names:
        family, _, seed = name.rpartition("-")
        if family not in courses.FAMILIES or not seed.isdigit():
            raise LD19ValueError(f"course {name!r}: expected FAMILY-SEED, FAMILY one of {', '.join(courses.FAMILIES)}")
        out.append(courses.course(family, int(seed)))
    return out


def _params(entry: BehaviourEntry) -> Any:
    """The parameters ``entry`` drives the courses with (see the module docstring)."""
    if entry.family in goals.GOTO:
        return goals.goal_params(entry.family)
    return entry.told(goals.ROBOT.footprint_radius)


def _record(entry: BehaviourEntry, run: goals.GoalRun) -> Record:
    """One run as the JSON lists it: the behaviour's family, the course's family (``course_family``), its
    measures rounded (s, m)."""
    fields = dataclasses.asdict(run)
    fields["course_family"] = fields.pop("family")
    rounded = {k: round(v, 3) if isinstance(v, float) else v for k, v in fields.items()}
    return {"family": entry.family, "behaviour": entry.name, **rounded}


def goal_report(
    entries: Sequence[BehaviourEntry], chosen: Sequence[Course], tick: Callable[[float, str], None]
) -> Record:
    """Every entry of ``entries`` on every course of ``chosen``: the courses, each family's parameters, the runs
    and per family its :func:`~ld19.sim.goals.table`; ``tick(seconds, label)`` after each run with the course's time
    limit (s)."""
    limit = {c.name: c.seconds for c in chosen}
    report: Record = {"courses": list(limit), "robot": _robot(), "params": {}, "runs": [], "tables": {}}
    for entry in entries:
        params = _params(entry)

        def progress(run: goals.GoalRun, label: str = f"{entry.family} {entry.name}") -> None:
            tick(limit[run.course], f"{label} {run.course}")

        runs, table = goals.evaluate(chosen, family=entry.family, progress=progress, policy=entry.policy, params=params)
        report["params"][entry.family] = repr(params)
        report["runs"] += [_record(entry, r) for r in runs]
        report["tables"][entry.family] = table
    return report


def _robot() -> Record:
    """The courses' base: footprint radius (m) and top speed (m/s)."""
    return {"footprint_radius_m": goals.ROBOT.footprint_radius, "max_speed_m_s": goals.ROBOT.max_linear}
