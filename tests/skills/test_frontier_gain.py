"""A frontier is worth what a look from it would show (`skills.navigation.gain`, our addition to the ranking).

Every frontier scores the same V_T, so the paper's score ranks them by V_S alone, and a flat V_S (a query unlike
anything seen yet) leaves the path's length to decide: the nearest frontier wins however little lies behind it.
With the gain, a door into an unseen room outranks the shadow behind a table next to the base.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from memory.maps2d import GridMaps
from skills.config import NavigationConfig
from skills.navigation import build_costmap, explore_goals
from skills.navigation.costmap import Costmap
from skills.navigation.gain import gain_rate, visible_unknown

CELL = 0.1


def costmap_of(obstacle: np.ndarray, unknown: np.ndarray) -> Costmap:
    grids = GridMaps.from_obstacles(obstacle, CELL, unknown)
    return build_costmap(grids, half_width=0.25, footprint_margin=0.05)


def room_with_a_door_and_a_pocket() -> tuple[np.ndarray, np.ndarray]:
    """A known 6 x 4 m room (i < 60, j < 40) with a wall at j = 40 and a 1 m door in it (i 40..49) onto unknown
    floor; inside the room, a 0.6 m unknown pocket behind a table (the table at i 10..15, j 10..12, the pocket the
    unknown cells i 10..15, j 6..9, closed on its far sides by the wall at j = 5)."""
    obstacle = np.zeros((60, 80), bool)
    unknown = np.zeros((60, 80), bool)
    unknown[:, 41:] = True
    obstacle[:, 40] = True
    obstacle[40:50, 40] = False  # the door
    unknown[40:50, 40] = True
    obstacle[:, 5] = True
    obstacle[[0, -1], :41] = True  # the room's end walls
    unknown[14:18, 22:26] = True  # the pocket
    return obstacle, unknown


def test_a_door_into_unknown_floor_shows_more_than_a_pocket_behind_a_table() -> None:
    obstacle, unknown = room_with_a_door_and_a_pocket()
    costmap = costmap_of(obstacle, unknown)
    door, pocket = np.array([[45, 39]]), np.array([[13, 24]])
    door_gain, pocket_gain = visible_unknown(costmap, np.vstack([door, pocket]))
    # Beyond the door: a half disc of 0.5..3 m less what the door's edges hide, several square metres.
    assert door_gain > 4.0
    # The pocket is 0.4 x 0.4 m, and half of it lies nearer than a look sees.
    assert pocket_gain < 0.2
    assert door_gain > 10 * pocket_gain


def test_an_obstacle_stops_the_rays_and_the_grid_s_outside_counts_as_unknown() -> None:
    obstacle = np.zeros((80, 80), bool)
    unknown = np.zeros((80, 80), bool)
    costmap = costmap_of(obstacle, unknown)
    centre = np.array([[40, 40]])
    assert visible_unknown(costmap, centre)[0] == 0.0  # all known: nothing to see
    edge = np.array([[40, 79]])  # 0.05 m from the grid's edge: half the disc lies outside it
    ring = math.pi * (3.0**2 - 0.5**2)
    assert visible_unknown(costmap, edge)[0] == pytest.approx(ring / 2, rel=0.1)
    walled = obstacle.copy()
    walled[:, 78] = True  # a wall between the cell and the grid's edge
    assert visible_unknown(costmap_of(walled, unknown), np.array([[40, 76]]))[0] == 0.0


def test_bad_ranges_are_refused() -> None:
    costmap = costmap_of(np.zeros((10, 10), bool), np.zeros((10, 10), bool))
    with pytest.raises(ValueError, match="near < far"):
        visible_unknown(costmap, np.array([[5, 5]]), near=3.0, far=1.0)
    with pytest.raises(ValueError, match="8 rays"):
        visible_unknown(costmap, np.array([[5, 5]]), rays=4)
    assert visible_unknown(costmap, np.zeros((0, 2), int)).shape == (0,)


def test_ranked_by_gain_the_door_beats_the_nearer_pocket_and_without_it_the_nearest_frontier_wins() -> None:
    obstacle, unknown = room_with_a_door_and_a_pocket()
    costmap = costmap_of(obstacle, unknown)
    flat = np.where(unknown, np.nan, 0.5)  # a query like nothing seen: V_S flat, V_T the same everywhere
    base = (0.55, 2.45)  # 0.9 m from the pocket, 4 m from the door
    by_gain = explore_goals(costmap, base, flat, flat, NavigationConfig(frontier_gain=True))
    by_distance = explore_goals(costmap, base, flat, flat, NavigationConfig(frontier_gain=False))

    def at_door(goal_xy: tuple[float, float]) -> bool:
        return 4.0 <= goal_xy[0] <= 5.0 and goal_xy[1] >= 3.8

    assert at_door(by_gain[0].xy) and by_gain[0].gain > 4.0
    assert not at_door(by_distance[0].xy) and by_distance[0].path_m < 2.0
    # The value is the score times the gain per second of getting there and looking.
    best = by_gain[0]
    assert best.value == pytest.approx(best.score * float(gain_rate(np.array(best.gain), np.array(best.path_m))))
    assert [g.value for g in by_gain] == sorted((g.value for g in by_gain), reverse=True)
