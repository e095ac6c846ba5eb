# ruff: noqa: N803, N806 - math names (T_base_camera, R) follow the robotics convention
"""The base of Pickup and Place: a skill leaf that runs a queue of manipulation steps, with the pieces both share.

Both leaves do the same things in another order: close the last gap to the object (`skills.manipulation.standoff`),
look at it from above with the wrist camera, segment it (`skills.manipulation.perceive`), build the scene the arm
must not touch from the memory's occupied voxels (`skills.manipulation.scene_boxes`), and run two-stage
approaches (`skills.manipulation.grasp_plan`) with the arm planned by `skills.manipulation.arm_motion`.

The scene is the memory's, never the simulator's: the voxels within reach of the arm, in the robot base frame by
SLAM's base pose, less the object itself (its footprint and a margin, above its support) and less whatever lies
inside the base's own box (the robot's body and what its basket carries; the robot model checks those shapes).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from dream_bt.nodes.action_node import LeafFailure
from dream_bt.nodes.base import Status
from drivers.interfaces import Pose2D
from drivers.robot.model import FOOTPRINT_M, HOME, LOOK_AHEAD, Box
from skills.camera_view import robot_model
from skills.leaf import SkillLeaf
from skills.manipulation.arm_motion import ArmMotion
from skills.manipulation.ik import OutOfReach, solve_ik
from skills.manipulation.joint_planner import NoPath
from skills.manipulation.object_cloud import ObjectCloud
from skills.manipulation.perceive import segment_object
from skills.manipulation.scene_boxes import boxes_from_points, padded_box, points_map_to_base
from skills.manipulation.standoff import approach_pose
from skills.manipulation.steps import ArmMove, AwaitImage, BaseTo, Decide, GripperTo, Step, StepContext, StepQueue

FloatArray = NDArray[np.float64]

BASKET_FLOOR = np.array([-0.22, 0.0, 0.30])
"""The rear basket's floor centre in the robot base frame (the robot description's ``basket`` frame)."""

BASKET_WALL_TOP = 0.45
"""The basket's walls end this high above the floor (m)."""

TUCKED = np.array([0.0, -1.31, -1.24, 0.0, 2.55, 0.0])
"""The arm folded up over the deck: the gripper pointing down with the TCP 0.10 m ahead of the base's centre and
0.75 m above the floor, no link more than 0.17 m ahead of the centre (the base's front is at 0.37 m), so that
nothing of the arm stands out over the furniture the base docked at. Transport moves pass through it."""


def look_at_pose(camera: FloatArray, point: FloatArray) -> FloatArray:
    """The camera optical frame (z forward, x right, y down) at `camera` looking at `point` (robot base frame)."""
    z = np.asarray(point, np.float64) - np.asarray(camera, np.float64)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-6 else np.array([0.0, -1.0, 0.0])
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = camera
    return T


class ManipulationLeaf(SkillLeaf):
    """A skill leaf that runs `StepQueue` scripts on the arm, the gripper and the base."""

    CONFIG_SECTION: ClassVar[str] = "manipulation"

    def __init__(self, name: str) -> None:
        super().__init__(name)
        #: Counters over the leaf's runs (the benchmarks sum them by node type): runs started and succeeded, and
        #: failures by reason.
        self.stats: dict[str, int] = {"attempts": 0, "succeeded": 0}

    def on_setup(self) -> None:
        self.model = robot_model()
        self.motion = ArmMotion(self.model, config=self.section("manipulation"))
        #: The same planner around the scene widened by `scene_padding` (`with_margin` plans with it): a second
        #: collision model, so that switching between the two costs nothing (rebuilding one takes about 90 ms
        #: with 400 boxes).
        self.margin_motion = ArmMotion(self.model, config=self.section("manipulation"))

    def on_success(self) -> None:
        self.stats["succeeded"] += 1

    def on_failure(self, failure: Any) -> None:
        key = f"failed_{failure.reason}"
        self.stats[key] = self.stats.get(key, 0) + 1

    def begin(self, steps: Sequence[Step]) -> Status:
        """Start a script (from `on_start`)."""
        self.stats["attempts"] += 1
        self.ctx = StepContext(self.robot, self.memory)
        self.queue = StepQueue(steps)
        self.image_id: int | None = None
        self.docked_path: list[Pose2D] = []
        self.has_margin = False  # `margin_motion` holds this run's scene (set by `refresh_scene`)
        self.pending: LeafFailure | None = None
        return self.on_poll()

    def on_poll(self) -> Status:
        try:
            done = self.queue.tick(self.ctx)
        except LeafFailure as failure:
            if self.pending is not None:  # the clean-up itself failed: report the first failure
                raise self.pending from None
            # Before failing, leave the robot as the tree's recoveries expect it: the arm in its driving pose, the
            # base back where Navigate docked (the last approach left it too close to the furniture to turn).
            self.pending = failure
            self.queue = StepQueue(self.leave_steps(put_back=self.ctx.held_width is not None))
            self.feedback(f"{failure.message}; backing off")
            return Status.RUNNING
        if done:
            if self.pending is not None:
                raise self.pending
            return Status.SUCCESS
        step = self.queue.current
        self.feedback(step.label if step is not None else "")
        return Status.RUNNING

    def leave_steps(self, put_back: bool = False) -> list[Step]:
        """The last steps of a script, and the clean-up after a failure: tuck the arm over the deck, drive the base
        back to where Navigate docked it if the last approach moved it, then stow the arm in its driving pose
        (which, docked close, would reach over the table's edge).

        None of these fails the leaf when it cannot be planned: the object is where the script put it (in the
        basket, in the container) or the failure is reported anyway; a tuck that is skipped is made up for by the
        stow, and a stow that no path reaches is tried through the tucked pose, then from where the base stands
        after backing off, against the scene seen from there (the scene's boxes are in the base frame: a base
        that moved makes the old ones wrong).

        Args:
            put_back: the gripper holds the object (a failure after the grasp): it goes back into the basket,
                where the tree's next try looks for it.
        """
        steps: list[Step] = [
            self.arm_move(
                "tucking the arm", self.with_margin(lambda q: self.motion.to_configuration(q, TUCKED)), optional=True
            )
        ]
        if put_back:
            steps.append(self.decide("putting the object back into the basket", self._back_into_basket))
        if self.docked_path:
            steps += [
                BaseTo("backing off to the docking point", p, best_effort=True) for p in reversed(self.docked_path)
            ]
            steps.append(self.decide("looking at the scene from here", self._rescene))
        steps.append(
            self.arm_move(
                "stowing the arm", self.with_margin(lambda q: self.direct_or_tucked(q, LOOK_AHEAD)), optional=True
            )
        )
        return steps

    # ------------------------------------------------------------------ frames
    def to_base(self, point_map: Sequence[float]) -> FloatArray:
        """A map point in the robot base frame, by SLAM's base pose."""
        return points_map_to_base([point_map], self.robot.slam.base_pose().as_matrix())[0]

    def camera_in_base(self) -> FloatArray:
        """The camera optical frame in the base frame, from the joint encoders."""
        return np.asarray(self.model.camera_pose_in_base(self.ctx.joints()), np.float64)

    # ------------------------------------------------------------------ the scene
    def scene_boxes(self, keep_out: Sequence[tuple[FloatArray, float, float]] = ()) -> list[Box]:
        """The occupied voxels within reach, as boxes in the base frame.

        Args:
            keep_out: (centre, radius, floor) columns to leave out, in the base frame: the points within `radius`
                on the floor plan of `centre` and higher than `floor` (the object, above its support).
        """
        cfg = self.manipulation
        pose = self.robot.slam.base_pose()
        _, pts_map = self.memory.points_near(np.array([pose.x, pose.y, 0.6]), cfg.scene_radius + 0.6)
        pts = points_map_to_base(pts_map, pose.as_matrix())
        if len(pts):
            inside = (np.abs(pts[:, 0]) < FOOTPRINT_M[0] / 2 + 0.03) & (np.abs(pts[:, 1]) < FOOTPRINT_M[1] / 2 + 0.03)
            keep = ~(inside & (pts[:, 2] < 0.7))
            for centre, radius, floor in keep_out:
                near = np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]) < radius
                keep &= ~(near & (pts[:, 2] > floor))
            pts = pts[keep]
        origin = self.model.arm_base_in_robot_base[:3, 3]
        return boxes_from_points(pts, cell=cfg.scene_cell, max_range=cfg.scene_radius, origin=origin)

    def refresh_scene(self, keep_out: Sequence[tuple[FloatArray, float, float]] = ()) -> None:
        """Plan around the scene the memory knows now (`scene_boxes`), less the boxes the arm stands in: the arm
        is there, so that space is free (a voxel of the memory's error, or of the object the arm has just let
        go of). `margin_motion` gets the same boxes widened by `scene_padding`, for `with_margin`; a widened box
        that the arm stands in now is kept at its true size there.

        Args:
            keep_out: see `scene_boxes`.
        """
        q = self.ctx.joints()
        plain = self._set_clear_of_arm(self.motion, self.scene_boxes(keep_out), q)
        padding = self.manipulation.scene_padding
        self.has_margin = padding > 0
        if self.has_margin:
            self._set_clear_of_arm(self.margin_motion, [padded_box(b, padding) for b in plain], q, plain)

    @staticmethod
    def _set_clear_of_arm(
        motion: ArmMotion, boxes: list[Box], q: FloatArray, instead: list[Box] | None = None
    ) -> list[Box]:
        """Give `motion` the boxes, each one the arm at `q` overlaps dropped (or replaced by `instead`'s box of the
        same index); the boxes it got."""
        motion.set_obstacles(boxes)
        touching = set(motion.planner.collision.boxes_touching(q))
        if touching:
            if instead is None:
                boxes = [b for k, b in enumerate(boxes) if k not in touching]
            else:
                boxes = [instead[k] if k in touching else b for k, b in enumerate(boxes)]
            motion.set_obstacles(boxes)
        return boxes

    def with_margin(self, plan: Callable[[FloatArray], Any]) -> Callable[[FloatArray], Any]:
        """A planning function for a motion away from the object (to the basket, tucking, stowing, to the
        pre-place): planned around the scene widened by `scene_padding` (the memory's map and SLAM's pose are a
        few centimetres off, and a table edge beside the robot is where a swinging arm meets it), and where that
        finds no way, around the scene as the memory has it. `plan` plans with `self.motion`, which is
        `margin_motion` while it runs with the margin."""

        def planned(q: FloatArray) -> Any:
            if not self.has_margin:
                return plan(q)
            plain = self.motion
            self.motion = self.margin_motion
            try:
                return plan(q)
            except (OutOfReach, NoPath) as exc:
                self.ctx.notes.append(f"no way with the scene's margin ({exc}); planning without it")
            finally:
                self.motion = plain
            return plan(q)

        return planned

    def _rescene(self, ctx: StepContext) -> Sequence[Step]:
        self.refresh_scene()
        return []

    @staticmethod
    def object_keep_out(cloud: ObjectCloud, margin: float = 0.04) -> tuple[FloatArray, float, float]:
        """The column of the object itself: its footprint's radius plus `margin`, above its lowest point less 2 cm."""
        pts = cloud.points
        centre = np.median(pts, axis=0)
        radius = float(np.max(np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]))) + margin
        return centre, radius, float(np.percentile(pts[:, 2], 2)) - 0.02

    # ------------------------------------------------------------------ steps both leaves use
    def approach_steps(self, target_map: Sequence[float], what: str) -> list[Step]:
        """Drive the base closer to a map point, facing it, until it is within the arm's reach (`reach_distance`),
        if needed (`skills.manipulation.standoff`); the way back is kept for `leave_steps`."""
        cfg = self.manipulation
        pose = self.robot.slam.base_pose()
        approach = approach_pose(
            self.memory.grid_maps(),
            pose,
            (float(target_map[0]), float(target_map[1])),
            cfg.reach_distance,
            arm_offset=float(self.model.arm_base_in_robot_base[0, 3]),
        )
        if not approach.poses:
            return []
        goal = approach.poses[-1]
        moved = math.hypot(goal.x - pose.x, goal.y - pose.y)
        turned = abs(math.remainder(goal.theta - pose.theta, 2 * math.pi))
        if moved < 0.03 and turned < math.radians(5):
            return []
        self.ctx.notes.append(
            f"closing in on {what}: {moved:.2f} m in {len(approach.poses)} legs, it is then {approach.distance:.2f} m"
            f" away ({approach.arm_distance:.2f} m from the arm)"
        )
        # The way back retraces the legs: from a base that backed off to turn, the straight line would not be clear.
        self.docked_path = [pose, *approach.poses[:-1]]
        return [
            BaseTo(f"driving {moved:.2f} m closer to {what}" + (f" (leg {k + 1})" if k else ""), p, best_effort=True)
            for k, p in enumerate(approach.poses)
        ]

    def look_steps(self, point_base: FloatArray, what: str, distance: float | None = None) -> list[Step]:
        """Move the wrist camera to look down at a base-frame point from `view_distance`, then take an image."""
        cfg = self.manipulation
        self.refresh_scene()
        d = cfg.view_distance if distance is None else distance
        point = np.asarray(point_base, np.float64)
        towards = point[:2] / max(float(np.linalg.norm(point[:2])), 1e-6)
        q_view = None
        # From above the point, on the robot's side (the view the wrist camera gets over a table's edge); where the
        # arm cannot take that pose without touching the scene, steeper and nearer or farther ones; for a point
        # deep on a high counter, out of reach from above, flatter ones (the camera nearer the counter's height).
        for elevation_deg in (cfg.view_elevation, 70.0, 89.0, 40.0, 25.0, 12.0):
            elevation = math.radians(elevation_deg)
            offset = np.array(
                [-towards[0] * math.cos(elevation), -towards[1] * math.cos(elevation), math.sin(elevation)]
            )
            for scale in (1.0, 0.8, 1.25, 0.6):
                try:
                    q_view = self._camera_ik(look_at_pose(point + d * scale * offset, point))
                    break
                except OutOfReach:
                    continue
            if q_view is not None:
                break
        if q_view is None:
            self.fail("unreachable", f"the wrist camera cannot look at {what} from any of its viewing poses")
        goal = q_view
        return [
            self.arm_move(f"looking at {what}", lambda q: self.direct_or_tucked(q, goal)),
            AwaitImage(f"looking at {what}", None, self._set_image),
        ]

    def _camera_ik(self, T_base_camera: FloatArray, restarts: int = 8) -> FloatArray:
        """A collision-free configuration that puts the camera at `T_base_camera` (the current configuration and
        the named ones as seeds first, then seeded random ones).

        Raises:
            OutOfReach: none found.
        """
        model = self.model
        rng = np.random.default_rng(0)
        low, high = np.maximum(model.lower, -np.pi), np.minimum(model.upper, np.pi)
        seeds = [self.ctx.joints(), LOOK_AHEAD, HOME] + [rng.uniform(low, high) for _ in range(restarts)]
        for q0 in seeds:
            q = model.ik(T_base_camera, frame="camera", q0=q0, in_robot_base=True, restarts=0, collision_free=True)
            if q is not None and not self.motion.planner.collision.collides(q):
                return np.asarray(q, np.float64)
        raise OutOfReach("no collision-free arm configuration gives that view")

    def _set_image(self, image_id: int) -> None:
        self.image_id = image_id

    def arm_move(
        self, label: str, plan: Callable[[FloatArray], Any], watch: bool = False, optional: bool = False
    ) -> ArmMove:
        """An arm motion whose planning failures fail the leaf as ``unreachable`` (or, `optional`, skip it: a
        retreat that the next motion's plan makes up for)."""

        def planned(q: FloatArray) -> Any:
            try:
                result = plan(q)
            except (OutOfReach, NoPath) as exc:
                if optional:
                    self.ctx.notes.append(f"skipped {label}: {exc}")
                    return None
                self.fail("unreachable", f"the arm cannot move {label.replace('to ', '', 1)}: {exc}")
            return result[0] if isinstance(result, tuple) else result

        return ArmMove(label, planned, watch_held=0.004 if watch else None)

    def segment(self, query: str, what: str) -> ObjectCloud:
        """The object in the image the last look took (fails ``not_found`` when it is not there)."""
        from skills.observe import recent_image_ids

        since = self.memory.observations.get(self.image_id).timestamp if self.image_id is not None else None
        ids = recent_image_ids(self.memory, since=since, count=3) if since is not None else []
        cloud = segment_object(self.localizer, query, ids, self.camera_in_base())
        if isinstance(cloud, str):
            self.fail("not_found", cloud)
        self.ctx.notes.append(f"segmented {what}: {len(cloud)} points in image {cloud.image_id}")
        return cloud

    def basket_drop_configuration(self, q_now: FloatArray, size: float) -> FloatArray | None:
        """A top-down TCP pose over the basket's centre, high enough for a held object of `size` metres to clear
        its walls by 5 cm (None: out of reach)."""
        for yaw in (0.0, np.pi / 2, -np.pi / 2, np.pi):
            T = np.eye(4)
            c, s = np.cos(yaw), np.sin(yaw)
            T[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([1.0, -1.0, -1.0])
            T[:3, 3] = [BASKET_FLOOR[0], BASKET_FLOOR[1], BASKET_WALL_TOP + 0.05 + size]
            try:
                return solve_ik(self.model, T, [q_now], self.motion.planner.collision, restarts=12)
            except OutOfReach:
                continue
        return None

    def _back_into_basket(self, ctx: StepContext) -> Sequence[Step]:
        q_drop = self.basket_drop_configuration(ctx.joints(), 0.12)
        if q_drop is None:
            return []
        goal = q_drop
        return [
            self.arm_move("over the basket", lambda q: self.direct_or_tucked(q, goal), optional=True),
            GripperTo("letting go over the basket", self.robot.gripper.range_m[1]),
        ]

    def direct_or_tucked(self, q: FloatArray, goal: FloatArray) -> Any:
        """The direct path to `goal`, or where none is found, the detour through the tucked pose."""
        try:
            return self.motion.to_configuration(q, goal)
        except NoPath:
            return self.motion.through(q, [TUCKED, goal])

    def tucked_move(self, label: str, goal: FloatArray, watch: bool = False) -> list[Step]:
        """To `goal` through the tucked pose (`TUCKED`, the arm folded over the deck): a swing from
        the table to the basket then stays over the base, where the memory may not have seen the furniture
        beside the robot that an arm swung out wide would meet."""
        return [
            self.arm_move(
                "tucking the arm", self.with_margin(lambda q: self.motion.to_configuration(q, TUCKED)), watch=watch
            ),
            self.arm_move(label, self.with_margin(lambda q: self.motion.to_configuration(q, goal)), watch=watch),
        ]

    def decide(self, label: str, fn: Callable[[StepContext], Sequence[Step]]) -> Decide:
        """A `Decide` step."""
        return Decide(label, fn)


__all__ = ["BASKET_FLOOR", "BASKET_WALL_TOP", "TUCKED", "ManipulationLeaf", "look_at_pose"]
