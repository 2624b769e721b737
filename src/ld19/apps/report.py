"""Markdown tables of an evaluation report (the dict :func:`ld19.apps.evaluate.run_evaluation` writes as JSON).

With more than one family every table has a ``family`` column, the families' rows side by side for the same rooms,
targets and scenarios.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["render_tables"]

Record = dict[str, Any]
TRAPPED_S = 15.0  #: s, a run trapped longer than this counts as trapped
FOLLOW_SETTLE_S = 2.5  #: s, the settling time the improved family is asked for
GUARD_FACE_S = (1.5, 3.0)  #: s, the facing times asked for within +-60 deg and beyond


def _fmt(value: float | None, digits: int = 2) -> str:
    return "-" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"


def _median(values: Sequence[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return float(np.median(vals)) if vals else None


def _pct(flags: Sequence[bool]) -> str:
    return f"{100.0 * sum(flags) / len(flags):.0f}%" if flags else "-"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _avoid_row(sel: list[Record], full: float) -> list[str]:
    """Contacts, progress (of ``full`` m, speed x time) and trapping of one family's runs in one room set."""
    hit = [r for r in sel if r["collisions"]]
    trapped = [r["trapped_s"] for r in sel]
    return [
        str(len(sel)),
        f"{len(hit)} ({_pct([bool(r['collisions']) for r in sel])})",
        str(sum(r["collisions"] for r in sel)),
        _fmt(_median([r["first_collision_s"] for r in hit]), 1),
        f"{100.0 * float(np.mean([r['forward_m'] for r in sel])) / full:.0f}%",
        f"{max(trapped):.1f}",
        str(sum(t > TRAPPED_S for t in trapped)),
    ]


def _avoid(runs: list[Record], families: Sequence[str], speed: dict[str, float], seconds: float) -> str:
    rows = []
    for kind in ("random", "poles"):
        for fp in sorted({r["footprint_radius_m"] for r in runs}):
            for family in families:
                sel = [r for r in runs if r["set"] == kind and r["footprint_radius_m"] == fp and r["family"] == family]
                if sel:
                    name = "thin-pole" if kind == "poles" else "random"
                    rows.append([family, name, f"{fp:g}", *_avoid_row(sel, speed[family] * seconds)])
    header = ["family", "rooms", "footprint (m)", "runs", "runs with contact", "contacts", "median first contact (s)"]
    return _table([*header, "mean forward progress", "max trapped (s)", f"runs trapped > {TRAPPED_S:g} s"], rows)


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


def _follow_row(sel: list[Record]) -> list[str]:
    quick = [r["settled"] and r["settling_s"] <= FOLLOW_SETTLE_S for r in sel]
    return [
        _pct([r["settled"] for r in sel]),
        _pct(quick),
        _fmt(_median([r["settling_s"] for r in sel]), 1),
        _fmt(_median([r["final_distance_m"] for r in sel]), 3),
        _fmt(_median([r["final_abs_bearing_deg"] for r in sel]), 1),
        str(sum(r["collisions"] for r in sel)),
    ]


def _guard_in_time(r: Record) -> bool:
    limit = GUARD_FACE_S[0] if abs(float(r["start_bearing_deg"])) <= 60 else GUARD_FACE_S[1]
    return r["facing_s"] is not None and r["facing_s"] <= limit


def _guard_row(sel: list[Record]) -> list[str]:
    errs = [r["heading_error_deg"] for r in sel]
    return [
        _pct([r["faced"] for r in sel]),
        _pct([_guard_in_time(r) for r in sel]),
        _fmt(_median(errs), 1),
        _fmt(float(np.percentile(errs, 90)), 1),
        _fmt(max(r["overshoot_deg"] for r in sel), 1),
    ]


def _outcome(r: Record) -> str:
    if r["behaviour"] == "avoid":
        first = r["first_collision_s"]
        text = f"{r['collisions']} contacts" + (f", first at {first:.1f} s" if first is not None else "")
        return text + f"; {r['forward_m']:.1f} m forward; trapped {r['trapped_s']:.0f} s"
    text = f"end: {r['final_distance_m']:.3f} m, {r['final_bearing_deg']:+.1f} deg"
    if r["behaviour"] == "follow":
        text += f"; settled at {r['settling_s']:.1f} s" if r["settled"] else "; not settled"
        if "moving_max_distance_error_m" in r:
            text += f"; moving: max \\|d - 0.3\\| {r['moving_max_distance_error_m']:.2f} m"
    else:
        text += f"; faced at {r['facing_s']:.1f} s" if r["facing_s"] is not None else "; not faced"
        text += f"; overshoot {r['overshoot_deg']:.1f} deg"
        if "moving_max_error_deg" in r:
            text += f"; moving: max \\|bearing\\| {r['moving_max_error_deg']:.1f} deg"
    return text + (f"; {r['collisions']} contacts" if r["collisions"] else "")


def _scenarios(records: list[Record], families: Sequence[str]) -> str:
    names = list(dict.fromkeys(r["scenario"] for r in records))
    by = {(r["scenario"], r["family"]): r for r in records}
    rows = []
    for name in names:
        first = next(r for r in records if r["scenario"] == name)
        head = [name, first["room"], f"{first['seconds']:g}", f"{first['footprint_radius_m']:g}", first["shows"]]
        rows.append(head + [_outcome(by[name, f]) if (name, f) in by else "-" for f in families])
    return _table(["scenario", "room", "s", "footprint (m)", "shows", *(f"{f}: result" for f in families)], rows)


def render_tables(report: Record) -> str:
    """The report as markdown: avoid, follow and guard over the random rooms, the named scenarios, the timing."""
    families: list[str] = report["families"]
    secs = report["seconds_per_room"]
    runs: list[Record] = report["random"]
    (fgap, fbear), (ggap, gbear) = report["targets"]["follow"], report["targets"]["guard"]
    tol = report["follow_tolerance"]
    follow_head = ["target at the start", "family", "runs", "settled", f"settled <= {FOLLOW_SETTLE_S:g} s"]
    follow_head += ["median settling (s)", "median final dist (m)", "median final \\|bearing\\| (deg)", "contacts"]
    guard_head = [
        "target at the start",
        "family",
        "runs",
        "faced (<= 5 deg)",
        "faced in time (1.5 s within 60 deg, 3 s)",
    ]
    guard_head += ["median error (deg)", "p90 error (deg)", "max overshoot (deg)"]
    parts = [
        f"#### Random rooms: {report['rooms']} rooms (random_room seeds {report['seed']}.."
        f"{report['seed'] + report['rooms'] - 1}) and {report['pole_rooms']} thin-pole rooms (pole_room seeds "
        f"{report['seed']}..{report['seed'] + report['pole_rooms'] - 1}); each family's default parameters",
        "",
        f"##### avoid ({secs['avoid']:g} s per room and footprint; progress = forward travel / (speed x time); "
        f"trapped = the longest stretch inside one circle of radius 0.5 m)",
        _avoid([r for r in runs if r["behaviour"] == "avoid"], families, report["speed_m_s"], secs["avoid"]),
        "",
        f"##### follow ({secs['follow']:g} s per room; target r=0.1 m, gap {fgap[0]:g}-{fgap[1]:g} m, bearing "
        f"+-{fbear:g} deg; settled = within {report['follow_goal_m']} +- {tol['distance_m']} m and "
        f"+-{tol['bearing_deg']:g} deg to the end)",
        _table(follow_head, _by_family([r for r in runs if r["behaviour"] == "follow"], families, _follow_row)),
        "",
        f"##### guard ({secs['guard']:g} s per room; target r=0.1 m, gap {ggap[0]:g}-{ggap[1]:g} m, bearing "
        f"+-{gbear:g} deg; faced in time = within 5 deg for good by then)",
        _table(guard_head, _by_family([r for r in runs if r["behaviour"] == "guard"], families, _guard_row)),
        "",
        "#### Named scenarios (each family's defaults)",
        _scenarios(report["scenarios"], families),
        "",
        f"Wall time {report['wall_time_s']:.1f} s for {report['simulated_s']:.0f} simulated s.",
    ]
    return "\n".join(parts)
