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

from dataclasses import replace

import numpy as np

from memory.maps2d import GridMaps
from skills.config import NavigationConfig
from skills.navigation.astar import SearchTree, UnreachableError
from skills.navigation.costmap import Costmap
from skills.navigation.frontier import (
    VIEW_RADIUS,
    FrontierGoal,
    disc_counts,
    explore_goals,
    revisit_goals,
    stale_counts,
)
from skills.navigation.gain import LOOK_TIME_S, SEARCH_SPEED_M_S, gain_rate
from skills.navigation.planner import on_grid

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
    since a moved target went). A frontier goal shows unknown cells within `view_radius`, of which as many are
    expected to be worth seeing as among the observed cells (the stale map's observed cells over all known
    cells): the unknown part of a house holds tables as densely as the known part. The cost is the path at
    `speed` plus `look_s`. A goal's `value` becomes that rate, so a table far away outranks the last few cells of
    one next to the base, and a small frontier speck does not outrank a whole unseen room.

    Args:
        costmap: the planning grid.
        goals: frontier goals (`explore_goals`) and revisit goals (`revisit_goals`, ``revisit=True``).
        staleness: per cell, 1 where worth seeing again, 0 where seen since, NaN where not a cell to see.
        view_radius: metres around a goal that a look from there sees well.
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
    hidden = disc_counts(costmap, unknown, view_radius)
    gains = np.array([old[goal.cell] if goal.revisit else density * hidden[goal.cell] for goal in goals], np.float64)
    rates = gain_rate(gains, np.array([goal.path_m for goal in goals]), speed, look_s)
    ranked = [replace(goal, value=float(rate)) for goal, rate in zip(goals, rates, strict=True)]
    return sorted(ranked, key=lambda goal: (-goal.value, goal.path_cost))


__all__ = [
    "MIN_SUPPORT_CELLS",
    "ranked_by_gain",
    "search_goals",
    "support_of",
]
