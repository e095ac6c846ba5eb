"""2D maps from the voxel memory (DREAM Sec. III-B): obstacle / navigable / frontier cells, V_T and V_S.

Heights are taken along `config.up` above the floor (`config.floor_height`, or the 2nd percentile of the voxel
heights when it is None). A cell is an obstacle if a voxel in it lies higher than `ground_threshold` (0.2 m),
navigable if it has voxels and all lie at or below it, unknown otherwise; frontier cells are the unknown cells
next to a navigable cell (4-neighbourhood), from which the explored region can grow.

Grids are indexed [i, j], i along the plane's first axis `axes[0]`, j along `axes[1]` (for up = +z: x and y).
Cells where the voxels have nothing take the retained geometry of global resets (`memory.retained`: the floor
plan pruned observations saw), as points without features: V_S is NaN there.

The per-voxel cell assignment and the grids are cached until the voxel map changes, so polling them every few
ticks is cheap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from memory.config import MemoryConfig
from memory.retained import RetainedGeometry
from memory.voxel_map import VoxelMap

SUPPORT_LOW_M = 0.3
"""A support cell's top is at least this high above the floor (m): above skirting, bins and floor clutter; a
chair's seat (0.45 m) and the lowest table tops count."""

SUPPORT_HIGH_M = 1.4
"""A support cell's top is at most this high (m): what the wrist camera sees from above or level."""

SUPPORT_GAP_M = 0.15
"""A support cell holds no voxel from `SUPPORT_FLOOR_M` up to this far below its top (m): a table top and what
stands on it are thinner than that; a wall or a cupboard's face seen from the side is not."""

SUPPORT_FLOOR_M = 0.1
"""Voxels below this height (m) are the floor seen under a table (with the depth noise of a far view), and do not
count against a support cell; a wall seen only up to 0.3-0.4 m (the camera's view cut it off) has voxels above."""


@dataclass(frozen=True)
class GridMaps:
    """Occupancy grids of one moment.

    Attributes:
        origin: plane coordinates (along `axes`) of the corner of cell [0, 0].
        cell_size: cell edge in metres.
        axes: (2, 3) unit vectors of the grid's i and j directions in the world.
        up: the world up vector.
        floor_height: floor height along `up`.
        obstacle, navigable, frontier, unknown: (ni, nj) bool grids.
        max_height: (ni, nj) highest voxel above the floor per cell (NaN where empty).
        support: (ni, nj) bool, obstacle cells that are the top of something objects rest on (a table, counter
            or chair top): the highest voxel between `SUPPORT_LOW_M` and `SUPPORT_HIGH_M` above the floor, and
            no voxel from `SUPPORT_FLOOR_M` to `SUPPORT_GAP_M` below that top (free space under a table, or
            the inside of a counter that no camera sees: not a wall's or a cupboard's face). None where the maps
            did not record it.
    """

    origin: np.ndarray
    cell_size: float
    axes: np.ndarray
    up: np.ndarray
    floor_height: float
    obstacle: np.ndarray
    navigable: np.ndarray
    frontier: np.ndarray
    unknown: np.ndarray
    max_height: np.ndarray
    support: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """(ni, nj)."""
        return (int(self.obstacle.shape[0]), int(self.obstacle.shape[1]))

    @classmethod
    def from_obstacles(
        cls,
        obstacle: np.ndarray,
        cell_size: float,
        unknown: np.ndarray | None = None,
        obstacle_height: float = 0.8,
    ) -> GridMaps:
        """Maps of a known floor plan in the x-y plane from (0, 0): obstacle cells, unknown cells (default none),
        every other cell navigable, the frontier bordering them (a true map, a test's map).

        Args:
            obstacle: (ni, nj) bool.
            cell_size: metres per cell.
            unknown: (ni, nj) bool, cells not observed (obstacle cells are never unknown).
            obstacle_height: the height recorded for obstacle cells (m above the floor).
        """
        obstacle = np.asarray(obstacle, bool)
        unknown = np.zeros_like(obstacle) if unknown is None else np.asarray(unknown, bool) & ~obstacle
        navigable = ~obstacle & ~unknown
        up = np.array([0.0, 0.0, 1.0])
        return cls(
            origin=np.zeros(2),
            cell_size=float(cell_size),
            axes=plane_axes(up),
            up=up,
            floor_height=0.0,
            obstacle=obstacle,
            navigable=navigable,
            frontier=frontier_cells(navigable, unknown),
            unknown=unknown,
            max_height=np.where(obstacle, obstacle_height, np.where(unknown, np.nan, 0.0)),
        )

    def to_cell(self, points: np.ndarray) -> np.ndarray:
        """(n, 2) integer cell indices of world points (may lie outside the grid)."""
        pts = np.atleast_2d(np.asarray(points, np.float64))
        plane = pts @ self.axes.T
        return np.floor((plane - self.origin) / self.cell_size).astype(np.int64)

    def to_world(self, cells: np.ndarray) -> np.ndarray:
        """(n, 3) world points at the centres of `cells`, on the floor."""
        ij = np.atleast_2d(np.asarray(cells, np.float64))
        plane = self.origin + (ij + 0.5) * self.cell_size
        return plane @ self.axes + self.floor_height * self.up


def frontier_cells(navigable: np.ndarray, unknown: np.ndarray) -> np.ndarray:
    """The unknown cells with a navigable 4-neighbour, from which the explored region can grow."""
    near = np.zeros_like(navigable)
    near[1:, :] |= navigable[:-1, :]
    near[:-1, :] |= navigable[1:, :]
    near[:, 1:] |= navigable[:, :-1]
    near[:, :-1] |= navigable[:, 1:]
    return unknown & near


def plane_axes(up: np.ndarray) -> np.ndarray:
    """Two unit vectors perpendicular to `up` and to each other (x and y for up = +z)."""
    up = up / np.linalg.norm(up)
    ref = np.eye(3)[int(np.argmin(np.abs(up)))]
    if abs(up[2]) > 0.9:
        ref = np.array([1.0, 0.0, 0.0])
    a = ref - up * (ref @ up)
    a /= np.linalg.norm(a)
    b = np.cross(up, a)
    return np.stack([a, b])


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-x))


@dataclass
class _Layout:
    version: tuple[int, int]
    cell_size: float
    slots: np.ndarray  # per sorted point: its voxel slot, or -1 - i for point i of the retained geometry
    cell_of: np.ndarray  # flat cell per sorted point
    starts: np.ndarray  # first sorted point of each occupied cell
    cells: np.ndarray  # flat index of each occupied cell
    grids: GridMaps


class Maps2D:
    """Builds and caches the 2D maps of a voxel map.

    Args:
        config: the memory's configuration.
        retained: the geometry no stored observation can rebuild (`memory.retained`), used in the cells where
            the voxels have nothing; None: the voxels alone.
    """

    def __init__(self, config: MemoryConfig, retained: RetainedGeometry | None = None) -> None:
        self.config = config
        self.up = np.asarray(config.up, np.float64)
        self.axes = plane_axes(self.up)
        self.retained = retained
        self._cache: _Layout | None = None

    def _layout(self, voxels: VoxelMap, cell_size: float | None) -> _Layout:
        cs = float(cell_size or self.config.map_cell_size)
        version = (voxels.version, self.retained.version if self.retained is not None else 0)
        if self._cache is not None and self._cache.version == version and self._cache.cell_size == cs:
            return self._cache
        slots = voxels.slots
        pos = voxels.positions(slots).astype(np.float64)
        old = self.retained.positions.astype(np.float64) if self.retained is not None else np.zeros((0, 3))
        points = np.concatenate([pos, old])
        heights_abs = points @ self.up
        if self.config.floor_height is not None:
            floor = float(self.config.floor_height)
        else:
            floor = float(np.percentile(heights_abs, 2.0)) if heights_abs.size else 0.0
        plane = points @ self.axes.T
        if plane.size:
            lo = np.floor(plane.min(axis=0) / cs) * cs - cs
            hi = np.floor(plane.max(axis=0) / cs) * cs + 2 * cs
        else:
            lo = np.zeros(2)
            hi = np.full(2, cs)
        shape = np.maximum(np.rint((hi - lo) / cs).astype(np.int64), 1)
        ij = np.clip(np.floor((plane - lo) / cs).astype(np.int64), 0, shape - 1)
        flat = ij[:, 0] * shape[1] + ij[:, 1]
        n_cells = int(shape[0] * shape[1])
        # retained points count only where the voxels have nothing: the memory's own evidence supersedes them
        seen_now = np.zeros(n_cells, bool)
        seen_now[flat[: len(slots)]] = True
        use = np.r_[np.ones(len(slots), bool), ~seen_now[flat[len(slots) :]]]
        source = np.r_[slots, -1 - np.arange(len(old), dtype=np.int64)][use]
        flat, heights = flat[use], heights_abs[use] - floor
        order = np.argsort(flat, kind="stable")
        flat_sorted = flat[order]
        starts = np.flatnonzero(np.r_[True, flat_sorted[1:] != flat_sorted[:-1]]) if flat.size else np.zeros(0, int)
        cells = flat_sorted[starts]
        grids = self._grids(flat, heights, order, starts, cells, shape, lo, cs, floor)
        self._cache = _Layout(version, cs, source[order], flat_sorted, starts, cells, grids)
        return self._cache

    def _grids(
        self,
        flat: np.ndarray,
        heights: np.ndarray,
        order: np.ndarray,
        starts: np.ndarray,
        cells: np.ndarray,
        shape: np.ndarray,
        lo: np.ndarray,
        cs: float,
        floor: float,
    ) -> GridMaps:
        """The grids from each point's flat cell and height above the floor (`order` sorts them by cell)."""
        n_cells = int(shape[0] * shape[1])
        max_h = np.full(n_cells, np.nan)
        if starts.size:
            max_h[cells] = np.maximum.reduceat(heights[order], starts)
        occupied = ~np.isnan(max_h)
        top = np.nan_to_num(max_h, nan=-np.inf)
        obstacle = occupied & (top > self.config.ground_threshold)
        # Support: a top in the band with nothing between the floor and just under it (see GridMaps.support).
        under = (heights > SUPPORT_FLOOR_M) & (heights < top[flat] - SUPPORT_GAP_M)
        support = obstacle & (top >= SUPPORT_LOW_M) & (top <= SUPPORT_HIGH_M)
        support &= np.bincount(flat[under], minlength=n_cells) == 0
        navigable = occupied & ~obstacle
        unknown = ~occupied
        nav2 = navigable.reshape(shape)
        return GridMaps(
            origin=lo,
            cell_size=cs,
            axes=self.axes,
            up=self.up,
            floor_height=floor,
            obstacle=obstacle.reshape(shape),
            navigable=nav2,
            frontier=frontier_cells(nav2, unknown.reshape(shape)),
            unknown=unknown.reshape(shape),
            max_height=max_h.reshape(shape),
            support=support.reshape(shape),
        )

    def nbytes(self) -> int:
        """Bytes held by the cached layout and grids (0 before the first query)."""
        lay = self._cache
        if lay is None:
            return 0
        g = lay.grids
        arrays = (lay.slots, lay.cell_of, lay.starts, lay.cells, g.obstacle, g.navigable, g.frontier, g.unknown)
        return int(sum(a.nbytes for a in arrays) + g.max_height.nbytes)

    def grids(self, voxels: VoxelMap, cell_size: float | None = None) -> GridMaps:
        """The obstacle / navigable / frontier grids (cached until the voxel map changes)."""
        return self._layout(voxels, cell_size).grids

    def recency(self, voxels: VoxelMap, now: float, cell_size: float | None = None, newest: bool = False) -> np.ndarray:
        """V_T per cell: σ(β_T (T* − μ_T)) with T* = max over the cell's voxels of (now − t); NaN where empty.

        Args:
            newest: take T* = min over the voxels instead: how long since *anything* in the cell was seen (a table
                whose top was just seen is fresh though its legs were seen long ago), for revisiting known places.
        """
        t_cell = self._cell_times(voxels, cell_size, newest)
        return np.asarray(_sigmoid(self.config.beta_t * ((now - t_cell) - self.config.mu_t)))

    def last_seen(self, voxels: VoxelMap, cell_size: float | None = None) -> np.ndarray:
        """The latest time anything in each cell was seen (max over the cell's voxels of t); NaN where empty. A
        place seen before some moment and not since may have changed since (an object put there out of view)."""
        return self._cell_times(voxels, cell_size, newest=True)

    def _cell_times(self, voxels: VoxelMap, cell_size: float | None, newest: bool) -> np.ndarray:
        """Per cell, the latest (`newest`) or earliest of its voxels' last-seen times; NaN where empty."""
        lay = self._layout(voxels, cell_size)
        out = np.full(lay.grids.obstacle.size, np.nan)
        if lay.starts.size:
            own = lay.slots >= 0
            times = np.empty(lay.slots.size, np.float64)
            times[own] = voxels.times(lay.slots[own])
            if self.retained is not None:
                times[~own] = self.retained.times[-1 - lay.slots[~own]]
            reduce = np.maximum if newest else np.minimum
            out[lay.cells] = reduce.reduceat(times, lay.starts)
        return out.reshape(lay.grids.shape)

    def semantic(self, voxels: VoxelMap, query: np.ndarray, cell_size: float | None = None) -> np.ndarray:
        """V_S per cell: σ(β_S (S* − μ_S)) with S* = max over the cell's voxels of f_q · f; NaN where empty."""
        lay = self._layout(voxels, cell_size)
        out = np.full(lay.grids.obstacle.size, np.nan)
        if lay.starts.size:
            q = np.asarray(query, np.float32).reshape(-1)
            own = lay.slots >= 0
            scores = np.full(lay.slots.size, -np.inf)  # retained geometry has no features
            scores[own] = voxels.scores(q, lay.slots[own])
            s_max = np.maximum.reduceat(scores, lay.starts)
            v_s = _sigmoid(self.config.beta_s * (s_max - self.config.mu_s))
            out[lay.cells] = np.where(np.isfinite(s_max), v_s, np.nan)
        return out.reshape(lay.grids.shape)


__all__ = [
    "SUPPORT_FLOOR_M",
    "SUPPORT_GAP_M",
    "SUPPORT_HIGH_M",
    "SUPPORT_LOW_M",
    "GridMaps",
    "Maps2D",
    "frontier_cells",
    "plane_axes",
]
