# ruff: noqa: N802, N806 - math names (T_world_camera, R, K) follow the robotics convention
"""The built-in simulator: a stepped world with a base, an arm, a gripper, a wrist RGB-D camera and SLAM.

Usage::

    sim = Simulator("S3", seed=0)
    robot = sim.robot            # a drivers.interfaces.Robot: what the skills get
    robot.base.set_velocity(0.3, 0.0, 0.0)
    sim.step(0.1)                # advance robot time; commands return at once, state advances here
    frame = robot.camera.latest_frame()
    est = robot.slam.estimate(frame.frame_id)
    truth = sim.ground_truth     # for the simulated perception models and scoring only

Time advances in control ticks of 1/20 s; the camera captures at 15 Hz and SLAM processes every third frame
(5 Hz). Images are rendered lazily, when a frame is asked for, from a snapshot taken at capture, with noise seeded
by the frame id, so that the output does not depend on when or whether frames are read.

The simulator steps the base and the arm itself and owns the parts that are concepts of their own: the gripper and
the object it holds (`drivers.sim.hand.SimHand`), the camera's kept frames (`drivers.sim.frames.FrameStore`), the
contact model, SLAM and the human; every random draw comes from a generator seeded here by (scene, seed, purpose).
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from drivers.interfaces import (
    D435I_640X480,
    BaseLimits,
    CollisionStop,
    JointState,
    JointTrajectory,
    MotionState,
    MotionStatus,
    Pose2D,
    RGBDFrame,
    Robot,
    Twist2D,
    Unreachable,
)
from drivers.sim.contact import ContactConfig, ContactModel, gripper_shapes
from drivers.sim.depth_noise import DepthNoiseConfig
from drivers.sim.devices import (
    GroundTruth,
    SimArm,
    SimBase,
    SimCamera,
    SimClock,
    SimEvent,
    SimGripper,
    SimSlam,
)
from drivers.sim.frames import FrameStore
from drivers.sim.geometry import Rect, rects_overlap
from drivers.sim.grasping import GraspConfig, SlipConfig
from drivers.sim.hand import SimHand
from drivers.sim.human import Human
from drivers.sim.landing import ROBOT_BASKET, RobotBasket
from drivers.sim.render import Renderer, RenderResult
from drivers.sim.scene import HumanSpec, Scene, load_scene
from drivers.sim.slam import SlamConfig, SlamModel
from drivers.sim.world import World

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SimConfig:
    """The simulator's parameters (rates and devices follow the paper's robot).

    Attributes:
        width, height: camera resolution; the intrinsics are the D435i's scaled to it.
        arm_start: named configuration of the arm at start ("look_ahead" or "home").
        human: replaces the scene's human block when given (e.g. ``HumanSpec(mode="never")``).
        camera_dropout_prob: probability that a camera frame is dropped.
        stream_timeout_s: `latest_frame` raises `SensorDropout` when the newest frame is older than this.
    """

    control_hz: float = 20.0
    camera_hz: float = 15.0
    slam_every_n_frames: int = 3
    width: int = 640
    height: int = 480
    base_limits: BaseLimits = field(default_factory=BaseLimits)
    base_accel: tuple[float, float] = (1.0, 2.0)  # m/s², rad/s²
    command_timeout_s: float = 0.5
    gripper_speed_mps: float = 0.1
    trajectory_start_tol_rad: float = 0.05
    arm_start: str = "look_ahead"
    arm_box_radius_m: float = 2.0
    depth: DepthNoiseConfig = field(default_factory=DepthNoiseConfig)
    slam: SlamConfig = field(default_factory=SlamConfig)
    grasp: GraspConfig = field(default_factory=GraspConfig)
    slip: SlipConfig = field(default_factory=SlipConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    human: HumanSpec | None = None
    camera_dropout_prob: float = 0.0
    stream_timeout_s: float = 0.5
    frames_kept: int = 8


def _seed(*parts: object) -> int:
    return zlib.crc32("|".join(str(p) for p in parts).encode())


class Simulator:
    """A simulated mobile manipulator in a scene. Deterministic for a given scene, seed and command sequence.

    Args:
        scene: a built-in scene name ("S1".."S4"), a path, or a loaded `Scene`.
        seed: the run's seed; every random choice comes from generators seeded by (scene, seed).
        config: parameters; defaults follow the paper's robot.
        robot_model: a `drivers.robot.RobotModel` (loaded when None).

    Raises:
        SceneError: the scene file is malformed.
        ValueError: the start pose collides with an obstacle.
    """

    def __init__(
        self,
        scene: str | Path | Scene,
        seed: int = 0,
        config: SimConfig | None = None,
        robot_model: Any | None = None,
    ) -> None:
        from drivers.robot import RobotModel

        self.scene = scene if isinstance(scene, Scene) else load_scene(scene)
        self.seed = seed
        self.cfg = config or SimConfig()
        self.model = robot_model if robot_model is not None else RobotModel.load()
        self.world = World.from_scene(self.scene)
        self.renderer = Renderer(self.world, texture_seed=_seed(self.scene.name, "texture"))
        self.intrinsics = D435I_640X480.scaled(self.cfg.width, self.cfg.height)
        self.events: list[SimEvent] = []
        self._tick_dt = 1.0 / self.cfg.control_hz
        self._tick = 0
        self._requested = 0.0
        # Base
        self._base_pose = self.scene.start
        if self._footprint_collides(self._base_pose):
            raise ValueError(f"{self.scene.path}: the start pose {self.scene.start} collides with an obstacle")
        self._base_vel = np.zeros(3)
        self._base_cmd = np.zeros(3)
        self._base_cmd_time = -1e9
        self._base_status = MotionStatus(MotionState.IDLE)
        self._base_fault: CollisionStop | None = None
        # Arm
        named = getattr(self.model, "named_configurations", {}) or {}
        q0 = named.get(self.cfg.arm_start, self.model.home)
        self._q = np.array(q0, dtype=float)
        self._qd = np.zeros_like(self._q)
        self._traj: JointTrajectory | None = None
        self._traj_t = 0.0
        self._arm_status = MotionStatus(MotionState.IDLE)
        # Contact and the rear basket come from the robot description (docs/robot.md).
        lo, hi = (float(v) for v in self.model.gripper_range_m)
        urdf = getattr(self.model, "urdf_path", None)
        self.basket = RobotBasket.from_urdf(urdf) if urdf is not None else RobotBasket()
        shapes = gripper_shapes(urdf, self.cfg.contact.include_camera) if urdf is not None else []
        self.contact = ContactModel(self.cfg.contact, shapes, hi)
        # Gripper and grasping (`drivers.sim.hand`); each grasp's slip is drawn from its own seeded generator.
        self.hand = SimHand(
            self,
            self.world,
            self.basket,
            self.events,
            (lo, hi),
            lambda name, n: np.random.default_rng(_seed(self.scene.name, self.seed, "slip", name, n)),
        )
        # Sensors
        self.slam = SlamModel(
            self.cfg.slam, np.random.default_rng(_seed(self.scene.name, seed, "slam")), self._base_pose
        )
        # Camera frames (`drivers.sim.frames`); a frame's depth noise is seeded by its id.
        self.frames = FrameStore(
            self.world,
            self.renderer,
            self.intrinsics,
            self,
            np.random.default_rng(_seed(self.scene.name, seed, "camera-dropout")),
            lambda frame_id: np.random.default_rng(_seed(self.scene.name, self.seed, "depth", frame_id)),
        )
        human = self.cfg.human or self.scene.human
        self.human = Human(human, self.world, np.random.default_rng(_seed(self.scene.name, seed, "human")))
        self.robot = Robot(
            base=SimBase(self),
            arm=SimArm(self),
            gripper=SimGripper(self),
            camera=SimCamera(self),
            slam=SimSlam(self),
            clock=SimClock(self),
        )
        self.ground_truth = GroundTruth(self)
        self._capture()

    # ------------------------------------------------------------------ time
    @property
    def time(self) -> float:
        """Robot time in seconds."""
        return self._tick * self._tick_dt

    def step(self, dt: float) -> None:
        """Advance robot time by `dt` seconds.

        The world moves in control ticks of 1/20 s: requested time accumulates, and every tick boundary it passes
        runs one tick (so ``step(0.02)`` five times runs two ticks).
        """
        if dt < 0:
            raise ValueError(f"step: dt must be >= 0, got {dt}")
        self._requested += dt
        while (self._tick + 1) * self._tick_dt <= self._requested + 1e-9:
            self._step_tick()

    def run_until(self, t: float) -> None:
        """Advance robot time to `t`."""
        if t > self._requested:
            self.step(t - self._requested)

    def _step_tick(self) -> None:
        dt = self._tick_dt
        self._tick += 1
        before = self._base_pose
        self._step_base(dt)
        self._carry(before)
        self._step_arm(dt)
        self.hand.step(dt)
        while self.frames.count / self.cfg.camera_hz <= self.time + 1e-9:
            self._capture()

    # ------------------------------------------------------------------ device state (what the facades read)
    @property
    def joint_names(self) -> tuple[str, ...]:
        """The arm's joint names."""
        return tuple(self.model.joint_names)

    @property
    def gripper_range(self) -> tuple[float, float]:
        """The fingers' opening range (m)."""
        return self.hand.range

    def base_velocity(self) -> Twist2D:
        """The base's current (true) velocity."""
        v = self._base_vel
        return Twist2D(float(v[0]), float(v[1]), float(v[2]))

    def base_status(self) -> MotionStatus:
        """The base's motion status."""
        return self._base_status

    def arm_state(self) -> JointState:
        """The arm's joint positions and velocities now."""
        return JointState(self.joint_names, self._q.copy(), self._qd.copy(), self.time)

    def arm_status(self) -> MotionStatus:
        """The arm's motion status."""
        return self._arm_status

    def gripper_width(self) -> float:
        """The fingers' opening now (m)."""
        return self.hand.width

    def gripper_status(self) -> MotionStatus:
        """The gripper's motion status."""
        return self.hand.status

    def true_base_pose(self) -> Pose2D:
        """The true base pose in the world frame (ground truth)."""
        return self._base_pose

    def held_object(self) -> str | None:
        """The name of the object in the gripper, if any (ground truth)."""
        return self.hand.held

    def true_camera_pose(self, frame_id: int | None = None) -> FloatArray:
        """The true camera-to-world pose now, or of a kept frame or a SLAM keyframe (ground truth).

        Raises:
            KeyError: the frame is neither kept nor a keyframe.
        """
        if frame_id is None:
            return self.T_world_base() @ self.T_base_camera()
        kept = self.frames.camera_pose(frame_id)
        if kept is not None:
            return kept
        kf = self.slam.true_camera_pose(frame_id)
        if kf is None:
            raise KeyError(frame_id)
        return kf

    # ------------------------------------------------------------------ base
    def command_base(self, vx: float, vy: float, wz: float) -> None:
        """A velocity command (`SimBase.set_velocity`).

        Raises:
            CollisionStop: the base touched something since the last command (raised once).
        """
        if self._base_fault is not None:
            err, self._base_fault = self._base_fault, None
            raise err
        self._base_cmd = np.array([vx, vy, wz], dtype=float)
        self._base_cmd_time = self.time
        if any((vx, vy, wz)):
            self._base_status = MotionStatus(MotionState.RUNNING)

    def stop_base(self) -> None:
        """Stop the base at once."""
        self._base_cmd = np.zeros(3)
        self._base_vel = np.zeros(3)
        if self._base_status.state is MotionState.RUNNING:
            self._base_status = MotionStatus(MotionState.STOPPED)

    def _footprint_collides(self, pose: Pose2D) -> str | None:
        fx, fy = self.model.footprint
        me = Rect(pose.x, pose.y, fx / 2, fy / 2, pose.theta)
        reach = math.hypot(fx, fy) / 2
        for r in self.world.obstacle_rects:
            if math.hypot(r.cx - pose.x, r.cy - pose.y) > reach + math.hypot(r.hx, r.hy):
                continue
            if rects_overlap(me, r):
                return r.owner or "an obstacle"
        return None

    def _step_base(self, dt: float) -> None:
        lim = self.cfg.base_limits
        cmd = self._base_cmd if self.time - self._base_cmd_time <= self.cfg.command_timeout_s else np.zeros(3)
        a_lin, a_ang = self.cfg.base_accel
        max_dv = np.array([a_lin * dt, a_lin * dt, a_ang * dt])
        self._base_vel = self._base_vel + np.clip(cmd - self._base_vel, -max_dv, max_dv)
        self._base_vel = np.clip(
            self._base_vel, [-lim.max_vx, -lim.max_vy, -lim.max_wz], [lim.max_vx, lim.max_vy, lim.max_wz]
        )
        v = self._base_vel
        if not np.any(v):
            if self._base_status.state is MotionState.RUNNING:
                self._base_status = MotionStatus(MotionState.SUCCEEDED)
            self.slam.move(self._base_pose)
            return
        from drivers.sim.slam import se2_exp

        new = self._base_pose.compose(se2_exp(v * dt))
        hit = self._footprint_collides(new)
        if hit is not None:
            self._base_vel = np.zeros(3)
            self._base_cmd = np.zeros(3)
            err = CollisionStop("base", f"the base touched {hit} and stopped")
            self._base_fault = err
            self._base_status = MotionStatus(MotionState.FAILED, err)
            self.events.append(SimEvent(self.time, "base_collision", hit))
            self.slam.move(self._base_pose)
            return
        self._base_pose = new
        self._base_status = MotionStatus(MotionState.RUNNING)
        self.slam.move(new)

    # ------------------------------------------------------------------ arm
    def arm_obstacle_boxes(self) -> list[tuple[FloatArray, FloatArray, float]]:
        """Furniture, walls and the floor near the base, as robot-model boxes in the base frame."""
        p = self._base_pose
        c, s = math.cos(p.theta), math.sin(p.theta)
        out: list[tuple[FloatArray, FloatArray, float]] = [
            (np.array([0.0, 0.0, -0.05]), np.array([3.0, 3.0, 0.05]), 0.0)
        ]
        for b in self.world.static_boxes:
            dx, dy = b.pose[0, 3] - p.x, b.pose[1, 3] - p.y
            if math.hypot(dx, dy) > self.cfg.arm_box_radius_m + math.hypot(b.half[0], b.half[1]):
                continue
            centre = np.array([c * dx + s * dy, -s * dx + c * dy, b.pose[2, 3]])
            yaw = math.atan2(b.pose[1, 0], b.pose[0, 0]) - p.theta
            out.append((centre, np.array(b.half), yaw))
        return out

    def _step_arm(self, dt: float) -> None:
        if self._traj is None:
            self._qd = np.zeros_like(self._q)
            return
        t_old, q_old = self._traj_t, self._q
        self._traj_t += dt
        q_new = self._traj.sample(self._traj_t)
        if self.model.collides_with_boxes(q_new, self.arm_obstacle_boxes()):
            err = CollisionStop("arm", "the arm would hit furniture and stopped")
            self._arm_status = MotionStatus(MotionState.FAILED, err)
            self._traj = None
            self._qd = np.zeros_like(self._q)
            self.events.append(SimEvent(self.time, "arm_collision", f"t={self._traj_t:.2f}s"))
            return
        self._qd = (q_new - self._q) / dt
        self._q = q_new
        self._touch_objects(self._traj, t_old, q_old)
        if self._traj_t >= self._traj.duration:
            self._traj = None
            self._qd = np.zeros_like(self._q)
            self._arm_status = MotionStatus(MotionState.SUCCEEDED)

    def _touch_objects(self, traj: JointTrajectory, t_old: float, q_old: FloatArray) -> None:
        """Let the gripper, moving from `q_old` (at `t_old`) to the current configuration, push what it meets
        (`drivers.sim.contact`), at intermediate poses when the TCP travelled far in this tick."""
        if not self.cfg.contact.enabled:
            return
        T_wb = self.T_world_base()
        start = T_wb @ self.model.fk_in_robot_base(q_old, "tcp")
        end = self.T_world_tcp()
        if not self.contact.near(self.world, end[:3, 3]) and not self.contact.near(self.world, start[:3, 3]):
            self.contact.forget()
            return
        travel = float(np.linalg.norm(end[:3, 3] - start[:3, 3]))
        n = min(self.cfg.contact.max_substeps, max(1, math.ceil(travel / self.cfg.contact.substep_m)))
        prev = start
        for k in range(1, n + 1):
            q = traj.sample(t_old + k * (self._traj_t - t_old) / n)
            T = end if k == n else T_wb @ self.model.fk_in_robot_base(q, "tcp")
            motion = T[:3, 3] - prev[:3, 3]
            for kind, detail in self.contact.step(self.world, self.basket, T_wb, T, self.hand.width, motion):
                self.events.append(SimEvent(self.time, kind, detail))
            prev = T

    def _carry(self, before: Pose2D) -> None:
        """Move what lies in the rear basket with the base (rigidly, by the base's motion in this tick)."""
        if self._base_pose == before:
            return
        delta = self._base_pose.as_matrix() @ np.linalg.inv(before.as_matrix())
        for st in self.world.objects.values():
            if st.support == ROBOT_BASKET:
                self.world.move_object(st.name, delta @ st.pose, ROBOT_BASKET)

    def execute_arm(self, traj: JointTrajectory) -> None:
        """Start a joint trajectory (`SimArm.execute`).

        Raises:
            ValueError: the trajectory has another number of joints than the arm.
            Unreachable: a point is outside the joint limits, it does not start at the current state, or it is
                faster than the velocity limits.
        """
        n = len(self.model.joint_names)
        if traj.positions.shape[1] != n:
            raise ValueError(f"the trajectory has {traj.positions.shape[1]} joints; the arm has {n}")
        lo, hi = np.asarray(self.model.lower), np.asarray(self.model.upper)
        if np.any(traj.positions < lo - 1e-6) or np.any(traj.positions > hi + 1e-6):
            raise Unreachable("arm", "a trajectory point is outside the joint limits")
        if np.max(np.abs(traj.positions[0] - self._q)) > self.cfg.trajectory_start_tol_rad and traj.times[0] == 0:
            raise Unreachable("arm", "the trajectory does not start at the current joint state")
        vlim = np.asarray(self.model.velocity_limits)
        if len(traj.times) > 1:
            v = np.diff(traj.positions, axis=0) / np.diff(traj.times)[:, None]
            if np.any(np.abs(v) > vlim * 1.05 + 1e-9):
                raise Unreachable("arm", "the trajectory exceeds the joint velocity limits")
        if traj.times[0] > 0:  # the first segment starts from the current state
            traj = JointTrajectory(
                np.concatenate([[0.0], traj.times]),
                np.vstack([self._q, traj.positions]),
                None if traj.velocities is None else np.vstack([np.zeros_like(self._q), traj.velocities]),
            )
        self._traj = traj
        self._traj_t = 0.0
        self._arm_status = MotionStatus(MotionState.RUNNING)

    def stop_arm(self) -> None:
        """Stop the arm where it is."""
        if self._traj is not None:
            self._traj = None
            self._arm_status = MotionStatus(MotionState.STOPPED)
        self._qd = np.zeros_like(self._q)

    # ------------------------------------------------------------------ gripper (`drivers.sim.hand`) and poses
    def T_world_base(self) -> FloatArray:
        """The true base pose (4x4)."""
        return self._base_pose.as_matrix()

    def T_world_tcp(self) -> FloatArray:
        """The true TCP pose (4x4)."""
        return self.T_world_base() @ self.model.fk_in_robot_base(self._q, "tcp")

    def move_gripper(self, width: float) -> None:
        """Open or close the fingers towards `width` (m) (`SimGripper.move_to`).

        Raises:
            ValueError: the width is outside the gripper's range.
        """
        self.hand.move(width)

    def stop_gripper(self) -> None:
        """Stop the fingers where they are."""
        self.hand.stop()

    # ------------------------------------------------------------------ camera and SLAM
    def T_base_camera(self) -> FloatArray:
        """The camera optical frame in the base frame (from the arm's kinematics)."""
        return np.asarray(self.model.camera_pose_in_base(self._q))

    def _capture(self) -> None:
        """Capture a camera frame, give it to SLAM, and let the human act on what it shows (`Human.update`)."""
        T_wb, T_bc = self.T_world_base(), self.T_base_camera()
        fid = self.frames.capture(self.time, T_wb, T_bc)
        self.slam.observe_frame(fid, self.time, T_bc, slam_tick=fid % self.cfg.slam_every_n_frames == 0)
        T_wc = T_wb @ T_bc
        intr = self.intrinsics.scaled(160, 120)
        rng = self.cfg.depth.max_range_m

        def visible(point: FloatArray, iid: int) -> bool:
            return self.renderer.visible(T_wc, intr, point, iid, min(rng, 3.5))

        move = self.human.update(self.time, visible)
        if move is not None:
            self.events.append(
                SimEvent(self.time, "relocation", f"{move.name}: {move.from_support} -> {move.to_support}")
            )

    def render_capture(self, frame_id: int) -> tuple[RenderResult, NDArray[np.float32]]:
        """The noiseless rendering and the noisy depth of a captured frame (cached).

        Raises:
            SensorDropout: the frame is not kept any more.
        """
        return self.frames.render(frame_id)

    def latest_frame_id(self) -> int | None:
        """The id of the frame `latest_frame` would return, without rendering it (None: it would raise)."""
        return self.frames.latest_id(self.time)

    def latest_frame(self) -> RGBDFrame:
        """The newest kept frame that was not dropped (see `SimCamera.latest_frame`).

        Raises:
            SensorDropout: no such frame is younger than `SimConfig.stream_timeout_s`.
        """
        return self.frames.latest(self.time)


def make_sim(scene: str | Path | Scene = "S1", seed: int = 0, **config: Any) -> Simulator:
    """A simulator with `SimConfig` fields overridden by keyword (e.g. ``make_sim("S3", width=320, height=240)``)."""
    return Simulator(scene, seed, replace(SimConfig(), **config))
