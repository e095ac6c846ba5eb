"""The local obstacle layer: the floor near the base as the last seconds of frames show it (Nav2's local costmap).

The memory's obstacle map merges every frame since the start, each placed with its own pose estimate. SLAM
drifts (0.1 to 0.3 m per 10 m in the simulator, as a real robot does between loop closures) and depth noise grows
with the square of the range (9 cm at 3 m), so a wall seen from across the room and again from its door can be
two walls 0.2 m apart: enough to close a 1.1 m door to a base that needs 0.56 m. Frames of the last `window_s`
seconds share nearly the base's present drift, and points within `max_range` carry the sensor's best accuracy,
so near the base their evidence replaces the memory's, as Nav2's local costmap (live sensors, odometry frame)
overrides its global one:

* a cell where they saw a point higher than the ground threshold is an obstacle;
* a cell where they saw floor (at least `min_floor_points` points) and nothing higher is free: an obstacle of
  the memory there is an older, displaced copy (a table top is seen from above in the same frames, its legs
  too, so the floor seen under a table does not free it).

Each frame's evidence is computed once, in world cells, and kept while the frame's pose stays the same (a
pose-graph correction moves the frame: its evidence is computed again).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from memory.geometry import backproject
from memory.maps2d import GridMaps


@dataclass(frozen=True)
class LocalLayerConfig:
    """The local layer's parameters.

    Attributes:
        window_s: frames this recent (robot seconds) make the layer.
        max_range: points this close to the camera (m) count.
        ground_threshold: a point this high above the floor (m) is an obstacle (the memory's 0.2 m).
        min_floor_points: floor points a cell needs to count as seen free.
    """

    window_s: float = 8.0
    max_range: float = 2.0
    ground_threshold: float = 0.2
    min_floor_points: int = 2


@dataclass
class _FrameEvidence:
    pose: np.ndarray
    hits: np.ndarray  # (n, 2) int world cells with a point above the ground threshold
    floor: np.ndarray  # (m, 2) int world cells with floor points
    floor_counts: np.ndarray  # (m,) points per floor cell


@dataclass
class LocalLayer:
    """The recent frames' obstacle evidence, applied to the memory's grid.

    Args:
        memory: the spatial memory (its stored observations: strided depth and optimised pose).
        config: the parameters.
    """

    memory: Any
    config: LocalLayerConfig = field(default_factory=LocalLayerConfig)
    _frames: dict[int, _FrameEvidence] = field(default_factory=dict, repr=False)

    def recent(self, now: float) -> list[Any]:
        """The stored observations of the last `window_s` seconds before `now` that kept their depth."""
        start = now - self.config.window_s
        return [o for o in self.memory.observations if o.timestamp >= start and o.depth_png is not None]

    def key(self, now: float) -> tuple[int, ...]:
        """What the layer depends on: the ids of the recent frames (a changed pose changes the memory's key)."""
        return tuple(o.obs_id for o in self.recent(now))

    def apply(self, grids: GridMaps, now: float) -> GridMaps:
        """`grids` with the recent frames' evidence in place of the memory's, where they have any."""
        frames = self.recent(now)
        keep = {o.obs_id for o in frames}
        for stale in [k for k in self._frames if k not in keep]:
            del self._frames[stale]
        if not frames:
            return grids
        cs = grids.cell_size
        base = np.rint(np.asarray(grids.origin, np.float64)[:2] / cs).astype(np.int64)
        ni, nj = grids.shape
        hit = np.zeros(grids.shape, bool)
        floor = np.zeros(grids.shape, np.int32)
        for obs in frames:
            ev = self._evidence(obs, grids)
            for cells, target, counts in ((ev.hits, hit, None), (ev.floor, floor, ev.floor_counts)):
                ij = cells - base
                inside = (ij[:, 0] >= 0) & (ij[:, 0] < ni) & (ij[:, 1] >= 0) & (ij[:, 1] < nj)
                if counts is None:
                    target[ij[inside, 0], ij[inside, 1]] = True
                else:  # a frame's cells are unique (`unique_cells_counted`), so += adds each count once
                    target[ij[inside, 0], ij[inside, 1]] += counts[inside]
        free = (floor >= self.config.min_floor_points) & ~hit
        obstacle = (np.asarray(grids.obstacle, bool) & ~free) | hit
        seen = free | hit
        return replace(
            grids,
            obstacle=obstacle,
            navigable=(np.asarray(grids.navigable, bool) | free) & ~obstacle,
            unknown=np.asarray(grids.unknown, bool) & ~seen,
            frontier=np.asarray(grids.frontier, bool) & ~seen,
        )

    def _evidence(self, obs: Any, grids: GridMaps) -> _FrameEvidence:
        pose = np.asarray(obs.optimised_pose, np.float64)
        cached = self._frames.get(obs.obs_id)
        if cached is not None and np.array_equal(cached.pose, pose):
            return cached
        depth = obs.decode_depth_strided()
        cfg = self.config
        points, _ = backproject(depth, obs.strided_intrinsics(), pose, 1, cfg.max_range)
        pts = points.astype(np.float64)
        height = pts @ np.asarray(grids.up, np.float64) - grids.floor_height
        # World cells: the grid's cells counted from the plane's origin (the memory's grids start on a multiple of
        # the cell size, so a grid's cell is this less its origin's cell).
        cells = np.floor(pts @ np.asarray(grids.axes, np.float64).T / grids.cell_size).astype(np.int64)
        above = height > cfg.ground_threshold
        hits = unique_cells(cells[above])
        low = ~above & (height > -cfg.ground_threshold)
        floor, counts = unique_cells_counted(cells[low])
        ev = _FrameEvidence(pose, hits, floor, counts)
        self._frames[obs.obs_id] = ev
        return ev


def unique_cells_counted(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of (n, 2) integer `cells` in lexicographic order, and how often each occurs: what
    ``np.unique(cells, axis=0, return_counts=True)`` gives, through one integer key per row (numpy's row-wise
    unique sorts a structured view, several times slower, and this runs for every recent frame)."""
    cells = np.asarray(cells, np.int64).reshape(-1, 2)
    if not len(cells):
        return np.zeros((0, 2), np.int64), np.zeros(0, np.int64)
    lo = cells.min(axis=0)
    width = int(cells[:, 1].max() - lo[1]) + 1
    keys, counts = np.unique((cells[:, 0] - lo[0]) * width + (cells[:, 1] - lo[1]), return_counts=True)
    rows = np.column_stack([keys // width + lo[0], keys % width + lo[1]])
    return rows, counts


def unique_cells(cells: np.ndarray) -> np.ndarray:
    """The distinct rows of (n, 2) integer `cells` in lexicographic order (``np.unique(cells, axis=0)``)."""
    return unique_cells_counted(cells)[0]


__all__ = ["LocalLayer", "LocalLayerConfig", "unique_cells", "unique_cells_counted"]
