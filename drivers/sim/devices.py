"""The simulator's devices: the ``drivers.interfaces`` protocols (base, arm, gripper, camera, SLAM, clock) as thin
facades over one :class:`~drivers.sim.simulator.Simulator`, and its ground truth (for scoring, never for skills).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from drivers.interfaces import (
    BaseLimits,
    CameraIntrinsics,
    JointState,
    JointTrajectory,
    MotionState,
    MotionStatus,
    Pose2D,
    PoseGraphUpdate,
    RGBDFrame,
    SensorDropout,
    SlamEstimate,
    Twist2D,
)

if TYPE_CHECKING:
    from drivers.sim.human import Relocation
    from drivers.sim.simulator import SimEvent, Simulator

FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------------------------------------------
# Devices (the drivers.interfaces protocols)
# --------------------------------------------------------------------------------------------------------------


class SimClock:
    """Robot time of the simulator."""

    def __init__(self, sim: Simulator) -> None:
        self._sim = sim

    def now(self) -> float:
        return self._sim.time


class SimBase:
    """The simulated Ranger Mini: omnidirectional, acceleration-limited, stopped by furniture."""

    def __init__(self, sim: Simulator) -> None:
        self._sim = sim

    @property
    def limits(self) -> BaseLimits:
        return self._sim.cfg.base_limits

    def set_velocity(self, vx: float, vy: float, wz: float) -> None:
        s = self._sim
        if s._base_fault is not None:
            err, s._base_fault = s._base_fault, None
            raise err
        s._base_cmd = np.array([vx, vy, wz], dtype=float)
        s._base_cmd_time = s.time
        if any((vx, vy, wz)):
            s._base_status = MotionStatus(MotionState.RUNNING)

    def stop(self) -> None:
        s = self._sim
        s._base_cmd = np.zeros(3)
        s._base_vel = np.zeros(3)
        if s._base_status.state is MotionState.RUNNING:
            s._base_status = MotionStatus(MotionState.STOPPED)

    def odometry(self) -> Pose2D:
        return self._sim.slam.odom

    def velocity(self) -> Twist2D:
        v = self._sim._base_vel
        return Twist2D(float(v[0]), float(v[1]), float(v[2]))

    def status(self) -> MotionStatus:
        return self._sim._base_status


class SimArm:
    """The simulated xArm6: follows trajectories exactly, stops before hitting furniture."""

    def __init__(self, sim: Simulator) -> None:
        self._sim = sim

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self._sim.model.joint_names)

    def joint_state(self) -> JointState:
        s = self._sim
        return JointState(self.joint_names, s._q.copy(), s._qd.copy(), s.time)

    def execute(self, trajectory: JointTrajectory) -> None:
        self._sim._arm_execute(trajectory)

    def stop(self) -> None:
        self._sim._arm_stop()

    def status(self) -> MotionStatus:
        return self._sim._arm_status


class SimGripper:
    """The simulated xArm gripper: 0 to 86 mm at 0.1 m/s; closing stalls on an object it holds."""

    def __init__(self, sim: Simulator) -> None:
        self._sim = sim

    @property
    def range_m(self) -> tuple[float, float]:
        lo, hi = self._sim._grip_range
        return (lo, hi)

    def open(self) -> None:
        self._sim._gripper_move(self._sim._grip_range[1])

    def move_to(self, width_m: float) -> None:
        self._sim._gripper_move(width_m)

    def width(self) -> float:
        return float(self._sim._grip_w)

    def stop(self) -> None:
        s = self._sim
        s._grip_target = s._grip_w
        if s._grip_status.state is MotionState.RUNNING:
            s._grip_status = MotionStatus(MotionState.STOPPED)

    def status(self) -> MotionStatus:
        return self._sim._grip_status


class SimCamera:
    """The simulated D435i on the wrist: 15 Hz, 640x480, D435i-like depth errors."""

    def __init__(self, sim: Simulator) -> None:
        self._sim = sim

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._sim.intrinsics

    @property
    def rate_hz(self) -> float:
        return self._sim.cfg.camera_hz

    def latest_frame(self) -> RGBDFrame:
        return self._sim.latest_frame()


class SimSlam:
    """The simulated SLAM backend: drifting estimates, keyframes, local corrections and loop closures."""

    def __init__(self, sim: Simulator) -> None:
        self._sim = sim

    def estimate(self, frame_id: int) -> SlamEstimate:
        try:
            return self._sim.slam.frames[frame_id]
        except KeyError:
            raise SensorDropout("slam", f"no estimate for frame {frame_id} (not captured or too old)") from None

    def base_pose(self) -> Pose2D:
        return self._sim.slam.base_estimate()

    def poll_updates(self) -> list[PoseGraphUpdate]:
        return self._sim.slam.drain_updates()

    def keyframe_poses(self) -> dict[int, FloatArray]:
        return self._sim.slam.keyframe_poses()


class GroundTruth:
    """The simulator's truth, for the simulated perception models and for scoring; never for the skills."""

    def __init__(self, sim: Simulator) -> None:
        self._sim = sim

    def base_pose(self) -> Pose2D:
        """The true base pose in the world (= map) frame."""
        return self._sim._base_pose

    def camera_pose(self, frame_id: int | None = None) -> FloatArray:
        """The true camera-to-world pose now, or of a kept frame."""
        s = self._sim
        if frame_id is None:
            return s.T_world_base() @ s.T_base_camera()
        cap = s._captures.get(frame_id)
        if cap is not None:
            return cap.T_world_base @ cap.T_base_camera
        kf = s.slam.true_camera_pose(frame_id)
        if kf is None:
            raise KeyError(frame_id)
        return kf

    def object_pose(self, name: str) -> FloatArray:
        """The true 4x4 world pose of an object's centre."""
        return self._sim.world.objects[name].pose.copy()

    def object_support(self, name: str) -> str:
        """What the object rests on: "floor", a furniture or container name, or "gripper"."""
        return self._sim.world.where_is(name)

    def object_names(self) -> list[str]:
        """Every movable object and container."""
        return list(self._sim.world.objects)

    def held_object(self) -> str | None:
        """The name of the object in the gripper, if any."""
        return self._sim._held

    def instances(self) -> dict[int, str]:
        """Instance id -> entity name (floor, walls, furniture, objects, containers)."""
        return {i: inst.name for i, inst in self._sim.world.instances.items()}

    def instance_ids(self, frame_id: int) -> NDArray[np.int32]:
        """The instance-id image of a kept frame (0 where nothing was hit)."""
        return self._sim.render_capture(frame_id)[0].instance

    def true_depth(self, frame_id: int) -> NDArray[np.float32]:
        """The noiseless z-depth of a kept frame (inf where nothing was hit)."""
        return self._sim.render_capture(frame_id)[0].depth

    def relocations(self) -> list[Relocation]:
        """The human's moves so far."""
        return list(self._sim.human.relocations)

    def events(self) -> list[SimEvent]:
        """Everything notable so far (collisions, grasps, releases, relocations)."""
        return list(self._sim.events)

    def base_position_error(self) -> float:
        """Distance between SLAM's current base estimate and the truth (m)."""
        return self._sim.slam.base_estimate().distance_to(self._sim._base_pose)
