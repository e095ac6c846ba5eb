# ruff: noqa: N818 - the exception names are part of the documented interface
"""Typed driver interfaces that the skills use and that every backend implements.

The backends are the built-in simulator (`drivers.sim`), ROS 2 topics of a real robot and the xArm SDK. Skills see
only these protocols and data classes, never a backend's internals, so that a skill runs unchanged in the simulator
and on the robot.

Conventions, for every backend:

- Units are SI: metres, radians, seconds. Angles in `Pose2D` are radians, wrapped to (-pi, pi].
- Frames: ``map`` is the SLAM world frame (z up, floor at z = 0); ``odom`` is the drifting odometry frame;
  ``base`` is the mobile base (``base_link`` at floor level, x forward, y left, z up); camera frames are ROS optical
  frames (z forward, x right, y down). A 4x4 pose named ``T_a_b`` maps points in frame ``b`` to frame ``a``.
- Every call is non-blocking: a command starts motion and returns at once; its progress is read with
  ``status()``; state advances with robot time (in the simulator, with ``Simulator.step``).
- Every call that can fail in the middle of a task raises a `DriverError` subclass, so that a behaviour-tree leaf
  can fail with a reason. When a `DriverError` is raised by a motion device, that device has already stopped.
  Malformed arguments (a trajectory with decreasing times, a width out of range) raise `ValueError` instead:
  those are programming errors, not task failures.

Depth policy (`RGBDFrame.depth`): float32 metres, z-depth along the optical axis (not ray length). A pixel with no
valid return (beyond the sensor's range, too close, an edge, a specular hole, random dropout) holds exactly 0.0.
Depth never holds NaN or inf.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

# --------------------------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------------------------


class DriverError(RuntimeError):
    """A driver call failed while the task ran; the device it concerns has been stopped.

    Attributes:
        device: which device failed ("base", "arm", "gripper", "camera", "slam").
        reason: one short sentence a leaf can report as its failure reason.
    """

    def __init__(self, device: str, reason: str) -> None:
        super().__init__(f"{device}: {reason}")
        self.device = device
        self.reason = reason


class SensorDropout(DriverError):
    """A sensor produced no data (no frame yet, a dropped frame, a frame id too old to be kept)."""


class CollisionStop(DriverError):
    """A motion was stopped because it would have collided (base footprint with furniture, arm with furniture)."""


class Unreachable(DriverError):
    """A commanded target lies outside the device's limits (joint limits, gripper range, velocity limits)."""


class DeviceBusy(DriverError):
    """A command arrived while the device was executing another one that cannot be pre-empted."""


class DeviceFault(DriverError):
    """The backend lost the device (a hardware fault, a lost connection, an emergency stop)."""


# --------------------------------------------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------------------------------------------


def wrap_angle(a: float) -> float:
    """Wrap an angle in radians to (-pi, pi]."""
    w = math.atan2(math.sin(a), math.cos(a))
    return math.pi if w == -math.pi else w


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position (x, y) in metres and heading theta in radians (wrapped to (-pi, pi])."""

    x: float
    y: float
    theta: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "theta", wrap_angle(float(self.theta)))

    def as_matrix(self) -> FloatArray:
        """The 4x4 homogeneous transform of this pose (a rotation about z and a translation in the plane)."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        m = np.eye(4)
        m[0, 0], m[0, 1], m[1, 0], m[1, 1] = c, -s, s, c
        m[0, 3], m[1, 3] = self.x, self.y
        return m

    @staticmethod
    def from_matrix(m: FloatArray) -> Pose2D:
        """The planar part of a 4x4 transform (its x, y and the heading of its x axis)."""
        return Pose2D(float(m[0, 3]), float(m[1, 3]), math.atan2(float(m[1, 0]), float(m[0, 0])))

    def compose(self, other: Pose2D) -> Pose2D:
        """``self ∘ other``: `other` expressed in this pose's frame, returned in this pose's parent frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(self.x + c * other.x - s * other.y, self.y + s * other.x + c * other.y, self.theta + other.theta)

    def inverse(self) -> Pose2D:
        """The inverse transform."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(-(c * self.x + s * self.y), -(-s * self.x + c * self.y), -self.theta)

    def distance_to(self, other: Pose2D) -> float:
        """Euclidean distance between the two positions, in metres."""
        return math.hypot(self.x - other.x, self.y - other.y)


@dataclass(frozen=True)
class Twist2D:
    """A planar velocity in the base frame: vx, vy in m/s, wz in rad/s."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0


@dataclass(frozen=True)
class BaseLimits:
    """Velocity limits of an omnidirectional base (absolute values)."""

    max_vx: float = 0.8
    max_vy: float = 0.5
    max_wz: float = 1.0


@dataclass(frozen=True)
class JointState:
    """Arm joint state: names, positions (rad), velocities (rad/s), and the robot time it was read."""

    names: tuple[str, ...]
    positions: FloatArray
    velocities: FloatArray
    stamp: float


@dataclass(frozen=True)
class JointTrajectory:
    """A time-parameterised joint trajectory.

    Attributes:
        times: shape (N,), seconds from the start of execution, strictly increasing, ``times[0] >= 0``.
        positions: shape (N, n_joints), radians; ``positions[0]`` should equal the current joint state.
        velocities: optional shape (N, n_joints), rad/s. When given, backends interpolate with cubic Hermite
            segments; when None, linearly.
    """

    times: FloatArray
    positions: FloatArray
    velocities: FloatArray | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float)
        p = np.asarray(self.positions, dtype=float)
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "positions", p)
        if t.ndim != 1 or t.size < 1:
            raise ValueError("JointTrajectory.times must be a non-empty 1-D array")
        if p.ndim != 2 or p.shape[0] != t.size:
            raise ValueError(f"JointTrajectory.positions must have shape ({t.size}, n_joints), got {p.shape}")
        if t[0] < 0 or np.any(np.diff(t) <= 0):
            raise ValueError("JointTrajectory.times must start at >= 0 and increase strictly")
        if not np.all(np.isfinite(p)):
            raise ValueError("JointTrajectory.positions must be finite")
        if self.velocities is not None:
            v = np.asarray(self.velocities, dtype=float)
            if v.shape != p.shape:
                raise ValueError(f"JointTrajectory.velocities must have shape {p.shape}, got {v.shape}")
            object.__setattr__(self, "velocities", v)

    @property
    def duration(self) -> float:
        """The time of the last point, in seconds."""
        return float(self.times[-1])

    def sample(self, t: float) -> FloatArray:
        """The joint positions at time `t` (clamped to the trajectory's span)."""
        times, pos = self.times, self.positions
        if t <= times[0]:
            return pos[0].copy()
        if t >= times[-1]:
            return pos[-1].copy()
        i = int(np.searchsorted(times, t, side="right")) - 1
        t0, t1 = times[i], times[i + 1]
        h = t1 - t0
        s = (t - t0) / h
        if self.velocities is None:
            return (1 - s) * pos[i] + s * pos[i + 1]
        v = self.velocities
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        return h00 * pos[i] + h10 * h * v[i] + h01 * pos[i + 1] + h11 * h * v[i + 1]


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a colour-aligned depth camera (no distortion)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def K(self) -> FloatArray:  # noqa: N802 - the conventional name
        """The 3x3 camera matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def scaled(self, width: int, height: int) -> CameraIntrinsics:
        """The same camera at another resolution (the principal point and focal lengths scale with it)."""
        sx, sy = width / self.width, height / self.height
        return CameraIntrinsics(width, height, self.fx * sx, self.fy * sy, self.cx * sx, self.cy * sy)


#: The RealSense D435i colour stream at 640x480 (typical factory values; depth is aligned to colour).
D435I_640X480 = CameraIntrinsics(width=640, height=480, fx=615.0, fy=615.0, cx=320.0, cy=240.0)


@dataclass(frozen=True)
class RGBDFrame:
    """One wrist RGB-D frame.

    Attributes:
        frame_id: increasing integer, unique per camera stream; SLAM estimates and keyframes refer to it.
        stamp: robot time of capture, seconds.
        color: uint8 array (H, W, 3), RGB.
        depth: float32 array (H, W), z-depth in metres, 0.0 where invalid (see the module docstring).
        intrinsics: the camera's pinhole model.
        T_base_camera: 4x4 pose of the camera optical frame in the mobile base frame, from the arm's joint state
            at capture and the robot model's kinematics (no SLAM involved).
    """

    frame_id: int
    stamp: float
    color: NDArray[np.uint8]
    depth: NDArray[np.float32]
    intrinsics: CameraIntrinsics
    T_base_camera: FloatArray

    @property
    def K(self) -> FloatArray:  # noqa: N802
        """The 3x3 camera matrix."""
        return self.intrinsics.K


@dataclass(frozen=True)
class SlamEstimate:
    """What SLAM says about one camera frame.

    Attributes:
        frame_id: the `RGBDFrame.frame_id` this estimate belongs to.
        stamp: robot time of that frame.
        T_map_camera: estimated 4x4 camera-to-map pose at the time of the frame (the estimate, never the truth).
        is_keyframe: whether SLAM inserted this frame into its pose graph. Only keyframes receive later
            `PoseGraphUpdate` corrections; the other frames are intermediate (RTAB-Map style).
    """

    frame_id: int
    stamp: float
    T_map_camera: FloatArray
    is_keyframe: bool


@dataclass(frozen=True)
class PoseGraphUpdate:
    """New optimised poses for earlier keyframes, published by SLAM at some frame.

    Attributes:
        at_frame: the frame id at which the optimisation was published.
        stamp: robot time of publication.
        poses: keyframe frame id -> new 4x4 camera-to-map pose. Contains only the keyframes whose poses changed.
        loop_closure: True when a loop closure caused it (many keyframes move at once); False for a small local
            correction.
    """

    at_frame: int
    stamp: float
    poses: dict[int, FloatArray] = field(default_factory=dict)
    loop_closure: bool = False


class MotionState(enum.Enum):
    """Where a motion command stands."""

    IDLE = "idle"  # nothing was commanded since start-up
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    STOPPED = "stopped"  # stopped on request (stop(), a new command pre-empting it)
    FAILED = "failed"  # aborted by the device; `MotionStatus.error` says why


@dataclass(frozen=True)
class MotionStatus:
    """The state of a device's latest motion command, and the error that aborted it if it failed."""

    state: MotionState
    error: DriverError | None = None

    @property
    def done(self) -> bool:
        """True when the motion is no longer running."""
        return self.state is not MotionState.RUNNING


# --------------------------------------------------------------------------------------------------------------
# Device protocols
# --------------------------------------------------------------------------------------------------------------


@runtime_checkable
class Clock(Protocol):
    """Robot time. In the simulator it advances only with `Simulator.step`; on a robot it is the ROS clock."""

    def now(self) -> float:
        """Robot time in seconds."""
        ...


@runtime_checkable
class Base(Protocol):
    """An omnidirectional mobile base (AgileX Ranger Mini 3.0)."""

    @property
    def limits(self) -> BaseLimits:
        """The velocity limits; commands beyond them are clipped."""
        ...

    def set_velocity(self, vx: float, vy: float, wz: float) -> None:
        """Command a velocity in the base frame (m/s, m/s, rad/s), held until the next command.

        A base stops by itself when no command arrives for `command_timeout_s` (0.5 s): leaves must keep
        sending commands while they drive.

        Raises:
            CollisionStop: the base stopped at contact with an obstacle since the last command (reported once).
            DeviceFault: the base is lost.
        """
        ...

    def stop(self) -> None:
        """Stop at once (zero velocity). Never raises."""
        ...

    def odometry(self) -> Pose2D:
        """The base pose in the odometry frame: smooth, drifting, never corrected by loop closures."""
        ...

    def velocity(self) -> Twist2D:
        """The measured velocity in the base frame."""
        ...

    def status(self) -> MotionStatus:
        """RUNNING while the base moves; FAILED with a `CollisionStop` after contact."""
        ...


@runtime_checkable
class Arm(Protocol):
    """A position-controlled arm (UFACTORY xArm6)."""

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joint names, in the order of every joint array."""
        ...

    def joint_state(self) -> JointState:
        """The current joint state."""
        ...

    def execute(self, trajectory: JointTrajectory) -> None:
        """Start executing a trajectory; returns at once. Pre-empts a running one.

        Raises:
            ValueError: the trajectory is malformed (wrong joint count).
            Unreachable: a point is outside the joint limits, or the first point is far from the current state.
            DeviceFault: the arm is lost.
        """
        ...

    def stop(self) -> None:
        """Stop the running trajectory where it is. Never raises."""
        ...

    def status(self) -> MotionStatus:
        """The state of the latest trajectory; FAILED with `CollisionStop` if it met an obstacle."""
        ...


@runtime_checkable
class Gripper(Protocol):
    """A parallel gripper (xArm gripper, 0 to 86 mm)."""

    @property
    def range_m(self) -> tuple[float, float]:
        """(closed, open) finger separation in metres: (0.0, 0.086) for the xArm gripper."""
        ...

    def open(self) -> None:
        """Open fully. Releases a held object."""
        ...

    def move_to(self, width_m: float) -> None:
        """Move the fingers to a separation in metres. Closing stops where the fingers meet an object.

        Raises:
            ValueError: `width_m` is outside `range_m`.
        """
        ...

    def width(self) -> float:
        """The measured finger separation in metres."""
        ...

    def stop(self) -> None:
        """Stop the fingers where they are. Never raises."""
        ...

    def status(self) -> MotionStatus:
        """RUNNING while the fingers move; SUCCEEDED when they reached the target or stalled on an object."""
        ...


@runtime_checkable
class RGBDCamera(Protocol):
    """A wrist RGB-D camera (RealSense D435i), depth aligned to colour."""

    @property
    def intrinsics(self) -> CameraIntrinsics:
        """The pinhole model of the frames."""
        ...

    @property
    def rate_hz(self) -> float:
        """The frame rate (15 Hz in the paper)."""
        ...

    def latest_frame(self) -> RGBDFrame:
        """The newest frame.

        Raises:
            SensorDropout: no frame has arrived yet, or the stream stalled.
        """
        ...


@runtime_checkable
class Slam(Protocol):
    """A SLAM backend (FAST-LIO2 + RTAB-Map in the paper): camera pose estimates, keyframes, pose-graph updates."""

    def estimate(self, frame_id: int) -> SlamEstimate:
        """The pose estimate SLAM attached to a camera frame (and whether the frame is a keyframe).

        Raises:
            SensorDropout: the frame id is unknown (not captured yet, or older than the backend keeps).
        """
        ...

    def base_pose(self) -> Pose2D:
        """The current base pose in the map frame (odometry corrected by every pose-graph update so far)."""
        ...

    def poll_updates(self) -> list[PoseGraphUpdate]:
        """The pose-graph updates published since the last call, oldest first (the queue is drained)."""
        ...

    def keyframe_poses(self) -> dict[int, FloatArray]:
        """The current optimised camera-to-map pose of every keyframe, by frame id."""
        ...


@dataclass(frozen=True)
class Robot:
    """The bundle of devices that behaviour-tree leaves receive at setup."""

    base: Base
    arm: Arm
    gripper: Gripper
    camera: RGBDCamera
    slam: Slam
    clock: Clock


__all__ = [
    "D435I_640X480",
    "Arm",
    "Base",
    "BaseLimits",
    "CameraIntrinsics",
    "Clock",
    "CollisionStop",
    "DeviceBusy",
    "DeviceFault",
    "DriverError",
    "Gripper",
    "JointState",
    "JointTrajectory",
    "MotionState",
    "MotionStatus",
    "Pose2D",
    "PoseGraphUpdate",
    "RGBDCamera",
    "RGBDFrame",
    "Robot",
    "SensorDropout",
    "Slam",
    "SlamEstimate",
    "Twist2D",
    "Unreachable",
    "wrap_angle",
]
