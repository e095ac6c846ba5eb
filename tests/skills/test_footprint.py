"""The base's rectangle on the planning grid: which headings fit where, and the headings a path is driven with.

The Ranger Mini is 0.74 x 0.50 m. A* plans for its centre on a grid inflated by its half width; these tests check
that the footprint layer closes what the rectangle cannot take at any heading, and that the heading profile holds
the narrow side through a slot, turns only where the rectangle has room, and says where a path cannot be driven.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from memory.maps2d import GridMaps
from skills.base_motion import MotionResult
from skills.navigation import build_costmap, plan_path
from skills.navigation.costmap import Costmap
from skills.navigation.docking import facing_fits
from skills.navigation.footprint import (
    HEADING_BINS,
    Footprint,
    bin_headings,
    fit_table,
    fits,
    heading_bin,
    heading_profile,
    heading_table,
)
from tests.skills.test_base_motion import drive, make

CELL = 0.05
RANGER_MINI = Footprint()  # 0.74 x 0.50 m, padded by 3 cm


def costmap_of(obstacle: np.ndarray, footprint: Footprint | None = RANGER_MINI) -> Costmap:
    grids = GridMaps.from_obstacles(obstacle, CELL)
    return build_costmap(grids, half_width=0.25, footprint_margin=0.2, footprint=footprint)


def cell(x: float, y: float) -> tuple[int, int]:
    return round(x / CELL - 0.5), round(y / CELL - 0.5)


def wall_with_slot(width_cells: int) -> np.ndarray:
    """A 4 x 4 m room with a wall along x at y = 2 m and a slot `width_cells` wide in its middle."""
    obstacle = np.zeros((80, 80), bool)
    obstacle[:, 40] = True
    lo = 40 - width_cells // 2
    obstacle[lo : lo + width_cells, 40] = False
    return obstacle


def test_in_a_slot_only_the_headings_through_it_fit() -> None:
    costmap = costmap_of(wall_with_slot(13))  # 0.65 m: the padded base is 0.56 m wide, 0.80 m long
    table = heading_table(costmap, np.array([[2.0, 2.025]]))[0]
    theta = bin_headings()
    through = np.abs(np.abs(theta) - math.pi / 2) < math.radians(12)  # heading north or south
    along = np.abs(np.sin(theta)) < 0.5
    assert table[through].all()
    assert not table[along].any()
    assert fits(costmap, 2.0, 2.025, math.pi / 2) and not fits(costmap, 2.0, 2.025, 0.0)
    # the table is symmetric under a half turn, like the rectangle
    assert np.array_equal(table[: HEADING_BINS // 2], table[HEADING_BINS // 2 :])


def test_a_heading_falls_in_its_nearest_bin_across_the_half_turn() -> None:
    theta = bin_headings()
    wanted = np.linspace(-3 * math.pi, 3 * math.pi, 721)
    nearest = np.argmin(np.abs(np.angle(np.exp(1j * (theta[None, :] - wanted[:, None])))), axis=1)
    got = heading_bin(wanted)
    # a heading half-way between two bins may go to either
    step = 2 * math.pi / HEADING_BINS
    off = np.abs(np.angle(np.exp(1j * (theta[got] - wanted))))
    assert np.all(off <= step / 2 + 1e-9)
    assert np.mean(got == nearest) > 0.99
    assert heading_bin(math.pi) == heading_bin(-math.pi) == 0


def test_in_a_slot_the_base_fits_facing_an_object_through_it_but_not_one_beside_it() -> None:
    costmap = costmap_of(wall_with_slot(13))
    slot = np.array([cell(2.0, 2.025)])
    assert facing_fits(costmap, slot, (2.0, 3.0))[0]  # north, through the slot
    assert not facing_fits(costmap, slot, (3.0, 2.025))[0]  # east, along the wall
    assert facing_fits(costmap_of(wall_with_slot(13), footprint=None), slot, (3.0, 2.025))[0]  # no table: all fit


def test_cells_the_rectangle_fits_at_no_heading_are_lethal_though_the_inscribed_circle_fits() -> None:
    obstacle = np.zeros((60, 60), bool)
    # four posts 0.30 m around (1.525, 1.525): the 0.25 m circle fits between them, the 0.56 x 0.80 rectangle never
    for di, dj in ((6, 0), (-6, 0), (0, 6), (0, -6)):
        obstacle[30 + di, 30 + dj] = True
    round_base = costmap_of(obstacle, footprint=None)
    rectangle = costmap_of(obstacle)
    assert not round_base.lethal[30, 30]
    assert rectangle.lethal[30, 30]
    assert not fit_table(obstacle, CELL)[:, 30, 30].any()
    # away from the posts nothing changes
    assert not rectangle.lethal[5, 5] and rectangle.cost[5, 5] == round_base.cost[5, 5]


def test_the_profile_holds_the_narrow_side_through_the_slot_and_turns_where_there_is_room() -> None:
    costmap = costmap_of(wall_with_slot(13))
    start = (2.0, 1.0, 0.0)  # facing east, 1 m below the slot
    path = plan_path(costmap, start[:2], (2.0, 3.0))
    profile = heading_profile(costmap, start, path.waypoints)
    assert profile.blocked_at is None
    table = heading_table(costmap, path.waypoints)
    theta = bin_headings()
    for heading, row in zip(profile.headings, table, strict=True):
        assert row[int(np.argmin(np.abs(np.angle(np.exp(1j * (theta - heading))))))]  # every heading fits
    in_slot = np.abs(path.waypoints[:, 1] - 2.0) < 0.2
    assert np.all(np.abs(np.sin(profile.headings[in_slot])) > math.sin(math.radians(75)))
    # it turns at most two bins per waypoint
    steps = np.abs(np.angle(np.exp(1j * np.diff(profile.headings))))
    assert steps.max() <= 2 * 2 * math.pi / HEADING_BINS + 1e-9


def test_the_profile_ends_at_the_requested_heading_where_it_fits() -> None:
    costmap = costmap_of(np.zeros((60, 60), bool))
    start = (0.5, 1.5, 0.0)
    path = plan_path(costmap, start[:2], (2.5, 1.5))
    profile = heading_profile(costmap, start, path.waypoints, final_heading=math.pi / 2)
    assert profile.blocked_at is None
    assert abs(profile.headings[-1] - math.pi / 2) < 1e-9
    assert abs(profile.headings[0]) < 0.25  # along the travel at first: the camera looks ahead


def test_a_path_through_a_place_the_rectangle_cannot_take_is_blocked_from_there() -> None:
    costmap = costmap_of(wall_with_slot(9))  # 0.45 m: narrower than the base at every heading
    start = (2.0, 1.0, math.pi / 2)
    waypoints = np.column_stack([np.full(30, 2.0), np.linspace(1.05, 2.5, 30)])
    profile = heading_profile(costmap, start, waypoints)
    assert profile.blocked_at is not None
    assert 1.5 < waypoints[profile.blocked_at, 1] <= 2.0
    assert np.isfinite(profile.headings[: profile.blocked_at]).all()
    assert np.isnan(profile.headings[profile.blocked_at :]).all()


def test_a_costmap_without_the_footprint_has_no_heading_table() -> None:
    costmap = costmap_of(np.zeros((10, 10), bool), footprint=None)
    with pytest.raises(ValueError, match="footprint"):
        heading_profile(costmap, (0.2, 0.2, 0.0), np.array([[0.3, 0.2]]))


def test_the_base_follows_the_profile_sideways_and_waits_for_its_turn() -> None:
    motion, base, clock = make()
    path = np.column_stack([np.linspace(0.05, 1.5, 30), np.zeros(30)])
    # sideways along +x, the narrow side ahead: hold heading north, as a profile through a slot would say
    motion.follow(path, headings=np.full(30, math.pi / 2), clearance=lambda x, y: 0.3)
    speeds, headings = [], []
    while motion.step() is MotionResult.RUNNING and clock.t < 30:
        speeds.append(math.hypot(*base.command[:2]))
        headings.append(base.pose.theta)
        base.advance(0.1)
        clock.t += 0.1
    assert math.hypot(base.pose.x - 1.5, base.pose.y) <= 0.1
    assert abs(base.pose.theta - math.pi / 2) < math.radians(6)
    # it turned where the profile said (not gated by the clearance), and crawled until the heading caught up
    assert speeds[0] < 0.05 and max(speeds) > 0.1
    assert drive(motion, base, clock) is MotionResult.ARRIVED
