"""How close the base may drive to an object before manipulating it: the last step of docking.

Navigate stops within the paper's manipulation range d_m = 0.85 m of the target, but our xArm6 stands 0.30 m
above the floor, 0.16 m ahead of the base's centre: a top-down grasp reaches a 0.75 m table top only within about
0.6 m of the base's centre (`skills.manipulation.grasp`). So Pickup and Place first close the gap, as a real
operator would: the omnidirectional base drives at the object and turns to face it (the arm's base leads), until
the object is `reach` metres away or the base's rectangle (0.74 x 0.50 m, grown by `padding`) would meet an
obstacle cell of the memory's map (the table the object stands on, most often). Where Navigate docked alongside
the furniture, too close to turn there, the base backs off first, turns, and drives in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drivers.interfaces import Pose2D
from drivers.robot.model import FOOTPRINT_M
from memory.maps2d import GridMaps

ARM_OFFSET_M = 0.16
"""How far ahead of the base's centre the arm's base stands (the robot description's ``link_base``)."""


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


@dataclass(frozen=True)
class Approach:
    """Where the base goes before the arm works, and how it gets there.

    Attributes:
        poses: the poses to drive to in turn (map frame), the last one facing the object; empty: stay.
        distance: the object's distance from the base's centre at the last pose (m).
        arm_distance: its distance on the floor plan from the arm's base there (m), what the arm must reach.
    """

    poses: tuple[Pose2D, ...]
    distance: float
    arm_distance: float


def _arm_distance(pose: Pose2D, object_xy: tuple[float, float], arm_offset: float) -> float:
    ax = pose.x + arm_offset * math.cos(pose.theta)
    ay = pose.y + arm_offset * math.sin(pose.theta)
    return math.hypot(object_xy[0] - ax, object_xy[1] - ay)


def _turn_clear(points: np.ndarray, x: float, y: float, start: float, goal: float, padding: float) -> bool:
    """Whether the base's rectangle stays clear while it turns in place at (x, y) from `start` to `goal`."""
    turn = math.remainder(goal - start, 2 * math.pi)
    n = max(1, math.ceil(abs(turn) / math.radians(5.0)))
    return all(footprint_clear(points, x, y, start + k / n * turn, padding) for k in range(n + 1))


def _route(
    points: np.ndarray, base: Pose2D, goal: Pose2D, away: tuple[float, float], padding: float, step: float
) -> tuple[Pose2D, ...] | None:
    """The drive from `base` to `goal`: straight (turning on the way), or, where that sweeps the base's corners
    into the furniture, back off along `away` (a unit vector) first, turn there, then drive straight in; None when
    neither is clear."""
    if _path_clear(points, base, goal, padding, step):
        return (goal,)
    for k in range(1, 9):  # back off up to 0.4 m
        w = (base.x + 0.05 * k * away[0], base.y + 0.05 * k * away[1])
        out, turned = Pose2D(w[0], w[1], base.theta), Pose2D(w[0], w[1], goal.theta)
        if not _path_clear(points, base, out, padding, step):
            return None  # backing off further meets something too
        if _turn_clear(points, w[0], w[1], base.theta, goal.theta, padding) and _path_clear(
            points, turned, goal, padding, step
        ):
            return (out, turned, goal)
    return None


def approach_pose(
    grids: GridMaps,
    base: Pose2D,
    object_xy: tuple[float, float],
    reach: float,
    padding: float = 0.05,
    step: float = 0.02,
    bearings_deg: float = 90.0,
    arm_offset: float = ARM_OFFSET_M,
    farther: float = 0.3,
) -> Approach:
    """Where the base should stand to have the object `reach` metres from its centre, facing it, and the way there.

    The candidates lie around the object, at bearings within `bearings_deg` of the one the base sees it from now
    (10 deg apart) and at distances from `reach` out to `farther` beyond where the base stands; a candidate counts
    when the base's rectangle, facing the object, is clear there and along the way from here (`_route`: straight,
    or backing off first to turn where the base docked alongside the furniture). The nearest to the object wins,
    then the shortest drive: a base that docked at a table's corner slides along its edge to the object. A candidate
    farther than the base stands now wins only when it brings the arm's base (`arm_offset` ahead of the centre)
    nearer: a base that docked side-on to a deep counter backs off and turns to face the object.

    Args:
        grids: the memory's 2D maps (their obstacle cells).
        base: the base's pose (map frame).
        object_xy: the object (map frame).
        reach: the wanted distance from the base's centre to the object (m).
        padding: the rectangle's margin (m): the map's cells and the pose estimate are a few centimetres off.
        step: the resolution of the search (m).
        bearings_deg: how far round the object the base may move (deg).
        arm_offset: how far ahead of the base's centre the arm stands (m).
        farther: how much farther from the object than now a candidate may lie (m).

    Returns:
        The approach; no poses when nothing is better than where the base stands (the caller then finds the object
        out of reach, or not).
    """
    ox, oy = object_xy
    distance = math.hypot(ox - base.x, oy - base.y)
    facing = math.atan2(oy - base.y, ox - base.x)
    stay = Approach((), distance, _arm_distance(base, object_xy, arm_offset))
    points = obstacle_points(grids, (ox, oy), distance + farther + 1.0)
    # Cells under the base where it stands now are the map's error or the robot's own load (the basket's
    # contents seen by the wrist camera), not something the base could drive into.
    points = points[~inside_footprint(points, base.x, base.y, base.theta, 0.0)]
    if distance <= reach:
        if _turn_clear(points, base.x, base.y, base.theta, facing, padding):
            here = Pose2D(base.x, base.y, facing)
            return Approach((here,), distance, distance - arm_offset)
        return stay
    seen_from = math.atan2(base.y - oy, base.x - ox)
    away = (math.cos(seen_from), math.sin(seen_from))
    best: tuple[float, float, Approach] | None = None
    for d in np.arange(reach, distance + farther + 1e-9, step):
        if d - arm_offset >= stay.arm_distance - 1e-9 or (best is not None and d > best[0] + 1e-9):
            break
        for b in np.radians(np.arange(-bearings_deg, bearings_deg + 1e-9, 10.0)):
            a = seen_from + float(b)
            pose = Pose2D(ox + d * math.cos(a), oy + d * math.sin(a), math.atan2(-math.sin(a), -math.cos(a)))
            if not footprint_clear(points, pose.x, pose.y, pose.theta, padding):
                continue
            drive = math.hypot(pose.x - base.x, pose.y - base.y)
            if best is not None and (d, drive) >= best[:2]:
                continue
            route = _route(points, base, pose, away, padding, step)
            if route is not None:
                best = (float(d), drive, Approach(route, float(d), float(d) - arm_offset))
    return best[2] if best is not None else stay


__all__ = ["Approach", "approach_pose", "footprint_clear", "inside_footprint", "obstacle_points"]
