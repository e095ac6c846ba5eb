"""The planning grid of the navigation skills: inflated obstacles, unknown cells closed, a clearance cost.

From a `GridMaps` (DREAM Sec. III-B: obstacle / navigable / frontier cells) this builds what A* and Dijkstra
search on:

* lethal cells: every cell whose centre lies within the base's half width r (its inscribed radius) of an obstacle
  cell's centre (`scipy.ndimage.distance_transform_edt`), so the base's centre can go anywhere else; the cells
  within the footprint margin beyond, r < d <= r + margin, are free but dear, up to `margin_cost` extra at the
  lethal edge (Nav2's inscribed / circumscribed split: the default margin puts its outer edge at the base's
  circumscribed radius, where it can turn): a path keeps the margin wherever the room allows one, and a 0.62 m
  passage, which the 0.50 m base clears by 6 cm a side, stays open;
* with the base's rectangle (`footprint`), lethal also where it fits at no heading: the inscribed circle lets
  the centre squeeze past a corner that the 0.74 m long base cannot take whichever way it faces
  (`skills.navigation.footprint`, which also picks the headings along a path);
* closed cells: unknown cells (nothing observed there, so nothing says the floor is free) are not traversed by
  paths; frontier cells are unknown too, so a planner may open the one it aims at (`Costmap.goal_ok`);
* the cost of entering a free navigable cell, an integer because tcod searches integer graphs:

      cost = base_cost + round(clearance_weight * exp(-(d - r - margin) / clearance_decay))

  with d the distance (m) from the cell's centre to the nearest obstacle cell's centre. Right at the margin's
  edge a cell costs base_cost + clearance_weight, and the extra cost halves every 0.69 * clearance_decay metres,
  so a path takes a detour of a few cells to stay off furniture when the room allows one (Nav2's inflation layer
  uses the same exponential decay), yet still squeezes through a narrow door when that is the only way.

The grid's plane must be the world's x-y plane (up = +z): the skills' poses are `drivers.interfaces.Pose2D`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from memory.maps2d import GridMaps
from skills.navigation.footprint import Footprint, fit_table

CARDINAL_COST = 70
"""tcod edge multiplier of a horizontal or vertical step (70 : 99 is 1 : 1.4143, within 0.01 % of sqrt 2)."""
DIAGONAL_COST = 99
"""tcod edge multiplier of a diagonal step."""


@dataclass(frozen=True)
class Costmap:
    """A planning grid over a `GridMaps`.

    Attributes:
        grids: the maps it was built from.
        cost: (ni, nj) int32 cost of entering each cell; 0 where a path may not go (lethal or unknown).
        lethal: (ni, nj) bool, obstacle cells and the cells within `inflation_radius` of one.
        clearance: (ni, nj) metres from each cell's centre to the nearest obstacle cell's centre (inf: none).
        inflation_radius: r in metres, the base's half width (the lethal radius).
        margin: the footprint margin beyond r (m), free at a high cost.
        base_cost: the cost of a free cell far from every obstacle (the minimum of `cost` where positive).
        headings_fit: (bins // 2, ni, nj) bool, which headings the base's rectangle fits with at each cell
            (`skills.navigation.footprint.fit_table`), or None for a round base.
    """

    grids: GridMaps
    cost: np.ndarray
    lethal: np.ndarray
    clearance: np.ndarray
    inflation_radius: float
    base_cost: int
    margin: float = 0.0
    headings_fit: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """(ni, nj)."""
        return self.grids.shape

    @property
    def traversable(self) -> np.ndarray:
        """(ni, nj) bool: cells a path may cross (navigable and not lethal)."""
        return self.cost > 0

    def cell_of(self, xy: tuple[float, float] | np.ndarray) -> tuple[int, int]:
        """The [i, j] cell under a world (x, y) point (possibly outside the grid)."""
        p = np.array([float(xy[0]), float(xy[1]), self.grids.floor_height])
        ij = self.grids.to_cell(p)[0]
        return (int(ij[0]), int(ij[1]))

    def in_bounds(self, cell: tuple[int, int]) -> bool:
        """Whether `cell` lies inside the grid."""
        return 0 <= cell[0] < self.shape[0] and 0 <= cell[1] < self.shape[1]

    def world_of(self, cells: np.ndarray) -> np.ndarray:
        """(n, 2) world (x, y) of the centres of (n, 2) cells."""
        return self.grids.to_world(np.asarray(cells).reshape(-1, 2))[:, :2]

    def goal_ok(self, cell: tuple[int, int]) -> bool:
        """Whether the base may stop at `cell`: traversable, or a frontier cell outside the inflation."""
        i, j = cell
        return bool(self.cost[i, j] > 0 or (self.grids.frontier[i, j] and not self.lethal[i, j]))


def build_costmap(
    grids: GridMaps,
    *,
    half_width: float,
    footprint_margin: float,
    clearance_weight: int = 40,
    clearance_decay: float = 0.3,
    base_cost: int = 10,
    margin_cost: int = 200,
    footprint: Footprint | None = None,
    passable: np.ndarray | None = None,
) -> Costmap:
    """The planning grid of `grids` for a base of the given half width.

    Args:
        grids: the obstacle / navigable / frontier maps.
        half_width: half the base's width (m); the base turns in place, so its centre keeps this far off.
        footprint_margin: the margin (m) beyond the half width that paths keep where they can
            (`NavigationConfig.footprint_margin`).
        clearance_weight: the extra cost of a free cell at the inflation edge (see the module's formula).
        clearance_decay: metres over which that extra cost falls by a factor e.
        base_cost: cost of a free cell far from obstacles (>= 1; larger values give the decay finer steps).
        margin_cost: the extra cost of a cell at the lethal edge of the margin (a step there costs ~20 free ones).
        footprint: the base's rectangle: cells where it fits at no heading are lethal too, and the costmap keeps
            which headings fit where (`skills.navigation.footprint`). None: a round base of radius `half_width`.
        passable: (ni, nj) bool, cells the base's centre is known to have crossed (its trail): not lethal unless
            they are obstacle cells themselves, at the margin's highest cost, so that a path leaves a pocket the
            inflation of a smeared map closed the way the base came in, and takes the trail only when it must.

    Raises:
        ValueError: the grid's plane is not the world's x-y plane, or a parameter is out of range.
    """
    if not np.allclose(np.abs(np.asarray(grids.up, np.float64)), [0.0, 0.0, 1.0]):
        raise ValueError(f"navigation needs maps whose up axis is +z or -z, got up = {list(grids.up)}")
    if half_width < 0 or footprint_margin < 0 or clearance_decay <= 0 or base_cost < 1 or clearance_weight < 0:
        raise ValueError(
            "build_costmap: expected half_width >= 0, footprint_margin >= 0, clearance_decay > 0, base_cost >= 1 "
            f"and clearance_weight >= 0; got {half_width}, {footprint_margin}, {clearance_decay}, {base_cost}, "
            f"{clearance_weight}"
        )
    radius = float(half_width)
    margin = float(footprint_margin)
    obstacle = np.asarray(grids.obstacle, bool)
    if obstacle.any():
        clearance = np.asarray(distance_transform_edt(~obstacle), np.float64) * grids.cell_size
    else:
        # distance_transform_edt has no zero to measure from; no obstacle means unbounded clearance.
        clearance = np.full(obstacle.shape, math.inf)
    # The tolerance keeps a cell exactly r away lethal despite rounding (3 * 0.1 m is 0.30000000000000004).
    lethal = obstacle | (clearance <= radius + 1e-9)
    headings_fit = None
    if footprint is not None:
        headings_fit = fit_table(obstacle, grids.cell_size, footprint)
        lethal |= ~headings_fit.any(axis=0)
    if passable is not None:
        lethal &= ~(np.asarray(passable, bool) & ~obstacle)
    free = np.asarray(grids.navigable, bool) & ~lethal
    extra = np.rint(clearance_weight * np.exp(-(np.minimum(clearance, 1e6) - radius - margin) / clearance_decay))
    # In the margin the extra cost rises linearly from clearance_weight at its outer edge to that + margin_cost at
    # the lethal edge: a path through a passage narrower than the base's circumscribed circle keeps to its middle.
    depth = np.clip((radius + margin - clearance) / max(margin, 1e-9), 0.0, 1.0)
    in_margin = clearance <= radius + margin + 1e-9
    extra = np.where(in_margin, clearance_weight + np.rint(margin_cost * depth), np.minimum(extra, clearance_weight))
    cost = np.where(free, base_cost + extra, 0).astype(np.int32)
    return Costmap(grids, cost, lethal, clearance, radius, int(base_cost), margin, headings_fit)


__all__ = ["CARDINAL_COST", "DIAGONAL_COST", "Costmap", "build_costmap"]
