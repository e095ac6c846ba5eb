"""The last step of docking: the base closes in on the object, facing it, before the arm works.

Navigate docks within the paper's 0.85 m; our arm needs the object nearer. The base drives at the object until it
is within reach or the base's rectangle would meet the furniture; where Navigate left it alongside a counter, too
close to turn there, it backs off, turns, and drives in, and the way back retraces those legs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.interfaces import Pose2D
from memory.maps2d import GridMaps
from skills.manipulation.standoff import approach_pose, footprint_clear, obstacle_points

CELL = 0.05


def counter_map(front_x: float = 0.66) -> GridMaps:
    """A 3 x 5 m room with a 0.6 m deep counter along its x = 0 wall (x from 0.06 to `front_x`)."""
    obstacle = np.zeros((60, 100), bool)
    obstacle[1 : round(front_x / CELL), 20:80] = True
    return GridMaps.from_obstacles(obstacle, CELL)


def test_a_base_facing_the_object_drives_straight_until_it_is_within_reach() -> None:
    grids = counter_map()
    base = Pose2D(2.0, 2.5, math.pi)
    approach = approach_pose(grids, base, (0.55, 2.5), reach=0.55)
    assert len(approach.poses) == 1
    goal = approach.poses[0]
    # The counter's front is 0.11 m from the object: the base's front (0.37 m ahead of its centre) stops at the
    # front less the padding, so the object is about 0.11 + 0.05 + 0.37 m away.
    assert approach.distance == pytest.approx(0.55, abs=0.03)
    assert goal.theta == pytest.approx(math.pi, abs=1e-6) and goal.y == pytest.approx(2.5, abs=1e-6)
    assert approach.arm_distance == pytest.approx(approach.distance - 0.16)


def test_a_base_docked_alongside_a_deep_counter_backs_off_turns_and_drives_in() -> None:
    grids = counter_map()
    obj = (0.24, 2.4)  # 0.42 m back from the counter's front
    # Navigate left the base parallel to the counter, 0.12 m from its front: turning there sweeps a corner into it.
    base = Pose2D(1.03, 2.6, -math.pi / 2 - 0.1)
    points = obstacle_points(grids, obj, 2.0)
    assert not footprint_clear(points, base.x, base.y, math.atan2(obj[1] - base.y, obj[0] - base.x), 0.05)
    approach = approach_pose(grids, base, obj, reach=0.55)
    out, turned, goal = approach.poses
    assert (out.x, out.y) == (turned.x, turned.y) and out.theta == base.theta  # straight back, then a turn
    assert out.x > base.x  # away from the counter
    assert math.cos(goal.theta - math.atan2(obj[1] - goal.y, obj[0] - goal.x)) == pytest.approx(1.0)
    before = math.hypot(obj[0] - base.x - 0.16 * math.cos(base.theta), obj[1] - base.y - 0.16 * math.sin(base.theta))
    # Farther from the base's centre than before, but the arm, which leads, is nearer.
    assert approach.distance > math.hypot(obj[0] - base.x, obj[1] - base.y)
    assert approach.arm_distance < before - 0.05
    for pose in approach.poses:
        assert footprint_clear(points, pose.x, pose.y, pose.theta, 0.05)


def test_a_base_that_cannot_do_better_stays_where_it_is() -> None:
    grids = counter_map()
    base = Pose2D(1.04, 2.5, math.pi)  # its padded front already overlaps the counter's edge cells
    approach = approach_pose(grids, base, (0.3, 2.5), reach=0.55)
    assert approach.poses == ()
    assert approach.distance == pytest.approx(0.74)
