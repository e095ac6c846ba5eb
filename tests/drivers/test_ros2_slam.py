# ruff: noqa: N803, N806 - T_map_camera and friends follow the robotics convention
"""SLAM over ROS 2: estimates from the odometry at each frame's stamp, keyframes from RTAB-Map's graph path
matched by stamp, and pose-graph updates when the path changes (a loop closure when many keyframes move)."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from ros2_helpers import Graph, ros_graph, wait_until

from drivers.interfaces import CameraIntrinsics, Pose2D, SensorDropout
from drivers.ros2.camera import Ros2Camera, fixed_mount
from drivers.ros2.config import Ros2Config
from drivers.ros2.messages import depth_to_image, intrinsics_to_camera_info, matrix_to_pose, rgb_to_image, sec_to_stamp
from drivers.ros2.slam import PoseHistory, Ros2Slam

INTR = CameraIntrinsics(4, 3, 3.0, 3.0, 2.0, 1.5)
T_MOUNT = np.array([[0.0, 0.0, 1.0, 0.3], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.8], [0.0, 0.0, 0.0, 1.0]])
FRAME_STAMPS = [1.0 + 0.1 * i for i in range(8)]


@pytest.fixture(scope="module")
def graph() -> Iterator[Graph]:
    with ros_graph() as g:
        yield g


def _odom_pose(t: float) -> np.ndarray:
    """The base drives along x at 0.5 m/s from x = 0 at t = 1."""
    return Pose2D(0.5 * (t - 1.0), 0.0, 0.0).as_matrix()


def _odometry(t: float, frame: str = "odom") -> Odometry:
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = sec_to_stamp(t), frame, "base_link"
    msg.pose.pose = matrix_to_pose(_odom_pose(t))
    return msg


def _path(nodes: list[tuple[float, np.ndarray]], stamp: float) -> Path:
    msg = Path()
    msg.header.stamp, msg.header.frame_id = sec_to_stamp(stamp), "map"
    for t, T in nodes:
        p = PoseStamped()
        p.header.stamp, p.header.frame_id = sec_to_stamp(t), "map"
        p.pose = matrix_to_pose(T)
        msg.poses.append(p)
    return msg


def _camera_with_frames(graph: Graph, cfg: Ros2Config) -> Ros2Camera:
    camera = Ros2Camera(graph.node, cfg.camera, fixed_mount(T_MOUNT))
    camera._on_info(intrinsics_to_camera_info(INTR, 0.0, "c"))
    for t in FRAME_STAMPS:
        camera._on_image("color", rgb_to_image(np.zeros((3, 4, 3), np.uint8), t, "c"))
        camera._on_image("depth", depth_to_image(np.ones((3, 4), np.float32), t, "c"))
    assert camera.stats.frames == len(FRAME_STAMPS)
    return camera


def _shifted(T: np.ndarray, dx: float) -> np.ndarray:
    out = T.copy()
    out[0, 3] += dx
    return out


def test_estimates_keyframes_and_pose_graph_updates_over_dds(graph: Graph) -> None:
    cfg = graph.config()
    camera = _camera_with_frames(graph, cfg)
    slam = Ros2Slam(graph.node, cfg.slam, cfg.frames, camera)
    odom = graph.publisher(cfg.slam.pose, Odometry)
    path = graph.publisher(cfg.slam.path, Path)
    for i in range(16):  # 20 Hz odometry over the frames' span
        odom.publish(_odometry(1.0 + 0.05 * i))
    wait_until(lambda: graph.node.activity()[cfg.slam.pose.name].count >= 16, what="the odometry")
    # A frame between two odometry poses: interpolated, and the camera's mount applied.
    e1 = slam.estimate(1)
    assert not e1.is_keyframe and e1.stamp == pytest.approx(1.1)
    np.testing.assert_allclose(e1.T_map_camera, _odom_pose(1.1) @ T_MOUNT, atol=1e-9)
    assert slam.estimate(1) is e1  # kept: asking again gives the same answer
    # The graph: nodes at frames 0 and 2, optimised 5 cm ahead of the odometry; node at t=0.5 matches no frame.
    nodes = [(0.5, np.eye(4)), (1.0, _shifted(_odom_pose(1.0), 0.05)), (1.2, _shifted(_odom_pose(1.2), 0.05))]
    path.publish(_path(nodes, 1.25))
    wait_until(lambda: graph.node.activity()[cfg.slam.path.name].count >= 1, what="the path")
    assert slam.unmatched_nodes == 1
    (update,) = slam.poll_updates()
    assert set(update.poses) == {0, 2} and not update.loop_closure
    assert update.at_frame == 7 and update.stamp == pytest.approx(1.25)
    np.testing.assert_allclose(update.poses[2], _shifted(_odom_pose(1.2), 0.05) @ T_MOUNT, atol=1e-9)
    assert slam.estimate(2).is_keyframe and set(slam.keyframe_poses()) == {0, 2}
    # map <- odom from the newest node: the base pose now is the newest odometry, 5 cm ahead.
    assert slam.base_pose().x == pytest.approx(0.5 * 0.75 + 0.05)
    # The same path again: nothing moved, no update.
    path.publish(_path(nodes, 1.3))
    wait_until(lambda: graph.node.activity()[cfg.slam.path.name].count >= 2, what="the second path")
    assert slam.poll_updates() == []
    # Frame 2's node moved by 10 cm: an update with it alone, a local correction.
    nodes[2] = (1.2, _shifted(_odom_pose(1.2), 0.15))
    path.publish(_path(nodes, 1.35))
    wait_until(lambda: graph.node.activity()[cfg.slam.path.name].count >= 3, what="the third path")
    (update,) = slam.poll_updates()
    assert set(update.poses) == {2} and not update.loop_closure
    np.testing.assert_allclose(slam.keyframe_poses()[2][:3, 3], (_shifted(_odom_pose(1.2), 0.15) @ T_MOUNT)[:3, 3])


def test_many_keyframes_moving_at_once_is_a_loop_closure(graph: Graph) -> None:
    cfg = graph.config()
    slam_cfg = dataclasses.replace(cfg.slam, loop_closure_min_keyframes=5, loop_closure_min_shift_m=0.1)
    camera = _camera_with_frames(graph, cfg)
    slam = Ros2Slam(graph.node, slam_cfg, cfg.frames, camera)
    for t in FRAME_STAMPS:
        slam._on_pose(_odometry(t))
    nodes = [(t, _odom_pose(t)) for t in FRAME_STAMPS[:6]]
    slam._on_path(_path(nodes, 1.6))
    first = slam.poll_updates()
    assert len(first) == 1 and not first[0].loop_closure  # new keyframes, none moved yet
    slam._on_path(_path([(t, _shifted(T, 0.01 * i * 5)) for i, (t, T) in enumerate(nodes)], 1.7))
    (update,) = slam.poll_updates()
    assert update.loop_closure and len(update.poses) == 5  # the first node did not move


def test_estimates_fail_with_sensor_dropout(graph: Graph) -> None:
    cfg = graph.config()
    camera = _camera_with_frames(graph, cfg)
    slam = Ros2Slam(graph.node, cfg.slam, cfg.frames, camera)
    with pytest.raises(SensorDropout, match="frame 99"):
        slam.estimate(99)
    with pytest.raises(SensorDropout, match=cfg.slam.pose.name):
        slam.estimate(0)  # no odometry yet
    with pytest.raises(SensorDropout):
        slam.base_pose()
    slam._on_pose(_odometry(1.0))
    with pytest.raises(SensorDropout, match=r"newest pose is at 1\.000"):
        slam.estimate(7)  # 0.7 s after the newest pose: more than max_extrapolation_s


def test_a_pose_in_the_map_frame_is_used_as_it_is(graph: Graph) -> None:
    cfg = graph.config()
    camera = _camera_with_frames(graph, cfg)
    slam = Ros2Slam(graph.node, dataclasses.replace(cfg.slam, pose_type="pose_stamped"), cfg.frames, camera)
    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = sec_to_stamp(1.0), "map"
    msg.pose = matrix_to_pose(_odom_pose(1.2))
    slam._on_pose(msg)
    assert slam.base_pose().x == pytest.approx(0.1)


def test_pose_history_interpolates_and_bounds() -> None:
    h = PoseHistory(span_s=1.0)
    h.add(0.0, Pose2D(0.0, 0.0, 0.0).as_matrix())
    h.add(1.0, Pose2D(1.0, 0.0, 1.0).as_matrix())
    mid = h.at(0.5, 0.1)
    assert mid is not None and Pose2D.from_matrix(mid).x == pytest.approx(0.5)
    assert Pose2D.from_matrix(mid).theta == pytest.approx(0.5)
    assert h.at(1.05, 0.1) is not None and h.at(1.2, 0.1) is None and h.at(-0.1, 0.1) is None
    h.add(2.5, np.eye(4))
    assert h.at(0.5, 0.1) is None  # older than the span
