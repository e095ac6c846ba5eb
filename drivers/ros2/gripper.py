"""The xArm gripper over ROS 2: xarm_ros2's gripper trajectory controller (``xarm_gripper_traj_controller``).

xarm_ros2 drives the gripper as one joint, ``drive_joint``, from 0 (open) to ``closed_position`` (0.85, closed),
through a ros2_control joint trajectory controller, and publishes its position in the arm's joint states. The
opening in metres is linear in it (0.086 m open, `drivers.robot.model.GRIPPER_RANGE_M`). A command is one
``trajectory_msgs/JointTrajectory`` point timed for ``speed_mps``; as with the SDK gripper
(`drivers.ros2.xarm_sdk.XArmSdkGripper`), a command succeeds at the target or when the fingers stall on an object
for ``stall_s``. ``stop()`` sends an empty trajectory (the controller holds position).

(xarm_ros2 also offers a ``control_msgs`` gripper action, which is not a standard message: not used here.)
"""

from __future__ import annotations

import contextlib
import threading
import time

from sensor_msgs.msg import JointState as JointStateMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from drivers.interfaces import DeviceFault, MotionState, MotionStatus, SensorDropout
from drivers.ros2.config import GripperConfig
from drivers.ros2.messages import sec_to_duration
from drivers.ros2.node import RosNode

GRIPPER_RANGE_M = (0.0, 0.086)
"""The opening range in metres (the robot model's, without loading Pinocchio)."""


def width_to_joint(width_m: float, closed_position: float) -> float:
    """The drive joint's position for an opening in metres (0 open, `closed_position` closed)."""
    lo, hi = GRIPPER_RANGE_M
    return closed_position * (hi - width_m) / (hi - lo)


def joint_to_width(position: float, closed_position: float) -> float:
    """The opening in metres for a drive joint position."""
    lo, hi = GRIPPER_RANGE_M
    return hi - (hi - lo) * position / closed_position


class Ros2Gripper:
    """The `drivers.interfaces.Gripper` protocol over a one-joint gripper trajectory controller.

    Args:
        node: the backend's node.
        cfg: the topics, the joint, the speed and the tolerances.
    """

    def __init__(self, node: RosNode, cfg: GripperConfig) -> None:
        self._cfg = cfg
        self._lock = threading.Lock()
        self._width: float | None = None
        self._state_at: float | None = None  # monotonic
        self._target: float | None = None
        self._status = MotionStatus(MotionState.IDLE)
        self._still_since = 0.0  # monotonic time the fingers last moved
        self._still_width = 0.0
        self._pub = node.publisher(cfg.trajectory, JointTrajectoryMsg)
        node.subscribe(cfg.joint_states, JointStateMsg, self._on_state, "gripper", "gripper joint state")
        node.on_close(self.stop)

    @property
    def range_m(self) -> tuple[float, float]:
        """The opening range (closed, open) in metres."""
        return GRIPPER_RANGE_M

    def _on_state(self, msg: JointStateMsg) -> None:
        if self._cfg.joint_name not in msg.name:
            return  # a joint state of the arm alone
        position = float(msg.position[list(msg.name).index(self._cfg.joint_name)])
        width = joint_to_width(position, self._cfg.closed_position)
        now = time.monotonic()
        with self._lock:
            if abs(width - self._still_width) > self._cfg.tolerance_m / 4:
                self._still_since, self._still_width = now, width
            self._width, self._state_at = width, now

    def open(self) -> None:
        """Open fully; returns at once."""
        self.move_to(GRIPPER_RANGE_M[1])

    def move_to(self, width_m: float) -> None:
        """Move the fingers to an opening; returns at once.

        Raises:
            ValueError: an opening outside the range.
            DeviceFault: the joint state is stale or missing (the gripper is lost).
        """
        lo, hi = GRIPPER_RANGE_M
        if not lo - 1e-9 <= width_m <= hi + 1e-9:
            raise ValueError(f"gripper opening {width_m:.3f} m outside [{lo}, {hi}] m")
        current = self._fresh_width()
        duration = max(0.1, abs(width_m - current) / self._cfg.speed_mps)
        msg = JointTrajectoryMsg(joint_names=[self._cfg.joint_name])
        point = JointTrajectoryPoint(positions=[width_to_joint(width_m, self._cfg.closed_position)])
        point.time_from_start = sec_to_duration(duration)
        msg.points.append(point)
        with self._lock:
            self._target = float(width_m)
            self._status = MotionStatus(MotionState.RUNNING)
            self._still_since, self._still_width = time.monotonic(), current
        self._pub.publish(msg)

    def _fresh_width(self) -> float:
        with self._lock:
            width, at = self._width, self._state_at
        if width is None or at is None:
            raise DeviceFault("gripper", f"no gripper joint state on {self._cfg.joint_states.name}")
        age = time.monotonic() - at
        if age > self._cfg.state_timeout_s:
            raise DeviceFault("gripper", f"the gripper joint state on {self._cfg.joint_states.name} is {age:.2f} s old")
        return width

    def width(self) -> float:
        """The opening now, in metres.

        Raises:
            SensorDropout: no joint state with the gripper's joint yet.
        """
        with self._lock:
            width = self._width
        if width is None:
            raise SensorDropout("gripper", f"no {self._cfg.joint_name} on {self._cfg.joint_states.name} yet")
        return width

    def stop(self) -> None:
        """Hold the fingers where they are (an empty trajectory). Never raises."""
        with self._lock:
            self._target = None
            if self._status.state is MotionState.RUNNING:
                self._status = MotionStatus(MotionState.STOPPED)
        with contextlib.suppress(Exception):  # a node already shut down
            self._pub.publish(JointTrajectoryMsg(joint_names=[self._cfg.joint_name]))

    def status(self) -> MotionStatus:
        """RUNNING until the opening reaches the target, or the fingers stalled (on an object) for ``stall_s``."""
        with self._lock:
            if self._status.state is not MotionState.RUNNING or self._target is None or self._width is None:
                return self._status
            reached = abs(self._width - self._target) <= self._cfg.tolerance_m
            stalled = time.monotonic() - self._still_since >= self._cfg.stall_s
            if reached or stalled:
                self._status, self._target = MotionStatus(MotionState.SUCCEEDED), None
            return self._status
