"""How the evaluation's report shows each behaviour: its section over the random rooms and one scenario's result.

Each function reads the records :func:`ld19.sim.metrics.evaluate_run` makes (SI units: m, s, deg as their keys
say) and writes markdown; the registry's entries (:mod:`ld19.sim.library`) name them, and
:func:`ld19.apps.report.render_tables` lays the sections out. With more than one family every table has a
``family`` column, the families' rows side by side for the same rooms, targets and scenarios.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Final

import numpy as np

__all__ = [
    "FOLLOW_SETTLE_S",
    "GUARD_FACE_S",
    "TRAPPED_S",
    "avoid_outcome",
    "avoid_table",
    "follow_outcome",
    "follow_table",
    "generic_outcome",
    "generic_table",
    "goal_tables",
    "guard_outcome",
    "guard_table",
    "table",
]

Record = dict[str, Any]
TRAPPED_S: Final = 15.0  #: s, a run trapped longer than this counts as trapped
FOLLOW_SETTLE_S: Final = 2.5  #: s, the settling time the improved family is asked for
GUARD_FACE_S: Final = (1.5, 3.0)  #: s, the facing times asked for within +-60 deg and beyond


def _fmt(value: float | None, digits: int = 2) -> str:
    return "-" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"


def _median(values: Sequence[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return float(np.median(vals)) if vals else None


def _pct(flags: Sequence[bool]) -> str:
    return f"{100.0 * sum(flags) / len(flags):.0f}%" if flags else "-"


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A markdown table of ``rows`` (cells as text, in the units their header says: m, s, deg) under ``header``."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _sets(
    runs: list[Record], families: Sequence[str], row: Callable[[list[Record], str], list[str]]
) -> list[list[str]]:
    """One row per room set, footprint and family: ``[family, rooms, footprint, *row(records, family)]``."""
    rows = []
    for kind in ("random", "poles"):
        for fp in sorted({r["footprint_radius_m"] for r in runs}):
            for family in families:
                sel = [r for r in runs if r["set"] == kind and r["footprint_radius_m"] == fp and r["family"] == family]
                if sel:
                    rows.append([family, "thin-pole" if kind == "poles" else "random", f"{fp:g}", *row(sel, family)])
    return rows


def _contacts(sel: list[Record]) -> list[str]:
    hit = [r for r in sel if r["collisions"]]
    return [
        str(len(sel)),
        f"{len(hit)} ({_pct([bool(r['collisions']) for r in sel])})",
        str(sum(r["collisions"] for r in sel)),
        _fmt(_median([r["first_collision_s"] for r in hit]), 1),
    ]


_SETS_HEAD: Final = (
    "family",
    "rooms",
    "footprint (m)",
    "runs",
    "runs with contact",
    "contacts",
    "median first contact (s)",
)


def avoid_table(runs: list[Record], families: Sequence[str], report: Record) -> str:
    """avoid's section: contacts, forward progress (of speed x time) and trapping (s) per room set and footprint (m)."""
    seconds, speed = report["seconds_per_room"]["avoid"], report["speed_m_s"]

    def row(sel: list[Record], family: str) -> list[str]:
        trapped = [r["trapped_s"] for r in sel]
        progress = 100.0 * float(np.mean([r["forward_m"] for r in sel])) / (speed[family] * seconds)
        return [*_contacts(sel), f"{progress:.0f}%", f"{max(trapped):.1f}", str(sum(t > TRAPPED_S for t in trapped))]

    head = f"##### avoid ({seconds:g} s per room and footprint; progress = forward travel / (speed x time); "
    head += "trapped = the longest stretch inside one circle of radius 0.5 m)"
    header = [*_SETS_HEAD, "mean forward progress", "max trapped (s)", f"runs trapped > {TRAPPED_S:g} s"]
    return head + "\n" + table(header, _sets(runs, families, row))


def generic_table(name: str) -> Callable[[list[Record], Sequence[str], Record], str]:
    """The section of a behaviour with no table of its own: contacts and distance driven (m) per room set."""

    def section(runs: list[Record], families: Sequence[str], report: Record) -> str:
        def row(sel: list[Record], family: str) -> list[str]:
            return [*_contacts(sel), _fmt(_median([r["distance_m"] for r in sel]), 2)]

        head = f"##### {name} ({report['seconds_per_room'][name]:g} s per room and footprint)"
        return head + "\n" + table([*_SETS_HEAD, "median distance (m)"], _sets(runs, families, row))

    return section


def _buckets(runs: list[Record]) -> list[tuple[str, list[Record]]]:
    """Runs grouped by how much of the target the seed's +-45 deg window sees at the start (centre +- half width)."""

    def near_edge(r: Record) -> float:
        return abs(float(r["start_bearing_deg"])) - float(r["start_half_width_deg"])

    def far_edge(r: Record) -> float:
        return abs(float(r["start_bearing_deg"])) + float(r["start_half_width_deg"])

    out: list[tuple[str, Callable[[Record], bool]]] = [
        ("all", lambda r: True),
        ("whole target within +-45 deg", lambda r: far_edge(r) <= 45),
        ("partly within +-45 deg", lambda r: near_edge(r) <= 45 < far_edge(r)),
        ("entirely outside +-45 deg", lambda r: near_edge(r) > 45),
    ]
    return [(name, [r for r in runs if pick(r)]) for name, pick in out]


def _by_family(
    runs: list[Record], families: Sequence[str], row: Callable[[list[Record]], list[str]]
) -> list[list[str]]:
    rows = []
    for name, sel in _buckets(runs):
        for family in families:
            mine = [r for r in sel if r["family"] == family]
            if mine:
                rows.append([name, family, str(len(mine)), *row(mine)])
    return rows


def _target_head(name: str, report: Record) -> str:
    (lo, hi), bound = report["targets"][name]
    return (
        f"{report['seconds_per_room'][name]:g} s per room; target r=0.1 m, gap {lo:g}-{hi:g} m, bearing +-{bound:g} deg"
    )


def follow_table(runs: list[Record], families: Sequence[str], report: Record) -> str:
    """follow's section: settled, settling time (s), final distance (m) and bearing (deg), by where the target
    starts."""

    def row(sel: list[Record]) -> list[str]:
        quick = [r["settled"] and r["settling_s"] <= FOLLOW_SETTLE_S for r in sel]
        return [
            _pct([r["settled"] for r in sel]),
            _pct(quick),
            _fmt(_median([r["settling_s"] for r in sel]), 1),
            _fmt(_median([r["final_distance_m"] for r in sel]), 3),
            _fmt(_median([r["final_abs_bearing_deg"] for r in sel]), 1),
            str(sum(r["collisions"] for r in sel)),
        ]

    tol = report["follow_tolerance"]
    head = f"##### follow ({_target_head('follow', report)}; settled = within {report['follow_goal_m']} +- "
    head += f"{tol['distance_m']} m and +-{tol['bearing_deg']:g} deg to the end)"
    header = ["target at the start", "family", "runs", "settled", f"settled <= {FOLLOW_SETTLE_S:g} s"]
    header += ["median settling (s)", "median final dist (m)", "median final \\|bearing\\| (deg)", "contacts"]
    return head + "\n" + table(header, _by_family(runs, families, row))


def _guard_in_time(r: Record) -> bool:
    limit = GUARD_FACE_S[0] if abs(float(r["start_bearing_deg"])) <= 60 else GUARD_FACE_S[1]
    return r["facing_s"] is not None and r["facing_s"] <= limit


def guard_table(runs: list[Record], families: Sequence[str], report: Record) -> str:
    """guard's section: faced, faced in time (s), heading error and overshoot (deg), by where the target starts."""

    def row(sel: list[Record]) -> list[str]:
        errs = [r["heading_error_deg"] for r in sel]
        return [
            _pct([r["faced"] for r in sel]),
            _pct([_guard_in_time(r) for r in sel]),
            _fmt(_median(errs), 1),
            _fmt(float(np.percentile(errs, 90)), 1),
            _fmt(max(r["overshoot_deg"] for r in sel), 1),
        ]

    head = f"##### guard ({_target_head('guard', report)}; faced in time = within 5 deg for good by then)"
    header = ["target at the start", "family", "runs", "faced (<= 5 deg)", "faced in time (1.5 s within 60 deg, 3 s)"]
    header += ["median error (deg)", "p90 error (deg)", "max overshoot (deg)"]
    return head + "\n" + table(header, _by_family(runs, families, row))


def _contacts_tail(r: Record) -> str:
    return f"; {r['collisions']} contacts" if r["collisions"] else ""


def _end(r: Record) -> str:
    return f"end: {r['final_distance_m']:.3f} m, {r['final_bearing_deg']:+.1f} deg"


def avoid_outcome(r: Record) -> str:
    """One avoid scenario's result: contacts, forward travel (m), trapped time (s)."""
    first = r["first_collision_s"]
    text = f"{r['collisions']} contacts" + (f", first at {first:.1f} s" if first is not None else "")
    return text + f"; {r['forward_m']:.1f} m forward; trapped {r['trapped_s']:.0f} s"


def follow_outcome(r: Record) -> str:
    """One follow scenario's result: the end's distance (m) and bearing (deg), settling, the moving error."""
    text = _end(r) + (f"; settled at {r['settling_s']:.1f} s" if r["settled"] else "; not settled")
    if "moving_max_distance_error_m" in r:
        text += f"; moving: max \\|d - 0.3\\| {r['moving_max_distance_error_m']:.2f} m"
    return text + _contacts_tail(r)


def guard_outcome(r: Record) -> str:
    """One guard scenario's result: the end's distance (m) and bearing (deg), facing time, overshoot."""
    text = _end(r) + (f"; faced at {r['facing_s']:.1f} s" if r["facing_s"] is not None else "; not faced")
    text += f"; overshoot {r['overshoot_deg']:.1f} deg"
    if "moving_max_error_deg" in r:
        text += f"; moving: max \\|bearing\\| {r['moving_max_error_deg']:.1f} deg"
    return text + _contacts_tail(r)


def generic_outcome(r: Record) -> str:
    """A scenario's result for a behaviour with no outcome of its own: the target's end if any (m, deg), distance
    driven (m), contacts."""
    text = f"{r['distance_m']:.1f} m driven"
    return (_end(r) + "; " + text if "final_distance_m" in r else text) + _contacts_tail(r)


def goal_tables(goals: Record) -> str:
    """The goal courses' section (the report's ``goals``, :mod:`ld19.apps.goal_evaluation`): per behaviour family
    and course family, the runs, successes, contacts, the median time over the straight-line time at top speed, the
    median path (m), the least clearance (m), the worst stretch inside one 0.5 m circle (s) and the runs that
    stayed in one longer than the report's ``circling_s`` (:data:`ld19.sim.goals.CIRCLING`)."""
    robot = goals["robot"]
    head = (
        f"#### Goal courses: {len(goals['courses'])} courses, footprint {robot['footprint_radius_m']:g} m, top speed "
        f"{robot['max_speed_m_s']:g} m/s; success = reached within the time limit with no contact (a goal inside an "
        "obstacle: stopped near the nearest safe point and said unreachable)"
    )
    header = ["family", "courses", "runs", "success", "contacts", "median time / straight", "median path (m)"]
    header += ["least clearance (m)", "worst oscillation (s)", f"runs > {goals['circling_s']:g} s in one circle"]
    rows = [_goal_row(family, r) for family, rows in goals["tables"].items() for r in rows]
    return head + "\n" + table(header, rows)


def _goal_row(family: str, r: Record) -> list[str]:
    """One row of :func:`goal_tables`: a behaviour family's line of :func:`ld19.sim.goals.table` (m, s)."""
    return [
        family, r["family"], str(r["runs"]), f"{r['success_pct']:g}%", str(r["contacts"]),
        _fmt(r["median_time_ratio"], 2), f"{r['median_path_m']:.2f}", f"{r['min_clearance_m']:.3f}",
        f"{r['worst_oscillation_s']:.1f}", str(r["circling_runs"]),
    ]  # fmt: skip
