"""Grid planning for the navigation skills: costmap, A*, docking points, frontier goals, receding horizon.

Every map here is a small synthetic `GridMaps` (0.1 m cells, cell [i, j] centred at x = (i + 0.5) / 10,
y = (j + 0.5) / 10), so each test states its scene in a few lines and runs in milliseconds.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import replace

import numpy as np
import pytest

from memory.maps2d import GridMaps
from skills.config import NavigationConfig
from skills.navigation import (
    UnreachableError,
    build_costmap,
    explore_goals,
    path_length,
    plan_docking,
    plan_path,
    revisit_goals,
    truncate_path,
)
from skills.navigation.close_views import CloseViews, search_staleness
from skills.navigation.costmap import Costmap
from skills.navigation.docking import local_free
from skills.navigation.frontier import FrontierGoal, known_share, unreached_frontiers
from skills.navigation.planner import cleared_under, trail_corridor
from skills.navigation.search import ranked_by_gain

CELL = 0.1
HALF_WIDTH = 0.25  # the Ranger Mini's 0.50 m width; with the 0.05 m margin r = 0.30 m


def make_grids(obstacle: np.ndarray, unknown: np.ndarray | None = None) -> GridMaps:
    """A GridMaps whose known non-obstacle cells are navigable and whose frontier borders them."""
    return GridMaps.from_obstacles(obstacle, CELL, unknown)


def costmap_of(obstacle: np.ndarray, unknown: np.ndarray | None = None, clearance_weight: int = 40) -> Costmap:
    grids = make_grids(obstacle, unknown)
    return build_costmap(grids, half_width=HALF_WIDTH, footprint_margin=0.05, clearance_weight=clearance_weight)


def clearance_along(costmap: Costmap, points: np.ndarray) -> float:
    """The smallest distance (m) from any of the (n, 2) points to an obstacle cell's centre."""
    obstacles = costmap.world_of(np.argwhere(costmap.grids.obstacle))
    return float(np.min(np.linalg.norm(points[:, None, :] - obstacles[None, :, :], axis=2)))


def segment(a: tuple[float, float], b: tuple[float, float], n: int = 200) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.asarray(a) + t * (np.asarray(b) - np.asarray(a))


def test_the_path_goes_around_a_wall_through_its_gap() -> None:
    obstacle = np.zeros((40, 40), bool)
    obstacle[20, :30] = True  # a wall along y at x = 2.05, open for y > 3.0
    costmap = costmap_of(obstacle)
    path = plan_path(costmap, (0.5, 0.5), (3.5, 0.5))

    assert np.allclose(path.waypoints[-1], (3.5, 0.5))
    assert all(costmap.traversable[i, j] for i, j in path.cells)
    crossing = path.cells[path.cells[:, 0] == 20]
    assert len(crossing) and crossing[:, 1].min() >= 30 + 3  # through the gap, a radius off the wall's end
    assert path_length(path.waypoints, (0.5, 0.5)) > 2 * 2.5  # up to the gap and back down
    steps = np.abs(np.diff(path.cells, axis=0))
    assert steps.max() == 1  # 8-connected, no jumps


def test_the_path_keeps_clear_of_a_pillar_when_the_room_allows_it() -> None:
    obstacle = np.zeros((60, 60), bool)
    obstacle[[0, -1], :] = obstacle[:, [0, -1]] = True  # the room's walls
    obstacle[28:33, 20:25] = True  # a 0.5 m pillar whose top edge is 0.5 m below the straight line
    start, goal = (1.0, 3.0), (5.0, 3.0)
    costmap = costmap_of(obstacle)
    assert costmap.traversable[costmap.cell_of((3.05, 3.0))]  # the shortcut is open: this is about clearance
    path = plan_path(costmap, start, goal)
    straight = clearance_along(costmap, segment(start, goal))
    planned = clearance_along(costmap, np.vstack([np.asarray(start), path.waypoints]))
    assert planned >= straight + CELL

    flat = costmap_of(obstacle, clearance_weight=0)  # without the clearance cost the shortcut is cheapest
    assert clearance_along(flat, plan_path(flat, start, goal).waypoints) < planned


def test_a_passage_the_base_clears_by_centimetres_stays_open_and_paths_keep_the_margin_elsewhere() -> None:
    obstacle = np.zeros((40, 40), bool)
    obstacle[20, :] = True
    obstacle[20, 4:10] = False  # a wall at x = 2.05 with a 0.6 m gap in y: the 0.5 m wide base fits
    costmap = build_costmap(make_grids(obstacle), half_width=HALF_WIDTH, footprint_margin=0.2)  # the default
    path = plan_path(costmap, (1.0, 0.7), (3.0, 0.7))
    through = [int(j) for i, j in path.cells if i == 20]
    assert through and all(4 <= j < 10 for j in through)
    # cells within the margin (r < d <= r + 0.2 m) are free but dear, so the open room keeps them out of paths
    assert costmap.cost[costmap.cell_of((1.75, 2.0))] > 10 * costmap.base_cost
    assert not costmap.lethal[costmap.cell_of((1.75, 2.0))]


def test_a_corridor_narrower_than_the_base_is_unreachable_and_says_why() -> None:
    obstacle = np.zeros((40, 40), bool)
    obstacle[20, :] = True
    obstacle[20, 18:22] = False  # a 0.4 m gap: the 0.6 m wide inflated base does not fit
    costmap = costmap_of(obstacle)
    with pytest.raises(UnreachableError) as err:
        plan_path(costmap, (0.5, 2.0), (3.5, 2.0))
    assert err.value.reason == "no_path"
    assert "no collision-free path" in str(err.value)

    with pytest.raises(UnreachableError) as err:
        plan_path(costmap, (0.5, 2.0), (2.05, 0.5))
    assert err.value.reason == "goal_in_obstacle"
    with pytest.raises(UnreachableError) as err:
        plan_path(costmap, (9.0, 2.0), (0.5, 0.5))
    assert err.value.reason == "start_outside_map"


def test_the_trail_the_base_drove_in_by_stays_open_where_a_smeared_map_closed_it() -> None:
    # The same 0.4 m gap, but the base's own trail runs through it (it drove in that way: the gap on the map is
    # narrower than the one it passed, smeared by drift). Its cells are passable at the margin's highest cost, so
    # the way out exists and is taken only because it must be.
    obstacle = np.zeros((40, 40), bool)
    obstacle[20, :] = True
    obstacle[20, 18:22] = False
    trail = np.array([[0.5, 2.0], [1.0, 2.0], [1.5, 2.0], [2.0, 2.0], [2.5, 2.0], [3.0, 2.0]])
    grids = make_grids(obstacle)
    corridor = trail_corridor(grids, trail)
    assert corridor[5:31, 20].all() and corridor.sum() == 26  # one line of cells from the first point to the last
    costmap = build_costmap(grids, half_width=HALF_WIDTH, footprint_margin=0.05, passable=corridor)
    path = plan_path(costmap, (3.5, 2.0), (0.5, 2.0))
    crossing = [tuple(c) for c in path.cells if c[0] == 20]
    assert crossing and all(corridor[c] for c in crossing)
    assert costmap.cost[20, 20] > costmap.cost[5, 5]  # the dearest free cost: the trail is a last resort

    # Points farther apart than MAX_TRAIL_GAP_M are not joined (the way between them is not known), and the
    # trail never opens an obstacle cell.
    far = trail_corridor(grids, np.array([[0.5, 2.0], [3.0, 2.0]]))
    assert not far.any()
    walled = obstacle.copy()
    walled[20, 20] = True
    costmap = build_costmap(
        make_grids(walled), half_width=HALF_WIDTH, footprint_margin=0.05, passable=trail_corridor(grids, trail)
    )
    assert costmap.lethal[20, 20]


def test_a_start_inside_the_inflation_escapes_to_the_nearest_free_cell_first() -> None:
    obstacle = np.zeros((40, 40), bool)
    obstacle[:, 20] = True  # a sideboard along x at y = 2.05
    costmap = costmap_of(obstacle)
    start = (1.05, 1.95)  # 0.1 m from it: two cells deep in r = 0.25 m, every neighbour closed as well
    assert costmap.lethal[costmap.cell_of(start)] and costmap.lethal[costmap.cell_of((1.05, 1.85))]
    path = plan_path(costmap, start, (3.0, 0.5))

    first_free = next(k for k, (i, j) in enumerate(path.cells) if costmap.traversable[i, j])
    assert first_free == 2  # straight away from the sideboard to the first free cell, not across the room
    assert all(costmap.traversable[i, j] for i, j in path.cells[first_free:])
    assert np.allclose(path.waypoints[-1], (3.0, 0.5))

    with pytest.raises(UnreachableError) as err:
        plan_path(costmap, (1.05, 2.05), (3.0, 0.5))
    assert err.value.reason == "start_in_obstacle"
    # The planner clears the cells under the base's centre first: the base cannot stand in furniture, the map is
    # wrong there; the escape then leads out of the inflation.
    cleared = cleared_under(make_grids(obstacle), (1.05, 2.05))
    assert not cleared.obstacle[9:12, 20].any() and cleared.obstacle[12, 20] and cleared.obstacle[8, 20]
    path = plan_path(build_costmap(cleared, half_width=HALF_WIDTH, footprint_margin=0.05), (1.05, 2.05), (3.0, 0.5))
    assert np.allclose(path.waypoints[-1], (3.0, 0.5))


def docking_scene() -> tuple[Costmap, tuple[float, float], tuple[float, float]]:
    """A table with a cup at its south-west corner, and a wall south of the table between it and the base."""
    obstacle = np.zeros((60, 60), bool)
    obstacle[28:33, 28:33] = True  # the table, 0.5 m square, x and y in [2.8, 3.3]
    obstacle[20:41, 24] = True  # a thin wall at y = 2.45 from x = 2.0 to 4.1
    return costmap_of(obstacle), (3.0, 1.0), (2.85, 2.85)


def test_a_docking_point_is_within_reach_in_the_open_facing_the_object_and_never_behind_the_wall() -> None:
    costmap, base, cup = docking_scene()
    config = NavigationConfig()
    plan = plan_docking(costmap, base, cup, config)
    pose = plan.pose
    cell = costmap.cell_of((pose.x, pose.y))

    assert costmap.traversable[cell]  # not inside the table nor within r of it
    assert math.dist((pose.x, pose.y), cup) <= config.docking_distance
    assert pose.theta == pytest.approx(math.atan2(cup[1] - pose.y, cup[0] - pose.x))
    obstacle_cells = np.argwhere(costmap.grids.obstacle)
    wall_cells = costmap.world_of(obstacle_cells[obstacle_cells[:, 1] == 24])
    corridor = segment((pose.x, pose.y), cup)
    assert np.min(np.linalg.norm(corridor[:, None] - wall_cells[None], axis=2)) > CELL / 2  # not through the wall
    assert np.allclose(plan.path.waypoints[-1], (pose.x, pose.y))

    # Cells just south of the wall are within d_m, free and the nearest to the base, yet their corridor
    # crosses the wall.
    behind = np.asarray([costmap.cell_of((2.85, 2.05))])
    assert math.dist(costmap.world_of(behind)[0], cup) <= config.docking_distance
    assert costmap.traversable[tuple(behind[0])]
    assert not local_free(costmap, behind, cup, 0.15)[0]


def test_the_docking_point_is_the_cheapest_feasible_candidate_by_path_cost() -> None:
    costmap, base, cup = docking_scene()
    config = NavigationConfig()
    plan = plan_docking(costmap, base, cup, config)
    cells = np.argwhere(costmap.traversable)
    cells = cells[np.linalg.norm(costmap.world_of(cells) - np.asarray(cup), axis=1) <= config.docking_distance]
    cells = cells[local_free(costmap, cells, cup, 0.15)]
    assert len(cells) == plan.candidates > 1
    # One A* per candidate, the slow way the Dijkstra replaces; the chosen one must cost the least.
    costs = [plan_path(costmap, base, tuple(costmap.world_of(c)[0])).cost for c in cells]
    assert plan.path.cost == min(costs)


def test_a_docking_place_where_the_turn_met_furniture_is_avoided_while_another_is_reachable() -> None:
    costmap, base, cup = docking_scene()
    config = NavigationConfig()
    first = plan_docking(costmap, base, cup, config)
    bad = (first.pose.x, first.pose.y)
    second = plan_docking(costmap, base, cup, config, avoid=[bad])
    assert math.dist((second.pose.x, second.pose.y), bad) >= 0.2
    assert math.dist((second.pose.x, second.pose.y), cup) <= config.docking_distance


def test_docking_with_every_corridor_blocked_is_unreachable() -> None:
    obstacle = np.zeros((40, 40), bool)
    obstacle[16:25, 16:25] = True  # a 0.9 m cabinet with the object in its middle: 0.45 m of it all round
    costmap = costmap_of(obstacle)
    with pytest.raises(UnreachableError) as err:
        plan_docking(costmap, (0.5, 0.5), (2.05, 2.05), NavigationConfig())
    assert err.value.reason == "no_free_corridor"


def frontier_scene() -> tuple[np.ndarray, np.ndarray]:
    """Known floor for x < 3 m (i < 30), unknown beyond; the frontier is the column i = 30."""
    obstacle = np.zeros((60, 60), bool)
    unknown = np.zeros((60, 60), bool)
    unknown[30:, :] = True
    return obstacle, unknown


def test_frontier_goals_prefer_cells_at_least_d_e_away_and_rank_by_score() -> None:
    # The paper's ranking, by score less the path's length (the gain's ranking: test_frontier_gain.py).
    obstacle, unknown = frontier_scene()
    costmap = costmap_of(obstacle, unknown)
    recency = np.where(unknown, np.nan, 0.1)
    semantic = np.where(unknown, np.nan, 0.1)
    semantic[27:30, 29:32] = 0.9  # promising, but right in front of the base
    semantic[27:30, 50:53] = 0.6  # promising and far
    base = (2.55, 3.05)
    config = NavigationConfig(frontier_gain=False)
    goals = explore_goals(costmap, base, recency, semantic, config)

    assert goals and all(g.far for g in goals)
    assert all(math.dist(g.xy, base) >= config.min_goal_distance for g in goals)
    assert all(costmap.grids.frontier[g.cell] for g in goals)
    best = goals[0]
    # Next to the far promising patch: its cells j = 50..52 reach 3 cells (score_radius 0.3 m) either side.
    assert best.cell[0] == 30 and 47 <= best.cell[1] <= 55
    assert [g.value for g in goals] == sorted((g.value for g in goals), reverse=True)
    assert all(g.value == pytest.approx(g.score - config.distance_weight * g.path_m) for g in goals)

    # The chosen frontier (unknown, so closed to paths) is still a valid A* goal; a deeper unknown cell is not.
    path = plan_path(costmap, base, best.xy)
    assert tuple(path.cells[-1]) == best.cell
    assert all(costmap.traversable[i, j] for i, j in path.cells[:-1])
    with pytest.raises(UnreachableError) as err:
        plan_path(costmap, base, (4.55, 3.05))
    assert err.value.reason == "goal_unknown"


def test_among_nearly_equal_scores_the_nearer_frontier_wins_and_a_clearly_better_one_is_worth_a_detour() -> None:
    obstacle, unknown = frontier_scene()
    costmap = costmap_of(obstacle, unknown)
    base = (1.0, 1.0)
    flat = np.where(unknown, np.nan, 0.60)
    flat[27:30, 50:53] = 0.61  # a hundredth better, far away
    goals = explore_goals(costmap, base, flat, flat, NavigationConfig(frontier_gain=False))
    far_patch = [g for g in goals if 47 <= g.cell[1] <= 55 and g.cell[0] >= 27]
    assert far_patch and goals[0].path_m < far_patch[0].path_m - 1.0
    better = flat.copy()
    better[27:30, 50:53] = 0.9
    goals = explore_goals(costmap, base, better, better, NavigationConfig(frontier_gain=False))
    assert 47 <= goals[0].cell[1] <= 55


def test_frontier_goals_fall_back_to_all_frontiers_when_none_is_d_e_away() -> None:
    obstacle = np.zeros((50, 50), bool)
    unknown = np.ones((50, 50), bool)
    unknown[20:28, 20:28] = False  # the robot has seen only 0.8 m around itself
    costmap = build_costmap(make_grids(obstacle, unknown), half_width=0.0, footprint_margin=0.0)
    zeros = np.where(unknown, np.nan, 0.5)
    goals = explore_goals(costmap, (2.4, 2.4), zeros, zeros, NavigationConfig())
    assert len(goals) == int(costmap.grids.frontier.sum())  # every frontier, none dropped
    assert not any(g.far for g in goals)


def test_frontier_goals_leave_out_frontiers_the_base_cannot_reach() -> None:
    obstacle, unknown = frontier_scene()
    obstacle[:30, 30] = True  # a wall splits the known floor; the north half's frontier is out of reach
    costmap = costmap_of(obstacle, unknown)
    values = np.where(unknown, np.nan, 0.5)
    goals = explore_goals(costmap, (1.0, 1.0), values, values, NavigationConfig())
    assert goals and all(g.cell[1] < 30 for g in goals)

    obstacle[:30, :] = False
    obstacle[25, :] = True  # now a wall cuts the base off from the whole frontier
    costmap = costmap_of(obstacle, unknown)
    with pytest.raises(UnreachableError) as err:
        explore_goals(costmap, (1.0, 1.0), values, values, NavigationConfig())
    assert err.value.reason == "no_frontier"
    # those frontiers are still there to head for (Explore drives to the reachable cell nearest to one and looks:
    # a doorway that drift closed on the map opens when the base is near)
    unreached = unreached_frontiers(costmap, (1.0, 1.0))
    assert len(unreached) == int(costmap.grids.frontier.sum())
    assert not len(unreached_frontiers(costmap_of(*frontier_scene()), (1.0, 1.0)))


def test_with_the_map_complete_revisit_goals_look_at_what_was_seen_longest_ago() -> None:
    # A room all known, a table (obstacle) in each far corner; the base in the middle of the south wall.
    obstacle = np.zeros((60, 60), bool)
    obstacle[5:10, 50:55] = True  # north-west table
    obstacle[50:55, 50:55] = True  # north-east table
    costmap = costmap_of(obstacle)
    base = (3.0, 0.6)
    semantic = np.full((60, 60), 0.1)
    staleness = np.full((60, 60), 0.05)  # all seen a moment ago ...
    staleness[40:, 40:] = 0.95  # ... but the north-east corner and its table, long ago
    config = NavigationConfig()
    goals = revisit_goals(costmap, base, staleness, semantic, config, view_radius=1.5, min_stale=0.2)
    best = goals[0]
    # the goals are places with the stale corner in view (nothing near the fresh north-west table), on free floor
    # away from the base; the best sees the most of it for the path to it
    assert all(g.xy[0] > 4.0 - 1.5 and g.xy[1] > 4.0 - 1.5 for g in goals)
    assert costmap.grids.navigable[best.cell] and not costmap.lethal[best.cell] and best.far
    assert [g.value for g in goals] == sorted((g.value for g in goals), reverse=True)
    edge = min(goals, key=lambda g: g.path_m)
    assert best.score > edge.score  # a look from the edge of the stale corner refreshes less

    # a few cells no camera pose sees again (behind the table's legs) do not call the base back
    staleness[40:, 40:] = 0.05
    staleness[55:57, 50:52] = 0.95
    with pytest.raises(UnreachableError) as err:
        revisit_goals(costmap, base, staleness, semantic, config, view_radius=1.5, min_stale=0.2)
    assert err.value.reason == "nothing_stale"


def test_after_a_target_went_the_places_unseen_since_are_goals_to_look_again_from() -> None:
    # A room all known: the east half last seen at t = 20 s, the west half at t = 50 s; the target was last seen
    # where it was at t = 40 s, and has gone since.
    obstacle = np.zeros((60, 60), bool)
    costmap = costmap_of(obstacle)
    last_seen = np.full((60, 60), 50.0)
    last_seen[:, 30:] = 20.0
    last_seen[0, 0] = np.nan  # a cell never seen
    # (a search's staleness with every cell counted as looked at from close whenever it was seen)
    stale = search_staleness(last_seen, last_seen, 40.0, np.ones((60, 60), bool))
    # The staleness map says which cells may have changed out of view since then
    assert np.isnan(stale[0, 0])
    assert (stale[1:, :30] == 0.0).all() and (stale[:, 30:] == 1.0).all()
    # And the goals to look again from lie where those cells are in view, marked as known places (not frontiers)
    semantic = np.full((60, 60), 0.1)
    goals = revisit_goals(costmap, (1.0, 3.0), stale, semantic, NavigationConfig(), search=None)
    assert goals and all(g.revisit and not g.approach for g in goals)
    assert all(g.xy[1] > 3.0 - 1.5 for g in goals)
    assert goals[0].score == pytest.approx(0.5 * 1.0 + 0.5 * 0.1, abs=0.01)  # nearly all it sees is stale


def test_the_horizon_truncates_far_from_the_target_and_not_within_d_m() -> None:
    config = NavigationConfig()
    waypoints = np.stack([np.arange(1, 31) * 0.1, np.zeros(30)], axis=1)
    assert path_length(waypoints, (0.0, 0.0)) == pytest.approx(3.0)
    far = truncate_path(waypoints, (0.0, 0.0), (3.0, 0.0), config)
    assert len(far) == config.horizon_waypoints and np.array_equal(far, waypoints[:16])
    assert len(truncate_path(waypoints, (0.0, 0.0), None, config)) == 16  # exploring: always truncated
    near = truncate_path(waypoints, (2.3, 0.0), (3.0, 0.0), config)
    assert len(near) == 30


def test_astar_corner_to_corner_on_a_240_by_280_grid_is_fast() -> None:
    obstacle = np.zeros((240, 280), bool)
    obstacle[[0, -1], :] = obstacle[:, [0, -1]] = True
    for k in range(1, 6):  # five walls with alternating gaps: the path must zig-zag the whole grid
        i = 40 * k
        if k % 2:
            obstacle[i, :240] = True
        else:
            obstacle[i, 40:] = True
    costmap = costmap_of(obstacle)
    times = []
    for _ in range(10):
        t0 = time.perf_counter()
        path = plan_path(costmap, (0.8, 0.8), (23.0, 27.0))
        times.append(time.perf_counter() - t0)
    median = statistics.median(times)
    print(f"A* 240x280 corner to corner: median {median * 1e3:.1f} ms over 10 runs, {len(path.cells)} cells")
    assert path_length(path.waypoints) > 5 * 20.0  # it did zig-zag
    assert median < 0.2


def test_a_search_ranks_goals_by_what_a_look_would_show_per_second_of_getting_there() -> None:
    # A known, walled 6 x 6 m room at 0.1 m, except an unknown strip along its east wall. Two table tops are worth
    # seeing (their staleness 1: unseen since the target went): a corner of one near the base (4 cells) and a whole
    # one across the room (48 cells). Three goals: a revisit place by each, and a frontier by the unknown strip.
    walls = np.zeros((60, 60), bool)
    walls[[0, -1], :] = walls[:, [0, -1]] = True
    unknown = np.zeros((60, 60), bool)
    unknown[55:59, 1:59] = True
    costmap = costmap_of(walls, unknown)
    staleness = np.full((60, 60), np.nan)
    staleness[10:12, 10:12] = 1.0  # the corner of a table near the base, the rest of it seen since
    staleness[12:20, 10:20] = 0.0
    staleness[40:46, 40:48] = 1.0  # a table across the room
    near = FrontierGoal((10, 14), (1.05, 1.45), 0.9, 30, True, path_m=1.0, revisit=True)
    far = FrontierGoal((43, 38), (4.35, 3.85), 0.9, 400, True, path_m=5.0, revisit=True)
    edge = FrontierGoal((54, 10), (5.45, 1.05), 1.0, 480, True, path_m=5.5)
    ranked = ranked_by_gain(costmap, [near, edge, far], staleness, view_radius=1.0, speed=0.5, look_s=10.0)
    # The whole table far away first (48 cells for 20 s), then the near corner (4 cells for 12 s); the frontier
    # looks at a strip 0.4 m wide between known floor and the wall, too narrow to hide a table: nothing.
    assert [g.xy for g in ranked] == [far.xy, near.xy, edge.xy]
    assert ranked[0].value == pytest.approx(48 / 20.0)
    assert ranked[1].value == pytest.approx(4 / 12.0)
    assert ranked[2].value == 0.0
    # Unseen 1.2 m deep, the strip may hold one, as densely as the known room holds its tops (114 in 2900 cells):
    # some 460 cells a look would see (the wall stops it), about 18 for 21 s.
    deep = np.zeros((60, 60), bool)
    deep[47:59, 1:59] = True
    edge = replace(edge, cell=(46, 10), xy=(4.65, 1.05))
    ranked = ranked_by_gain(
        costmap_of(walls, deep), [near, edge, far], staleness, view_radius=1.0, speed=0.5, look_s=10.0
    )
    assert [g.xy for g in ranked] == [far.xy, edge.xy, near.xy]


def test_a_search_values_a_door_by_the_unseen_room_past_the_grids_edge() -> None:
    # A known, walled 6 x 6 m room at 0.1 m with a 1 m door in its north wall, on the grid's edge: the memory's grid
    # spans only what the camera saw, so the room beyond the door is not on it. A stale table top of 24 cells lies
    # 5 m away; the frontier in the doorway 4 m away looks through it into the unseen room, which holds table tops
    # as densely as the known room (148 support cells in 3400 known).
    walls = np.zeros((60, 60), bool)
    walls[[0, -1], :] = walls[:, [0, -1]] = True
    unknown = np.zeros((60, 60), bool)
    walls[25:35, -1] = False
    unknown[25:35, -1] = True  # the doorway, never seen
    costmap = costmap_of(walls, unknown)
    staleness = np.full((60, 60), np.nan)
    staleness[10:14, 10:16] = 1.0  # a table unseen since the target went
    staleness[40:52, 10:20] = 0.0  # one seen since
    table = FrontierGoal((12, 18), (1.25, 1.85), 0.9, 400, True, path_m=5.0, revisit=True)
    door = FrontierGoal((30, 57), (3.05, 5.75), 1.0, 300, True, path_m=4.0)
    ranked = ranked_by_gain(costmap, [table, door], staleness, view_radius=1.0, speed=0.5, look_s=10.0)
    # The table: 24 cells for 20 s. The doorway: its look through the door sees several square metres past the
    # grid's edge (its ten unknown cells alone would be worth less than one support cell).
    assert [g.xy for g in ranked] == [door.xy, table.xy]
    assert ranked[1].value == pytest.approx(24 / 20.0)
    assert ranked[0].value > 1.5 * ranked[1].value


def test_the_known_share_of_a_ring_counts_cells_outside_the_grid_as_unknown() -> None:
    # A 4 x 4 m grid at 0.1 m, all known but its west half: a ring round its centre is half known; one round a
    # point on its east edge is known only over the grid's part of it.
    unknown = np.zeros((40, 40), bool)
    unknown[:20, :] = True
    grids = make_grids(np.zeros((40, 40), bool), unknown)
    assert known_share(grids, (2.0, 2.0), (0.5, 1.5)) == pytest.approx(0.5, abs=0.03)
    assert known_share(grids, (4.0, 2.0), (0.5, 1.5)) == pytest.approx(0.5, abs=0.05)
    assert known_share(grids, (3.0, 2.0), (0.2, 0.8)) == 1.0


class _Frame:
    """What `CloseViews` reads of a stored observation: a camera at (x, y) `height` m up, looking along `yaw`
    pitched `pitch` degrees down, 320 x 240 with a 69° horizontal field of view (or, with `sim_camera`, the robot
    model's 640 x 480 with 55° by 43°), taken at time `t`, with `depth` stored (strided) or none."""

    def __init__(
        self,
        obs_id: int,
        x: float,
        y: float,
        yaw: float,
        t: float,
        pitch: float = 30.0,
        height: float = 1.0,
        sim_camera: bool = False,
        depth: np.ndarray | None = None,
    ) -> None:
        down = math.radians(pitch)
        forward = np.array([math.cos(yaw) * math.cos(down), math.sin(yaw) * math.cos(down), -math.sin(down)])
        right = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
        self.obs_id = obs_id
        self.pose = np.eye(4)
        self.pose[:3, 0], self.pose[:3, 1], self.pose[:3, 2] = right, np.cross(forward, right), forward
        self.pose[:3, 3] = (x, y, height)
        if sim_camera:
            self.intrinsics = np.array([[615.0, 0.0, 320.0], [0.0, 615.0, 240.0], [0.0, 0.0, 1.0]])
            self.image_shape = (480, 640)
        else:
            self.intrinsics = np.array([[232.0, 0.0, 160.0], [0.0, 232.0, 120.0], [0.0, 0.0, 1.0]])
            self.image_shape = (240, 320)
        self.timestamp = t
        self.depth = depth  # the stored (strided) depth, metres
        self.depth_stride = 1 if depth is None else self.image_shape[0] // depth.shape[0]

    def decode_depth_strided(self) -> np.ndarray | None:
        return self.depth


def test_a_search_counts_a_table_top_as_looked_at_only_from_a_close_view() -> None:
    # A 6 x 6 m known room at 0.1 m whose every cell is a table top, all last seen at t = 20 s. The target went
    # at t = 10 s. Frames: one before that, by (3, 3) looking east; since then, one looking east from (0.5, 3) (a
    # cell 1.5 m ahead, one 3.5 m ahead) and one looking north from (5, 0.5).
    grids = make_grids(np.zeros((60, 60), bool))
    last_seen = np.full((60, 60), 20.0)
    last_seen[:, 59] = np.nan  # never seen
    tops = np.ones((60, 60), bool)
    views = CloseViews(grids.axes, 0.1, radius=2.0)
    assert views.update([_Frame(0, 3.0, 3.0, 0.0, 5.0)]) == 1
    frames = [_Frame(0, 3.0, 3.0, 0.0, 5.0), _Frame(1, 0.5, 3.0, 0.0, 15.0), _Frame(2, 5.0, 0.5, math.pi / 2, 18.0)]
    assert views.update(frames) == 2  # only the frames it has not read
    stale = search_staleness(last_seen, views.on(grids), 10.0, tops)
    assert stale[20, 30] == 0.0  # (2.05, 3.05): 1.5 m ahead of the second camera
    assert stale[40, 30] == 1.0  # (4.05, 3.05): 3.5 m ahead, too far for a small object
    assert stale[50, 20] == 0.0  # (5.05, 2.05): 1.5 m ahead of the third camera
    assert stale[30, 5] == 1.0  # (3.05, 0.55): 2 m to the side of the third camera, out of its view
    assert stale[35, 30] == 1.0  # close to the first frame, which came before the target went
    assert np.isnan(stale[10, 59])
    # a target never seen: a close look at any time counts, the first frame's too
    never = search_staleness(last_seen, views.on(grids), -np.inf, tops)
    assert never[35, 30] == 0.0 and never[40, 30] == 0.0 and never[30, 5] == 1.0
    # the record does not depend on the memory's history: frames pruned since are still counted
    assert views.update([]) == 0 and search_staleness(last_seen, views.on(grids), -np.inf, tops)[35, 30] == 0.0


def test_a_table_top_the_camera_passed_with_its_view_on_the_floor_is_not_searched() -> None:
    # A table 0.75 m high from 0.7 m to 1.7 m ahead of the camera, 0.92 m up, looking along it. At the driving
    # pitch (30° down) the frame holds the table's near edge, but an object on its far half stands above the image
    # (6° below the horizon; the view starts 8.7° below): its legs seen make its cells seen, not its top searched.
    # At the look's 15° the whole top is in view.
    obstacle = np.zeros((60, 60), bool)
    obstacle[15:25, 25:35] = True  # x 1.5 to 2.5 m, y 2.5 to 3.5 m
    grids = GridMaps.from_obstacles(obstacle, CELL, obstacle_height=0.75)
    for pitch, far_half_searched in ((30.0, False), (15.0, True)):
        views = CloseViews(grids.axes, CELL, radius=2.0, up=grids.up, floor_height=grids.floor_height)
        views.update([_Frame(0, 0.8, 3.0, 0.0, 5.0, pitch=pitch, height=0.92, sim_camera=True)], grids)
        looked = ~np.isnan(views.on(grids))
        assert looked[15, 30]  # (1.55, 3.05): the near edge, 0.75 m ahead
        assert looked[22, 30] == far_half_searched  # (2.25, 3.05): 1.45 m ahead
    # Without the grid's heights, a top is taken 0.8 m up: the same.
    views = CloseViews(grids.axes, CELL, radius=2.0)
    views.update([_Frame(0, 0.8, 3.0, 0.0, 5.0, pitch=30.0, height=0.92, sim_camera=True)])
    assert np.isnan(views.on(grids)[22, 30])


def test_a_table_top_behind_a_chairs_back_is_not_searched_from_there() -> None:
    # The table of the test before, looked at from 0.8 m at the look's 15°: the frame's depth shows a chair's back
    # 0.5 m ahead over the left half of the image, where the table top's north half projects: that half is not
    # searched from here; the other half is.
    obstacle = np.zeros((60, 60), bool)
    obstacle[15:25, 25:35] = True
    grids = GridMaps.from_obstacles(obstacle, CELL, obstacle_height=0.75)
    depth = np.full((160, 214), 2.5, np.float32)  # 640 x 480 at stride 3: the far wall
    depth[:, :107] = 0.5  # the chair's back fills the image's left half (the table's north half, y > 3 m)
    views = CloseViews(grids.axes, CELL, radius=2.0, up=grids.up, floor_height=grids.floor_height)
    views.update([_Frame(0, 0.8, 3.0, 0.0, 5.0, pitch=15.0, height=0.92, sim_camera=True, depth=depth)], grids)
    looked = ~np.isnan(views.on(grids))
    assert not looked[20, 33]  # (2.05, 3.35): left of the view's centre line, behind the chair
    assert looked[20, 27]  # (2.05, 2.75): right of it, in the clear
