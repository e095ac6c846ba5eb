# ruff: noqa: N806 - math names (T_base_camera, R) follow the robotics convention
"""Place: take the object from the rear basket and put it into or onto the container (DREAM Sec. III-C).

.. code-block:: xml

    <Place query="{container}" target="{container_target}" object="{object}" error_code="{why}"/>

Run after Navigate has docked at the container. The script (`skills.manipulation.steps`):

1. close the last gap to the container, as Pickup does (`skills.manipulation.standoff`);
2. look down at it, segment it, and compute the placement point of Eq. (12): the median (x, y) of its points, and
   `place_margin` above the highest point within `place_window` of it (`skills.manipulation.placement`);
3. look into the basket, segment `object` there, and re-grasp it with the heuristic top-down grasp in two stages
   (pre-grasp above, straight down, close in 5 mm steps), then lift it straight out of the basket;
4. move the object to the pre-place point above the placement pose (the top-down TCP at the placement point),
   straight down to it, open, straight back up, and stow the arm. When the top-down pose is out of the arm's
   reach, the pose is tilted about the closing axis, keeping the held object's centre where the top-down pose
   puts it (our addition, as for Pickup).

Failures: ``not_found`` (the container, or the object in the basket, is not where the camera looks),
``unreachable``, ``grasp_failed``, ``dropped``, ``blocked``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from skills.leaf import config_port, query_port, target_port
from skills.manipulation.cartesian import straight_line
from skills.manipulation.grasp import Grasp, heuristic_grasps
from skills.manipulation.grasp_plan import choose_grasp
from skills.manipulation.ik import OutOfReach, solve_ik
from skills.manipulation.manipulation_leaf import BASKET_FLOOR, BASKET_WALL_TOP, ManipulationLeaf
from skills.manipulation.placement import placement_point
from skills.manipulation.steps import CloseOnObject, GripperTo, Step, StepContext
from skills.target import Target

FloatArray = NDArray[np.float64]


BASKET_PITCHES_DEG = (90.0, 75.0, 60.0)
"""The approaches offered for the re-grasp from the basket, in order (degrees below the horizon)."""


BASKET_INNER_HALF_M = (0.13, 0.19)
"""Half the basket's inside along x and y (the robot description's walls, 0.01 m thick, at 0.135 and 0.195)."""
NEAR_WALL_M = 0.08
"""An object whose centre is closer than this to a wall's inside has the gripper's body over that wall."""


def basket_viewpoint(object_xy: FloatArray, arm_xy: FloatArray) -> FloatArray:
    """Where the heuristic grasp should take its line of sight from, for an object in the basket.

    Its tilted approaches lean along that line, away from the viewpoint, which puts the gripper's body on the
    viewpoint's side of the object. Next to a wall, the viewpoint is on the far side from the wall: the body
    leans away from it and the fingers close along it (an orange rolled against the left wall: every top-down
    and arm-side tilt put the gripper's base into that wall). Elsewhere, the arm's base, as on a table.

    Args:
        object_xy: the object's footprint centre in the robot base frame.
        arm_xy: the arm's base on the floor plan.
    """
    x, y = float(object_xy[0] - BASKET_FLOOR[0]), float(object_xy[1] - BASKET_FLOOR[1])
    hx, hy = BASKET_INNER_HALF_M
    walls = {(1.0, 0.0): hx - x, (-1.0, 0.0): hx + x, (0.0, 1.0): hy - y, (0.0, -1.0): hy + y}
    outward, gap = min(walls.items(), key=lambda item: item[1])
    if gap > NEAR_WALL_M:
        return np.asarray(arm_xy, np.float64)
    return np.asarray(object_xy, np.float64)[:2] - np.asarray(outward)


class Place(ManipulationLeaf):
    """Re-grasp the object from the basket and place it in the container."""

    INPUT_PORTS: dict[str, PortInformation] = {
        "query": query_port("the container to place into"),
        "target": target_port("the localized container"),
        "object": PortInformation(data_type=str, description="the object in the basket to place", required=True),
        "place_margin": config_port("manipulation", "place_margin", "release height above the container (m)"),
        "place_window": config_port("manipulation", "place_window", "half window around its centre (m)"),
        "reach_distance": config_port("manipulation", "reach_distance", "dock this close to the container (m)"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}

    def on_start(self) -> Status:
        self.query = str(self.read("query"))
        self.object = str(self.read("object"))
        target = self.read("target")
        if not isinstance(target, Target):
            self.fail("not_found", f"Place needs a localized target for {self.query}, got {target!r}")
        self.place_at: FloatArray | None = None
        return self.begin(
            [
                self.decide("planning the approach", lambda ctx: self.approach_steps(target.position, self.query)),
                self.decide(
                    "planning the look", lambda ctx: self.look_steps(self.to_base(target.position), self.query)
                ),
                self.decide("finding the placement point", self._placement_steps),
                self.decide("choosing the re-grasp", self._regrasp_steps),
            ]
        )

    def _placement_steps(self, ctx: StepContext) -> Sequence[Step]:
        cfg = self.manipulation
        cloud = self.segment(self.query, self.query)
        self.place_at = placement_point(cloud.points, cfg.place_margin, cfg.place_window)
        x, y, z = self.place_at
        ctx.notes.append(f"placement point ({x:.2f}, {y:.2f}, {z:.2f}) m over {self.query}")
        self.container_keep_out = self.object_keep_out(cloud, margin=0.02)
        # The basket lies behind the arm: the camera looks down into it from above the deck.
        return self.look_steps(BASKET_FLOOR + np.array([0.0, 0.0, 0.05]), "the basket", distance=0.5)

    def _regrasp_steps(self, ctx: StepContext) -> Sequence[Step]:
        cfg = self.manipulation
        cloud = self.segment(self.object, f"{self.object} in the basket")
        self.refresh_scene([self.container_keep_out])
        grasps = heuristic_grasps(
            cloud.points,
            basket_viewpoint(cloud.points[:, :2].mean(axis=0), self.model.arm_base_in_robot_base[:2, 3]),
            support_z=float(BASKET_FLOOR[2]),
            # Top-down first; an object against the basket's wall leaves no room there for the gripper's body,
            # which a tilt away from the wall (towards the arm) lifts clear of it.
            pitches_deg=BASKET_PITCHES_DEG,
        )
        try:
            planned = choose_grasp(
                self.model,
                grasps,
                ctx.joints(),
                self.motion.planner.collision,
                pregrasp_offset=min(cfg.pregrasp_offset, 0.2),
                max_width=self.robot.gripper.range_m[1],
            )
        except OutOfReach as exc:
            self.fail("unreachable", f"cannot grasp {self.object} in the basket: {exc}")
        grasp = planned.grasp
        self.grasp = grasp
        # The object stands on the basket's floor, whose height the robot description gives.
        self.object_centre_z = float(np.percentile(cloud.points[:, 2], 98) + BASKET_FLOOR[2]) / 2
        assert planned.q_pregrasp is not None
        q_pre = planned.q_pregrasp
        high = self.robot.gripper.range_m[1]
        return [
            GripperTo("opening the gripper", high),
            self.arm_move("to the pre-grasp in the basket", lambda q: self.motion.to_configuration(q, q_pre)),
            self.arm_move("straight down into the basket", lambda q: self.motion.line_to(q, grasp.tcp_pose())),
            CloseOnObject("closing on the object", step=cfg.gripper_step, stall=cfg.gripper_stall),
            self.arm_move("lifting it out of the basket", self._lift_out, watch=True),
            self.decide("planning the placement", self._place_steps),
        ]

    def _lift_out(self, q: np.ndarray) -> object:
        """Straight up until the object's bottom clears the basket's walls by 5 cm."""
        T = self.model.fk_in_robot_base(q, "tcp")
        below = T[2, 3] - float(BASKET_FLOOR[2])  # how far the object reaches below the TCP, at most
        T[2, 3] = max(T[2, 3] + 0.1, BASKET_WALL_TOP + 0.05 + below)
        return self.motion.line_to(q, T)

    def _place_steps(self, ctx: StepContext) -> Sequence[Step]:
        self.refresh_scene([self.container_keep_out])  # the scene now, the object lifted out of the basket
        pose, q_pre = self._place_poses(ctx.joints())
        T_place = pose.tcp_pose()
        T_back = pose.tcp_pose(0.1)  # back out along the approach: straight up after a top-down placement
        high = self.robot.gripper.range_m[1]
        return [
            *self.tucked_move("to the pre-place", q_pre, watch=True),
            self.arm_move("straight down to the placement", lambda q: self.motion.line_to(q, T_place), watch=True),
            GripperTo("letting go", high),
            self.arm_move("straight back up", lambda q: self.motion.line_to(q, T_back), optional=True),
            *self.leave_steps(),
        ]

    def _place_poses(self, q_now: np.ndarray) -> tuple[Grasp, FloatArray]:
        """The TCP pose (as a `Grasp`: position, approach, closing) that puts the held object's centre where the
        paper's top-down placement pose puts it, and the configuration of the pre-place above it from which the
        arm can go straight down to it: top-down at several yaws first, then tilted about the closing axis (our
        addition, for the arm's reach); the pre-place 0.15 m above, or 0.08 m where that is out of reach."""
        assert self.place_at is not None
        # The top-down re-grasp put the TCP `offset` short of the object's centre along the approach (at the centre,
        # or higher for a tall object): the object hangs that far beyond the TCP along any approach.
        offset = float(self.grasp.position[2] - self.object_centre_z)
        # The paper's placement pose is the top-down TCP at (x_m, y_m, z_max): the object's centre hangs `offset`
        # below it, and a tilted pose puts the object's centre there too.
        centre = self.place_at - np.array([0.0, 0.0, offset])
        towards = math.atan2(float(self.place_at[1]), float(self.place_at[0]))
        collision = self.motion.planner.collision
        why = ""
        for pitch in (90.0, 60.0, 45.0, 30.0, 15.0, 0.0):
            for yaw in np.radians([0.0, 90.0, 45.0, -45.0]):
                closing = np.array([math.cos(yaw + towards), math.sin(yaw + towards), 0.0])
                along = np.array([-closing[1], closing[0], 0.0])
                if float(np.dot(along[:2], self.place_at[:2])) < 0:
                    along = -along  # tilted away from the robot
                p = math.radians(pitch)
                approach = math.cos(p) * along + np.array([0.0, 0.0, -math.sin(p)])
                pose = Grasp(centre - offset * approach, approach, closing, 0.0)
                try:
                    q = solve_ik(self.model, pose.tcp_pose(), [q_now], collision, restarts=2)
                except OutOfReach as exc:
                    why = str(exc)
                    continue
                for up in (0.15, 0.08):
                    T_pre = pose.tcp_pose()
                    T_pre[2, 3] += up
                    try:
                        q_pre = solve_ik(self.model, T_pre, [q, q_now], collision, restarts=2)
                        straight_line(self.model, q_pre, pose.tcp_pose(), obstacles=collision)
                    except OutOfReach as exc:
                        why = str(exc)
                        continue
                    return pose, q_pre
        self.fail("unreachable", f"the arm cannot hold {self.object} over {self.query}: {why}")


__all__ = ["Place"]
