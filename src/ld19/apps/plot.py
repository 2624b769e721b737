"""Pictures (PNG) of scans and of simulated runs, with matplotlib (the optional ``plot`` extra).

Frames: scans are drawn in the robot frame (REP-103: x forward, y left, metres); runs in the world frame of the
simulator (metres). Nothing here is imported by ``import ld19``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..io._extra import missing

if TYPE_CHECKING:
    from ..scan import Scan
    from ..sim.world import World

__all__ = ["plot_run", "plot_scans"]


def _pyplot() -> Any:
    try:
        import matplotlib
    except ImportError as exc:
        raise missing("matplotlib", "drawing pictures", extra="plot") from exc
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_scans(scans: Sequence[Scan], out: Path, *, title: str = "", max_range: float | None = None) -> Path:
    """Draw ``scans`` top-down in the robot frame (x forward up the page, y left), coloured by intensity.

    Metres on both axes, the sensor at the origin with an arrow for its forward direction. Writes ``out`` (PNG).
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 7.5), dpi=110)
    sc = None
    for scan in scans:
        pts = scan.xy(valid_only=True)
        inten = scan.intensity[scan.valid]
        # Screen: up = robot forward (+x), left = robot left (+y, with the horizontal axis inverted below).
        sc = ax.scatter(pts[:, 1], pts[:, 0], c=inten, s=4, cmap="viridis", vmin=0, vmax=255)
    extent = max_range or max((float(np.nanmax(s.range)) for s in scans if s.valid.any()), default=1.0) * 1.05
    ax.annotate("", xy=(0, 0.3 * extent / 4), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": "red"})
    ax.plot([0], [0], "r^", markersize=8, label="sensor (arrow: forward, +x)")
    ax.set_xlim(extent, -extent)  # inverted: +y (the robot's left) on the left of the page
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    ax.set_xlabel("y (m)   (robot left, +y, to the left)")
    ax.set_ylabel("x (m)   (robot forward is up)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    if sc is not None:
        fig.colorbar(sc, ax=ax, shrink=0.75, label="intensity")
    ax.set_title(title or "lidar scan, robot frame")
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def plot_run(
    world: World,
    path: np.ndarray,
    out: Path,
    *,
    last_scan_xy: np.ndarray | None = None,
    footprint_radius: float = 0.1,
    collisions: np.ndarray | None = None,
    targets: Sequence[tuple[float, float, float]] = (),
    title: str = "",
    summary: str = "",
    goal: tuple[float, float] | None = None,
) -> Path:
    """Draw a simulated run: the room, the robot's path, its final footprint and the last scan (world frame, m).

    ``path`` is an (N, 3) array of poses (x m, y m, yaw rad); ``last_scan_xy`` an (M, 2) array of the last scan's
    points already in the world frame (m); ``collisions`` an (K, 2) array of where the footprint touched something
    (m); ``targets`` (x m, y m, radius m) circles drawn as the targets; ``footprint_radius`` in m; ``summary`` a
    text box below the picture; ``goal`` (x, y m) a star, a go-to-goal run's goal. Writes ``out`` (PNG) and
    returns it.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 7.5), dpi=110)
    _draw_world(ax, world, targets)
    if last_scan_xy is not None and len(last_scan_xy):
        ax.scatter(last_scan_xy[:, 0], last_scan_xy[:, 1], s=3, color="tab:red", label="last scan", zorder=3)
    if len(path):
        _draw_path(ax, path, footprint_radius)
    if collisions is not None and len(collisions):
        ax.scatter(collisions[:, 0], collisions[:, 1], marker="x", color="k", s=30, label="collision", zorder=5)
    if goal is not None:
        ax.scatter([goal[0]], [goal[1]], marker="*", color="tab:purple", s=160, label="goal", zorder=6)
    _frame(ax, world.segments)
    if summary:  # below the axes, where it hides no wall
        ax.text(
            0.0,
            -0.09,
            summary,
            transform=ax.transAxes,
            fontsize=8,
            family="monospace",
            va="top",
            bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85},
        )
    ax.set_title(title or f"virtual LD19 in room {world.name!r}")
    fig.tight_layout()
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    return out


def _draw_world(ax: Any, world: World, targets: Sequence[tuple[float, float, float]]) -> None:
    """The walls and boxes (segments), pillars (circles) and targets (x, y, radius), metres in the world frame."""
    from matplotlib.patches import Circle

    for k, (x0, y0, x1, y1) in enumerate(world.segments):
        ax.plot([x0, x1], [y0, y1], color="0.15", linewidth=2, label="walls and boxes" if k == 0 else None)
    for k, (cx, cy, r) in enumerate(world.circles):
        ax.add_patch(Circle((cx, cy), r, facecolor="0.55", edgecolor="0.15", label="pillar" if k == 0 else None))
    for tx, ty, tr in targets:
        ax.add_patch(Circle((tx, ty), tr, facecolor="tab:orange", edgecolor="k", alpha=0.8, label="target"))


def _draw_path(ax: Any, path: np.ndarray, footprint_radius: float) -> None:
    """The robot's path (poses x m, y m, yaw rad), its start, and its footprint (m) and heading at the end."""
    from matplotlib.patches import Circle

    ax.plot(path[:, 0], path[:, 1], color="tab:blue", linewidth=1.2, label="robot path", zorder=2)
    ax.plot(path[0, 0], path[0, 1], "o", color="tab:green", label="start", zorder=4)
    x, y, yaw = path[-1]
    robot = f"robot at the end ({footprint_radius:g} m footprint, arrow: heading)"
    ax.add_patch(
        Circle((x, y), footprint_radius, fill=False, edgecolor="tab:blue", linewidth=1.5, zorder=4, label=robot)
    )
    ax.annotate(
        "",
        xy=(x + 2 * footprint_radius * math.cos(yaw), y + 2 * footprint_radius * math.sin(yaw)),
        xytext=(x, y),
        arrowprops={"arrowstyle": "->", "color": "tab:blue"},
        zorder=4,
    )


def _frame(ax: Any, segments: np.ndarray) -> None:
    """Axes in metres around the walls (0.3 m of margin), equal scales, a grid and one legend entry per label."""
    if len(segments):
        xs = np.concatenate([segments[:, 0], segments[:, 2]])
        ys = np.concatenate([segments[:, 1], segments[:, 3]])
        pad = 0.3
        ax.set_xlim(xs.min() - pad, xs.max() + pad)
        ax.set_ylim(ys.min() - pad, ys.max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    ax.legend(unique.values(), unique.keys(), loc="upper right", fontsize=8, framealpha=0.9)
