"""The picture a run leaves in its log folder: the memory's final 2D maps with where the robot went.

Three panels on the same floor plan, drawn with matplotlib:

* the obstacle / navigable / frontier map (Sec. III-B), with the robot's path as SLAM estimated it, the docking
  points where a Navigate leaf arrived, and the targets the tree last held;
* the recency map V_T (Eq. 6): how long ago each cell was seen;
* the semantic map V_S (Eq. 7) for the task's object: where the memory's features match its words.

Everything drawn is what the robot knew (SLAM's poses, the memory's maps, the tree's targets), not the
simulator's truth: the picture shows what the robot believed, which is what a user debugging it needs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np


@dataclass(frozen=True)
class MapMarks:
    """What to draw over the maps.

    Attributes:
        path: (n, 2) base positions (m, map frame) in order.
        docks: base positions where a Navigate leaf succeeded.
        targets: (label, (x, y)) of the targets the tree holds at the end.
        query: the words whose semantic map is drawn ("" for none).
    """

    path: np.ndarray
    docks: Sequence[tuple[float, float]] = ()
    targets: Sequence[tuple[str, tuple[float, float]]] = ()
    query: str = ""


def _extent(maps: Any) -> tuple[float, float, float, float]:
    """The grid's floor-plan extent (x0, x1, y0, y1) for imshow (rows along x, columns along y)."""
    ni, nj = maps.shape
    x0, y0 = (float(v) for v in maps.origin)
    return (x0, x0 + ni * maps.cell_size, y0, y0 + nj * maps.cell_size)


def save_run_maps(memory: Any, marks: MapMarks, path: Path, text_encoder: Any = None) -> bool:
    """Draw the three panels into a PNG.

    Args:
        memory: the run's `memory.spatial_memory.SpatialMemory`.
        marks: the path, docking points, targets and query.
        path: the PNG to write.
        text_encoder: encodes `marks.query` for the semantic map (None: that panel is left out).

    Returns:
        False when the memory is still empty (nothing is written).
    """
    if len(memory) == 0:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    maps = memory.grid_maps()
    layers = np.full(maps.shape, 0.5)
    layers[maps.navigable] = 1.0
    layers[maps.frontier] = 0.75
    layers[maps.obstacle] = 0.0
    panels: list[tuple[str, np.ndarray, str]] = [("obstacles (black), frontier (light)", layers, "gray")]
    panels.append(("recency V_T (1: seen long ago)", memory.recency_map(), "viridis"))
    if marks.query and text_encoder is not None:
        feature = np.asarray(text_encoder.encode([marks.query]), np.float32)[0]
        panels.append((f"semantic V_S for {marks.query!r}", memory.semantic_map(feature), "magma"))
    extent = _extent(maps)
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 5.0))
    for ax, (title, grid, cmap) in zip(np.atleast_1d(axes), panels, strict=True):
        # imshow's rows run down the picture: the grid's first axis (x) goes across, the second (y) upwards.
        ax.imshow(np.asarray(grid, np.float64).T, origin="lower", extent=extent, cmap=cmap, vmin=0.0, vmax=1.0)
        _draw_marks(ax, marks)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    np.atleast_1d(axes)[0].legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True


def _draw_marks(ax: Any, marks: MapMarks) -> None:
    if len(marks.path):
        ax.plot(marks.path[:, 0], marks.path[:, 1], "-", color="tab:blue", linewidth=1.2, label="path (SLAM)")
        ax.plot(*marks.path[0], "o", color="tab:blue", markersize=5, label="start")
    if marks.docks:
        docks = np.asarray(marks.docks)
        ax.plot(docks[:, 0], docks[:, 1], "s", color="tab:green", markersize=6, label="docking points")
    for label, (x, y) in marks.targets:
        ax.plot(x, y, "*", color="tab:red", markersize=11)
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7, color="tab:red")


__all__ = ["MapMarks", "save_run_maps"]
