# ruff: noqa: N803 - math names (T_base_tcp, T) follow the robotics convention
"""Inverse kinematics of a TCP pose in the robot base frame, collision-free, nearest the current configuration.

The robot model's damped least squares (`drivers.robot.RobotModel.ik`, Pinocchio) solves from one start; this
module chooses the starts (the current configuration first, then the caller's seeds, then seeded random ones),
rejects solutions in self collision or in an obstacle box, and keeps the one nearest the first seed in joint
space. Joints 1, 4 and 6 turn through ±2π, so an angle and the same angle ± 2π are one pose of the arm: a
solution is first moved to the equivalent angle nearest the first seed, so that the arm does not unwind a turn.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike

from drivers.robot import RobotModel
from drivers.robot.model import Box
from skills.manipulation.collision import ArmCollision


class OutOfReach(ValueError):  # noqa: N818 - the name the leaves catch (issue 11)
    """No collision-free joint configuration puts the TCP at the asked pose (the message says which and why)."""


def pose_text(T: np.ndarray) -> str:
    """A pose as a short phrase for messages: its position, ``(x, y, z) m``."""
    x, y, z = (float(v) for v in np.asarray(T)[:3, 3])
    return f"({x:.2f}, {y:.2f}, {z:.2f}) m"


def nearest_equivalent(q: np.ndarray, reference: np.ndarray, model: RobotModel) -> np.ndarray:
    """``q`` with each joint moved by whole turns to the angle nearest ``reference`` that stays within limits."""
    turns = np.round((reference - q) / (2.0 * np.pi))
    shifted = q + 2.0 * np.pi * turns
    inside = (shifted >= model.lower) & (shifted <= model.upper)
    return np.where(inside, shifted, q)


def solve_ik(
    model: RobotModel,
    T_base_tcp: ArrayLike,
    seeds: Sequence[ArrayLike],
    obstacles: Sequence[Box] | ArmCollision = (),
    *,
    restarts: int = 8,
    seed: int = 0,
    pos_tol: float = 1e-4,
    rot_tol: float = 1e-3,
) -> np.ndarray:
    """Joint angles that put the TCP at ``T_base_tcp``, free of collisions, nearest ``seeds[0]``.

    Each seed is tried in turn; the random restarts run only when no seed gave a collision-free solution (a good
    seed answers in a fraction of a millisecond). Among the solutions found, the nearest to ``seeds[0]``
    (Euclidean joint distance) wins.

    Args:
        model: the robot model.
        T_base_tcp: the 4x4 TCP pose in the robot base frame ``base_link``.
        seeds: starting configurations, the current one first (at least one).
        obstacles: boxes the arm must not touch (robot base frame), or a prepared :class:`ArmCollision`
            (faster for repeated calls; its boxes are used).
        restarts: random starts after the seeds.
        seed: the seed of the random starts (answers are reproducible).
        pos_tol: position tolerance (m).
        rot_tol: orientation tolerance (rad).

    Raises:
        OutOfReach: no solution within the joint limits, or every solution collides (the message names with what).
        ValueError: ``seeds`` is empty or the pose is not 4x4.
    """
    goal = np.asarray(T_base_tcp, dtype=float)
    starts = [np.asarray(s, dtype=float).reshape(6) for s in seeds]
    if not starts:
        raise ValueError("solve_ik needs at least one seed (the current configuration)")
    why_colliding = _collision_check(model, obstacles)
    reference = starts[0]
    found: list[np.ndarray] = []
    collisions: list[str] = []
    for q in _solutions(model, goal, starts, restarts, seed, pos_tol, rot_tol, found):
        q = nearest_equivalent(q, reference, model)
        why = why_colliding(q)
        if why is None:
            found.append(q)
        else:
            collisions.append(why)
    if found:
        return min(found, key=lambda q: float(np.linalg.norm(q - reference)))
    if collisions:
        raise OutOfReach(f"every IK solution for the TCP at {pose_text(goal)} collides: {collisions[0]}")
    raise OutOfReach(f"the TCP cannot reach {pose_text(goal)}: no IK solution within the joint limits")


def _collision_check(model: RobotModel, obstacles: Sequence[Box] | ArmCollision) -> Callable[[np.ndarray], str | None]:
    """A function from a configuration to what it collides with (None: free)."""
    if not isinstance(obstacles, ArmCollision) and not obstacles:
        # Self collision alone: the robot model's own check, without loading a second geometry model.
        def self_only(q: np.ndarray) -> str | None:
            if not model.self_collision(q):
                return None
            first, second = model.colliding_pairs(q)[0]
            return f"{first} with {second}"

        return self_only
    checker = obstacles if isinstance(obstacles, ArmCollision) else ArmCollision(model, obstacles)
    return lambda q: checker.explain(q) if checker.collides(q) else None


def _solutions(
    model: RobotModel,
    goal: np.ndarray,
    starts: list[np.ndarray],
    restarts: int,
    seed: int,
    pos_tol: float,
    rot_tol: float,
    found: list[np.ndarray],
) -> Iterator[np.ndarray]:
    """The DLS solutions from each seed, then (only while ``found`` is empty) from random starts."""
    for q0 in starts:
        q = model.ik(goal, q0=q0, in_robot_base=True, restarts=0, pos_tol=pos_tol, rot_tol=rot_tol)
        if q is not None:
            yield q
    rng = np.random.default_rng(seed)
    # Random starts within one turn of zero: the wide joints' other turns are reached by nearest_equivalent.
    low, high = np.maximum(model.lower, -np.pi), np.minimum(model.upper, np.pi)
    for _ in range(restarts):
        if found:
            return
        q = model.ik(goal, q0=rng.uniform(low, high), in_robot_base=True, restarts=0, pos_tol=pos_tol, rot_tol=rot_tol)
        if q is not None:
            yield q
