"""The xArm6 over ROS 2: joint states in, a JointTrajectory for the ros2_control controller out, progress judged
from the joint state."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from ros2_helpers import Graph, ros_graph, wait_until
from sensor_msgs.msg import JointState as JointStateMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from drivers.interfaces import DeviceFault, JointTrajectory, MotionState, SensorDropout, Unreachable
from drivers.ros2.arm import Ros2Arm
from drivers.ros2.messages import duration_to_sec, sec_to_stamp

NAMES = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")


class ManualClock:
    """Robot time the test sets."""

    def __init__(self) -> None:
        self.t = 100.0

    def now(self) -> float:
        return self.t


@pytest.fixture(scope="module")
def graph() -> Iterator[Graph]:
    with ros_graph() as g:
        yield g


def _state(q: np.ndarray, stamp: float, extra: bool = True) -> JointStateMsg:
    """A joint state as xarm_ros2 publishes it, here in a shuffled order with a gripper joint added."""
    msg = JointStateMsg()
    msg.header.stamp = sec_to_stamp(stamp)
    order = [5, 3, 1, 0, 2, 4]
    msg.name = [NAMES[i] for i in order] + (["drive_joint"] if extra else [])
    msg.position = [float(q[i]) for i in order] + ([0.4] if extra else [])
    msg.velocity = [0.0] * len(msg.name)
    return msg


def _arm(graph: Graph, clock: ManualClock, **changes: float) -> tuple[Ros2Arm, Any, Any]:
    cfg = graph.config()
    arm_cfg = dataclasses.replace(cfg.arm, **changes)
    limits = (np.full(6, -2.0), np.full(6, 2.0))
    arm = Ros2Arm(graph.node, arm_cfg, clock, limits)
    states = graph.publisher(arm_cfg.joint_states, JointStateMsg)
    commands = graph.subscription(arm_cfg.trajectory, JointTrajectoryMsg)
    return arm, states, commands


def _publish_state(graph: Graph, arm: Ros2Arm, states: Any, q: np.ndarray, stamp: float) -> None:
    topic = states.topic_name
    before = graph.node.activity()[topic].count
    states.publish(_state(q, stamp))
    wait_until(lambda: graph.node.activity()[topic].count > before, what="the joint state")


def test_the_trajectory_message_and_its_timing(graph: Graph) -> None:
    clock = ManualClock()
    arm, states, commands = _arm(graph, clock)
    with pytest.raises(SensorDropout):
        arm.joint_state()
    q0 = np.array([0.0, -1.0, -0.5, 0.0, 1.5, 0.0])
    _publish_state(graph, arm, states, q0, 100.0)
    state = arm.joint_state()
    np.testing.assert_allclose(state.positions, q0)  # reordered by name, the gripper joint left out
    q1 = q0 + 0.3
    traj = JointTrajectory(
        np.array([0.0, 0.75, 1.5]),
        np.stack([q0, (q0 + q1) / 2, q1]),
        np.stack([np.zeros(6), np.full(6, 0.4), np.zeros(6)]),
    )
    arm.execute(traj)
    wait_until(lambda: len(commands.messages) == 1, what="the trajectory message")
    msg = commands.messages[0]
    assert list(msg.joint_names) == list(NAMES)
    assert msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 0  # zero: the controller starts it now
    assert [duration_to_sec(p.time_from_start) for p in msg.points] == pytest.approx([0.0, 0.75, 1.5])
    np.testing.assert_allclose([list(p.positions) for p in msg.points], traj.positions)
    np.testing.assert_allclose([list(p.velocities) for p in msg.points], traj.velocities)
    assert arm.status().state is MotionState.RUNNING
    clock.t = 101.0  # within the duration: running, whatever the joints say
    _publish_state(graph, arm, states, q1, 101.0)
    assert arm.status().state is MotionState.RUNNING
    clock.t = 101.6  # past the duration, at the goal: succeeded
    assert arm.status().state is MotionState.SUCCEEDED
    np.testing.assert_allclose(arm.positions_at(100.5), q0)  # the camera mount's history
    np.testing.assert_allclose(arm.positions_at(101.2), q1)


def test_a_trajectory_that_does_not_arrive_fails_and_stop_sends_an_empty_one(graph: Graph) -> None:
    clock = ManualClock()
    arm, states, commands = _arm(graph, clock, goal_time_s=0.5)
    q0 = np.zeros(6)
    _publish_state(graph, arm, states, q0, 100.0)
    arm.execute(JointTrajectory(np.array([0.0, 1.0]), np.stack([q0, q0 + 0.2])))
    clock.t = 101.2  # after the duration, not there yet: still running within goal_time_s
    assert arm.status().state is MotionState.RUNNING
    clock.t = 101.6
    status = arm.status()
    assert status.state is MotionState.FAILED and isinstance(status.error, DeviceFault)
    assert "joint1" in status.error.reason
    wait_until(lambda: len(commands.messages) == 2, what="the stop after the failure")
    assert commands.messages[-1].points == []
    # stop() cancels a running trajectory with an empty one.
    arm.execute(JointTrajectory(np.array([0.0, 1.0]), np.stack([q0, q0 + 0.2])))
    arm.stop()
    wait_until(lambda: len(commands.messages) == 4, what="the stop")
    stop = commands.messages[-1]
    assert stop.points == [] and list(stop.joint_names) == list(NAMES)
    assert arm.status().state is MotionState.STOPPED


def test_trajectories_it_cannot_start_are_refused(graph: Graph) -> None:
    clock = ManualClock()
    arm, states, _ = _arm(graph, clock)
    q0 = np.zeros(6)
    _publish_state(graph, arm, states, q0, 100.0)
    with pytest.raises(ValueError, match="5 joints"):
        arm.execute(JointTrajectory(np.array([0.0]), np.zeros((1, 5))))
    with pytest.raises(Unreachable, match="joint3"):
        arm.execute(JointTrajectory(np.array([0.0, 1.0]), np.stack([q0, np.array([0, 0, 2.5, 0, 0, 0])])))
    with pytest.raises(Unreachable, match="starts"):
        arm.execute(JointTrajectory(np.array([0.0]), np.full((1, 6), 0.5)))
    assert arm.status().state is MotionState.IDLE
    # A first point after t = 0 starts from wherever the arm is: the controller interpolates from the state.
    arm.execute(JointTrajectory(np.array([1.0]), np.full((1, 6), 0.5)))
    assert arm.status().state is MotionState.RUNNING


def test_trajectories_faster_than_the_velocity_limits_are_refused(graph: Graph) -> None:
    cfg = graph.config()
    arm = Ros2Arm(graph.node, cfg.arm, ManualClock(), velocity_limits=np.full(6, 2.0))
    states = graph.publisher(cfg.arm.joint_states, JointStateMsg)
    _publish_state(graph, arm, states, np.zeros(6), 100.0)
    fast = np.array([0.0, 0.0, 0.0, 0.0, 0.5, 0.0])
    with pytest.raises(Unreachable, match=r"joint5 at 5\.00 rad/s \(limit 2\.00"):
        arm.execute(JointTrajectory(np.array([0.0, 0.1]), np.stack([np.zeros(6), fast])))
    arm.execute(JointTrajectory(np.array([0.0, 0.25]), np.stack([np.zeros(6), fast])))  # 2 rad/s: at the limit


def test_a_stale_joint_state_is_a_lost_arm(graph: Graph) -> None:
    clock = ManualClock()
    arm, states, _ = _arm(graph, clock, state_timeout_s=0.05)
    _publish_state(graph, arm, states, np.zeros(6), 100.0)
    wait_until(lambda: _stale(arm), timeout_s=2.0, what="the joint state to go stale")


def _stale(arm: Ros2Arm) -> bool:
    try:
        arm.joint_state()
    except DeviceFault:
        return True
    return False


def test_a_point_on_a_joint_limit_is_not_outside_it() -> None:
    from drivers.ros2.arm import check_trajectory

    names = ("j1", "j2")
    lower, upper = np.array([-2 * np.pi, -1.0]), np.array([2 * np.pi, 1.0])
    on_limit = np.array([[0.0, 0.0], [-2 * np.pi - 1e-8, 0.0]])  # a planner's -2 pi, within float error
    check_trajectory(JointTrajectory(np.array([0.0, 10.0]), on_limit), names, np.zeros(2), 0.05, (lower, upper))
    beyond = np.array([[0.0, 0.0], [-2 * np.pi - 1e-3, 0.0]])
    with pytest.raises(Unreachable, match="outside"):
        check_trajectory(JointTrajectory(np.array([0.0, 10.0]), beyond), names, np.zeros(2), 0.05, (lower, upper))
