"""The docking point (DREAM Sec. III-B, Eq. docking_goals): where the base stops to manipulate an object.

Candidates are the traversable cells (navigable, outside the inflated obstacles, so never inside furniture)
within d_m of the object's (x, y) whose straight corridor to the object is free in the obstacle map
(`local_free`). The object itself and the furniture it stands on are obstacle cells next to it, so obstacle
cells within `object_radius` of the object are not counted. Among the feasible candidates the one with the
lowest path cost from the base wins, read from one Dijkstra search from the base (not one A* per candidate);
the clearance cost makes that also the candidate with the most room around it for a similar distance. The
docking pose faces the object (yaw = atan2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from drivers.interfaces import Pose2D
from skills.config import NavigationConfig
from skills.navigation.astar import UNREACHED, PlannedPath, UnreachableError, search_from
from skills.navigation.costmap import Costmap
from skills.navigation.footprint import fits_headings
from skills.target import Target


@dataclass(frozen=True)
class DockingPlan:
    """A docking pose and the path there.

    Attributes:
        pose: the base pose at the docking cell's centre, facing the object.
        path: the path from the base (its last waypoint is the docking cell's centre).
        candidates: how many cells satisfied Eq. (docking_goals) (within d_m, corridor free).
    """

    pose: Pose2D
    path: PlannedPath
    candidates: int


def local_free(
    costmap: Costmap,
    cells: np.ndarray,
    target_xy: tuple[float, float],
    object_radius: float,
    sight_height: float | None = None,
) -> np.ndarray:
    """localFree(g, o) of (n, 2) candidate cells: no obstacle cell on the segment from g's centre to o.

    The segment is sampled every half cell, so no cell it crosses is skipped; samples within `object_radius` of
    the object are not checked (they are the object and its support).

    Args:
        costmap: the planning grid (its obstacle map is checked, not the inflation).
        cells: (n, 2) candidate cells.
        target_xy: the object's (x, y).
        object_radius: metres around the object whose obstacle cells are the object's own.
        sight_height: the object's height above the floor (m): an obstacle cell lower than it (the table top under
            it) does not block the line of sight; None: every obstacle cell blocks.
    """
    cells = np.asarray(cells, np.int64).reshape(-1, 2)
    if not len(cells):
        return np.zeros(0, bool)
    grids = costmap.grids
    start = costmap.world_of(cells)
    target = np.asarray(target_xy, np.float64)
    length = np.linalg.norm(target - start, axis=1)
    n = max(int(np.ceil(length.max() / (0.5 * grids.cell_size))) + 1, 2)
    t = np.linspace(0.0, 1.0, n)
    pts = start[:, None, :] + t[None, :, None] * (target - start)[:, None, :]  # (n_cand, n, 2)
    near_object = np.linalg.norm(pts - target, axis=2) <= object_radius
    xyz = np.concatenate([pts, np.full((*pts.shape[:2], 1), grids.floor_height)], axis=2).reshape(-1, 3)
    ij = grids.to_cell(xyz)
    inside = (ij[:, 0] >= 0) & (ij[:, 0] < costmap.shape[0]) & (ij[:, 1] >= 0) & (ij[:, 1] < costmap.shape[1])
    hit = np.zeros(len(ij), bool)
    hit[inside] = grids.obstacle[ij[inside, 0], ij[inside, 1]]
    if sight_height is not None:
        # NaN (an obstacle without a measured height) keeps blocking.
        low = grids.max_height[ij[inside, 0], ij[inside, 1]] <= sight_height
        hit[inside] &= ~low
    blocked = hit.reshape(pts.shape[:2]) & ~near_object
    return ~blocked.any(axis=1)


def facing_fits(costmap: Costmap, cells: np.ndarray, target_xy: tuple[float, float]) -> np.ndarray:
    """(n,) bool: whether the base's footprint fits at each candidate cell when it faces the object (all True on a
    costmap without a footprint table)."""
    cells = np.asarray(cells, np.int64).reshape(-1, 2)
    if costmap.headings_fit is None or not len(cells):
        return np.ones(len(cells), bool)
    centres = costmap.world_of(cells)
    yaw = np.arctan2(target_xy[1] - centres[:, 1], target_xy[0] - centres[:, 0])
    return fits_headings(costmap, centres, yaw)


def plan_docking(
    costmap: Costmap,
    base_xy: tuple[float, float],
    target_xy: tuple[float, float],
    config: NavigationConfig,
    object_radius: float = 0.15,
    turn_clearance: float = 0.0,
    sight_height: float | None = None,
    avoid: Sequence[tuple[float, float]] = (),
    avoid_radius: float = 0.2,
) -> DockingPlan:
    """The docking pose for an object and the path to it.

    Args:
        costmap: the planning grid.
        base_xy: the base's (x, y).
        target_xy: the object's (x, y) (o_t).
        config: `docking_distance` (d_m).
        object_radius: metres around the object whose obstacle cells are its own (see `local_free`).
        turn_clearance: prefer reachable candidates at least this far from obstacles (m), where the rectangular
            base can turn in place for another look; and, on a costmap with a footprint table, candidates where
            the footprint fits facing the object (`facing_fits`) before those where it does not.
        sight_height: the object's height above the floor, for the corridor check (see `local_free`).
        avoid: places where docking went wrong (a turn met furniture the map did not show there); candidates
            within `avoid_radius` (m) of them come only when no other is reachable.

    Raises:
        UnreachableError: no_docking_candidate (no free cell within d_m), no_free_corridor (every candidate's
            corridor is blocked), no_path (no feasible candidate is reachable), or the base's own reasons.
    """
    centres_i, centres_j = np.nonzero(costmap.traversable)
    cells = np.stack([centres_i, centres_j], axis=1)
    centres = costmap.world_of(cells) if len(cells) else np.zeros((0, 2))
    within = np.linalg.norm(centres - np.asarray(target_xy), axis=1) <= config.docking_distance
    cells = cells[within]
    if not len(cells):
        raise UnreachableError(
            "no_docking_candidate",
            f"no free cell within d_m = {config.docking_distance:.2f} m of the object at {target_xy}",
        )
    cells = cells[local_free(costmap, cells, target_xy, object_radius, sight_height)]
    if not len(cells):
        raise UnreachableError(
            "no_free_corridor",
            f"every free cell within {config.docking_distance:.2f} m of the object at {target_xy} has an "
            "obstacle between it and the object",
        )
    tree = search_from(costmap, base_xy)
    dist = tree.distance[cells[:, 0], cells[:, 1]].astype(np.int64)
    if int(dist.min()) >= UNREACHED:
        raise UnreachableError(
            "no_path", f"none of the {len(cells)} docking candidates near {target_xy} is reachable from {base_xy}"
        )
    reached = dist < UNREACHED
    if len(avoid):
        centres = costmap.world_of(cells)
        near = np.zeros(len(cells), bool)
        for xy in avoid:
            near |= np.linalg.norm(centres - np.asarray(xy, np.float64), axis=1) < avoid_radius
        if (reached & ~near).any():
            reached &= ~near
    roomy = costmap.clearance[cells[:, 0], cells[:, 1]] >= turn_clearance
    facing = facing_fits(costmap, cells, target_xy)
    # Best: the base fits there facing the object and can turn for a second look; then: it fits facing the object
    # (the heading profile turns it on the way in); then any reachable candidate.
    for preferred in (reached & roomy & facing, reached & facing, reached & roomy):
        if preferred.any():
            cells, dist = cells[preferred], dist[preferred]
            break
    best = cells[int(np.argmin(dist))]
    cell = (int(best[0]), int(best[1]))
    path = tree.path_to(cell)
    x, y = (float(v) for v in costmap.world_of(best)[0])
    pose = Pose2D(x, y, math.atan2(target_xy[1] - y, target_xy[0] - x))
    return DockingPlan(pose, path, len(cells))


CORRIDOR_SLACK_M = 0.1
"""Added to `object_radius` in the docking corridor check: the localized centre is a few centimetres off, and the
object's voxels smear by a cell or two, so the obstacle cells right around it are its own."""

BAD_DOCK_RADIUS_M = 0.4
"""Docking cells this close to a place where the turn to face the target met furniture come last: 0.2 m picked a
cell beside the same table edge, whose turn met it again (S2, measured)."""

DOCKING_MARGIN_M = 0.1
"""A docking point this much nearer than d_m is preferred: the margin for a target localized a little off."""

TURN_CLEARANCE_M = 0.45
"""A docking cell this far from obstacles lets the 0.74 x 0.50 m base turn in place (its circumscribed radius)."""


def docking_path(
    costmap: Costmap,
    base_xy: tuple[float, float],
    target: Target,
    config: NavigationConfig,
    bad_docks: Sequence[tuple[float, float]] = (),
) -> np.ndarray:
    """The path to Navigate's docking point: one within `DOCKING_MARGIN_M` less than d_m first, so that a target
    localized a little off still ends within the arrival distance, else one within d_m, else (our addition:
    chairs round a table can leave no cell within d_m) one within `DOCKING_MARGIN_M` less than the arrival
    distance, which the paper's criterion still accepts.

    A docking point away from the places where the turn to face the target met furniture (`bad_docks`) wins
    over a nearer radius.

    Raises:
        UnreachableError: no docking point within any of those (see `plan_docking`).
    """
    radius = config.object_radius + CORRIDOR_SLACK_M
    tight = replace(config, docking_distance=config.docking_distance - DOCKING_MARGIN_M)
    loose = replace(config, docking_distance=config.arrival_distance - DOCKING_MARGIN_M)
    tries = [tight, config] + ([loose] if loose.docking_distance > config.docking_distance else [])
    first: np.ndarray | None = None
    error: UnreachableError | None = None
    for cfg in tries:
        try:
            plan = plan_docking(
                costmap,
                base_xy,
                target.xy,
                cfg,
                radius,
                turn_clearance=TURN_CLEARANCE_M,
                sight_height=target.position[2] - costmap.grids.floor_height,
                avoid=bad_docks,
                avoid_radius=BAD_DOCK_RADIUS_M,
            )
        except UnreachableError as failed:
            error = failed
            continue
        dock = (plan.pose.x, plan.pose.y)
        if not any(math.dist(dock, bad) < BAD_DOCK_RADIUS_M for bad in bad_docks):
            return plan.path.waypoints
        # Every cell this near lies where a turn met furniture: a wider radius may hold another place.
        first = plan.path.waypoints if first is None else first
    if first is not None:
        return first
    assert error is not None
    raise error


def within_reach(
    costmap: Costmap, base_xy: tuple[float, float], target: Target, config: NavigationConfig, seen_here: bool
) -> bool:
    """Whether the base already stands within the arrival distance of the target with a free line of sight, so
    that looking from there can meet the paper's criterion although the map shows no docking cell (the
    furniture's edge smeared by a cell or two of drift hides the ring within d_m). The line of sight is free on
    the map, or `seen_here`: the target was verified in a frame the camera took from about there, and the
    detection itself shows the sight line (the map's smeared edge between them does not: S2 #0 of the benchmark
    gave up 0.9 m from the hamburger it had just verified). This is the last resort once no docking point and
    no approach is left, so the whole arrival distance counts (no `DOCKING_MARGIN_M`): the final look decides
    (S2 #0 gave up again 0.96 m from the hamburger, 0.98 m in truth).
    """
    if target.distance_xy(base_xy) > config.arrival_distance:
        return False
    if seen_here:
        return True
    cell = np.asarray([costmap.cell_of(base_xy)])
    sight = target.position[2] - costmap.grids.floor_height
    radius = config.object_radius + CORRIDOR_SLACK_M
    return bool(local_free(costmap, cell, target.xy, radius, sight)[0])


__all__ = [
    "BAD_DOCK_RADIUS_M",
    "CORRIDOR_SLACK_M",
    "DOCKING_MARGIN_M",
    "TURN_CLEARANCE_M",
    "DockingPlan",
    "docking_path",
    "facing_fits",
    "local_free",
    "plan_docking",
    "within_reach",
]
