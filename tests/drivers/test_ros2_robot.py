"""One node and the topics file make the whole `drivers.interfaces.Robot`, as a ROS 2 session will build it: every
driver satisfies its protocol, the wrist camera is placed from the arm's joint state at each frame's stamp, and
closing the node stops what moves."""

from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import Twist
from ros2_helpers import ros_graph, wait_until
from sensor_msgs.msg import CameraInfo, Image
from sensor_msgs.msg import JointState as JointStateMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from xarm_fake import FakeXArmAPI

from drivers.interfaces import Arm, Base, Clock, Gripper, RGBDCamera, Robot, Slam
from drivers.robot.model import HOME, RobotModel
from drivers.ros2.arm import Ros2Arm
from drivers.ros2.base import Ros2Base
from drivers.ros2.camera import Ros2Camera, mount_from_joints
from drivers.ros2.config import load_ros2_config
from drivers.ros2.messages import depth_to_image, intrinsics_to_camera_info, rgb_to_image, sec_to_stamp
from drivers.ros2.node import RosClock, RosNode, SilentTopics
from drivers.ros2.slam import Ros2Slam
from drivers.ros2.xarm_sdk import XArmSdkGripper


def test_one_node_and_the_topics_file_make_the_robot() -> None:
    cfg = load_ros2_config().with_prefix("/t_robot")
    model = RobotModel.load()
    with ros_graph() as graph:
        node = RosNode.start(cfg.node_name, domain_id=graph.domain_id)
        try:
            clock = RosClock(node)
            arm = Ros2Arm(node, cfg.arm, clock, (model.lower, model.upper), model.velocity_limits)
            camera_model = RobotModel.load()  # the executor thread's own (RobotModel is not thread-safe)
            mount = mount_from_joints(arm.positions_at, camera_model.camera_pose_in_base)
            camera = Ros2Camera(node, cfg.camera, mount)
            gripper = XArmSdkGripper(FakeXArmAPI(is_radian=True), cfg.xarm)
            robot = Robot(
                Ros2Base(node, cfg.base), arm, gripper, camera, Ros2Slam(node, cfg.slam, cfg.frames, camera), clock
            )
            for device, protocol in [
                (robot.base, Base),
                (robot.arm, Arm),
                (robot.gripper, Gripper),
                (robot.camera, RGBDCamera),
                (robot.slam, Slam),
                (robot.clock, Clock),
            ]:
                assert isinstance(device, protocol), protocol.__name__
            # The camera's mount comes from the joint state at the frame's stamp, through the robot model.
            states = graph.publisher(cfg.arm.joint_states, JointStateMsg, on=node)
            color = graph.publisher(cfg.camera.color, Image, on=node)
            depth = graph.publisher(cfg.camera.depth, Image, on=node)
            info = graph.publisher(cfg.camera.info, CameraInfo, on=node)
            twists = graph.subscription(cfg.base.cmd_vel, Twist, on=node)
            trajectories = graph.subscription(cfg.arm.trajectory, JointTrajectoryMsg, on=node)
            msg = JointStateMsg(name=list(cfg.arm.joint_names), position=[float(v) for v in HOME])
            msg.header.stamp = sec_to_stamp(5.0)
            states.publish(msg)
            info.publish(intrinsics_to_camera_info(model.camera_intrinsics, 5.0, cfg.frames.camera))
            wait_until(lambda: node.activity()[cfg.arm.joint_states.name].count == 1, what="the joint state")
            wait_until(lambda: node.activity()[cfg.camera.info.name].count == 1, what="the camera info")
            h, w = 48, 64
            color.publish(rgb_to_image(np.zeros((h, w, 3), np.uint8), 5.02, cfg.frames.camera))
            depth.publish(depth_to_image(np.ones((h, w), np.float32), 5.02, cfg.frames.camera))
            wait_until(lambda: camera.stats.frames == 1, what="a frame")
            np.testing.assert_allclose(camera.latest_frame().T_base_camera, model.camera_pose_in_base(HOME))
            # The slam and base topics stay silent here: the start-up wait names them.
            with pytest.raises(SilentTopics) as silent:
                node.wait_for_topics(0.2)
            assert cfg.slam.path.name in str(silent.value) and cfg.base.odom.name in str(silent.value)
            assert cfg.camera.color.name not in str(silent.value)
        finally:
            node.close()
        # close() stopped what moves: a zero velocity, and an empty trajectory (the controller holds).
        wait_until(lambda: len(twists.messages) >= 1 and len(trajectories.messages) >= 1, what="the stops")
        assert twists.messages[-1].linear.x == 0.0 and trajectories.messages[-1].points == []
