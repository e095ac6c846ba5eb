"""The robot model: dream-bt's own description of the Ranger Mini 3.0 + xArm6 + gripper + wrist D435i.

Kinematics, joint limits, named frames, inverse kinematics and collision checks with primitive shapes, on
Pinocchio and coal. The description is ``dream_xarm6.urdf`` beside this module; docs/robot.md lists its frames,
numbers and sources.

Two reference frames are used throughout:

* the **arm base** frame ``link_base`` (UFACTORY's convention: z up the first joint, x forward), in which
  :meth:`RobotModel.fk` and :meth:`RobotModel.ik` work by default;
* the **robot base** frame ``base_link``: the mobile base's centre on the floor, x forward, y left, z up, in which
  :meth:`RobotModel.fk_in_robot_base` and the obstacle boxes of :meth:`RobotModel.collides_with_boxes` are given.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from drivers.interfaces import D435I_640X480

DEFAULT_URDF = Path(__file__).resolve().parent / "dream_xarm6.urdf"
"""dream-bt's own robot description (package data)."""

ARM_JOINTS: tuple[str, ...] = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")

FRAME_ALIASES: dict[str, str] = {
    "camera": "camera_color_optical_frame",
    "depth_camera": "camera_depth_optical_frame",
    "robot_base": "base_link",
    "arm_base": "link_base",
}
"""Short names accepted wherever a frame is asked for."""

MOVEIT_VELOCITY_LIMIT = 2.14
"""rad/s per joint: UFACTORY's MoveIt configuration (the URDF itself says 3.14)."""

ACCELERATION_LIMIT = 4.0
"""rad/s² per joint for trajectory timing: a conservative project choice, well under the controller's maximum."""

JERK_LIMIT = 40.0
"""rad/s³ per joint for trajectory timing: a project choice (ruckig needs one; UFACTORY publishes none)."""

HOME = np.array([0.0, -1.05, -0.48, 0.0, 1.53, 0.0])
"""The stowed configuration: upper arm tilted back, gripper pointing straight down with the TCP 0.20 m ahead of
and 0.25 m above the arm base (0.36 m ahead of the base centre, 0.55 m above the floor), inside the footprint."""

LOOK_AHEAD = np.array([0.0, -1.62, -0.36, 0.0, 1.11, 0.0])
"""A viewing configuration: the wrist camera about 0.85 m above the floor, looking forward and 40° down."""

FOOTPRINT_M = (0.74, 0.50)
"""Ranger Mini 3.0 footprint, length x width (m)."""

GRIPPER_RANGE_M = (0.0, 0.086)
"""xArm gripper opening, closed to fully open (m)."""

TCP_OFFSET_M = 0.172
"""Distance from the flange to the tool centre point along the flange's z axis (UFACTORY's xArm gripper TCP)."""

Box = tuple[ArrayLike, ArrayLike, float]
"""An obstacle box: (centre xyz, half extents xyz, yaw about z in rad), in the robot base frame (m)."""


class RobotModelError(ValueError):
    """The robot description cannot be used (missing file, wrong joints, unknown frame)."""


def _as_q(q: ArrayLike) -> np.ndarray:
    arr = np.asarray(q, dtype=float).reshape(-1)
    if arr.shape != (6,):
        raise ValueError(f"expected 6 joint angles, got an array of shape {np.shape(q)}")
    return arr


class RobotModel:
    """The mobile manipulator's kinematics, limits, frames and collision shapes.

    Build it with :meth:`load`. Not thread-safe: each thread should hold its own instance (loading takes a few
    milliseconds).

    Attributes:
        urdf_path: the description it was built from.
        joint_names: the 6 arm joints, in configuration order.
        lower, upper: position limits (rad), UFACTORY's.
        urdf_velocity_limits: the URDF's velocity limits (3.14 rad/s).
        velocity_limits: the limits to plan with (UFACTORY's MoveIt value, 2.14 rad/s).
        acceleration_limits, jerk_limits: the limits to time trajectories with (project choices, see docs/robot.md).
        home: a safe stowed configuration.
        named_configurations: ``home`` and ``look_ahead`` (see the module constants).
        footprint: base length and width (m).
        gripper_range_m: gripper opening range (m).
        tcp_offset_m: flange to TCP distance (m).
        camera_intrinsics: the wrist colour camera's nominal intrinsics.
        arm_base_in_robot_base: 4x4 pose of ``link_base`` in ``base_link``.
    """

    def __init__(self, model: pin.Model, collision_model: pin.GeometryModel, urdf_path: Path) -> None:
        """Wrap a Pinocchio model and its collision geometry; use :meth:`load` instead of calling this.

        Raises:
            RobotModelError: the model's joints are not the six xArm6 joints or a required frame is absent.
        """
        names = tuple(str(n) for n in model.names[1:])
        if names != ARM_JOINTS or model.nq != 6:
            raise RobotModelError(f"{urdf_path}:1: joints {names}; expected exactly the xArm6 joints {ARM_JOINTS}")
        for frame in ("base_link", "link_base", "flange", "tcp", *FRAME_ALIASES.values()):
            if not model.existFrame(frame):
                raise RobotModelError(f"{urdf_path}:1: no frame {frame!r}; expected dream-bt's robot description")
        self.urdf_path = urdf_path
        self._model = model
        self._data = model.createData()
        self._geom = collision_model
        self.joint_names: tuple[str, ...] = names
        self.lower: np.ndarray = np.array(model.lowerPositionLimit, dtype=float)
        self.upper: np.ndarray = np.array(model.upperPositionLimit, dtype=float)
        self.urdf_velocity_limits: np.ndarray = np.array(model.velocityLimit, dtype=float)
        self.velocity_limits: np.ndarray = np.full(6, MOVEIT_VELOCITY_LIMIT)
        self.acceleration_limits: np.ndarray = np.full(6, ACCELERATION_LIMIT)
        self.jerk_limits: np.ndarray = np.full(6, JERK_LIMIT)
        self.home: np.ndarray = HOME.copy()
        self.named_configurations: dict[str, np.ndarray] = {"home": HOME.copy(), "look_ahead": LOOK_AHEAD.copy()}
        self.footprint: tuple[float, float] = FOOTPRINT_M
        self.gripper_range_m: tuple[float, float] = GRIPPER_RANGE_M
        self.camera_intrinsics = D435I_640X480
        self._frame_ids: dict[str, int] = {str(f.name): i for i, f in enumerate(model.frames) if str(f.name)}
        self._frame_ids.pop("universe", None)
        for alias, target in FRAME_ALIASES.items():
            self._frame_ids[alias] = self._frame_ids[target]
        q0 = pin.neutral(model)
        pin.framesForwardKinematics(model, self._data, q0)
        self._arm_base = pin.SE3(self._data.oMf[self._frame_ids["link_base"]])
        self._arm_base_inv = self._arm_base.inverse()
        self.arm_base_in_robot_base: np.ndarray = np.asarray(self._arm_base.homogeneous)
        tcp = self._arm_base_inv * self._data.oMf[self._frame_ids["tcp"]]
        flange = self._arm_base_inv * self._data.oMf[self._frame_ids["flange"]]
        self.tcp_offset_m: float = float(np.linalg.norm(flange.actInv(tcp).translation))
        self._moving = np.array([i for i, g in enumerate(collision_model.geometryObjects) if g.parentJoint > 0])
        self._all = np.arange(len(collision_model.geometryObjects))
        # Bounding-sphere radii for a cheap cull before the exact test (every URDF primitive is centred on the
        # origin of its own placement, so the sphere's centre is the placement's translation).
        radii = []
        for g in collision_model.geometryObjects:
            g.geometry.computeLocalAABB()
            radii.append(float(g.geometry.aabb_radius) + float(np.linalg.norm(g.geometry.aabb_center)))
        self._radii = np.array(radii)
        self._parents = np.array([g.parentJoint for g in collision_model.geometryObjects], dtype=int)
        self._local_centres = np.array([g.placement.translation for g in collision_model.geometryObjects])
        self._set_self_collision_pairs()
        self._geom_data = pin.GeometryData(self._geom)

    # ------------------------------------------------------------------ construction
    @classmethod
    def load(cls, urdf: Path | None = None) -> RobotModel:
        """Build the model from a URDF, by default dream-bt's own ``dream_xarm6.urdf``.

        Raises:
            RobotModelError: the file is missing, unreadable, or not a dream-bt robot description.
        """
        path = Path(urdf) if urdf is not None else DEFAULT_URDF
        if not path.is_file():
            raise RobotModelError(f"{path}:1: no such robot description; expected a URDF file")
        try:
            model = pin.buildModelFromUrdf(str(path))
            geom = pin.buildGeomFromUrdf(model, str(path), pin.COLLISION)
        except (RuntimeError, ValueError) as exc:
            raise RobotModelError(f"{path}:1: Pinocchio could not read it ({exc}); expected a valid URDF") from exc
        return cls(model, geom, path)

    def _set_self_collision_pairs(self) -> None:
        # A pair is checked unless both shapes ride on the same body or on bodies joined by one joint (their
        # shapes touch by construction), or unless neither moves. Shapes of the fixed base (joint 0) and of link1
        # are adjacent, so the base is checked from link2 on.
        objs = self._geom.geometryObjects
        self._geom.removeAllCollisionPairs()
        for i, j in itertools.combinations(range(len(objs)), 2):
            ji, jj = objs[i].parentJoint, objs[j].parentJoint
            if max(ji, jj) == 0 or abs(ji - jj) <= 1:
                continue
            self._geom.addCollisionPair(pin.CollisionPair(i, j))

    # ------------------------------------------------------------------ frames
    @property
    def frame_names(self) -> tuple[str, ...]:
        """Every frame name accepted by :meth:`fk` (links, named frames and aliases)."""
        return tuple(sorted(self._frame_ids))

    def _fid(self, frame: str) -> int:
        try:
            return self._frame_ids[frame]
        except KeyError:
            raise RobotModelError(
                f"unknown frame {frame!r}; expected one of {', '.join(sorted(self._frame_ids))}"
            ) from None

    def _world(self, q: np.ndarray, fid: int) -> pin.SE3:
        pin.forwardKinematics(self._model, self._data, q)
        return pin.updateFramePlacement(self._model, self._data, fid)

    def fk(self, q: ArrayLike, frame: str = "tcp") -> np.ndarray:
        """The 4x4 pose of ``frame`` in the arm base frame ``link_base``.

        Args:
            q: the 6 joint angles (rad).
            frame: a link or named frame (``link_base``, ``link1``..``link6``, ``flange``, ``tcp``, ``camera``, ...).

        Raises:
            RobotModelError: unknown frame.
            ValueError: ``q`` does not hold 6 values.
        """
        fid = self._fid(frame)
        return np.asarray((self._arm_base_inv * self._world(_as_q(q), fid)).homogeneous)

    def fk_in_robot_base(self, q: ArrayLike, frame: str = "tcp") -> np.ndarray:
        """The 4x4 pose of ``frame`` in the robot base frame ``base_link`` (floor level, x forward).

        Raises:
            RobotModelError: unknown frame.
            ValueError: ``q`` does not hold 6 values.
        """
        fid = self._fid(frame)
        return np.asarray(self._world(_as_q(q), fid).homogeneous)

    def camera_pose_in_base(self, q: ArrayLike) -> np.ndarray:
        """The colour camera's optical frame (z forward, x right, y down) in the robot base frame."""
        return self.fk_in_robot_base(q, "camera")

    def jacobian(self, q: ArrayLike, frame: str = "tcp") -> np.ndarray:
        """The 6x6 frame Jacobian (linear rows first) in the frame's own axes (Pinocchio's LOCAL)."""
        qq = _as_q(q)
        fid = self._fid(frame)
        pin.computeJointJacobians(self._model, self._data, qq)
        pin.updateFramePlacements(self._model, self._data)
        return np.asarray(pin.getFrameJacobian(self._model, self._data, fid, pin.LOCAL))

    # ------------------------------------------------------------------ limits
    def within_limits(self, q: ArrayLike, tol: float = 1e-9) -> bool:
        """Whether every joint angle lies within its position limits (widened by ``tol`` rad)."""
        qq = _as_q(q)
        return bool(np.all(qq >= self.lower - tol) and np.all(qq <= self.upper + tol))

    def clamp(self, q: ArrayLike) -> np.ndarray:
        """``q`` with each angle clipped into its position limits."""
        return np.clip(_as_q(q), self.lower, self.upper)

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """A configuration drawn uniformly within the position limits."""
        return rng.uniform(self.lower, self.upper)

    # ------------------------------------------------------------------ inverse kinematics
    def ik(
        self,
        target: ArrayLike,
        frame: str = "tcp",
        q0: ArrayLike | None = None,
        *,
        in_robot_base: bool = False,
        pos_tol: float = 1e-4,
        rot_tol: float = 1e-3,
        max_iters: int = 200,
        damping: float = 1e-6,
        restarts: int = 8,
        seed: int = 0,
        collision_free: bool = False,
    ) -> np.ndarray | None:
        """Joint angles that put ``frame`` at the pose ``target``, or None when none was found.

        Damped least squares on the SE(3) error in the frame's own axes, with every step clipped into the joint
        limits; it starts from ``q0`` (default :attr:`home`), then from ``restarts`` seeded random configurations.

        Args:
            target: the 4x4 goal pose, in the arm base frame (or the robot base frame with ``in_robot_base``).
            frame: the frame to place (``tcp`` by default).
            q0: the starting configuration; the answer tends to be the solution nearest to it.
            in_robot_base: whether ``target`` is given in ``base_link`` instead of ``link_base``.
            pos_tol: position tolerance (m).
            rot_tol: orientation tolerance (rad).
            max_iters: iterations per start.
            damping: the damping λ² of the least-squares step.
            restarts: how many random starts to try after ``q0``.
            seed: the seed of those random starts (answers are reproducible).
            collision_free: also reject solutions in self-collision.

        Raises:
            RobotModelError: unknown frame.
            ValueError: ``target`` is not a 4x4 matrix or ``q0`` does not hold 6 values.
        """
        goal = np.asarray(target, dtype=float)
        if goal.shape != (4, 4):
            raise ValueError(f"expected a 4x4 target pose, got an array of shape {goal.shape}")
        fid = self._fid(frame)
        o_goal = pin.SE3(goal[:3, :3], goal[:3, 3])
        if not in_robot_base:
            o_goal = self._arm_base * o_goal
        start = self.home if q0 is None else self.clamp(q0)
        rng = np.random.default_rng(seed)
        starts: Iterable[np.ndarray] = itertools.chain(
            [start],
            (rng.uniform(np.maximum(self.lower, -np.pi), np.minimum(self.upper, np.pi)) for _ in range(restarts)),
        )
        for q_init in starts:
            q = self._dls(o_goal, fid, q_init, pos_tol, rot_tol, max_iters, damping)
            if q is not None and (not collision_free or not self.self_collision(q)):
                return q
        return None

    def _dls(
        self, o_goal: pin.SE3, fid: int, q: np.ndarray, pos_tol: float, rot_tol: float, max_iters: int, damping: float
    ) -> np.ndarray | None:
        model, data = self._model, self._data
        q = q.copy()
        eye = np.eye(6)
        for _ in range(max_iters):
            pin.forwardKinematics(model, data, q)
            current = pin.updateFramePlacement(model, data, fid)
            err_se3 = current.actInv(o_goal)
            err = pin.log6(err_se3).vector
            if np.linalg.norm(err[:3]) < pos_tol and np.linalg.norm(err[3:]) < rot_tol:
                return q
            jac = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
            jac = pin.Jlog6(err_se3) @ jac
            dq = jac.T @ np.linalg.solve(jac @ jac.T + damping * eye, err)
            step = np.linalg.norm(dq)
            if step > 0.5:  # keep each step inside the region where the linearisation holds
                dq *= 0.5 / step
            q = np.clip(q + dq, self.lower, self.upper)
        return None

    # ------------------------------------------------------------------ collisions
    def self_collision(self, q: ArrayLike) -> bool:
        """Whether any two non-adjacent collision shapes of the robot (arm, gripper, camera, base) overlap."""
        qq = _as_q(q)
        return bool(pin.computeCollisions(self._model, self._data, self._geom, self._geom_data, qq, True))

    def colliding_pairs(self, q: ArrayLike) -> list[tuple[str, str]]:
        """The names of every pair of shapes in self-collision at ``q`` (for diagnostics)."""
        qq = _as_q(q)
        pin.computeCollisions(self._model, self._data, self._geom, self._geom_data, qq, False)
        objs = self._geom.geometryObjects
        out = []
        for k, pair in enumerate(self._geom.collisionPairs):
            if self._geom_data.collisionResults[k].isCollision():
                out.append((str(objs[pair.first].name), str(objs[pair.second].name)))
        return out

    def collides_with_boxes(self, q: ArrayLike, boxes: Sequence[Box], include_base: bool = False) -> bool:
        """Whether the arm, gripper or camera at ``q`` overlaps any of the given boxes.

        Args:
            q: the 6 joint angles (rad).
            boxes: obstacles as (centre xyz, half extents xyz, yaw about z in rad) in the robot base frame (m).
            include_base: also test the fixed shapes of the mobile base (chassis, lidar, basket, arm base).

        Raises:
            ValueError: ``q`` or a box is malformed.
        """
        qq = _as_q(q)
        obstacles = [_coal_box(b) for b in boxes]
        if not obstacles:
            return False
        pin.forwardKinematics(self._model, self._data, qq)
        indices = self._all if include_base else self._moving
        # Bounding-sphere cull, vectorised over shapes and boxes; the exact coal test runs only where it fails.
        joints = np.array([m.homogeneous for m in self._data.oMi])
        parents = self._parents[indices]
        local = self._local_centres[indices]
        centres = np.einsum("nij,nj->ni", joints[parents, :3, :3], local) + joints[parents, :3, 3]
        box_centres = np.array([tf.getTranslation() for _, tf, _ in obstacles])
        box_radii = np.array([r for _, _, r in obstacles])
        gaps = np.linalg.norm(centres[:, None, :] - box_centres[None, :, :], axis=2)
        gaps -= self._radii[indices][:, None] + box_radii[None, :]
        request = coal.CollisionRequest()
        objs = self._geom.geometryObjects
        for a, b in zip(*np.nonzero(gaps <= 0.0), strict=True):
            i = int(indices[a])
            placement = self._data.oMi[int(parents[a])] * objs[i].placement
            box, box_tf, _ = obstacles[b]
            result = coal.CollisionResult()
            tf = coal.Transform3s(placement.rotation, placement.translation)
            if coal.collide(objs[i].geometry, tf, box, box_tf, request, result) > 0:
                return True
        return False


def neutral_geometry(urdf: Path | str) -> tuple[pin.Model, pin.GeometryModel, pin.Data]:
    """A robot description's Pinocchio model, its collision geometry and its data with every frame placed at the
    neutral configuration (for reading fixed shapes and frames: the fingers, the basket).

    Raises:
        RuntimeError, ValueError: Pinocchio cannot read the file.
    """
    model = pin.buildModelFromUrdf(str(urdf))
    geom = pin.buildGeomFromUrdf(model, str(urdf), pin.COLLISION)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    return model, geom, data


def _coal_box(box: Box) -> tuple[coal.Box, coal.Transform3s, float]:
    centre, half, yaw = box
    c = np.asarray(centre, dtype=float).reshape(-1)
    h = np.asarray(half, dtype=float).reshape(-1)
    if c.shape != (3,) or h.shape != (3,) or np.any(h <= 0):
        raise ValueError(f"a box is (centre xyz, positive half extents xyz, yaw); got {box!r}")
    cy, sy = np.cos(float(yaw)), np.sin(float(yaw))
    rot = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return coal.Box(*(2.0 * h)), coal.Transform3s(rot, c), float(np.linalg.norm(h))
