"""Collision-free joint paths: the direct segment when it is free, else OMPL's RRTConnect and path shortcutting.

A configuration is valid when it lies within the joint limits and :class:`skills.manipulation.collision.ArmCollision`
finds no self collision and no contact of the arm, gripper or camera with an obstacle box. A segment is free
when every point interpolated along it at the joint resolution (Euclidean, in rad, as OMPL's discrete motion
validator steps) is valid. Planning is seeded (OMPL's global seed, set before each planner is made), so the same
problem gives the same path.

The planner samples within the joint limits, narrowed to π around the start and goal on each joint: joints 1, 4
and 6 turn through ±2π, and a path that wanders a full turn away is never the one wanted.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from drivers.robot import RobotModel
from drivers.robot.model import Box
from skills.manipulation.collision import ArmCollision

# OMPL logs every planner run at INFO on stderr; a behavior-tree leaf reports its own failures.
ou.setLogLevel(ou.LOG_WARN)


PLAN_ATTEMPTS = 3
"""Plans tried (with different seeds) before a path that fails the final segment check is given up."""


class NoPath(ValueError):  # noqa: N818 - the name the leaves catch (issue 11)
    """No collision-free joint path joins the two configurations (the message says why)."""


class JointPlanner:
    """Joint-space paths for the arm among obstacle boxes (robot base frame).

    Not thread-safe (the collision check holds Pinocchio data; OMPL's seed is global).
    """

    def __init__(
        self, model: RobotModel, obstacles: Sequence[Box] = (), resolution: float = 0.02, shortcut_steps: int = 20
    ) -> None:
        """Prepare the checks.

        Args:
            model: the robot model (limits, shapes).
            obstacles: boxes the arm must not touch, as (centre xyz, half extents xyz, yaw) in ``base_link`` (m).
            resolution: the joint-space step at which segments are checked (rad, Euclidean over the 6 joints).
            shortcut_steps: random shortcuts tried on each path (OMPL's ``reduceVertices`` steps).

        Raises:
            ValueError: a box is malformed or the resolution is not positive.
        """
        if not resolution > 0:
            raise ValueError(f"the joint resolution must be positive; got {resolution}")
        self.model = model
        self.resolution = float(resolution)
        self.shortcut_steps = int(shortcut_steps)
        self.collision = ArmCollision(model, obstacles)

    def set_obstacles(self, boxes: Sequence[Box]) -> None:
        """Replace the obstacle boxes."""
        self.collision.set_boxes(boxes)

    def why_invalid(self, q: ArrayLike) -> str | None:
        """Why ``q`` is not a valid configuration (``outside the joint limits``, ``link3_0 with ...``), or None."""
        qq = np.asarray(q, dtype=float).reshape(6)
        if not self.model.within_limits(qq):
            return "outside the joint limits"
        return self.collision.explain(qq) if self.collision.collides(qq) else None

    def valid(self, q: ArrayLike) -> bool:
        """Whether ``q`` is within the joint limits and collision-free."""
        qq = np.asarray(q, dtype=float).reshape(6)
        return self.model.within_limits(qq) and not self.collision.collides(qq)

    def segment_free(self, q0: ArrayLike, q1: ArrayLike) -> bool:
        """Whether every point of the straight joint segment, at the joint resolution, is valid (ends included)."""
        a = np.asarray(q0, dtype=float).reshape(6)
        b = np.asarray(q1, dtype=float).reshape(6)
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / self.resolution))
        if not (self.valid(a) and self.valid(b)):
            return False
        # Coarse to fine, as OMPL's motion validator does: a blocked segment is usually found in a few checks.
        return all(self.valid(a + (b - a) * (k / n)) for k in _coarse_to_fine(n))

    def plan(self, q0: ArrayLike, q1: ArrayLike, timeout_s: float = 1.0, seed: int = 0) -> list[np.ndarray]:
        """A collision-free path from ``q0`` to ``q1`` as waypoints (``q0`` first, ``q1`` last, both exact).

        Args:
            q0: the start configuration (rad).
            q1: the goal configuration (rad).
            timeout_s: planning time allowed to RRTConnect (s); shortcutting comes after it.
            seed: OMPL's random seed for this plan.

        Raises:
            NoPath: the start or the goal is invalid (the message says which and what it collides with), or
                RRTConnect found no path in time.
        """
        start = np.asarray(q0, dtype=float).reshape(6)
        goal = np.asarray(q1, dtype=float).reshape(6)
        for name, q in (("start", start), ("goal", goal)):
            why = self.why_invalid(q)
            if why is not None:
                raise NoPath(f"the arm's {name} configuration is invalid: {why}")
        if self.segment_free(start, goal):
            return [start.copy(), goal.copy()]
        for attempt in range(PLAN_ATTEMPTS):
            path = self._rrt_connect(start, goal, timeout_s, seed + 1000 * attempt)
            path[0], path[-1] = start.copy(), goal.copy()
            # OMPL steps a segment at points a rounding away from ours: a path that grazes an obstacle between
            # them is planned again with another seed.
            if all(self.segment_free(a, b) for a, b in itertools.pairwise(path)):
                return path
        raise NoPath(f"every planned arm path grazed an obstacle between its waypoints ({PLAN_ATTEMPTS} tries)")

    def _rrt_connect(self, start: np.ndarray, goal: np.ndarray, timeout_s: float, seed: int) -> list[np.ndarray]:
        space = ob.RealVectorStateSpace(6)
        bounds = ob.RealVectorBounds(6)
        low = np.maximum(self.model.lower, np.minimum(start, goal) - np.pi)
        high = np.minimum(self.model.upper, np.maximum(start, goal) + np.pi)
        for i in range(6):
            bounds.setLow(i, float(low[i]))
            bounds.setHigh(i, float(high[i]))
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        setup.setStateValidityChecker(lambda state: not self.collision.collides(state[0:6]))
        info = setup.getSpaceInformation()
        info.setStateValidityCheckingResolution(self.resolution / space.getMaximumExtent())
        # OMPL complains when its seed is set after sampling started; later samplers still follow the new seed.
        level = ou.getLogLevel()
        ou.setLogLevel(ou.LOG_NONE)
        ou.RNG.setSeed(seed + 1)  # 0 is refused
        ou.setLogLevel(level)
        setup.setPlanner(og.RRTConnect(info))
        s, g = space.allocState(), space.allocState()
        s[0:6] = [float(v) for v in start]
        g[0:6] = [float(v) for v in goal]
        setup.setStartAndGoalStates(s, g)
        status = setup.solve(timeout_s)
        if status.getStatus() != ob.PlannerStatus.EXACT_SOLUTION:
            raise NoPath(f"no collision-free arm path found in {timeout_s:g} s ({status.asString()})")
        solution = setup.getSolutionPath()
        # Shortcutting with a step budget rather than a time budget, so that a seed gives one answer: random
        # vertex pairs joined where the segment is free, then the rope shortcut along the remaining corners.
        simplifier = og.PathSimplifier(info)
        simplifier.reduceVertices(solution, self.shortcut_steps)
        simplifier.ropeShortcutPath(solution)
        return [np.array(solution.getState(k)[0:6]) for k in range(solution.getStateCount())]


def _coarse_to_fine(n: int) -> list[int]:
    """The interior indices 1..n-1 of an n-step segment, halving the stride: n/2 first, then n/4 and 3n/4, ..."""
    order: list[int] = []
    seen = {0, n}
    stride = 1 << max(0, (n - 1).bit_length() - 1)
    while stride >= 1:
        for k in range(stride, n, stride):
            if k not in seen:
                seen.add(k)
                order.append(k)
        stride //= 2
    return order
