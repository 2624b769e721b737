"""The goal courses in an evaluation: every behaviour that steers to a goal (goto) on the seeded courses of
:mod:`ld19.sim.courses`, driven by :func:`ld19.sim.goals.drive_to` and tabled by :func:`ld19.sim.goals.table`.

``ld19 evaluate`` runs this part for the entries whose ``goal`` is set (they have no random-room runs); the others
never meet it, so a report without goto has no ``goals`` key. Each family's parameters are
:func:`~ld19.sim.goals.goal_params` (a 0.2 m footprint, 0.3 m/s top speed; a plug-in's family: its defaults told
that footprint); the base :data:`~ld19.sim.goals.ROBOT`; every course's full time limit (s), also under ``--quick``,
which only picks fewer courses (:data:`QUICK_COURSES`). World frame REP-103, metres, seconds.

The courses may be driven in parallel worker processes (``jobs``): every run is seeded by its course alone (the
sensor's noise seed 0), so the runs, their order and the tables are those of a serial run. A worker is a fresh
interpreter (the ``spawn`` start method, on every platform), so the behaviour's step and parameters must pickle
(the library's do; a plug-in's defined at a module's top level does).
"""

from __future__ import annotations

import dataclasses
import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Final

from ..errors import LD19ValueError
from ..sim import courses, goals
from ..sim.courses import Course
from ..sim.registry import BehaviourEntry
from ..validation import integer
from .cli.options import LIMITS

__all__ = ["QUICK_COURSES", "chosen_courses", "goal_report", "kind_courses"]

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


def kind_courses(kinds: Sequence[str], quick: bool = False) -> tuple[str, ...]:
    """The names of every course of each kind of ``kinds`` (course families of :data:`ld19.sim.courses.FAMILIES`), in
    that order; only the first of each (seed 0) when ``quick``. A kind that is none raises
    :class:`~ld19.errors.LD19ValueError`."""
    unknown = [k for k in kinds if k not in courses.FAMILIES]
    if unknown:
        raise LD19ValueError(f"course kinds {unknown}: expected among {', '.join(courses.FAMILIES)}")
    return tuple(f"{k}-{seed}" for k in kinds for seed in range(1 if quick else courses.FAMILIES[k]))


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


def _drive(job: tuple[Course, str, Any, Callable[..., Any]]) -> goals.GoalRun:
    """One run in a worker: :func:`~ld19.sim.goals.drive_to` on ``(course, family, params, policy)``."""
    course, family, params, policy = job
    return goals.drive_to(course, family=family, params=params, policy=policy)


def _runs(entry: BehaviourEntry, chosen: Sequence[Course], params: Any, jobs: int) -> Iterator[goals.GoalRun]:
    """``entry``'s runs on ``chosen``, in the courses' order, each as it ends: in this process when ``jobs`` is 1
    (or there is one course), else in ``jobs`` worker processes (at most one a course)."""
    work = [(c, entry.family, params, entry.policy) for c in chosen]
    if jobs <= 1 or len(work) <= 1:
        yield from map(_drive, work)
        return
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(min(jobs, len(work)), mp_context=spawn) as pool:
        yield from pool.map(_drive, work)


def goal_report(
    entries: Sequence[BehaviourEntry], chosen: Sequence[Course], tick: Callable[[float, str], None], jobs: int = 1
) -> Record:
    """Every entry of ``entries`` on every course of ``chosen``: the courses, the base, the circling bound (s),
    each family's parameters, the runs and per family its :func:`~ld19.sim.goals.table`; ``tick(seconds, label)``
    after each run with the course's time limit (s). ``jobs`` (>= 1) worker processes drive the courses (1: this
    process; the same report either way)."""
    jobs = integer("jobs", jobs, 1, int(LIMITS["--jobs"].hi), "worker processes")
    limit = {c.name: c.seconds for c in chosen}
    report: Record = {"courses": list(limit), "robot": _robot(), "circling_s": goals.CIRCLING, "params": {}}
    report |= {"runs": [], "tables": {}}
    for entry in entries:
        params, runs = _params(entry), []
        for run in _runs(entry, chosen, params, jobs):
            runs.append(run)
            tick(limit[run.course], f"{entry.family} {entry.name} {run.course}")
        report["params"][entry.family] = repr(params)
        report["runs"] += [_record(entry, r) for r in runs]
        report["tables"][entry.family] = goals.table(runs)
    return report


def _robot() -> Record:
    """The courses' base: footprint radius (m) and top speed (m/s)."""
    return {"footprint_radius_m": goals.ROBOT.footprint_radius, "max_speed_m_s": goals.ROBOT.max_linear}
