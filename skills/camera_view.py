"""Where the wrist camera looks: the arm configuration that tilts it to a pitch, and moving the arm there.

The arm's start pose (`drivers.robot.model.LOOK_AHEAD`) tilts the camera 40° below the horizon, which sees the
floor a metre ahead but not the table tops; a look-around sweep raises it. At LOOK_AHEAD the wrist pitch joint
(joint 5) is horizontal, so the camera's pitch changes one to one with it; the relation is calibrated once with
the robot model's forward kinematics.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from drivers.interfaces import Arm, JointTrajectory, Pose2D
from drivers.robot.model import LOOK_AHEAD, MOVEIT_VELOCITY_LIMIT, RobotModel

WRIST_PITCH_JOINT = 4
"""Index of joint 5 (the wrist pitch) in the arm's joint arrays."""

ARM_YAW_JOINT = 0
"""Index of joint 1 (the arm's vertical base joint) in the arm's joint arrays."""


@functools.lru_cache(maxsize=1)
def robot_model() -> RobotModel:
    """The project's xArm6 model, loaded once per process."""
    return RobotModel.load()


def camera_pitch(q: np.ndarray) -> float:
    """Degrees below the horizon that the camera looks at in arm configuration `q`."""
    axis = robot_model().camera_pose_in_base(np.asarray(q, np.float64))[:3, 2]
    return float(math.degrees(math.asin(-float(np.clip(axis[2], -1.0, 1.0)))))


def look_configuration(pitch_deg: float, yaw_deg: float = 0.0) -> np.ndarray:
    """LOOK_AHEAD with the wrist pitched so that the camera looks `pitch_deg` below the horizon, and the arm
    turned `yaw_deg` to the left of the base's heading (joint 1 is vertical: the camera turns with it one to one).

    Raises:
        ValueError: the pitch is outside what joint 5 can give from LOOK_AHEAD (about -60° to 80°), or the yaw
            outside joint 1's limits.
    """
    q = LOOK_AHEAD.copy()
    q[WRIST_PITCH_JOINT] += math.radians(pitch_deg - camera_pitch(LOOK_AHEAD))
    q[ARM_YAW_JOINT] += math.radians(yaw_deg)
    if not robot_model().within_limits(q):
        raise ValueError(f"camera pitch {pitch_deg}° and yaw {yaw_deg}° are outside the arm's joint limits")
    return q


def yaw_towards(base: Pose2D, point_xy: tuple[float, float]) -> float:
    """Degrees to turn the arm (joint 1) to the left of the base's heading so that the camera's optical axis, seen
    from above, passes through `point_xy`.

    Joint 1 stands behind the camera (0.16 m ahead of the base's centre, the camera 0.3 m), so the bearing from
    the base's centre would turn the camera too little for a point beside the base; the camera also sits a few
    centimetres to the side of the line through the joint along its view, which the turn makes up for.

    Args:
        base: the base's pose (map frame).
        point_xy: the point to look at (map frame).
    """
    model = robot_model()
    axis = np.asarray(model.arm_base_in_robot_base, np.float64)[:2, 3]
    camera = model.camera_pose_in_base(LOOK_AHEAD)
    forward = camera[:2, 2] / max(float(np.linalg.norm(camera[:2, 2])), 1e-9)
    offset = camera[:2, 3] - axis
    lateral = float(forward[0] * offset[1] - forward[1] * offset[0])  # the camera's offset left of its view line
    c, s = math.cos(base.theta), math.sin(base.theta)
    dx, dy = point_xy[0] - base.x, point_xy[1] - base.y
    local = np.array([c * dx + s * dy, -s * dx + c * dy]) - axis
    distance = float(np.hypot(*local))
    bearing = math.atan2(local[1], local[0]) - math.atan2(forward[1], forward[0])
    if distance > abs(lateral):
        bearing -= math.asin(lateral / distance)
    return math.degrees(math.remainder(bearing, 2 * math.pi))


def move_arm(arm: Arm, goal: np.ndarray, speed: float = 0.5 * MOVEIT_VELOCITY_LIMIT) -> float:
    """Start a straight joint-space motion to `goal`; return its duration (s), 0 when already there.

    Only for short, collision-free moves of the wrist (the viewing poses); manipulation plans its own paths.

    Raises:
        DriverError: the arm refused the trajectory (it has stopped).
    """
    start = np.asarray(arm.joint_state().positions, np.float64)
    goal = np.asarray(goal, np.float64)
    delta = float(np.max(np.abs(goal - start)))
    if delta < 1e-3:
        return 0.0
    duration = max(0.4, delta / speed)
    times = np.linspace(0.0, duration, 9)
    s = times / duration
    blend = 3 * s**2 - 2 * s**3  # smooth start and stop
    arm.execute(JointTrajectory(times, start + blend[:, None] * (goal - start)))
    return duration


__all__ = [
    "ARM_YAW_JOINT",
    "WRIST_PITCH_JOINT",
    "camera_pitch",
    "look_configuration",
    "move_arm",
    "robot_model",
    "yaw_towards",
]
