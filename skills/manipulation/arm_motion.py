# ruff: noqa: N803 - math names (T_base_tcp, T) follow the robotics convention
"""The arm motions the manipulation leaves ask for: to a configuration, to a TCP pose, along a straight line.

One facade over the motion stack: IK (`skills.manipulation.ik`), joint planning with OMPL
(`skills.manipulation.joint_planner`), the Cartesian line (`skills.manipulation.cartesian`) and ruckig timing
(`skills.manipulation.timing`), all against one set of obstacle boxes (`skills.manipulation.scene_boxes`).
Every trajectory starts exactly at the configuration the caller gives (the arm's state now), so a backend
accepts it; failures are :class:`~skills.manipulation.ik.OutOfReach` or
:class:`~skills.manipulation.joint_planner.NoPath` with a one-sentence message a leaf can show.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from drivers.interfaces import JointTrajectory
from drivers.robot import RobotModel
from drivers.robot.model import Box
from skills.config import ManipulationConfig
from skills.manipulation.cartesian import straight_line
from skills.manipulation.ik import solve_ik
from skills.manipulation.joint_planner import JointPlanner
from skills.manipulation.timing import ArmLimits, along_path, rest_to_rest


class ArmMotion:
    """Plans and times arm trajectories among obstacle boxes (robot base frame). Not thread-safe."""

    def __init__(
        self,
        model: RobotModel,
        limits: ArmLimits | None = None,
        obstacles: Sequence[Box] = (),
        config: ManipulationConfig | None = None,
    ) -> None:
        """Prepare the planner and the limits.

        Args:
            model: the robot model.
            limits: the timing limits (default: the model's, scaled as ``config`` says).
            obstacles: the scene's boxes (see :func:`skills.manipulation.scene_boxes.boxes_from_points`).
            config: the motion parameters (default: `skills.config.ManipulationConfig`'s).

        Raises:
            ValueError: a box or a parameter is malformed.
        """
        self.model = model
        self.config = config if config is not None else ManipulationConfig()
        cfg = self.config
        self.limits = limits or ArmLimits.from_model(model, cfg.velocity_scale, cfg.acceleration_scale, cfg.jerk_scale)
        self.planner = JointPlanner(model, obstacles, resolution=cfg.joint_resolution)
        self.plan_seed = 0

    @property
    def obstacles(self) -> tuple[Box, ...]:
        """The obstacle boxes planned around now."""
        return self.planner.collision.boxes

    def set_obstacles(self, boxes: Sequence[Box]) -> None:
        """Replace the obstacle boxes (for example after the memory saw the scene again)."""
        self.planner.set_obstacles(boxes)

    def to_configuration(self, q_now: ArrayLike, q_goal: ArrayLike) -> JointTrajectory:
        """A collision-free trajectory from ``q_now`` to ``q_goal``, at rest at each planned waypoint.

        Raises:
            NoPath: the start or goal is invalid, or no path was found in the planning time.
        """
        start = np.asarray(q_now, dtype=float).reshape(6)
        path = self.planner.plan(start, q_goal, timeout_s=self.config.planning_timeout, seed=self.plan_seed)
        return rest_to_rest(path, self.limits, self.config.trajectory_dt)

    def through(self, q_now: ArrayLike, configurations: Sequence[ArrayLike]) -> JointTrajectory:
        """A collision-free trajectory from ``q_now`` through each of ``configurations`` in turn (planned leg by
        leg, at rest at each waypoint): a detour through a pose known to be clear when the direct way is not.

        Raises:
            NoPath: a leg's start or goal is invalid, or no path was found for it in the planning time.
        """
        path = [np.asarray(q_now, dtype=float).reshape(6)]
        for goal in configurations:
            leg = self.planner.plan(path[-1], goal, timeout_s=self.config.planning_timeout, seed=self.plan_seed)
            path.extend(leg[1:])
        return rest_to_rest(path, self.limits, self.config.trajectory_dt)

    def to_pose(
        self, q_now: ArrayLike, T_base_tcp: ArrayLike, seeds: Sequence[ArrayLike] = ()
    ) -> tuple[JointTrajectory, np.ndarray]:
        """A collision-free trajectory that puts the TCP at ``T_base_tcp``, and the configuration it ends in.

        Args:
            q_now: the arm's configuration now (rad); also the first IK seed.
            T_base_tcp: the 4x4 TCP pose in the robot base frame.
            seeds: more IK seeds after ``q_now``.

        Raises:
            OutOfReach: no collision-free IK solution.
            NoPath: no path to it.
        """
        start = np.asarray(q_now, dtype=float).reshape(6)
        q_goal = solve_ik(self.model, T_base_tcp, [start, *seeds], self.planner.collision)
        return self.to_configuration(start, q_goal), q_goal

    def line_to(self, q_now: ArrayLike, T_base_tcp: ArrayLike) -> tuple[JointTrajectory, np.ndarray]:
        """A trajectory that moves the TCP on a straight line to ``T_base_tcp``, and the configuration it ends in.

        Raises:
            OutOfReach: a point of the line has no IK solution, the arm would flip or collide, or the joint path
                leaves the line.
        """
        start = np.asarray(q_now, dtype=float).reshape(6)
        cfg = self.config
        path = straight_line(
            self.model, start, T_base_tcp, cfg.line_step, self.planner.collision, max_deviation_m=cfg.line_deviation
        )
        return along_path(path, self.limits, cfg.trajectory_dt), path[-1]
