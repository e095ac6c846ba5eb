# ruff: noqa: N806 - math names (T_base_camera, R) follow the robotics convention
"""Pickup: grasp the localized object and store it in the robot's rear basket (DREAM Sec. III-C).

.. code-block:: xml

    <Pickup query="{object}" target="{object_target}" two_stage="true" error_code="{why}"/>

Run after Navigate has docked at the object. The script (`skills.manipulation.steps`):

1. close the last gap: drive straight at the object until it is `reach_distance` away, or the base's rectangle
   would meet the table (`skills.manipulation.standoff`);
2. look down at it with the wrist camera from `view_distance`, detect, verify and segment it in the new image,
   and back-project the mask into the base frame (`skills.manipulation.perceive`);
3. grasp candidates: a grasp server's proposals on the object's mask, when `grasp_server` is set, then the
   heuristic grasp of Eq. (10)-(11), top-down first (`skills.manipulation.grasp`); the first the arm can execute
   without touching the scene the memory knows (`skills.manipulation.grasp_plan`);
4. open the gripper; with `two_stage` (the paper's default), to the pre-grasp p - 0.25 a by a collision-free
   joint path, then straight to p; without, straight to the grasp configuration in joint space (the ablation);
5. close in 5 mm steps, watching the width, until a step moves the fingers less than 1 mm: held; the mechanical
   limit without a stall fails ``grasp_failed``;
6. lift by backing out along the approach by `lift_height` (straight up after a top-down grasp), then move over
   the basket, watching the width all the way: fingers that
   close further mean the object slipped out (``dropped``); open, and stow the arm in the driving pose.

A failure names its reason: ``not_found`` (the camera does not show the object here: Reacquire), ``unreachable``
(no grasp the arm can reach), ``grasp_failed``, ``dropped``, ``blocked`` (the arm or the base met something).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from skills.leaf import config_port, query_port, target_port
from skills.manipulation.grasp import Grasp, heuristic_grasps
from skills.manipulation.grasp_plan import PlannedGrasp, choose_grasp
from skills.manipulation.grasp_proposals import GraspServerClient, GraspServerError, on_mask, to_grasp
from skills.manipulation.ik import OutOfReach
from skills.manipulation.manipulation_leaf import ManipulationLeaf
from skills.manipulation.object_cloud import ObjectCloud
from skills.manipulation.steps import CloseOnObject, GripperTo, Step, StepContext
from skills.target import Target

UP = np.array([0.0, 0.0, 1.0])


class Pickup(ManipulationLeaf):
    """Grasp the object and store it in the rear basket."""

    INPUT_PORTS: dict[str, PortInformation] = {
        "query": query_port("the object to pick"),
        "target": target_port("the localized object"),
        "two_stage": config_port("manipulation", "two_stage", "pre-grasp, then a straight final approach"),
        "pregrasp_offset": config_port("manipulation", "pregrasp_offset", "pre-grasp distance back along a (m)"),
        "reach_distance": config_port("manipulation", "reach_distance", "dock this close to the object (m)"),
        "lift_height": config_port("manipulation", "lift_height", "lift straight up by this after the grasp (m)"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}

    def on_start(self) -> Status:
        self.query = str(self.read("query"))
        target = self.read("target")
        if not isinstance(target, Target):
            self.fail("not_found", f"Pickup needs a localized target for {self.query}, got {target!r}")
        self.target = target
        self.planned: PlannedGrasp | None = None
        return self.begin(
            [
                self.decide("planning the approach", lambda ctx: self.approach_steps(target.position, self.query)),
                self.decide(
                    "planning the look", lambda ctx: self.look_steps(self.to_base(target.position), self.query)
                ),
                self.decide("choosing a grasp", self._grasp_steps),
            ]
        )

    # ------------------------------------------------------------------ the grasp
    def _grasp_steps(self, ctx: StepContext) -> Sequence[Step]:
        cfg = self.manipulation
        cloud = self.segment(self.query, self.query)
        self.cloud = cloud
        self.refresh_scene([self.object_keep_out(cloud)])
        candidates = self._proposals(cloud)
        if cfg.heuristic_grasp:
            candidates += heuristic_grasps(
                cloud.points, self.model.arm_base_in_robot_base[:2, 3], support_z=cloud.support_z
            )
        try:
            planned = choose_grasp(
                self.model,
                candidates,
                ctx.joints(),
                self.motion.planner.collision,
                pregrasp_offset=cfg.pregrasp_offset,
                two_stage=cfg.two_stage,
                max_width=self.robot.gripper.range_m[1],
            )
        except OutOfReach as exc:
            self.fail("unreachable", f"cannot grasp {self.query}: {exc}")
        self.planned = planned
        grasp = planned.grasp
        ctx.notes.append(
            f"{grasp.source} grasp at ({grasp.position[0]:.2f}, {grasp.position[1]:.2f}, {grasp.position[2]:.2f}) m, "
            f"yaw {np.degrees(grasp.yaw):.0f} deg, pitch {grasp.pitch_deg:.0f} deg"
        )
        high = self.robot.gripper.range_m[1]
        steps: list[Step] = [GripperTo("opening the gripper", high)]
        if planned.q_pregrasp is not None:
            q_pre = planned.q_pregrasp
            steps += [
                self.arm_move("to the pre-grasp", lambda q: self.motion.to_configuration(q, q_pre)),
                self.arm_move("straight to the grasp", lambda q: self.motion.line_to(q, grasp.tcp_pose())),
            ]
        else:
            q_grasp = planned.q_grasp
            steps.append(self.arm_move("to the grasp", lambda q: self.motion.to_configuration(q, q_grasp)))
        steps += [
            CloseOnObject("closing on the object", step=cfg.gripper_step, stall=cfg.gripper_stall),
            self.arm_move("lifting the object", self._lift, watch=True),
            self.decide("planning the way to the basket", self._basket_steps),
        ]
        return steps

    def _proposals(self, cloud: ObjectCloud) -> list[Grasp]:
        """The grasp server's proposals on the object's mask (none when no server is configured)."""
        cfg = self.manipulation
        if not cfg.grasp_server:
            return []
        view = self.localizer.image_view(cloud.image_id)
        if view is None or view.depth is None or cloud.mask is None or not cloud.segmented:
            return []
        mask = cloud.mask
        try:
            proposals = GraspServerClient(cfg.grasp_server, cfg.grasp_timeout).propose(
                view.rgb, view.depth, view.intrinsics, mask, self.query
            )
        except GraspServerError as exc:
            # The paper's fallback: when the learned proposals fail, the heuristic grasp is used.
            self.ctx.notes.append(f"no grasp proposals ({exc}); using the heuristic grasp")
            return []
        T = self.camera_in_base()
        return [to_grasp(p, T) for p in proposals if on_mask(p, mask, view.intrinsics)]

    def _lift(self, q: np.ndarray) -> object:
        """Back out along the final approach by `lift_height` (straight up after a top-down grasp, up and towards
        the robot after a tilted one: the way in was free and within reach); where that line is out of reach,
        straight up, then half as far.

        Raises:
            OutOfReach: none of these lines can be followed.
        """
        assert self.planned is not None
        height = self.manipulation.lift_height
        first: OutOfReach | None = None
        for direction, d in ((-self.planned.grasp.approach, height), (UP, height), (UP, height / 2)):
            T = self.model.fk_in_robot_base(q, "tcp")
            T[:3, 3] += d * direction
            try:
                return self.motion.line_to(q, T)
            except OutOfReach as exc:
                first = first or exc
        assert first is not None
        raise first

    # ------------------------------------------------------------------ the basket
    def _basket_steps(self, ctx: StepContext) -> Sequence[Step]:
        q_drop = self._drop_configuration(ctx.joints())
        high = self.robot.gripper.range_m[1]
        return [
            *self.tucked_move("over the basket", q_drop, watch=True),
            GripperTo("letting go over the basket", high),
            *self.leave_steps(),
        ]

    def _drop_configuration(self, q_now: np.ndarray) -> np.ndarray:
        """Over the basket, high enough for the held object to clear its walls."""
        assert self.planned is not None
        size = max(float(np.ptp(self.cloud.points[:, 2])), self.planned.grasp.width)
        q = self.basket_drop_configuration(q_now, size)
        if q is None:
            self.fail("unreachable", f"the arm cannot reach over the basket with {self.query}")
        return q


__all__ = ["Pickup"]
