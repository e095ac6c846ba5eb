# ruff: noqa: N806 - T and R follow the robotics convention
"""Conversions between ROS 2 messages and numpy or the interfaces' data classes (no node involved)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from sensor_msgs.msg import Image
from sensor_msgs.msg import JointState as JointStateMsg

from drivers.interfaces import CameraIntrinsics, JointTrajectory, Pose2D
from drivers.ros2.messages import (
    camera_info_to_intrinsics,
    depth_to_image,
    duration_to_sec,
    image_to_depth,
    image_to_rgb,
    interpolate_pose,
    intrinsics_to_camera_info,
    joint_state_from_msg,
    matrix_to_pose,
    pose_to_matrix,
    quaternion_to_matrix,
    rgb_to_image,
    sec_to_stamp,
    stamp_to_sec,
    trajectory_to_msg,
)


def _raw(encoding: str, arr: np.ndarray, pad: int = 0, big: bool = False) -> Image:
    """An image message with `pad` bytes of row padding, in either byte order."""
    a = arr.astype(arr.dtype.newbyteorder(">" if big else "<"))
    h, w = a.shape[:2]
    row = w * a.dtype.itemsize * (a.shape[2] if a.ndim == 3 else 1)
    data = b"".join(a[i].tobytes() + b"\xff" * pad for i in range(h))
    return Image(height=h, width=w, encoding=encoding, is_bigendian=int(big), step=row + pad, data=data)


def test_16uc1_millimetres_become_float_metres_with_zero_kept() -> None:
    mm = np.array([[0, 1, 1500], [65535, 250, 0]], np.uint16)
    for big in (False, True):
        depth = image_to_depth(_raw("16UC1", mm, pad=4, big=big))
        assert depth.dtype == np.float32 and depth.shape == (2, 3)
        np.testing.assert_allclose(depth, mm.astype(np.float32) / 1000.0, rtol=1e-6)
        assert depth[0, 0] == 0.0 and depth[1, 2] == 0.0
    assert image_to_depth(_raw("16UC1", mm), max_depth_m=10.0)[1, 0] == 0.0  # 65.5 m: beyond the range


def test_32fc1_holes_become_exactly_zero() -> None:
    m = np.array([[np.nan, np.inf, -np.inf], [-0.5, 0.0, 2.25]], np.float32)
    depth = image_to_depth(_raw("32FC1", m, pad=8))
    assert np.all(np.isfinite(depth))
    np.testing.assert_array_equal(depth, np.array([[0, 0, 0], [0, 0, 2.25]], np.float32))


def test_unknown_encodings_and_truncated_images_are_refused() -> None:
    with pytest.raises(ValueError, match="expected one of 16UC1"):
        image_to_depth(_raw("8UC1", np.zeros((2, 2), np.uint8)))
    with pytest.raises(ValueError, match="rgb8"):
        image_to_rgb(_raw("yuv422", np.zeros((2, 2, 2), np.uint8)))
    short = _raw("16UC1", np.zeros((4, 4), np.uint16))
    short.data = bytes(8)
    with pytest.raises(ValueError, match="bytes of data"):
        image_to_depth(short)


def test_colour_encodings_become_rgb() -> None:
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    np.testing.assert_array_equal(image_to_rgb(_raw("bgr8", rgb[..., ::-1].copy(), pad=2)), rgb)
    rgba = np.concatenate([rgb, np.full((2, 3, 1), 255, np.uint8)], axis=2)
    np.testing.assert_array_equal(image_to_rgb(_raw("rgba8", rgba)), rgb)
    np.testing.assert_array_equal(image_to_rgb(rgb_to_image(rgb, 1.0, "c")), rgb)


def test_depth_round_trips_through_both_encodings() -> None:
    d = np.array([[0.0, 1.234], [5.5, 0.25]], np.float32)
    np.testing.assert_allclose(image_to_depth(depth_to_image(d, 0.0, "c", "16UC1")), d, atol=5e-4)
    np.testing.assert_array_equal(image_to_depth(depth_to_image(d, 0.0, "c", "32FC1")), d)
    msg = depth_to_image(d, 12.5, "cam", "16UC1")
    assert msg.header.frame_id == "cam" and stamp_to_sec(msg.header.stamp) == pytest.approx(12.5)


def test_camera_info_and_intrinsics() -> None:
    intr = CameraIntrinsics(640, 480, 615.0, 616.0, 321.0, 239.0)
    assert camera_info_to_intrinsics(intrinsics_to_camera_info(intr, 0.0, "c")) == intr
    blank = intrinsics_to_camera_info(intr, 0.0, "c")
    blank.k = [0.0] * 9
    with pytest.raises(ValueError, match="not calibrated"):
        camera_info_to_intrinsics(blank)


def test_poses_stamps_and_interpolation() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        T = np.eye(4)
        T[:3, :3] = quaternion_to_matrix(*q)
        T[:3, 3] = rng.normal(size=3)
        np.testing.assert_allclose(pose_to_matrix(matrix_to_pose(T)), T, atol=1e-12)
    T0, T1 = Pose2D(0.0, 0.0, 0.0).as_matrix(), Pose2D(2.0, 0.0, math.pi / 2).as_matrix()
    mid = Pose2D.from_matrix(interpolate_pose(T0, T1, 0.5))
    assert (mid.x, mid.theta) == pytest.approx((1.0, math.pi / 4))
    assert stamp_to_sec(sec_to_stamp(1234.000000001)) == pytest.approx(1234.000000001, abs=1e-9)


def test_joint_states_by_name_and_trajectory_messages() -> None:
    msg = JointStateMsg(name=["b", "drive_joint", "a"], position=[2.0, 9.0, 1.0], velocity=[0.2, 0.0, 0.1])
    state = joint_state_from_msg(msg, ("a", "b"))
    np.testing.assert_array_equal(state.positions, [1.0, 2.0])
    np.testing.assert_array_equal(state.velocities, [0.1, 0.2])
    with pytest.raises(ValueError, match="without c"):
        joint_state_from_msg(msg, ("a", "c"))
    traj = JointTrajectory(np.array([0.0, 0.5, 1.25]), np.arange(6.0).reshape(3, 2))
    out = trajectory_to_msg(traj, ("a", "b"))
    assert list(out.joint_names) == ["a", "b"]
    assert [duration_to_sec(p.time_from_start) for p in out.points] == [0.0, 0.5, 1.25]
    assert [list(p.positions) for p in out.points] == [[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]]
    assert all(len(p.velocities) == 0 for p in out.points)  # none given: the controller interpolates linearly
