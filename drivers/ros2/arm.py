"""The xArm6 over ROS 2: ``sensor_msgs/JointState`` in, ``trajectory_msgs/JointTrajectory`` out, as xarm_ros2's
ros2_control joint trajectory controller (``xarm6_traj_controller``) takes it on its topic interface.

The topic interface has no result: the trajectory's progress is judged from the joint state. A trajectory is
RUNNING until its duration has passed (robot time), SUCCEEDED once the joints are within
``goal_tolerance_rad`` of its last point, FAILED (`DeviceFault`) when they are not ``goal_time_s`` later (the
controller aborted it, or something stopped the arm). :meth:`Ros2Arm.stop` sends an empty trajectory, which the
controller takes as "cancel and hold the current position".

The joint states are also kept for ``history_s``, so that the wrist camera's mount is computed at each frame's
stamp (`positions_at`, for `drivers.ros2.camera.mount_from_joints`).
"""

from __future__ import annotations

import bisect
import contextlib
import threading
import time
from collections import deque

import numpy as np
from numpy.typing import NDArray
from sensor_msgs.msg import JointState as JointStateMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from drivers.interfaces import (
    Clock,
    DeviceFault,
    JointState,
    JointTrajectory,
    MotionState,
    MotionStatus,
    SensorDropout,
    Unreachable,
)
from drivers.ros2.config import ArmConfig
from drivers.ros2.messages import joint_state_from_msg, trajectory_to_msg
from drivers.ros2.node import RosNode

FloatArray = NDArray[np.float64]


def check_trajectory(
    trajectory: JointTrajectory,
    names: tuple[str, ...],
    current: FloatArray,
    start_tolerance_rad: float,
    limits: tuple[FloatArray, FloatArray] | None,
    velocity_limits: FloatArray | None = None,
    device: str = "arm",
) -> None:
    """Refuse a trajectory this arm cannot start (shared by the ROS and SDK arms), as the simulator does.

    A trajectory whose first time is after 0 starts from wherever the arm is (the controller interpolates the
    first segment from the current state), so only one starting at 0 must start at the current state.

    Raises:
        ValueError: the wrong number of joints.
        Unreachable: a point outside the joint limits, a segment faster than the velocity limits, or a first
            point at time 0 far from the current state.
    """
    n = len(names)
    if trajectory.positions.shape[1] != n:
        raise ValueError(f"trajectory of {trajectory.positions.shape[1]} joints for an arm of {n} ({', '.join(names)})")
    if limits is not None:
        lower, upper = limits
        # 1e-6 rad, as the simulator: a planner's point on a limit (joint6 at -2 pi) is not outside it
        bad = np.argwhere((trajectory.positions < lower - 1e-6) | (trajectory.positions > upper + 1e-6))
        if bad.size:
            i, j = (int(v) for v in bad[0])
            raise Unreachable(
                device,
                f"point {i} puts {names[j]} at {trajectory.positions[i, j]:.3f} rad, outside "
                f"[{lower[j]:.3f}, {upper[j]:.3f}]",
            )
    if velocity_limits is not None and len(trajectory.times) > 1:
        v = np.abs(np.diff(trajectory.positions, axis=0) / np.diff(trajectory.times)[:, None])
        if np.any(v > velocity_limits * 1.05 + 1e-9):  # 5 %: a time-optimal profile touches the limit
            i, j = (int(k) for k in np.argwhere(v > velocity_limits * 1.05 + 1e-9)[0])
            raise Unreachable(
                device, f"segment {i} moves {names[j]} at {v[i, j]:.2f} rad/s (limit {velocity_limits[j]:.2f} rad/s)"
            )
    gap = np.abs(trajectory.positions[0] - current)
    j = int(np.argmax(gap))
    if trajectory.times[0] == 0 and gap[j] > start_tolerance_rad:
        raise Unreachable(
            device,
            f"the trajectory starts {gap[j]:.3f} rad from the current {names[j]} (at most {start_tolerance_rad} rad)",
        )


class Ros2Arm:
    """The `drivers.interfaces.Arm` protocol over a joint trajectory controller's topic.

    Args:
        node: the backend's node.
        cfg: topics, joint names, tolerances and timeouts.
        clock: robot time (the node's ROS clock), in which trajectories are timed.
        limits: (lower, upper) joint limits in rad (the robot model's); None checks none.
        velocity_limits: joint speed limits in rad/s (the robot model's ``velocity_limits``); None checks none.
    """

    def __init__(
        self,
        node: RosNode,
        cfg: ArmConfig,
        clock: Clock,
        limits: tuple[FloatArray, FloatArray] | None = None,
        velocity_limits: FloatArray | None = None,
    ) -> None:
        self._cfg = cfg
        self._clock = clock
        self._limits = limits
        self._velocity_limits = velocity_limits
        self._lock = threading.Lock()
        self._state: JointState | None = None
        self._state_at: float | None = None  # monotonic
        self._stamps: deque[float] = deque()
        self._positions: deque[FloatArray] = deque()
        self._trajectory: JointTrajectory | None = None
        self._started = 0.0  # robot time the trajectory started
        self._status = MotionStatus(MotionState.IDLE)
        self.malformed_states = 0
        """Joint states that lacked one of the arm's joints (ignored)."""
        self._pub = node.publisher(cfg.trajectory, JointTrajectoryMsg)
        node.subscribe(cfg.joint_states, JointStateMsg, self._on_state, "arm", "arm joint states")
        node.on_close(self.stop)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joint names, in the order of every joint array."""
        return self._cfg.joint_names

    def _on_state(self, msg: JointStateMsg) -> None:
        try:
            state = joint_state_from_msg(msg, self._cfg.joint_names)
        except ValueError:
            with self._lock:
                self.malformed_states += 1
            return
        with self._lock:
            self._state, self._state_at = state, time.monotonic()
            if not self._stamps or state.stamp > self._stamps[-1]:
                self._stamps.append(state.stamp)
                self._positions.append(state.positions)
                while self._stamps[0] < state.stamp - self._cfg.history_s:
                    self._stamps.popleft()
                    self._positions.popleft()

    def joint_state(self) -> JointState:
        """The newest joint state.

        Raises:
            SensorDropout: none yet.
            DeviceFault: none for ``state_timeout_s`` (the arm driver stopped publishing).
        """
        with self._lock:
            state, at = self._state, self._state_at
        if state is None or at is None:
            raise SensorDropout("arm", f"no joint state on {self._cfg.joint_states.name} yet")
        age = time.monotonic() - at
        if age > self._cfg.state_timeout_s:
            raise DeviceFault("arm", f"the joint state on {self._cfg.joint_states.name} is {age:.2f} s old")
        return state

    def positions_at(self, stamp: float) -> FloatArray | None:
        """The joint positions at a robot time (the newest state at or before it), or None if not covered."""
        with self._lock:
            i = bisect.bisect_right(self._stamps, stamp)
            if i == 0:
                return self._positions[0].copy() if self._stamps and self._stamps[0] - stamp < 0.05 else None
            return self._positions[i - 1].copy()

    def execute(self, trajectory: JointTrajectory) -> None:
        """Send a trajectory to the controller; returns at once (the controller pre-empts a running one).

        Raises:
            ValueError: the wrong number of joints.
            Unreachable: a point outside the joint limits, a segment too fast, or a first point far from the
                current state.
            DeviceFault: the joint state is stale (the arm is lost).
        """
        current = self.joint_state().positions
        check_trajectory(
            trajectory, self.joint_names, current, self._cfg.start_tolerance_rad, self._limits, self._velocity_limits
        )
        msg = trajectory_to_msg(trajectory, self.joint_names)
        with self._lock:
            self._trajectory = trajectory
            self._started = self._clock.now()
            self._status = MotionStatus(MotionState.RUNNING)
        self._pub.publish(msg)

    def stop(self) -> None:
        """Cancel the running trajectory (an empty one: the controller holds position). Never raises."""
        with self._lock:
            self._trajectory = None
            if self._status.state is MotionState.RUNNING:
                self._status = MotionStatus(MotionState.STOPPED)
        with contextlib.suppress(Exception):  # a node already shut down
            self._pub.publish(JointTrajectoryMsg(joint_names=list(self.joint_names)))

    def status(self) -> MotionStatus:
        """The latest trajectory's state, judged from the joint state after its duration."""
        with self._lock:
            traj, started, status, state = self._trajectory, self._started, self._status, self._state
        if traj is None or status.state is not MotionState.RUNNING:
            return status
        elapsed = self._clock.now() - started
        if elapsed < traj.duration or state is None:
            return status
        error = np.abs(state.positions - traj.positions[-1])
        if float(error.max()) <= self._cfg.goal_tolerance_rad:
            return self._finish(traj, MotionStatus(MotionState.SUCCEEDED))
        if elapsed < traj.duration + self._cfg.goal_time_s:
            return status
        j = int(np.argmax(error))
        fault = DeviceFault(
            "arm",
            f"{self.joint_names[j]} is {error[j]:.3f} rad from the trajectory's end {self._cfg.goal_time_s} s after "
            f"its {traj.duration:.2f} s duration; the controller aborted it or the arm was stopped",
        )
        return self._finish(traj, MotionStatus(MotionState.FAILED, fault))

    def _finish(self, traj: JointTrajectory, status: MotionStatus) -> MotionStatus:
        with self._lock:
            if self._trajectory is traj:  # not pre-empted meanwhile
                self._trajectory, self._status = None, status
            result = self._status
        if result.state is MotionState.FAILED:
            self.stop()  # a device that reports a failure has stopped (the interfaces' contract)
            with self._lock:
                self._status = result
        return result
