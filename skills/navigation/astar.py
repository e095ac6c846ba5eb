"""A* and Dijkstra on a `Costmap` with tcod, and the escape from a start cell inside the inflation.

Search is 8-connected with edge costs CARDINAL_COST / DIAGONAL_COST (70 : 99, a diagonal step is sqrt 2 times a
straight one) times the cost of the entered cell, so paths are the shortest octile paths under the clearance cost.
The A* heuristic (tcod's `greed`) is the free-cell cost, the lowest cost a cell can have, so it never
overestimates and the A* path is optimal.

A base parked next to furniture stands inside the inflated region; like Nav2's planners the search then first
escapes to the nearest traversable cell along non-obstacle cells (at most `escape_limit` away) and plans from
there, instead of refusing to move.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import tcod.path

from skills.navigation.costmap import CARDINAL_COST, DIAGONAL_COST, Costmap

Reason = Literal[
    "start_outside_map",
    "start_in_obstacle",
    "goal_outside_map",
    "goal_in_obstacle",
    "goal_unknown",
    "no_path",
    "no_docking_candidate",
    "no_free_corridor",
    "no_frontier",
    "nothing_stale",
]


class UnreachableError(ValueError):
    """No path (or no goal) exists on the current map; `reason` says which check failed.

    Attributes:
        reason: a machine-readable cause (`Reason`), for the leaves' feedback and the event log.
    """

    def __init__(self, reason: Reason, message: str) -> None:
        super().__init__(f"{reason}: {message}")
        self.reason: Reason = reason


@dataclass(frozen=True)
class PlannedPath:
    """A path on the grid.

    Attributes:
        cells: (n, 2) grid cells from the start's cell to the goal's, both included.
        waypoints: (n - 1, 2) world (x, y) of the cells after the start's (the goal's exact point last);
            empty when start and goal share a cell.
        cost: the search cost of the path from the first traversable cell (tcod units, for comparing paths).
    """

    cells: np.ndarray
    waypoints: np.ndarray
    cost: int


@dataclass(frozen=True)
class SearchTree:
    """A Dijkstra search from the base over a costmap (for docking and frontier goals).

    Attributes:
        costmap: what it searched.
        distance: (ni, nj) int cost from the base to each cell; `UNREACHED` where none.
        escape: (m, 2) cells from the base's cell to the first traversable one, both included.
        pathfinder: the resolved tcod search, to read paths back from.
    """

    costmap: Costmap
    distance: np.ndarray
    escape: np.ndarray
    pathfinder: tcod.path.Pathfinder

    def path_to(self, cell: tuple[int, int], goal_xy: tuple[float, float] | None = None) -> PlannedPath:
        """The path from the base to `cell` (its centre, or `goal_xy` as the last waypoint).

        Raises:
            UnreachableError: ("no_path") the search did not reach `cell`.
        """
        if int(self.distance[cell]) >= UNREACHED:
            raise UnreachableError("no_path", f"cell {cell} is not reachable from the base through free cells")
        tail = np.asarray(self.pathfinder.path_to(cell), np.int64).reshape(-1, 2)
        return _assemble(self.costmap, self.escape, tail, int(self.distance[cell]), goal_xy)


UNREACHED = int(np.iinfo(np.int32).max)
"""`SearchTree.distance` of a cell the search did not reach."""


def escape_cells(costmap: Costmap, start: tuple[int, int], escape_limit: float) -> np.ndarray:
    """Cells from `start` to the nearest traversable cell, crossing only non-obstacle cells.

    Unknown cells may be crossed here: the floor under and right next to the base is often unseen by its
    cameras, and the base stands there already. tcod itself only leaves a closed root through an open
    neighbour, so a base two or more cells deep in the inflation needs this escape to move at all.

    Args:
        costmap: the planning grid.
        start: the base's cell, inside the grid and not an obstacle cell.
        escape_limit: the farthest (m, along the escape) a traversable cell may lie.

    Raises:
        UnreachableError: ("start_in_obstacle") no traversable cell within `escape_limit`.
    """
    if costmap.cost[start] > 0:
        return np.asarray([start], np.int64)
    # The search stays in a window around the start: the escape is short, the grid may be large.
    k = int(np.ceil(escape_limit / costmap.grids.cell_size)) + 1
    lo = (max(start[0] - k, 0), max(start[1] - k, 0))
    hi = (min(start[0] + k + 1, costmap.shape[0]), min(start[1] + k + 1, costmap.shape[1]))
    window = ~np.asarray(costmap.grids.obstacle[lo[0] : hi[0], lo[1] : hi[1]], bool)
    pf = tcod.path.Pathfinder(
        tcod.path.SimpleGraph(cost=window.astype(np.int8), cardinal=CARDINAL_COST, diagonal=DIAGONAL_COST)
    )
    local = (start[0] - lo[0], start[1] - lo[1])
    pf.add_root(local)
    pf.resolve()
    dist = np.asarray(pf.distance, np.int64)
    limit_units = escape_limit / costmap.grids.cell_size * CARDINAL_COST
    ok = (costmap.cost[lo[0] : hi[0], lo[1] : hi[1]] > 0) & (dist <= limit_units)
    if not ok.any():
        raise UnreachableError(
            "start_in_obstacle",
            f"the base at cell {start} is within {costmap.inflation_radius:.2f} m of obstacles and no free cell "
            f"lies within {escape_limit:.2f} m of it",
        )
    flat = int(np.argmin(np.where(ok, dist, np.iinfo(np.int64).max)))
    target = np.unravel_index(flat, ok.shape)
    cells = np.asarray(pf.path_to((int(target[0]), int(target[1]))), np.int64).reshape(-1, 2)
    return cells + np.asarray(lo, np.int64)


def _start_cell(costmap: Costmap, start_xy: tuple[float, float]) -> tuple[int, int]:
    cell = costmap.cell_of(start_xy)
    if not costmap.in_bounds(cell):
        raise UnreachableError("start_outside_map", f"the base at {start_xy} lies outside the map {costmap.shape}")
    if costmap.grids.obstacle[cell]:
        raise UnreachableError("start_in_obstacle", f"the base at {start_xy} stands on an obstacle cell {cell}")
    return cell


def _default_escape(costmap: Costmap) -> float:
    # Twice the inflation: a base touching furniture is at most one radius deep in it, plus slack for map noise.
    return 2.0 * costmap.inflation_radius + costmap.grids.cell_size


def _assemble(
    costmap: Costmap, escape: np.ndarray, tail: np.ndarray, cost: int, goal_xy: tuple[float, float] | None
) -> PlannedPath:
    cells = np.concatenate([escape, tail[1:]]) if len(tail) else escape
    waypoints = costmap.world_of(cells[1:]) if len(cells) > 1 else np.zeros((0, 2))
    if goal_xy is not None and len(waypoints):
        waypoints[-1] = goal_xy
    return PlannedPath(cells, waypoints, cost)


def search_from(costmap: Costmap, start_xy: tuple[float, float], escape_limit: float | None = None) -> SearchTree:
    """A Dijkstra search from the base over every traversable cell.

    Args:
        costmap: the planning grid.
        start_xy: the base's world (x, y).
        escape_limit: how far (m) the base may escape the inflation first (default 2 r + one cell).

    Raises:
        UnreachableError: the base lies outside the map or in an obstacle with no free cell nearby.
    """
    start = _start_cell(costmap, start_xy)
    escape = escape_cells(costmap, start, _default_escape(costmap) if escape_limit is None else escape_limit)
    root = (int(escape[-1][0]), int(escape[-1][1]))
    graph = tcod.path.SimpleGraph(cost=costmap.cost, cardinal=CARDINAL_COST, diagonal=DIAGONAL_COST)
    pf = tcod.path.Pathfinder(graph)
    pf.add_root(root)
    pf.resolve()
    return SearchTree(costmap, np.asarray(pf.distance), escape, pf)


def plan_path(
    costmap: Costmap,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    escape_limit: float | None = None,
) -> PlannedPath:
    """The cheapest path from the base to a goal point (A*).

    Args:
        costmap: the planning grid.
        start_xy: the base's world (x, y).
        goal_xy: the goal's world (x, y): a traversable cell, or a frontier cell outside the inflation.
        escape_limit: how far (m) the base may escape the inflation first (default 2 r + one cell).

    Raises:
        UnreachableError: with reason start_outside_map / start_in_obstacle / goal_outside_map /
            goal_in_obstacle / goal_unknown / no_path.
    """
    start = _start_cell(costmap, start_xy)
    goal = costmap.cell_of(goal_xy)
    if not costmap.in_bounds(goal):
        raise UnreachableError("goal_outside_map", f"the goal {goal_xy} lies outside the map {costmap.shape}")
    if costmap.lethal[goal]:
        raise UnreachableError(
            "goal_in_obstacle",
            f"the goal {goal_xy} (cell {goal}) is an obstacle or within {costmap.inflation_radius:.2f} m of one",
        )
    if not costmap.goal_ok(goal):
        raise UnreachableError("goal_unknown", f"the goal {goal_xy} (cell {goal}) is unexplored and not a frontier")
    escape = escape_cells(costmap, start, _default_escape(costmap) if escape_limit is None else escape_limit)
    root = (int(escape[-1][0]), int(escape[-1][1]))
    cost = costmap.cost
    if cost[goal] == 0:
        # A frontier goal is unknown, hence closed: open that one cell so the path may end on it.
        cost = cost.copy()
        cost[goal] = costmap.base_cost
    graph = tcod.path.SimpleGraph(cost=cost, cardinal=CARDINAL_COST, diagonal=DIAGONAL_COST, greed=costmap.base_cost)
    pf = tcod.path.Pathfinder(graph)
    pf.add_root(root)
    pf.resolve(goal)
    reached = int(np.asarray(pf.distance)[goal])
    if reached >= UNREACHED:
        raise UnreachableError(
            "no_path", f"no collision-free path from {start_xy} to {goal_xy} through explored free cells"
        )
    tail = np.asarray(pf.path_to(goal), np.int64).reshape(-1, 2)
    return _assemble(costmap, escape, tail, reached, goal_xy)


__all__ = ["UNREACHED", "PlannedPath", "SearchTree", "UnreachableError", "escape_cells", "plan_path", "search_from"]
