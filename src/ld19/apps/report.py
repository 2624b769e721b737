"""Markdown tables of an evaluation report (the dict :func:`ld19.apps.evaluate.run_evaluation` writes as JSON).

Each behaviour's section and scenario results are its registry entry's (``entry.report``: :mod:`ld19.sim.tables`
holds the library's and the generic ones). With more than one family every table has a ``family`` column, the
families' rows side by side for the same rooms, targets and scenarios.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..sim import tables
from ..sim.registry import BehaviourEntry, resolve

__all__ = ["render_tables"]

Record = dict[str, Any]


def _entry(name: str, family: str | None, entries: Sequence[BehaviourEntry]) -> BehaviourEntry:
    """The entry of ``name`` (in ``family`` if given) among ``entries``, else the registry's."""
    for entry in entries:
        if entry.name == name and family in (None, entry.family):
            return entry
    return resolve(name, family)


def _outcome(r: Record, entries: Sequence[BehaviourEntry]) -> str:
    outcome = _entry(r["behaviour"], r["family"], entries).report.outcome
    return (outcome or tables.generic_outcome)(r)


def _section(name: str, report: Record, entries: Sequence[BehaviourEntry]) -> str:
    """``name``'s section over the random rooms: its entry's table, else the generic one."""
    runs = [r for r in report["random"] if r["behaviour"] == name]
    table = _entry(name, None, entries).report.table or tables.generic_table(name)
    return table(runs, report["families"], report)


def _scenarios(records: list[Record], families: Sequence[str], entries: Sequence[BehaviourEntry]) -> str:
    names = list(dict.fromkeys(r["scenario"] for r in records))
    by = {(r["scenario"], r["family"]): r for r in records}
    rows = []
    for name in names:
        first = next(r for r in records if r["scenario"] == name)
        head = [name, first["room"], f"{first['seconds']:g}", f"{first['footprint_radius_m']:g}", first["shows"]]
        rows.append(head + [_outcome(by[name, f], entries) if (name, f) in by else "-" for f in families])
    return tables.table(["scenario", "room", "s", "footprint (m)", "shows", *(f"{f}: result" for f in families)], rows)


def render_tables(report: Record, entries: Sequence[BehaviourEntry] = ()) -> str:
    """The report as markdown: each behaviour's section over the random rooms (in the report's order), the named
    scenarios, the timing. ``entries`` are the entries that ran (others are looked up in the registry by name)."""
    families: list[str] = report["families"]
    parts = [
        f"#### Random rooms: {report['rooms']} rooms (random_room seeds {report['seed']}.."
        f"{report['seed'] + report['rooms'] - 1}) and {report['pole_rooms']} thin-pole rooms (pole_room seeds "
        f"{report['seed']}..{report['seed'] + report['pole_rooms'] - 1}); each family's default parameters",
    ]
    for name in report["seconds_per_room"]:
        parts += ["", _section(name, report, entries)]
    parts += [
        "",
        "#### Named scenarios (each family's defaults)",
        _scenarios(report["scenarios"], families, entries),
        "",
        f"Wall time {report['wall_time_s']:.1f} s for {report['simulated_s']:.0f} simulated s.",
    ]
    return "\n".join(parts)
