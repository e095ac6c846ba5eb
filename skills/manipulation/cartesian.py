# ruff: noqa: N803, N806 - math names (T_base_tcp, T) follow the robotics convention
"""A Cartesian straight line of the TCP, for the final approach and the descent: IK at points along the line.

The line runs from the TCP's pose at the start configuration to the goal pose, positions linear and orientation
slerped (scipy's `Slerp`), in steps of at most ``step_m`` (and ``step_rad`` of rotation). Each point is solved by
the robot model's damped least squares seeded with the previous solution, so the arm follows one branch of its
inverse kinematics; a point without a solution, or a jump between consecutive solutions (the arm flipping to
another branch), ends the line with :class:`skills.manipulation.ik.OutOfReach`. The joint path between the points
is then checked against the line: the TCP at the middle of each joint segment must stay within ``max_deviation_m``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation, Slerp

from drivers.robot import RobotModel
from drivers.robot.model import Box
from skills.manipulation.collision import ArmCollision
from skills.manipulation.ik import OutOfReach, pose_text


def line_poses(T_start: np.ndarray, T_goal: np.ndarray, step_m: float, step_rad: float) -> list[np.ndarray]:
    """The poses along the straight line from ``T_start`` to ``T_goal`` (both included), evenly spaced."""
    p0, p1 = T_start[:3, 3], T_goal[:3, 3]
    rotations = Rotation.from_matrix(np.stack([T_start[:3, :3], T_goal[:3, :3]]))
    angle = float((rotations[0].inv() * rotations[1]).magnitude())
    n = max(1, math.ceil(float(np.linalg.norm(p1 - p0)) / step_m), math.ceil(angle / step_rad))
    s = np.linspace(0.0, 1.0, n + 1)
    slerp = Slerp([0.0, 1.0], rotations)(s).as_matrix()
    poses = []
    for k, sk in enumerate(s):
        T = np.eye(4)
        T[:3, :3] = slerp[k]
        T[:3, 3] = (1.0 - sk) * p0 + sk * p1
        poses.append(T)
    return poses


def distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The distance of point ``p`` from the segment ``a``-``b`` (m)."""
    ab = b - a
    denom = float(ab @ ab)
    t = 0.0 if denom == 0.0 else float(np.clip((p - a) @ ab / denom, 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def straight_line(
    model: RobotModel,
    q_start: ArrayLike,
    T_goal: ArrayLike,
    step_m: float = 0.01,
    obstacles: Sequence[Box] | ArmCollision = (),
    *,
    step_rad: float = 0.05,
    max_joint_step: float = 0.25,
    max_deviation_m: float = 0.005,
) -> list[np.ndarray]:
    """Joint configurations that move the TCP along the straight line to ``T_goal`` (``q_start`` first).

    Args:
        model: the robot model.
        q_start: the current configuration (rad); the line starts at its TCP pose.
        T_goal: the 4x4 goal TCP pose in the robot base frame.
        step_m: the largest TCP step between consecutive points (m).
        obstacles: boxes the arm must not touch (robot base frame), or a prepared :class:`ArmCollision`.
        step_rad: the largest TCP rotation between consecutive points (rad).
        max_joint_step: consecutive solutions further apart than this on any joint are a flip (rad).
        max_deviation_m: the largest distance of the TCP from the line, midway between points (m).

    Raises:
        OutOfReach: a point has no IK solution, the arm would flip, collide, or leave the line (the message says
            where along the line).
    """
    q0 = np.asarray(q_start, dtype=float).reshape(6)
    goal = np.asarray(T_goal, dtype=float)
    T0 = model.fk_in_robot_base(q0)
    poses = line_poses(T0, goal, step_m, step_rad)
    checker = obstacles if isinstance(obstacles, ArmCollision) else ArmCollision(model, obstacles)
    path = [q0]
    for k, T in enumerate(poses[1:], start=1):
        where = f"the straight line to {pose_text(goal)} at {100.0 * k / (len(poses) - 1):.0f} %"
        q = model.ik(T, q0=path[-1], in_robot_base=True, restarts=0)
        if q is None:
            raise OutOfReach(f"{where} has no IK solution within the joint limits")
        if float(np.max(np.abs(q - path[-1]))) > max_joint_step:
            raise OutOfReach(f"{where} needs the arm to flip to another IK branch")
        if checker.collides(q):
            raise OutOfReach(f"{where} collides: {checker.explain(q)}")
        path.append(q)
    deviation = max_line_deviation(model, path, T0[:3, 3], goal[:3, 3])
    if deviation > max_deviation_m:
        raise OutOfReach(f"the joint path to {pose_text(goal)} leaves the straight line by {1000 * deviation:.1f} mm")
    return path


def max_line_deviation(model: RobotModel, path: Sequence[np.ndarray], start: np.ndarray, goal: np.ndarray) -> float:
    """The largest distance of the TCP from the segment ``start``-``goal`` at the middle of each joint step (m)."""
    worst = 0.0
    for a, b in itertools.pairwise(path):
        tcp = model.fk_in_robot_base(0.5 * (a + b))[:3, 3]
        worst = max(worst, distance_to_segment(tcp, start, goal))
    return worst
