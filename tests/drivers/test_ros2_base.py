"""The Ranger Mini over ROS 2: odometry in, Twist out, clipped, and a watchdog that zeroes the velocity."""

from __future__ import annotations

import dataclasses
import re
import time
from collections.abc import Iterator

import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from ros2_helpers import Graph, ros_graph, wait_until

from drivers.interfaces import CollisionStop, DeviceFault, MotionState, Pose2D, SensorDropout
from drivers.ros2.base import Ros2Base
from drivers.ros2.messages import matrix_to_pose
from drivers.ros2.node import RosNode


@pytest.fixture(scope="module")
def graph() -> Iterator[Graph]:
    with ros_graph() as g:
        yield g


def _odom(x: float, y: float, theta: float, vx: float = 0.0) -> Odometry:
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = "odom", "base_link"
    msg.pose.pose = matrix_to_pose(Pose2D(x, y, theta).as_matrix())
    msg.twist.twist.linear.x = vx
    return msg


def _zero(t: Twist) -> bool:
    return t.linear.x == 0.0 and t.linear.y == 0.0 and t.angular.z == 0.0


def test_odometry_in_and_clipped_velocity_out(graph: Graph) -> None:
    cfg = graph.config()
    base = Ros2Base(graph.node, cfg.base)
    with pytest.raises(SensorDropout):
        base.odometry()
    odom = graph.publisher(cfg.base.odom, Odometry)
    twists = graph.subscription(cfg.base.cmd_vel, Twist)
    odom.publish(_odom(1.0, 2.0, 0.5, vx=0.3))
    wait_until(lambda: graph.node.activity()[cfg.base.odom.name].count >= 1, what="odometry")
    pose = base.odometry()
    assert (pose.x, pose.y) == pytest.approx((1.0, 2.0)) and pose.theta == pytest.approx(0.5)
    assert base.velocity().vx == pytest.approx(0.3)
    base.set_velocity(5.0, -5.0, 0.2)
    wait_until(lambda: len(twists.messages) >= 1, what="a Twist")
    t = twists.messages[0]
    assert (t.linear.x, t.linear.y, t.angular.z) == pytest.approx((0.8, -0.5, 0.2))  # clipped to the limits
    assert base.status().state is MotionState.RUNNING
    base.stop()
    wait_until(lambda: len(twists.messages) >= 2, what="the stop's zero Twist")
    assert _zero(twists.messages[-1])
    assert base.status().state is MotionState.STOPPED


def test_the_watchdog_zeroes_the_velocity_when_commands_stop(graph: Graph) -> None:
    cfg = graph.config()
    base_cfg = dataclasses.replace(cfg.base, command_timeout_s=0.3)
    base = Ros2Base(graph.node, base_cfg)
    odom = graph.publisher(cfg.base.odom, Odometry)
    twists = graph.subscription(cfg.base.cmd_vel, Twist)
    odom.publish(_odom(0.0, 0.0, 0.0))
    wait_until(lambda: graph.node.activity()[cfg.base.odom.name].count >= 1, what="odometry")
    sent = time.monotonic()
    base.set_velocity(0.2, 0.0, 0.0)
    wait_until(lambda: any(_zero(t) for t in twists.messages), timeout_s=5.0, what="the watchdog's zero Twist")
    elapsed = time.monotonic() - sent
    assert elapsed >= 0.3 - 1e-3  # not before the timeout
    assert elapsed < 0.3 + 2.0  # and soon after it (a busy machine's latency)
    assert not _zero(twists.messages[0])
    assert base.watchdog_stops == 1
    assert base.status().state is MotionState.STOPPED
    # One zero, not a stream of them: a joystick on /cmd_vel is not fought with.
    count = len(twists.messages)
    time.sleep(0.3)  # several watchdog periods, to show that nothing more is sent
    assert len(twists.messages) == count


def test_commands_without_odometry_are_a_lost_base(graph: Graph) -> None:
    cfg = graph.config()
    base = Ros2Base(graph.node, cfg.base)
    with pytest.raises(DeviceFault, match=re.escape(cfg.base.odom.name)):
        base.set_velocity(0.1, 0.0, 0.0)
    assert base.status().state is MotionState.IDLE


def test_closing_the_node_stops_the_base(graph: Graph) -> None:
    cfg = graph.config()
    node = RosNode.start("dream_bt_closing", domain_id=graph.domain_id)
    try:
        base = Ros2Base(node, cfg.base)
        odom = graph.publisher(cfg.base.odom, Odometry, on=node)
        twists = graph.subscription(cfg.base.cmd_vel, Twist, on=node)
        odom.publish(_odom(0.0, 0.0, 0.0))
        wait_until(lambda: node.activity()[cfg.base.odom.name].count >= 1, what="odometry")
        base.set_velocity(0.3, 0.0, 0.0)
        wait_until(lambda: len(twists.messages) == 1, what="the command")
    finally:
        node.close()  # the session's close(): the drivers' stop hooks, then the node goes
    wait_until(lambda: len(twists.messages) == 2, what="the zero velocity sent at close")
    assert _zero(twists.messages[-1])
    node.close()  # a second close does nothing


def test_a_base_that_does_not_follow_its_command_is_blocked(graph: Graph) -> None:
    cfg = graph.config()
    base = Ros2Base(graph.node, cfg.base)
    odom = graph.publisher(cfg.base.odom, Odometry)
    twists = graph.subscription(cfg.base.cmd_vel, Twist)

    def push(vx: float, seconds: float, measured: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            odom.publish(_odom(0.0, 0.0, 0.0, vx=measured))  # fresh odometry saying how fast it goes
            time.sleep(0.02)
            base.set_velocity(vx, 0.0, 0.0)
            time.sleep(0.08)

    push(0.3, 1.0, measured=0.3)  # following: no contact
    base.stop()
    with pytest.raises(CollisionStop, match="did not follow"):
        push(0.3, 2.0, measured=0.0)  # pressed against something the map does not show
    assert base.stalls == 1
    wait_until(lambda: _zero(twists.messages[-1]), what="the zero Twist sent before raising")
    push(-0.1, 0.4, measured=0.0)  # backing off is a new direction: its wait starts again
