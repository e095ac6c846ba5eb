"""Exploration goals (DREAM Sec. III-B, Eq. explore_goals): frontier cells ranked by the exploration score.

The score map is w * V_T + (1 - w) * V_S (recency and semantic similarity, from `memory.maps2d.Maps2D`),
w = `NavigationConfig.recency_weight`. A frontier cell is unobserved by definition: no voxel of it has a last-seen
time, so T* is unbounded and its V_T is 1, the same for every frontier; its V_S is the highest of the observed cells
within `score_radius` of it (a frontier bordering a promising region ranks high). Only frontier cells the base can
reach count (one Dijkstra from the base; a frontier cell is reached through its best traversable 8-neighbour), and
those outside the inflated obstacles (the base must be able to stand there). Cells at least d_e from the base come
first (the set F_t); when there are none, every reachable frontier is a candidate (G_t).

Candidates are ranked by their score less `distance_weight` per metre of path to them (our addition to the
paper's ranking): V_S is flat for a query unlike anything yet seen, so the scores of frontiers across the map
differ by hundredths, and ranking by score alone sends the base to and fro across the room for nothing. A
distinctly better score still wins over a few metres. (An earlier version gave a frontier the V_T of the observed
cells next to it: the frontier just opened by a look around then bordered fresh cells and every older frontier
outranked it by up to w, which is worth 15 m of path; on S3 the base criss-crossed one quarter of the room for
five minutes.)

V_T proper ranks observed places: `revisit_goals`, for when no frontier is left (our addition), scores each free
cell by the share of the observed cells within a view radius unseen for long, mixed with the best V_S there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.ndimage import label, maximum_filter

from memory.maps2d import GridMaps
from skills.config import NavigationConfig
from skills.navigation.astar import UNREACHED, SearchTree, UnreachableError, search_from
from skills.navigation.costmap import CARDINAL_COST, DIAGONAL_COST, Costmap
from skills.navigation.gain import gain_rate, visible_unknown
from skills.navigation.planner import padded

MIN_FRONTIER_RUN = 10
"""Frontier cells count in 8-connected runs of at least this many (0.5 m of frontier at 5 cm cells)."""

VIEW_RADIUS = 1.5
"""Metres around a revisit goal whose staleness it is scored by: what a look around from there sees well (table
tops within about 1.5 m at the look's 15-40° camera pitch)."""

MIN_STALE = 0.2
"""The share of the observed cells within `VIEW_RADIUS` of a revisit goal that must be stale for it to count (a
staleness of 0.5 or more, `stale_counts`: for V_T with `newest`, σ(β_T (T − μ_T)) ≥ 0.5, unseen for μ_T, 30 s
with the default memory parameters)."""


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
        beyond: for a known cell on the way to a frontier the map does not connect yet (`unreached_frontiers`),
            that frontier's (x, y); None for a goal that is itself the place to look from.
        revisit: a known place to look again from (`revisit_goals`), not a frontier cell.
        gain: for a frontier ranked by its gain (`NavigationConfig.frontier_gain`), the unknown floor a look from
            it would see (m², `skills.navigation.gain.visible_unknown`); 0 otherwise.
    """

    cell: tuple[int, int]
    xy: tuple[float, float]
    score: float
    path_cost: int
    far: bool
    path_m: float = 0.0
    value: float = 0.0
    beyond: tuple[float, float] | None = None
    revisit: bool = False
    gain: float = 0.0

    @property
    def approach(self) -> bool:
        """Whether the goal only leads towards an unreached frontier (`beyond`)."""
        return self.beyond is not None


def frontier_scores(
    costmap: Costmap, recency: np.ndarray, semantic: np.ndarray, weight: float, score_radius: float
) -> np.ndarray:
    """(ni, nj) exploration score of every cell: w V_T + (1 - w) V_S, where an unobserved cell's V_T is 1 (never
    seen) and its V_S the best within `score_radius` (see the module's docstring); read at frontier cells.

    Args:
        costmap: the planning grid (for the shape and cell size).
        recency: V_T per cell (NaN where unobserved).
        semantic: V_S per cell (NaN where unobserved).
        weight: w, the weight of V_T.
        score_radius: metres around a cell whose observed V_S it takes.

    Raises:
        ValueError: a map's shape differs from the grid's, or `weight` is outside [0, 1].
    """
    _check(costmap, recency, semantic, weight)
    never_seen = np.nan_to_num(recency, nan=1.0)
    return weight * never_seen + (1.0 - weight) * _best_within(costmap, np.nan_to_num(semantic, nan=0.0), score_radius)


def disc_counts(costmap: Costmap, mask: np.ndarray, radius: float) -> np.ndarray:
    """(ni, nj): for every cell, how many cells of `mask` lie within `radius` (m) of it."""
    disc = view_disc(costmap, radius).astype(np.float32)
    # OpenCV filters with a large kernel through the DFT: 15 ms on 240 x 280 with a 1.5 m disc, scipy's direct
    # convolution 325 ms (measured here). The disc is symmetric, so correlation is convolution. The DFT leaves
    # rounding noise of about 1e-4 where the true count is 0: counts are rounded.
    return np.rint(cv2.filter2D(np.asarray(mask, np.float32), -1, disc, borderType=cv2.BORDER_CONSTANT))


def stale_counts(costmap: Costmap, staleness: np.ndarray, radius: float, level: float) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, how many observed cells lie within `radius` of it, and how many of those are stale (`level`).

    Raises:
        ValueError: the map's shape differs from the grid's.
    """
    if staleness.shape != costmap.shape:
        raise ValueError(f"the staleness map {staleness.shape} must have the grid's shape {costmap.shape}")
    observed = ~np.isnan(staleness)
    stale = observed & (np.nan_to_num(staleness, nan=0.0) >= level)
    return disc_counts(costmap, observed, radius), disc_counts(costmap, stale, radius)


def look_points(
    grids: GridMaps,
    base_xy: tuple[float, float],
    ring: tuple[float, float],
    staleness: np.ndarray | None = None,
) -> np.ndarray:
    """(k, 2) floor points from `ring[0]` to `ring[1]` metres around the base that a look there should see: the
    unknown cells (the grid grown with unknown cells around the base, which may stand near its edge) and, with
    `staleness`, the cells worth seeing again (a moved target may be there now).

    Args:
        grids: the memory's 2D maps.
        base_xy: the base's (x, y).
        ring: the inner radius (the floor hidden under the camera) and the look's range (m).
        staleness: per cell of `grids`, 1 where worth seeing again, 0 or NaN where not (e.g.
            `close_views.search_staleness`).
    """
    near, far = ring
    grown = padded(grids, np.array([base_xy]), far)
    unknown = np.argwhere(np.asarray(grown.unknown, bool))
    points = [grown.to_world(unknown)[:, :2]] if len(unknown) else []
    if staleness is not None:
        stale = np.argwhere(np.nan_to_num(staleness, nan=0.0) > 0.5)
        if len(stale):
            points.append(grids.to_world(stale)[:, :2])
    if not points:
        return np.zeros((0, 2))
    xy = np.concatenate(points)
    r = np.linalg.norm(xy - np.asarray(base_xy, np.float64), axis=1)
    return np.asarray(xy[(r >= near) & (r <= far)])


def known_share(grids: GridMaps, xy: tuple[float, float], ring: tuple[float, float]) -> float:
    """The share of the cells from `ring[0]` to `ring[1]` metres around `xy` that `grids` knows (not unknown;
    cells outside the grid count as unknown): how much of the floor a look from there would see is mapped."""
    centre = grids.to_cell(np.array([[xy[0], xy[1], grids.floor_height]]))[0]
    k = math.ceil(ring[1] / grids.cell_size)
    di, dj = np.mgrid[-k : k + 1, -k : k + 1]
    r = np.hypot(di, dj) * grids.cell_size
    band = (r <= ring[1]) & (r >= ring[0])
    ii, jj = centre[0] + di[band], centre[1] + dj[band]
    inside = (ii >= 0) & (ii < grids.shape[0]) & (jj >= 0) & (jj < grids.shape[1])
    known = ~np.asarray(grids.unknown, bool)[ii[inside], jj[inside]]
    return float(known.sum()) / max(int(band.sum()), 1)


def _check(costmap: Costmap, recency: np.ndarray, semantic: np.ndarray, weight: float) -> None:
    if recency.shape != costmap.shape or semantic.shape != costmap.shape:
        raise ValueError(f"V_T {recency.shape} and V_S {semantic.shape} must have the grid's shape {costmap.shape}")
    if not 0.0 <= weight <= 1.0:
        raise ValueError(f"recency_weight must lie in [0, 1], got {weight}")


def _best_within(costmap: Costmap, values: np.ndarray, radius: float) -> np.ndarray:
    """The maximum of `values` over the disc of `radius` (m) around each cell."""
    return np.asarray(maximum_filter(values, footprint=view_disc(costmap, radius), mode="constant"))


def view_disc(costmap: Costmap, radius: float) -> np.ndarray:
    """The cells within `radius` (m) of a cell, as a (2k + 1, 2k + 1) bool footprint."""
    k = int(np.ceil(radius / costmap.grids.cell_size))
    di, dj = np.mgrid[-k : k + 1, -k : k + 1]
    return np.asarray(np.hypot(di, dj) * costmap.grids.cell_size <= radius + 1e-9)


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
    min_run: int = MIN_FRONTIER_RUN,
    search: SearchTree | None = None,
) -> list[FrontierGoal]:
    """The exploration goal candidates, best first (Eq. explore_goals).

    Args:
        costmap: the planning grid.
        base_xy: the base's (x, y) (p_t).
        recency: V_T per cell.
        semantic: V_S per cell (of the current query).
        config: `min_goal_distance` (d_e), `recency_weight` (w) and `distance_weight`.
        score_radius: see `frontier_scores`.
        min_run: frontier cells count only in 8-connected runs of at least this many cells.
        search: the search tree from the base on `costmap` when the caller has it (`search_from`).

    Raises:
        UnreachableError: ("no_frontier") the map has no reachable frontier cell outside the inflation, or the
            base's own reasons (outside the map, in an obstacle).
        ValueError: the score maps do not match the grid.
    """
    scores = frontier_scores(costmap, recency, semantic, config.recency_weight, score_radius)
    # Frontier specks (a few unknown cells behind a chair's leg, floor points that depth noise put beyond a wall)
    # hold nothing to find and cost a drive and a look each: a goal lies on a run of at least `min_run` cells.
    frontier = _runs_of(np.asarray(costmap.grids.frontier, bool), min_run) & ~costmap.lethal
    if not frontier.any():
        raise UnreachableError(
            "no_frontier", f"the map has no frontier run of {min_run} cells or more outside the inflated obstacles"
        )
    tree = search if search is not None else search_from(costmap, base_xy)
    costs = _frontier_costs(tree, frontier)
    reached = costs < UNREACHED
    if not reached.any():
        raise UnreachableError(
            "no_frontier", f"none of the {int(frontier.sum())} frontier cells is reachable from {base_xy}"
        )
    return _ranked(costmap, base_xy, _roomy_first(costmap, reached), costs, scores, config)


def unreached_frontiers(
    costmap: Costmap,
    base_xy: tuple[float, float],
    min_cells: int = MIN_FRONTIER_RUN,
    search: SearchTree | None = None,
) -> np.ndarray:
    """(k, 2): the world (x, y) of the frontier cells the base cannot reach on this grid (a doorway that drift
    closed on the map, a frontier seen across a room through furniture), in connected runs of at least
    `min_cells` cells: the few cells that depth noise puts behind a wall are not worth heading for. `search` is
    the search tree from the base on `costmap` when the caller has it (`search_from`).

    Raises:
        UnreachableError: the base's own reasons (outside the map, in an obstacle).
    """
    frontier = np.asarray(costmap.grids.frontier, bool)
    tree = search if search is not None else search_from(costmap, base_xy)
    costs = _frontier_costs(tree, frontier & ~costmap.lethal)
    unreached = _runs_of(frontier & ~(costs < UNREACHED), min_cells)
    return costmap.world_of(np.argwhere(unreached)) if unreached.any() else np.zeros((0, 2))


def _runs_of(mask: np.ndarray, min_cells: int) -> np.ndarray:
    """The cells of `mask` in 8-connected runs of at least `min_cells` cells."""
    labels, count = label(mask, structure=np.ones((3, 3), bool))
    if not count:
        return np.zeros_like(mask, bool)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    return np.asarray(sizes[labels] >= min_cells)


def _roomy_first(costmap: Costmap, reached: np.ndarray) -> np.ndarray:
    """The reached candidate cells where the base can turn (outside the margin) when there are any, else all of
    them: arriving head first next to a table would put the base's front corners into it, but a frontier in a
    doorway is better than none."""
    roomy = reached & (costmap.clearance > costmap.inflation_radius + costmap.margin)
    return np.argwhere(roomy if roomy.any() else reached)


def _ranked(
    costmap: Costmap,
    base_xy: tuple[float, float],
    cells: np.ndarray,
    costs: np.ndarray,
    scores: np.ndarray,
    config: NavigationConfig,
    revisit: bool = False,
) -> list[FrontierGoal]:
    """The reached candidate `cells` as goals, best value first: those at least d_e from the base when there are
    any (F_t), else all (G_t), ranked by score less `distance_weight` per metre of path; with `frontier_gain`
    (frontiers only), by score times the unknown floor a look from there would see per second of getting there
    and looking (`skills.navigation.gain`)."""
    xy = costmap.world_of(cells)
    far = np.linalg.norm(xy - np.asarray(base_xy, np.float64), axis=1) >= config.min_goal_distance
    keep = far if far.any() else np.ones(len(cells), bool)
    cells, xy, far = cells[keep], xy[keep], far[keep]
    cell_scores = scores[cells[:, 0], cells[:, 1]]
    cell_costs = costs[cells[:, 0], cells[:, 1]]
    path_m = cell_costs / float(CARDINAL_COST * costmap.base_cost) * costmap.grids.cell_size
    gains = np.zeros(len(cells))
    if config.frontier_gain and not revisit:
        gains = visible_unknown(costmap, cells)
        values = cell_scores * gain_rate(gains, path_m)
    else:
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
            revisit=revisit,
            gain=float(gains[k]),
        )
        for k in order
    ]


def revisit_goals(
    costmap: Costmap,
    base_xy: tuple[float, float],
    staleness: np.ndarray,
    semantic: np.ndarray,
    config: NavigationConfig,
    view_radius: float = VIEW_RADIUS,
    min_stale: float = MIN_STALE,
    search: SearchTree | None = None,
    min_stale_cells: int = 0,
) -> list[FrontierGoal]:
    """Places to look again from when no frontier is left (our addition to the paper's exploration): reachable
    free cells scored by w F + (1 - w) V_S, F the share of the observed cells within `view_radius` that have gone
    unseen for long (`stale_counts` of the staleness map: `memory.maps2d.Maps2D.recency` with ``newest``, how
    long since anything in a cell was seen) and V_S the best semantic value there, ranked as frontier goals are
    (d_e first, less `distance_weight` per metre of path).

    A target the human moved onto furniture the robot mapped earlier is on no frontier; looking again where the
    memory is oldest finds it, and each look makes that place fresh, so the next goal is elsewhere.

    Args:
        costmap: the planning grid.
        base_xy: the base's (x, y).
        staleness: V per cell (NaN where unobserved).
        semantic: V_S per cell (of the current query).
        config: `recency_weight` (w), `min_goal_distance` (d_e), `distance_weight`.
        view_radius: metres around a goal that a look from there sees well.
        min_stale: goals with a smaller stale share F are left out (looking again there would show little).
        search: the search tree from the base on `costmap` when the caller has it (`search_from`).
        min_stale_cells: goals with fewer stale cells than this in view are left out too (a staleness map of a
            few cells, such as the support cells of `memory.maps2d.GridMaps.support`, gives a speck a full share).

    Raises:
        UnreachableError: ("nothing_stale") no reachable cell has enough stale cells in view, or the base's own
            reasons (outside the map, in an obstacle).
        ValueError: the score maps do not match the grid.
    """
    _check(costmap, staleness, semantic, config.recency_weight)
    seen, old = stale_counts(costmap, staleness, view_radius, 0.5)
    # A share, not the stalest cell, so that a few cells no camera pose can see again (behind a table's legs) do
    # not call the base back for ever.
    share = np.clip(np.where(seen > 0.5, old / np.maximum(seen, 1.0), 0.0), 0.0, 1.0)
    best_semantic = _best_within(costmap, np.nan_to_num(semantic, nan=0.0), view_radius)
    scores = config.recency_weight * share + (1.0 - config.recency_weight) * best_semantic
    free = np.asarray(costmap.grids.navigable, bool) & ~costmap.lethal
    tree = search if search is not None else search_from(costmap, base_xy)
    costs = np.where(free, tree.distance.astype(np.int64), UNREACHED)
    reached = (costs < UNREACHED) & (share >= min_stale) & (old >= min_stale_cells)
    if not reached.any():
        raise UnreachableError(
            "nothing_stale", f"no reachable place sees {min_stale:.0%} of its surroundings unseen for long"
        )
    return _ranked(costmap, base_xy, _roomy_first(costmap, reached), costs, scores, config, revisit=True)


__all__ = [
    "MIN_STALE",
    "VIEW_RADIUS",
    "FrontierGoal",
    "disc_counts",
    "explore_goals",
    "frontier_scores",
    "known_share",
    "look_points",
    "revisit_goals",
    "stale_counts",
    "unreached_frontiers",
    "view_disc",
]
