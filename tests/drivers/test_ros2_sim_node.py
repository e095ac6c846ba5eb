"""``dream-bt sim-node`` over a real DDS graph: the simulator publishes the robot's topics and obeys its commands.

The sim node runs in this process on its own thread (`SimNode.run`), on a random domain with topics under a random
prefix; the robot side is the backend's own drivers (`skills.ros2_session.build_robot`), so the test checks both
ends of the contract: a Twist moves the odometry, a JointTrajectory moves the arm's joints, a gripper trajectory
moves the fingers, and the camera, SLAM and sidecar topics make frames with estimates and instance images.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pytest
from ros2_helpers import ros_graph, wait_until

from drivers.interfaces import JointTrajectory, MotionState, Robot
from drivers.ros2.config import Ros2Config
from drivers.sim.ros2_node import SimNode
from drivers.sim.simulator import make_sim
from skills.ros2_session import InstanceSidecar, build_robot


@dataclass
class Rig:
    sim_node: SimNode
    robot: Robot
    sidecar: InstanceSidecar
    cfg: Ros2Config


@pytest.fixture(scope="module")
def rig() -> Iterator[Rig]:
    with ros_graph() as graph:
        cfg = graph.config()
        sim = make_sim("S1", seed=0, width=160, height=120)
        sim_node = SimNode(sim, graph.peer, cfg)
        thread = threading.Thread(target=sim_node.run, daemon=True)
        robot = build_robot(graph.node, cfg)
        sidecar = InstanceSidecar(graph.node, cfg)
        thread.start()
        try:
            graph.node.wait_for_topics(10.0)
            yield Rig(sim_node, robot, sidecar, cfg)
        finally:
            sim_node.request_stop()
            thread.join(timeout=5.0)


def test_every_robot_topic_is_published(rig: Rig) -> None:
    wait_until(lambda: rig.robot.camera.newest_record() is not None, what="a synchronised frame")
    frame = rig.robot.camera.latest_frame()
    assert frame.color.shape == (120, 160, 3) and frame.depth.dtype == np.float32
    assert frame.depth.max() > 0.3  # depth in metres, 0 where invalid
    wait_until(lambda: _estimate(rig, frame.frame_id), what="SLAM's estimate of the frame")
    instance = rig.sidecar.image_at(frame.stamp)
    assert instance is not None and instance.shape == (120, 160) and instance.max() > 0
    labels = rig.sidecar.labels()
    assert "orange" in labels.values() and "floor" in labels.values()
    assert rig.sidecar.stuff_ids()  # floor, walls and furniture are marked


def _estimate(rig: Rig, frame_id: int) -> bool:
    try:
        rig.robot.slam.estimate(frame_id)
    except Exception:
        return False
    return True


def test_a_twist_moves_the_odometry(rig: Rig) -> None:
    before = rig.robot.base.odometry()
    done = threading.Event()
    for _ in range(15):  # 1.5 s at the tree's rate, as a leaf commands it
        rig.robot.base.set_velocity(0.3, 0.0, 0.0)
        done.wait(0.1)
    wait_until(lambda: rig.robot.base.odometry().distance_to(before) > 0.15, what="the base to move")
    rig.robot.base.stop()
    wait_until(lambda: abs(rig.robot.base.velocity().vx) < 1e-3, what="the base to stop")
    assert rig.robot.slam.base_pose().distance_to(before) > 0.1  # SLAM follows the odometry


def test_a_joint_trajectory_moves_the_joints(rig: Rig) -> None:
    arm = rig.robot.arm
    q0 = arm.joint_state().positions
    q1 = q0.copy()
    q1[0] += 0.3
    arm.execute(JointTrajectory(np.array([0.0, 1.0]), np.vstack([q0, q1])))
    wait_until(lambda: arm.status().state is MotionState.SUCCEEDED, what="the trajectory to finish")
    assert abs(arm.joint_state().positions[0] - q1[0]) < 0.02
    back = arm.joint_state().positions
    arm.execute(JointTrajectory(np.array([0.0, 1.0]), np.vstack([back, q0])))
    wait_until(lambda: arm.status().state is MotionState.SUCCEEDED, what="the way back")


def test_a_gripper_trajectory_moves_the_fingers(rig: Rig) -> None:
    gripper = rig.robot.gripper
    assert gripper.width() == pytest.approx(0.086, abs=0.002)
    gripper.move_to(0.04)
    wait_until(lambda: gripper.status().state is MotionState.SUCCEEDED, what="the fingers to close")
    assert gripper.width() == pytest.approx(0.04, abs=0.003)
    gripper.open()
    wait_until(lambda: gripper.status().state is MotionState.SUCCEEDED, what="the fingers to open")
    assert not rig.sim_node.rejected


def test_a_trajectory_without_the_arms_joints_is_refused_by_name(rig: Rig) -> None:
    from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
    from trajectory_msgs.msg import JointTrajectoryPoint

    msg = JointTrajectoryMsg(joint_names=["joint1"], points=[JointTrajectoryPoint(positions=[0.0])])
    rig.sim_node._on_arm(msg)  # as the executor calls it with a message naming one joint of six
    assert any("joint2" in r for r in rig.sim_node.rejected)
