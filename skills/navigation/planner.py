"""The navigation skills' view of the memory: the planning grid of this moment and the clearance around a point.

Navigate, Explore and Reacquire all plan on the same grid: the memory's obstacle / navigable / frontier maps
(`SpatialMemory.grid_maps`, at `plan_cell_size`), inflated by the base's half width plus the footprint margin,
with the clearance cost (`skills.navigation.costmap`). The grid is rebuilt only when the memory changed (the
memory caches its 2D maps until its voxels change) or the base moved, so a leaf may ask for it every tick.

Near the base, the frames of the last seconds replace the memory's obstacle evidence (`local_layer`: the memory's
map holds walls seen with poses that drifted apart), and the costmap carries the base's rectangle (`footprint`):
where it fits at no heading is lethal, and `headings` gives a path its heading profile.

The wrist camera does not see the floor right around the base, so those cells stay unknown in the memory's maps;
but the base stood there. Cells within the base's half width of a place the base has stood (the base pose now,
and the base position behind each stored observation's camera pose) are free unless an obstacle was seen there:
the robot's own trail, from SLAM's poses. The ring beyond, out to `blind_radius`, where the camera cannot see the
floor from the base, holds no frontier (the robot would explore its own blind spot), and around the base's pose
now its unknown cells are free too, so that a plan can leave the base's position: obstacles there were seen from
farther away before (the memory keeps them), and a new one stops the base on contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import cv2
import numpy as np

from drivers.interfaces import Pose2D
from drivers.robot.model import FOOTPRINT_M
from memory.maps2d import GridMaps
from skills.config import NavigationConfig
from skills.navigation.costmap import Costmap, build_costmap
from skills.navigation.footprint import Footprint, HeadingProfile, heading_profile
from skills.navigation.local_layer import LocalLayer, LocalLayerConfig, unique_cells

PLAN_CELL_SIZE = 0.05
"""Metres per planning cell: the voxel size, so that 0.62 m passages keep free cells for the base's centre."""

CAMERA_AHEAD_M = 0.3
"""How far ahead of the base's centre the wrist camera is in its viewing poses (0.21 to 0.34 m in the model)."""


MAX_TRAIL_GAP_M = 0.5
"""Consecutive trail points farther apart than this (m) are not joined into the trail's corridor: at 5 Hz and
0.5 m/s the base moves 0.1 m between frames, and kept keyframes alone lie farther apart."""

CONTACT_RADIUS_M = 0.1
"""Radius of the obstacle a contact leaves in the planning grid (the bumper's uncertainty about where it hit)."""


def trail_points_of(camera_poses: Any) -> np.ndarray:
    """(n, 2) where the base stood when the camera had each of these (4, 4) poses: `CAMERA_AHEAD_M` behind the
    camera along its optical axis on the floor plan (a camera looking straight down is left out)."""
    poses = np.asarray(list(camera_poses), np.float64).reshape(-1, 4, 4)
    forward = poses[:, :2, 2]  # the optical axis on the floor plan
    norm = np.hypot(forward[:, 0], forward[:, 1])
    keep = norm >= 1e-6
    return (poses[keep, :2, 3] - CAMERA_AHEAD_M * forward[keep] / norm[keep, None]).reshape(-1, 2)


def trail_points(memory: Any, base: Pose2D | None) -> np.ndarray:
    """(n, 2) places the base has stood, oldest first: behind the camera of every stored observation (in the
    order they were taken), then the base now."""
    points = trail_points_of(obs.optimised_pose for obs in memory.observations)
    if base is not None:
        points = np.vstack([points, [[base.x, base.y]]])
    return points


def trail_corridor(grids: GridMaps, points: np.ndarray, max_gap: float = MAX_TRAIL_GAP_M) -> np.ndarray:
    """(ni, nj) bool: the cells on the lines between consecutive trail points (`trail_points`, in time order) no
    more than `max_gap` apart: where the base's centre went. Farther apart (a stretch whose frames were pruned,
    a pose-graph jump), the way between is not known and is left out."""
    mask = np.zeros(grids.shape, np.uint8)
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    if len(pts) < 2:
        return mask.astype(bool)
    cells = grids.to_cell(np.column_stack([pts, np.full(len(pts), grids.floor_height)]))
    breaks = np.flatnonzero(np.linalg.norm(np.diff(pts, axis=0), axis=1) > max_gap) + 1
    # OpenCV draws in (x, y) = (column, row) = (j, i); polylines clips what falls outside the grid.
    runs = [run[:, ::-1].astype(np.int32).reshape(-1, 1, 2) for run in np.split(cells, breaks) if len(run) >= 2]
    if runs:
        cv2.polylines(mask, runs, isClosed=False, color=1, thickness=1)
    return mask.astype(bool)


def _near(grids: GridMaps, centres: np.ndarray, radius: float) -> np.ndarray:
    """(ni, nj) bool: cells whose centre lies within `radius` of one of the (n, 2) cells `centres` (centres may
    lie outside the grid; their disc still marks the cells inside it)."""
    ni, nj = grids.shape
    if radius < 0:
        return np.zeros((ni, nj), bool)
    k = math.floor(radius / grids.cell_size)
    # A dilation of the centres by the disc (OpenCV: one pass over the grid, however many centres; the costmap is
    # rebuilt at every memory change and the trail holds every stored frame). The grid is padded by the disc's
    # radius so that centres just outside it still reach in.
    mask = np.zeros((ni + 2 * k, nj + 2 * k), np.uint8)
    cells = np.asarray(centres, np.int64).reshape(-1, 2) + k
    cells = cells[(cells[:, 0] >= 0) & (cells[:, 0] < ni + 2 * k) & (cells[:, 1] >= 0) & (cells[:, 1] < nj + 2 * k)]
    mask[cells[:, 0], cells[:, 1]] = 1
    if k > 0:
        di, dj = np.mgrid[-k : k + 1, -k : k + 1]
        disc = (np.hypot(di, dj) * grids.cell_size <= radius).astype(np.uint8)
        mask = np.asarray(cv2.dilate(mask, disc), np.uint8)
    return mask[k : k + ni, k : k + nj].astype(bool)


def padded(grids: GridMaps, points: np.ndarray, margin: float) -> GridMaps:
    """`grids` grown with unknown cells so that every (n, 2) point lies `margin` inside it.

    The memory's grid spans only what the camera has seen; early on (a fresh memory, a base that faced a wall)
    the base itself may stand outside it, and a plan must start somewhere.
    """
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    if not len(pts):
        return grids
    k = math.ceil(margin / grids.cell_size)
    cells = grids.to_cell(np.column_stack([pts, np.full(len(pts), grids.floor_height)]))
    ni, nj = grids.shape
    lo = np.maximum(0, k - cells.min(axis=0))
    hi = np.maximum(0, cells.max(axis=0) + k + 1 - np.array([ni, nj]))
    if not (lo.any() or hi.any()):
        return grids
    pad = ((int(lo[0]), int(hi[0])), (int(lo[1]), int(hi[1])))
    return replace(
        grids,
        origin=np.asarray(grids.origin, np.float64) - lo * grids.cell_size,
        obstacle=np.pad(grids.obstacle, pad, constant_values=False),
        navigable=np.pad(grids.navigable, pad, constant_values=False),
        frontier=np.pad(grids.frontier, pad, constant_values=False),
        unknown=np.pad(grids.unknown, pad, constant_values=True),
        max_height=np.pad(grids.max_height, pad, constant_values=np.nan),
        support=None if grids.support is None else np.pad(grids.support, pad, constant_values=False),
    )


BASE_CLEAR_M = 0.1
"""Obstacle cells this close to the base's centre are cleared from its planning grid (the footprint clearing of
Nav2's obstacle layer, kept small so that a bumper mark at the base's edge stays)."""


def cleared_under(grids: GridMaps, xy: tuple[float, float], radius: float = BASE_CLEAR_M) -> GridMaps:
    """`grids` with the cells within `radius` of the base's centre `xy` free.

    The base stands where it stands: an obstacle cell under its centre is the map's error (drift, a smeared
    edge), as Nav2's obstacle layer clears the robot's footprint. S1 #0 of the task benchmark ended with every
    retry of Navigate failing "start_in_obstacle" beside a table.
    """
    under = _near(grids, grids.to_cell(np.array([[xy[0], xy[1], grids.floor_height]])), radius)
    return replace(
        grids, obstacle=grids.obstacle & ~under, navigable=grids.navigable | under, unknown=grids.unknown & ~under
    )


def with_trail(
    grids: GridMaps, points: np.ndarray, radius: float, blind_radius: float = 0.0, base: Pose2D | None = None
) -> GridMaps:
    """`grids` with the unknown cells within `radius` of the trail points (and within `blind_radius` of `base`)
    made navigable, and no frontier within `blind_radius` of the trail points."""
    if not len(points) and base is None:
        return grids

    def cells_of(pts: np.ndarray) -> np.ndarray:
        xyz = np.column_stack([pts, np.full(len(pts), grids.floor_height)])
        return unique_cells(grids.to_cell(xyz))

    centres = cells_of(points) if len(points) else np.zeros((0, 2), np.int64)
    opened = _near(grids, centres, radius)
    if base is not None:
        opened |= _near(grids, cells_of(np.array([[base.x, base.y]])), blind_radius)
    opened &= grids.unknown
    blind = _near(grids, centres, blind_radius) if blind_radius > radius else opened
    return replace(
        grids,
        navigable=grids.navigable | opened,
        unknown=grids.unknown & ~opened,
        frontier=grids.frontier & ~opened & ~blind,
    )


def on_grid(values: np.ndarray, origin: np.ndarray, costmap: Costmap) -> np.ndarray:
    """A per-cell map of the memory's grid (corner `origin`) on the planning grid, which may be larger (grown
    around the base); NaN (unobserved) outside the memory's grid.

    Args:
        values: (ni, nj) values on the memory's grid of the same cell size.
        origin: the plane coordinates of that grid's cell [0, 0] corner.
        costmap: the planning grid.
    """
    out = np.full(costmap.shape, np.nan)
    cell = costmap.grids.cell_size
    shift = np.rint((np.asarray(origin, np.float64) - np.asarray(costmap.grids.origin, np.float64)) / cell)
    di, dj = int(shift[0]), int(shift[1])
    ni, nj = values.shape
    # The overlap of the two grids, in each grid's indices.
    i0, j0 = max(0, di), max(0, dj)
    i1, j1 = min(costmap.shape[0], di + ni), min(costmap.shape[1], dj + nj)
    if i1 > i0 and j1 > j0:
        out[i0:i1, j0:j1] = values[i0 - di : i1 - di, j0 - dj : j1 - dj]
    return out


MAX_CONTACTS = 20
"""Contact points a leaf keeps across its runs (the newest): furniture does not move, but the map frame drifts."""


@dataclass
class PlanningMap:
    """The planning grid of the memory, rebuilt when the memory changes.

    Args:
        memory: the spatial memory.
        config: the navigation parameters (footprint margin, clearance cost).
        cell_size: metres per cell.
        half_width: half the base's width (m).
    """

    memory: Any
    config: NavigationConfig
    cell_size: float = PLAN_CELL_SIZE
    half_width: float = FOOTPRINT_M[1] / 2
    _cached: tuple[Any, Costmap] | None = field(default=None, repr=False)
    #: The recent frames' obstacle evidence near the base (`skills.navigation.local_layer`); None: the memory's
    #: map alone.
    local: LocalLayer | None = None
    #: Points (x, y) where the base touched something the map does not show (a bumper layer, as Nav2's).
    contacts: list[tuple[float, float]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.local is None and self.config.local_window > 0:
            self.local = LocalLayer(self.memory, LocalLayerConfig(window_s=self.config.local_window))

    def mark_contact(self, x: float, y: float) -> None:
        """Remember an obstacle the base touched at (x, y): an obstacle cell there from now on (the newest
        `MAX_CONTACTS`; a leaf that hands in its own list keeps them across its runs)."""
        self.contacts.append((float(x), float(y)))
        del self.contacts[:-MAX_CONTACTS]

    def costmap(self, base: Pose2D | None = None) -> Costmap:
        """The planning grid now, with the trail of the base (and its pose `base`) free.

        Raises:
            ValueError: the memory's maps are not in the x-y plane (see `build_costmap`).
        """
        here = None if base is None else (round(base.x / self.cell_size), round(base.y / self.cell_size))
        key = (*self._memory_key(), here, len(self.contacts))
        if self._cached is not None and self._cached[0] == key:
            return self._cached[1]
        trail = trail_points(self.memory, base)
        margin = max(self.config.blind_radius, self.half_width) + self.cell_size
        memory_grids = self.memory.grid_maps(self.cell_size)
        if self.local is not None and len(self.memory):
            memory_grids = self.local.apply(memory_grids, float(self.memory.last_time))
        grids = with_trail(
            padded(memory_grids, trail, margin),
            trail,
            self.half_width,
            self.config.blind_radius,
            base,
        )
        # The base's centre went along its trail, so a smeared map's inflation there is wrong (a pocket it drove
        # into would trap it: S2 #0 ended with the base between a table and the wall and no path out).
        corridor = trail_corridor(grids, trail)
        grids = replace(
            grids,
            navigable=grids.navigable | (corridor & grids.unknown),
            unknown=grids.unknown & ~corridor,
            frontier=grids.frontier & ~corridor,
        )
        if base is not None:
            grids = cleared_under(grids, (base.x, base.y))
        if self.contacts:
            xyz = np.column_stack([np.asarray(self.contacts), np.full(len(self.contacts), grids.floor_height)])
            touched = _near(grids, grids.to_cell(xyz), CONTACT_RADIUS_M)
            grids = replace(grids, obstacle=grids.obstacle | touched, navigable=grids.navigable & ~touched)
            corridor &= ~touched
        cfg = self.config
        costmap = build_costmap(
            grids,
            half_width=self.half_width,
            footprint_margin=cfg.footprint_margin,
            clearance_weight=cfg.clearance_weight,
            clearance_decay=cfg.clearance_decay,
            footprint=Footprint(padding=cfg.footprint_padding),
            passable=corridor,
        )
        self._cached = (key, costmap)
        return costmap

    def headings(self, base: Pose2D, waypoints: np.ndarray, final_heading: float | None = None) -> HeadingProfile:
        """The headings to drive (n, 2) waypoints from `base` with, on the grid of that pose
        (`skills.navigation.footprint.heading_profile`)."""
        return heading_profile(self.costmap(base), (base.x, base.y, base.theta), waypoints, final_heading)

    def current(self) -> Costmap:
        """The last grid built while the memory has not changed since (whatever base pose it opened), else the
        grid without a base pose: the clearance and path checks of every tick then reuse the plan's grid."""
        if (
            self._cached is not None
            and self._cached[0][:2] == self._memory_key()
            and (self._cached[0][3] == len(self.contacts))
        ):
            return self._cached[1]
        return self.costmap()

    def _memory_key(self) -> tuple[int, int]:
        return (int(self.memory.voxels.version), len(self.memory.observations))

    def clearance(self, x: float, y: float) -> float:
        """Metres from (x, y) to the nearest obstacle cell of the current grid (inf outside the grid)."""
        costmap = self.current()
        cell = costmap.cell_of((x, y))
        if not costmap.in_bounds(cell):
            return math.inf
        return float(costmap.clearance[cell])

    def is_obstacle_free(self, points: np.ndarray) -> bool:
        """Whether none of the (n, 2) points lies in an inflated obstacle cell (a path still free to follow)."""
        costmap = self.current()
        pts = np.asarray(points, np.float64).reshape(-1, 2)
        if not len(pts):
            return True
        xyz = np.column_stack([pts, np.full(len(pts), costmap.grids.floor_height)])
        ij = costmap.grids.to_cell(xyz)
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < costmap.shape[0]) & (ij[:, 1] >= 0) & (ij[:, 1] < costmap.shape[1])
        return not bool(costmap.lethal[ij[inside, 0], ij[inside, 1]].any())


__all__ = [
    "CAMERA_AHEAD_M",
    "MAX_CONTACTS",
    "MAX_TRAIL_GAP_M",
    "PLAN_CELL_SIZE",
    "PlanningMap",
    "on_grid",
    "padded",
    "trail_corridor",
    "trail_points",
    "trail_points_of",
    "with_trail",
]
