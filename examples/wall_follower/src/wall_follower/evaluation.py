"""What ``ld19 evaluate`` measures of the wall follower and how its report shows it (m, s)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ld19.sim.tables import table

__all__ = ["wall_metrics", "wall_outcome", "wall_table"]

BAND = 0.1  #: m, "at the wall": within this of the set distance


def wall_metrics(result: Any) -> dict[str, Any]:
    """The clearance (m) of the robot's centre over the run's second half, against ``params.distance``: its
    median, the median error and the share of the time within :data:`BAND`."""
    half = result.times >= result.times[-1] / 2
    gap = result.world.clearances(result.path[half, :2])
    err = np.abs(gap - result.params.distance)
    return {
        "wall_gap_m": round(float(np.median(gap)), 3),
        "wall_error_m": round(float(np.median(err)), 3),
        "at_wall_share": round(float(np.mean(err <= BAND)), 3),
    }


def wall_table(runs: list[dict[str, Any]], families: Sequence[str], report: dict[str, Any]) -> str:
    """The report's section: per family, runs, contacts, median gap and error (m), time at the wall."""
    rows = []
    for family in families:
        sel = [r for r in runs if r["family"] == family]
        if sel:
            rows.append(
                [
                    family,
                    str(len(sel)),
                    str(sum(r["collisions"] for r in sel)),
                    f"{np.median([r['wall_gap_m'] for r in sel]):.3f}",
                    f"{np.median([r['wall_error_m'] for r in sel]):.3f}",
                    f"{100 * np.mean([r['at_wall_share'] for r in sel]):.0f}%",
                ]
            )
    head = f"##### wall_follow ({report['seconds_per_room']['wall_follow']:g} s per room; gap = clearance of the "
    head += "robot's centre over the second half)"
    header = ["family", "runs", "contacts", "median gap (m)", "median error (m)", f"within {BAND:g} m"]
    return head + "\n" + table(header, rows)


def wall_outcome(record: dict[str, Any]) -> str:
    """One named scenario's result: the median gap and error (m), contacts."""
    return f"gap {record['wall_gap_m']:.2f} m, error {record['wall_error_m']:.2f} m; {record['collisions']} contacts"
