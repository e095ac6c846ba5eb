"""The simulator's devices: the ``drivers.interfaces`` protocols (base, arm, gripper, camera, SLAM, clock) as thin
facades over one simulator, and its ground truth (for scoring, never for skills).

The facades know the simulator only through :class:`SimulatorCore`, the members they use, which
:class:`~drivers.sim.simulator.Simulator` satisfies: this module does not import `drivers.sim.simulator` (which
builds the facades), so the two modules do not import each other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from drivers.interfaces import (
    BaseLimits,
    CameraIntrinsics,
    JointState,
    JointTrajectory,
    MotionStatus,
    Pose2D,
    PoseGraphUpdate,
    RGBDFrame,
    SensorDropout,
    SlamEstimate,
    Twist2D,
)
from drivers.sim.human import Human, Relocation
from drivers.sim.slam import SlamModel
from drivers.sim.world import World

if TYPE_CHECKING:  # only for annotations: the renderer loads Open3D
    from drivers.sim.render import RenderResult

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SimEvent:
    """Something the simulator did that a test or a score may want to know (ground truth)."""

    time: float
    kind: str  # "base_collision", "arm_collision", "grasp", "grasp_failed", "release", "slipped", "pushed",
    # "tipped", "fell", "relocation"
    detail: str


class DeviceRates(Protocol):
    """The configuration the facades report (`SimConfig` satisfies it)."""

    @property
    def base_limits(self) -> BaseLimits: ...

    @property
    def camera_hz(self) -> float: ...


class SimulatorCore(Protocol):
    """What the facades and the ground truth use of the simulator (`drivers.sim.simulator.Simulator`).

    Commands change the simulator's state at once; the world advances only in the simulator's `step`.
    """

    @property
    def time(self) -> float: ...

    @property
    def cfg(self) -> DeviceRates: ...

    @property
    def intrinsics(self) -> CameraIntrinsics: ...

    @property
    def slam(self) -> SlamModel: ...

    @property
    def world(self) -> World: ...

    @property
    def human(self) -> Human: ...

    @property
    def events(self) -> list[SimEvent]: ...

    @property
    def joint_names(self) -> tuple[str, ...]: ...

    @property
    def gripper_range(self) -> tuple[float, float]: ...

    def command_base(self, vx: float, vy: float, wz: float) -> None: ...

    def stop_base(self) -> None: ...

    def base_velocity(self) -> Twist2D: ...

    def base_status(self) -> MotionStatus: ...

    def arm_state(self) -> JointState: ...

    def execute_arm(self, traj: JointTrajectory) -> None: ...

    def stop_arm(self) -> None: ...

    def arm_status(self) -> MotionStatus: ...

    def move_gripper(self, width: float) -> None: ...

    def stop_gripper(self) -> None: ...

    def gripper_width(self) -> float: ...

    def gripper_status(self) -> MotionStatus: ...

    def latest_frame(self) -> RGBDFrame: ...

    def render_capture(self, frame_id: int) -> tuple[RenderResult, NDArray[np.float32]]: ...

    def true_base_pose(self) -> Pose2D: ...

    def true_camera_pose(self, frame_id: int | None = None) -> FloatArray: ...

    def held_object(self) -> str | None: ...


# --------------------------------------------------------------------------------------------------------------
# Devices (the drivers.interfaces protocols)
# --------------------------------------------------------------------------------------------------------------


class SimClock:
    """Robot time of the simulator."""

    def __init__(self, sim: SimulatorCore) -> None:
        self._sim = sim

    def now(self) -> float:
        return self._sim.time


class SimBase:
    """The simulated Ranger Mini: omnidirectional, acceleration-limited, stopped by furniture."""

    def __init__(self, sim: SimulatorCore) -> None:
        self._sim = sim

    @property
    def limits(self) -> BaseLimits:
        return self._sim.cfg.base_limits

    def set_velocity(self, vx: float, vy: float, wz: float) -> None:
        self._sim.command_base(vx, vy, wz)

    def stop(self) -> None:
        self._sim.stop_base()

    def odometry(self) -> Pose2D:
        return self._sim.slam.odom

    def velocity(self) -> Twist2D:
        return self._sim.base_velocity()

    def status(self) -> MotionStatus:
        return self._sim.base_status()


class SimArm:
    """The simulated xArm6: follows trajectories exactly, stops before hitting furniture."""

    def __init__(self, sim: SimulatorCore) -> None:
        self._sim = sim

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._sim.joint_names

    def joint_state(self) -> JointState:
        return self._sim.arm_state()

    def execute(self, trajectory: JointTrajectory) -> None:
        self._sim.execute_arm(trajectory)

    def stop(self) -> None:
        self._sim.stop_arm()

    def status(self) -> MotionStatus:
        return self._sim.arm_status()


class SimGripper:
    """The simulated xArm gripper: 0 to 86 mm at 0.1 m/s; closing stalls on an object it holds."""

    def __init__(self, sim: SimulatorCore) -> None:
        self._sim = sim

    @property
    def range_m(self) -> tuple[float, float]:
        return self._sim.gripper_range

    def open(self) -> None:
        self._sim.move_gripper(self._sim.gripper_range[1])

    def move_to(self, width_m: float) -> None:
        self._sim.move_gripper(width_m)

    def width(self) -> float:
        return self._sim.gripper_width()

    def stop(self) -> None:
        self._sim.stop_gripper()

    def status(self) -> MotionStatus:
        return self._sim.gripper_status()


class SimCamera:
    """The simulated D435i on the wrist: 15 Hz, 640x480, D435i-like depth errors."""

    def __init__(self, sim: SimulatorCore) -> None:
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

    def __init__(self, sim: SimulatorCore) -> None:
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

    def __init__(self, sim: SimulatorCore) -> None:
        self._sim = sim

    def base_pose(self) -> Pose2D:
        """The true base pose in the world (= map) frame."""
        return self._sim.true_base_pose()

    def camera_pose(self, frame_id: int | None = None) -> FloatArray:
        """The true camera-to-world pose now, or of a kept frame or a keyframe.

        Raises:
            KeyError: the frame is neither kept nor a keyframe.
        """
        return self._sim.true_camera_pose(frame_id)

    def object_pose(self, name: str) -> FloatArray:
        """The true 4x4 world pose of an object's centre."""
        return self._sim.world.objects[name].pose.copy()

    def object_support(self, name: str) -> str:
        """What the object rests on: "floor", a furniture or container name, "robot_basket" (the robot's rear
        basket, which carries it along), or "gripper"."""
        return self._sim.world.where_is(name)

    def object_names(self) -> list[str]:
        """Every movable object and container."""
        return list(self._sim.world.objects)

    def held_object(self) -> str | None:
        """The name of the object in the gripper, if any."""
        return self._sim.held_object()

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
        return self._sim.slam.base_estimate().distance_to(self._sim.true_base_pose())
