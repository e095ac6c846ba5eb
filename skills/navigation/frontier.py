"""Exploration goals (DREAM Sec. III-B, Eq. explore_goals): frontier cells ranked by the exploration score.

The score map is w * V_T + (1 - w) * V_S (recency and semantic similarity, from `memory.maps2d.Maps2D`),
w = `NavigationConfig.recency_weight`. V_T and V_S live on observed cells and a frontier cell is unobserved by
definition, so a frontier takes the highest score of the observed cells within `score_radius` of it: a frontier
bordering a stale or promising region ranks high. Only frontier cells the base can reach count (one Dijkstra
from the base; a frontier cell is reached through its best traversable 8-neighbour), and those outside the
inflated obstacles (the base must be able to stand there). Cells at least d_e from the base come first
(the set F_t); when there are none, every reachable frontier is a candidate (G_t).

Candidates are ranked by their score less `distance_weight` per metre of path to them (our addition to the
paper's ranking): V_T saturates within a minute and V_S is flat for a query unlike anything yet seen, so the
scores of frontiers across the map differ by hundredths, and ranking by score alone sends the base to and fro
across the room for nothing (measured on S3: goals 6 m apart chosen on 0.001 differences). A distinctly better
score still wins over a few metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter

from skills.config import NavigationConfig
from skills.navigation.astar import UNREACHED, SearchTree, UnreachableError, search_from
from skills.navigation.costmap import CARDINAL_COST, DIAGONAL_COST, Costmap


@dataclass(frozen=True)
class FrontierGoal:
    """One exploration goal.

    Attributes:
        cell: its [i, j] grid cell.
        xy: the world (x, y) of the cell's centre.
        score: its exploration score in [0, 1].
        path_cost: the search cost from the base (tcod units; lower is closer).
        far: whether it lies at least d_e from the base (in F_t).
        path_m: that cost in metres of free floor (a clearance-weighted path length).
        value: the ranking value, `score - distance_weight * path_m`.
    """

    cell: tuple[int, int]
    xy: tuple[float, float]
    score: float
    path_cost: int
    far: bool
    path_m: float = 0.0
    value: float = 0.0


def frontier_scores(
    costmap: Costmap, recency: np.ndarray, semantic: np.ndarray, weight: float, score_radius: float
) -> np.ndarray:
    """(ni, nj) exploration score of every cell: the best w V_T + (1 - w) V_S within `score_radius`.

    Args:
        costmap: the planning grid (for the shape and cell size).
        recency: V_T per cell (NaN where unobserved).
        semantic: V_S per cell (NaN where unobserved).
        weight: w, the weight of V_T.
        score_radius: metres around a cell whose observed scores it takes.

    Raises:
        ValueError: a map's shape differs from the grid's, or `weight` is outside [0, 1].
    """
    if recency.shape != costmap.shape or semantic.shape != costmap.shape:
        raise ValueError(f"V_T {recency.shape} and V_S {semantic.shape} must have the grid's shape {costmap.shape}")
    if not 0.0 <= weight <= 1.0:
        raise ValueError(f"recency_weight must lie in [0, 1], got {weight}")
    combined = weight * np.nan_to_num(recency, nan=0.0) + (1.0 - weight) * np.nan_to_num(semantic, nan=0.0)
    observed = ~(np.isnan(recency) & np.isnan(semantic))
    k = int(np.ceil(score_radius / costmap.grids.cell_size))
    return np.asarray(maximum_filter(np.where(observed, combined, 0.0), size=2 * k + 1, mode="constant"))


def _frontier_costs(tree: SearchTree, frontier: np.ndarray) -> np.ndarray:
    """Search cost of stepping from the best reached 8-neighbour onto each frontier cell (UNREACHED: none)."""
    dist = tree.distance.astype(np.int64)
    best = np.full(dist.shape, np.iinfo(np.int64).max)
    padded = np.pad(dist, 1, constant_values=UNREACHED)
    ni, nj = dist.shape
    step_cost = tree.costmap.base_cost
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di == 0 and dj == 0:
                continue
            neighbour = padded[1 + di : 1 + di + ni, 1 + dj : 1 + dj + nj]
            edge = (DIAGONAL_COST if di and dj else CARDINAL_COST) * step_cost
            via = np.where(neighbour < UNREACHED, neighbour + edge, np.iinfo(np.int64).max)
            best = np.minimum(best, via)
    return np.where(frontier & (best < np.iinfo(np.int64).max), best, UNREACHED)


def explore_goals(
    costmap: Costmap,
    base_xy: tuple[float, float],
    recency: np.ndarray,
    semantic: np.ndarray,
    config: NavigationConfig,
    score_radius: float = 0.3,
) -> list[FrontierGoal]:
    """The exploration goal candidates, best first (Eq. explore_goals).

    Args:
        costmap: the planning grid.
        base_xy: the base's (x, y) (p_t).
        recency: V_T per cell.
        semantic: V_S per cell (of the current query).
        config: `min_goal_distance` (d_e), `recency_weight` (w) and `distance_weight`.
        score_radius: see `frontier_scores`.

    Raises:
        UnreachableError: ("no_frontier") the map has no reachable frontier cell outside the inflation, or the
            base's own reasons (outside the map, in an obstacle).
        ValueError: the score maps do not match the grid.
    """
    scores = frontier_scores(costmap, recency, semantic, config.recency_weight, score_radius)
    frontier = np.asarray(costmap.grids.frontier, bool) & ~costmap.lethal
    # A goal where the base can turn (outside the margin) whenever there is one: arriving head first next to a
    # table would put the base's front corners into it.
    roomy = frontier & (costmap.clearance > costmap.inflation_radius + costmap.margin)
    if roomy.any():
        frontier = roomy
    if not frontier.any():
        raise UnreachableError("no_frontier", "the map has no frontier cell outside the inflated obstacles")
    tree = search_from(costmap, base_xy)
    costs = _frontier_costs(tree, frontier)
    cells = np.argwhere(costs < UNREACHED)
    if not len(cells):
        raise UnreachableError(
            "no_frontier", f"none of the {int(frontier.sum())} frontier cells is reachable from {base_xy}"
        )
    xy = costmap.world_of(cells)
    far = np.linalg.norm(xy - np.asarray(base_xy, np.float64), axis=1) >= config.min_goal_distance
    keep = far if far.any() else np.ones(len(cells), bool)
    cells, xy, far = cells[keep], xy[keep], far[keep]
    cell_scores = scores[cells[:, 0], cells[:, 1]]
    cell_costs = costs[cells[:, 0], cells[:, 1]]
    path_m = cell_costs / float(CARDINAL_COST * costmap.base_cost) * costmap.grids.cell_size
    values = cell_scores - config.distance_weight * path_m
    # Best value first; among equal values the nearer frontier.
    order = np.lexsort((cell_costs, -values))
    return [
        FrontierGoal(
            (int(cells[k, 0]), int(cells[k, 1])),
            (float(xy[k, 0]), float(xy[k, 1])),
            float(cell_scores[k]),
            int(cell_costs[k]),
            bool(far[k]),
            float(path_m[k]),
            float(values[k]),
        )
        for k in order
    ]


__all__ = ["FrontierGoal", "explore_goals", "frontier_scores"]
