"""The search for a target (our addition to DREAM Sec. III-B's exploration): where to look next.

A small object rests on the top of something: a table, a counter, a chair. The memory marks those tops as its
support cells (`memory.maps2d.GridMaps.support`); a search has looked at one only where a frame had it within
2 m (`skills.navigation.close_views`: farther, the object is a few pixels the detector mostly misses). For a
target never seen, every support cell not yet looked at from close is worth a look; for one that a human moved
(Navigate found it gone from where the memory had it), every support cell not looked at from close since it was
last seen there. The candidates are the frontier goals of the paper's exploration (the object may be where the
robot has not been) and the known places from which such support cells lie within view (`revisit_goals` over
those cells). Both kinds are ranked by what a look from there would show per second of getting there and
looking (`ranked_by_gain`): a greedy coverage order, in which a whole table across the room outranks the last
few cells of one beside the base, and a small frontier speck does not outrank a room unseen since.
"""

from __future__ import annotations

import math
from dataclasses import replace

import cv2
import numpy as np

from memory.maps2d import GridMaps
from skills.config import NavigationConfig
from skills.navigation.astar import SearchTree, UnreachableError
from skills.navigation.costmap import Costmap
from skills.navigation.frontier import (
    VIEW_RADIUS,
    FrontierGoal,
    explore_goals,
    revisit_goals,
    stale_counts,
)
from skills.navigation.gain import LOOK_TIME_S, SEARCH_SPEED_M_S, gain_rate, visible_unknown
from skills.navigation.planner import on_grid

UNSEEN_REGION_M = 0.7
"""The narrowest unknown region (m) whose unseen floor counts towards a frontier's gain: a table's short side."""

GAIN_BLOCK_M = 0.25
"""Frontier cells within one block of this size (m) share one look's count of unknown floor (`frontier_views`)."""

MIN_SUPPORT_CELLS = 20
"""A known place is worth looking at again when at least this many support cells (5 cm) in its view are unseen
since the target went: 0.05 m², the top of a small box."""


def support_of(grids: GridMaps) -> np.ndarray:
    """(ni, nj) bool: the grid's support cells (`GridMaps.support`), none where the maps did not record them."""
    return np.zeros(grids.shape, bool) if grids.support is None else np.asarray(grids.support, bool)


def search_goals(
    costmap: Costmap,
    base_xy: tuple[float, float],
    grids: GridMaps,
    staleness: np.ndarray,
    recency: np.ndarray,
    semantic: np.ndarray,
    config: NavigationConfig,
    search: SearchTree | None = None,
) -> list[FrontierGoal]:
    """Where to look for a target, best first (module docstring).

    Args:
        costmap: the planning grid.
        base_xy: the base's (x, y).
        grids: the memory's 2D maps, of the same cell size.
        staleness: per cell of `grids`, 1 for a support cell not looked at from close since the target could have
            come there, 0 for one that was, NaN elsewhere (`close_views.search_staleness`).
        recency, semantic: V_T and V_S on the planning grid (`frontier.explore_goals`).
        config: the navigation parameters.
        search: the search tree from the base on `costmap` when the caller has it.

    Raises:
        UnreachableError: ("no_frontier") no frontier and no known place is left, or the base's own reasons.
    """
    try:
        goals = explore_goals(costmap, base_xy, recency, semantic, config, config.score_radius, search=search)
    except UnreachableError as error:
        if error.reason != "no_frontier":
            raise
        goals = []
    # Only the tops of things count (the caller's staleness): the object rests on one (the floor's staleness says
    # nothing of it, and a look at the table-top pitch leaves the floor near the base unseen: counted, it called
    # the base back a metre at a time).
    staleness = on_grid(staleness, grids.origin, costmap)
    try:
        stale = revisit_goals(
            costmap, base_xy, staleness, semantic, config, search=search, min_stale_cells=MIN_SUPPORT_CELLS
        )
    except UnreachableError:
        stale = []
    if not goals and not stale:
        raise UnreachableError(
            "no_frontier", "no frontier left, and every place in reach was seen since the target went"
        )
    return ranked_by_gain(costmap, [*goals, *stale], staleness)


def ranked_by_gain(
    costmap: Costmap,
    goals: list[FrontierGoal],
    staleness: np.ndarray,
    view_radius: float = VIEW_RADIUS,
    speed: float = SEARCH_SPEED_M_S,
    look_s: float = LOOK_TIME_S,
) -> list[FrontierGoal]:
    """Frontier and revisit goals in one ranking for a search (our addition): by the cells worth seeing a look
    from each would show, per second it costs to get there and look (a greedy coverage order).

    A revisit goal shows the stale cells within `view_radius` (`staleness` >= 0.5, e.g. the support cells unseen
    since a moved target went). A frontier goal shows the unknown floor in its line of sight out to `GAIN_FAR_M`
    (`gain.visible_unknown`: walls stop the rays, and past the grid's edge counts as unknown, for the memory's grid
    spans only what the camera has seen: the room beyond a door is not on it yet), of which as many cells are
    expected to be worth seeing as among the observed cells (the stale map's observed cells over all known cells):
    the unknown part of a house holds tables as densely as the known part. The cost is the path at `speed` plus
    `look_s`. A goal's `value` becomes that rate, so a table far away outranks the last few cells of one next to
    the base, and a small frontier speck does not outrank a whole unseen room. (Counted within `view_radius` on the
    grid alone, S3's back room, past the grid's edge until the base looked through its door, was worth nothing,
    and a search for the mandarin orange put there spent four minutes on the tables of the first room.)

    Args:
        costmap: the planning grid.
        goals: frontier goals (`explore_goals`) and revisit goals (`revisit_goals`, ``revisit=True``).
        staleness: per cell, 1 where worth seeing again, 0 where seen since, NaN where not a cell to see.
        view_radius: metres around a revisit goal that a look from there sees well.
        speed: the base's mean speed along a path (m/s).
        look_s: the time a look at a goal takes (s).

    Raises:
        ValueError: the staleness map does not match the grid.
    """
    if not goals:
        return []
    _, old = stale_counts(costmap, staleness, view_radius, 0.5)
    unknown = np.asarray(costmap.grids.unknown, bool)
    known = max(int((~unknown).sum()), 1)
    density = float((~np.isnan(staleness)).sum()) / known
    hidden = frontier_views(costmap, [goal.cell for goal in goals if not goal.revisit])
    gains = np.array([old[goal.cell] if goal.revisit else density * hidden[goal.cell] for goal in goals], np.float64)
    rates = gain_rate(gains, np.array([goal.path_m for goal in goals]), speed, look_s)
    ranked = [replace(goal, value=float(rate)) for goal, rate in zip(goals, rates, strict=True)]
    return sorted(ranked, key=lambda goal: (-goal.value, goal.path_cost))


def unseen_regions(unknown: np.ndarray, cell_size: float, width: float = UNSEEN_REGION_M) -> np.ndarray:
    """(ni, nj) bool: the unknown cells of regions at least `width` across (a morphological opening with a disc of
    that diameter, past the grid's edge counting as unknown). The slivers of floor a look left unseen behind
    furniture inside a mapped room hold no table: the tables there are on the map; a region wide enough for one
    (a room not seen yet, the space past a door) may."""
    mask = np.asarray(unknown, np.uint8)
    radius = max(1, math.ceil(width / (2.0 * cell_size)))
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    padded = cv2.copyMakeBorder(mask, radius, radius, radius, radius, cv2.BORDER_CONSTANT, value=1)
    opened = cv2.morphologyEx(padded, cv2.MORPH_OPEN, disc, borderType=cv2.BORDER_CONSTANT, borderValue=1)
    return opened[radius:-radius, radius:-radius].astype(bool) & np.asarray(unknown, bool)


def frontier_views(costmap: Costmap, cells: list[tuple[int, int]]) -> dict[tuple[int, int], float]:
    """Per frontier cell, how many cells of unknown floor a look from there would see (`gain.visible_unknown`).

    Neighbouring cells see about the same: the rays are cast from one cell of each `GAIN_BLOCK_M` block (the
    first given), and its count serves the block (a search has thousands of frontier cells, a few hundred blocks).
    """
    if not cells:
        return {}
    block = max(1, round(GAIN_BLOCK_M / costmap.grids.cell_size))
    first: dict[tuple[int, int], tuple[int, int]] = {}
    for cell in cells:
        first.setdefault((cell[0] // block, cell[1] // block), (int(cell[0]), int(cell[1])))
    keys = list(first)
    regions = unseen_regions(costmap.grids.unknown, costmap.grids.cell_size)
    areas = visible_unknown(costmap, np.array([first[k] for k in keys], np.int64), unknown=regions)
    per_block = dict(zip(keys, areas / costmap.grids.cell_size**2, strict=True))
    return {cell: float(per_block[(cell[0] // block, cell[1] // block)]) for cell in cells}


__all__ = [
    "GAIN_BLOCK_M",
    "MIN_SUPPORT_CELLS",
    "UNSEEN_REGION_M",
    "frontier_views",
    "ranked_by_gain",
    "search_goals",
    "support_of",
    "unseen_regions",
]
