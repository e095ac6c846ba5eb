"""How close the base may drive to an object before manipulating it: the last step of docking.

Navigate stops within the paper's manipulation range d_m = 0.85 m of the target, but our xArm6 stands 0.30 m
above the floor, 0.16 m ahead of the base's centre: a top-down grasp reaches a 0.75 m table top only within about
0.6 m of the base's centre (`skills.manipulation.grasp`). So Pickup and Place first close the gap, as a real
operator would: the omnidirectional base drives straight at the object, still facing it, until the object is
`reach` metres away or the base's rectangle (0.74 x 0.50 m, grown by `padding`) would meet an obstacle cell of the
memory's map (the table the object stands on, most often).
"""

from __future__ import annotations

import math

import numpy as np

from drivers.interfaces import Pose2D
from drivers.robot.model import FOOTPRINT_M
from memory.maps2d import GridMaps


def obstacle_points(grids: GridMaps, centre: tuple[float, float], radius: float) -> np.ndarray:
    """(n, 2) world (x, y) of the obstacle cells' centres within `radius` of `centre`."""
    cells = np.argwhere(grids.obstacle)
    if not len(cells):
        return np.zeros((0, 2))
    xy = grids.to_world(cells)[:, :2]
    return xy[np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1]) <= radius]


def inside_footprint(points: np.ndarray, x: float, y: float, theta: float, padding: float) -> np.ndarray:
    """(n,) bool: which (n, 2) points lie inside the base's rectangle at (x, y, theta), grown by `padding`."""
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    c, s = math.cos(theta), math.sin(theta)
    d = pts - np.array([x, y])
    lx, ly = d[:, 0] * c + d[:, 1] * s, -d[:, 0] * s + d[:, 1] * c
    hx, hy = FOOTPRINT_M[0] / 2 + padding, FOOTPRINT_M[1] / 2 + padding
    inside: np.ndarray = (np.abs(lx) < hx) & (np.abs(ly) < hy)
    return inside


def footprint_clear(points: np.ndarray, x: float, y: float, theta: float, padding: float) -> bool:
    """Whether no point lies inside the base's rectangle at (x, y, theta), grown by `padding` on every side."""
    return not bool(np.any(inside_footprint(points, x, y, theta, padding)))


def _path_clear(points: np.ndarray, start: Pose2D, goal: Pose2D, padding: float, step: float) -> bool:
    """Whether the base's rectangle stays clear along the straight drive from `start` to `goal`, its heading
    turning evenly on the way (the omnidirectional base turns while it drives)."""
    length = math.hypot(goal.x - start.x, goal.y - start.y)
    turn = math.remainder(goal.theta - start.theta, 2 * math.pi)
    n = max(1, math.ceil(length / step))
    for k in range(1, n + 1):
        f = k / n
        x, y = start.x + f * (goal.x - start.x), start.y + f * (goal.y - start.y)
        if not footprint_clear(points, x, y, start.theta + f * turn, padding):
            return False
    return True


def approach_pose(
    grids: GridMaps,
    base: Pose2D,
    object_xy: tuple[float, float],
    reach: float,
    padding: float = 0.05,
    step: float = 0.02,
    bearings_deg: float = 90.0,
) -> tuple[Pose2D, float]:
    """Where the base should stand to have the object `reach` metres from its centre, facing it.

    The candidates lie around the object, at bearings within `bearings_deg` of the one the base sees it from now
    (10 deg apart) and at distances from `reach` out to where the base stands; a candidate counts when the base's
    rectangle, facing the object, is clear there and along the straight drive from here. The nearest to the object
    wins, then the shortest drive: a base that docked at a table's corner slides along its edge to the object.

    Args:
        grids: the memory's 2D maps (their obstacle cells).
        base: the base's pose (map frame).
        object_xy: the object (map frame).
        reach: the wanted distance from the base's centre to the object (m).
        padding: the rectangle's margin (m): the map's cells and the pose estimate are a few centimetres off.
        step: the resolution of the search (m).
        bearings_deg: how far round the object the base may move (deg).

    Returns:
        (the pose, the object's distance from it); the current position turned to face the object when nothing
        nearer is clear (the caller then finds the object out of reach, or not).
    """
    ox, oy = object_xy
    distance = math.hypot(ox - base.x, oy - base.y)
    here = Pose2D(base.x, base.y, math.atan2(oy - base.y, ox - base.x))
    if distance <= reach:
        return here, distance
    points = obstacle_points(grids, (ox, oy), distance + 1.0)
    # Cells under the base where it stands now are the map's error or the robot's own load (the basket's
    # contents seen by the wrist camera), not something the base could drive into.
    points = points[~inside_footprint(points, base.x, base.y, base.theta, 0.0)]
    seen_from = math.atan2(base.y - oy, base.x - ox)
    best: tuple[float, float, Pose2D] = (distance, 0.0, here)
    for d in np.arange(reach, distance - 1e-9, step):
        if d >= best[0]:
            break
        for b in np.radians(np.arange(-bearings_deg, bearings_deg + 1e-9, 10.0)):
            a = seen_from + float(b)
            pose = Pose2D(ox + d * math.cos(a), oy + d * math.sin(a), math.atan2(-math.sin(a), -math.cos(a)))
            if not footprint_clear(points, pose.x, pose.y, pose.theta, padding):
                continue
            drive = math.hypot(pose.x - base.x, pose.y - base.y)
            if (d, drive) < best[:2] and _path_clear(points, base, pose, padding, step):
                best = (float(d), drive, pose)
        if best[0] <= d + 1e-9:
            break  # the nearest distance with a clear pose: the shortest drive among them is taken
    return best[2], best[0]


__all__ = ["approach_pose", "footprint_clear", "inside_footprint", "obstacle_points"]
