"""Markdown tables of an evaluation report (the dict :func:`ld19.sim.evaluate.run_evaluation` writes as JSON)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["render_tables"]

Record = dict[str, Any]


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


def _avoid(runs: list[Record]) -> str:
    hit = [r for r in runs if r["collisions"]]
    row = [
        str(len(runs)),
        f"{len(hit)} ({_pct([bool(r['collisions']) for r in runs])})",
        str(sum(r["collisions"] for r in runs)),
        _fmt(_median([r["first_collision_s"] for r in hit]), 1),
        _fmt(sum(r["contact_time_s"] for r in runs), 1),
        _fmt(_median([r["distance_m"] for r in runs]), 1),
    ]
    header = ["runs", "runs with contact", "contacts", "median first contact (s)", "contact time (s)", "median m"]
    return _table(header, [row])


def _buckets(runs: list[Record], gap_split: bool) -> list[tuple[str, list[Record]]]:
    """Runs grouped by how much of the target the +-45 deg window sees at the start (centre bearing +- half width)."""

    def near_edge(r: Record) -> float:
        return abs(float(r["start_bearing_deg"])) - float(r["start_half_width_deg"])

    def far_edge(r: Record) -> float:
        return abs(float(r["start_bearing_deg"])) + float(r["start_half_width_deg"])

    out: list[tuple[str, Callable[[Record], bool]]] = []
    whole = "whole target in the window"
    if gap_split:
        out.append((f"{whole}, gap >= 0.18 m", lambda r: far_edge(r) <= 45 and r["start_gap_m"] >= 0.18))
        out.append((f"{whole}, gap < 0.18 m", lambda r: far_edge(r) <= 45 and r["start_gap_m"] < 0.18))
    else:
        out.append((whole, lambda r: far_edge(r) <= 45))
    out.append(("partly in the window", lambda r: near_edge(r) <= 45 < far_edge(r)))
    out.append(("entirely outside +-45 deg", lambda r: near_edge(r) > 45))
    return [(name, [r for r in runs if pick(r)]) for name, pick in out]


def _follow(runs: list[Record]) -> str:
    rows = []
    for name, sel in _buckets(runs, gap_split=True):
        rows.append(
            [
                name,
                str(len(sel)),
                _pct([r["settled"] for r in sel]),
                _fmt(_median([r["settling_s"] for r in sel]), 1),
                _fmt(_median([r["final_distance_m"] for r in sel]), 3),
                _fmt(_median([r["final_abs_bearing_deg"] for r in sel]), 1),
                str(sum(r["collisions"] for r in sel)),
            ]
        )
    header = ["target at the start", "runs", "settled", "median settling (s)", "median final dist (m)"]
    return _table([*header, "median final \\|bearing\\| (deg)", "contacts"], rows)


def _guard(runs: list[Record]) -> str:
    rows = []
    for name, sel in _buckets(runs, gap_split=False):
        errs = [r["heading_error_deg"] for r in sel]
        p90 = float(np.percentile(errs, 90)) if errs else None
        rows.append([name, str(len(sel)), _pct([r["faced"] for r in sel]), _fmt(_median(errs), 1), _fmt(p90, 1)])
    return _table(["target at the start", "runs", "faced (<= 5 deg)", "median error (deg)", "p90 error (deg)"], rows)


def _outcome(r: Record) -> str:
    if r["behaviour"] == "avoid":
        first = r["first_collision_s"]
        return f"{r['collisions']} contacts" + (f", first at {first:.1f} s" if first is not None else "")
    text = f"end: {r['final_distance_m']:.3f} m, {r['final_bearing_deg']:+.1f} deg"
    if r["behaviour"] == "follow":
        text += f"; settled at {r['settling_s']:.1f} s" if r["settled"] else "; not settled"
    else:
        text += "; faced" if r["faced"] else "; not faced"
    return text + (f"; {r['collisions']} contacts" if r["collisions"] else "")


def render_tables(report: Record) -> str:
    """The report as markdown: random-room tables per behaviour, the named scenarios, and the timing."""
    secs = report["seconds_per_room"]
    runs: list[Record] = report["random"]
    parts = [
        f"## Random rooms: {report['rooms']} rooms (random_room seeds {report['seed']}.."
        f"{report['seed'] + report['rooms'] - 1}), "
        f"{report['params']}, footprint {report['robot']['footprint_radius_m']} m",
        "",
        f"### avoid ({secs['avoid']:g} s per room)",
        _avoid([r for r in runs if r["behaviour"] == "avoid"]),
        "",
        f"### follow ({secs['follow']:g} s per room; target r=0.1 m, gap 0.12-0.5 m, bearing +-70 deg; settled = "
        f"within {report['follow_goal_m']} +- {report['follow_tolerance']['distance_m']} m and +-"
        f"{report['follow_tolerance']['bearing_deg']:g} deg to the end)",
        _follow([r for r in runs if r["behaviour"] == "follow"]),
        "",
        f"### guard ({secs['guard']:g} s per room; target r=0.1 m, gap 0.2-0.5 m, bearing +-90 deg)",
        _guard([r for r in runs if r["behaviour"] == "guard"]),
        "",
        "## Named scenarios (built-in rooms, seed defaults)",
        _table(
            ["scenario", "room", "s", "footprint (m)", "shows", "result"],
            [
                [r["scenario"], r["room"], f"{r['seconds']:g}", f"{r['footprint_radius_m']:g}", r["shows"], _outcome(r)]
                for r in report["scenarios"]
            ],
        ),
        "",
        f"Wall time {report['wall_time_s']:.1f} s for {report['simulated_s']:.0f} simulated s.",
    ]
    return "\n".join(parts)
