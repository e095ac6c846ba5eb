"""The wrist camera over ROS 2: colour, aligned depth and camera info synchronised by stamp, depth in metres
with 0.0 where invalid, dropped and late images counted, a stalled stream reported."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import numpy as np
import pytest
from ros2_helpers import Graph, ros_graph, wait_until
from sensor_msgs.msg import CameraInfo, Image

from drivers.interfaces import CameraIntrinsics, SensorDropout
from drivers.ros2.camera import Ros2Camera, fixed_mount, mount_from_joints
from drivers.ros2.config import CameraConfig
from drivers.ros2.messages import depth_to_image, intrinsics_to_camera_info, rgb_to_image

INTR = CameraIntrinsics(8, 6, 5.0, 5.5, 4.0, 3.0)
T_MOUNT = np.eye(4)
T_MOUNT[:3, 3] = (0.3, 0.0, 0.8)


@pytest.fixture(scope="module")
def graph() -> Iterator[Graph]:
    with ros_graph() as g:
        yield g


def _color(stamp: float, value: int = 10) -> Image:
    rgb = np.full((6, 8, 3), value, np.uint8)
    rgb[..., 2] = 200
    return rgb_to_image(rgb, stamp, "camera_color_optical_frame")


def _depth_m() -> np.ndarray:
    d = np.full((6, 8), 1.5, np.float32)
    d[0, 0] = 0.0  # no return
    d[1, 1] = 0.25
    return d


def test_synchronised_frames_over_dds_in_both_depth_encodings(graph: Graph) -> None:
    cfg = graph.config().camera
    camera = Ros2Camera(graph.node, cfg, fixed_mount(T_MOUNT))
    color = graph.publisher(cfg.color, Image)
    depth = graph.publisher(cfg.depth, Image)
    info = graph.publisher(cfg.info, CameraInfo)
    info.publish(intrinsics_to_camera_info(INTR, 0.0, "camera_color_optical_frame"))
    wait_until(lambda: camera.intrinsics == INTR, what="the camera info")
    # 16UC1 millimetres (realsense2_camera), the depth 5 ms after the colour: one frame.
    color.publish(_color(10.000))
    depth.publish(depth_to_image(_depth_m(), 10.005, "camera_color_optical_frame", "16UC1"))
    wait_until(lambda: camera.stats.frames == 1, what="the first frame")
    frame = camera.latest_frame()
    assert frame.frame_id == 0 and frame.stamp == pytest.approx(10.000)  # the colour image's stamp
    assert frame.color.dtype == np.uint8 and frame.color.shape == (6, 8, 3) and frame.color[0, 0, 2] == 200
    assert frame.depth.dtype == np.float32
    np.testing.assert_allclose(frame.depth, _depth_m(), atol=5e-4)
    assert frame.depth[0, 0] == 0.0
    assert frame.intrinsics == INTR
    np.testing.assert_array_equal(frame.T_base_camera, T_MOUNT)
    # 32FC1 metres with NaN, inf and negative holes: all become exactly 0.0.
    d = _depth_m()
    d[2, 2], d[3, 3], d[4, 4] = np.nan, np.inf, -1.0
    depth.publish(depth_to_image(d, 10.066, "camera_color_optical_frame", "32FC1"))
    color.publish(_color(10.067))
    wait_until(lambda: camera.stats.frames == 2, what="the second frame")
    frame = camera.latest_frame()
    assert frame.frame_id == 1
    assert np.all(np.isfinite(frame.depth))
    assert frame.depth[2, 2] == frame.depth[3, 3] == frame.depth[4, 4] == frame.depth[0, 0] == 0.0
    assert frame.depth[1, 1] == pytest.approx(0.25)
    assert camera.record(0) is not None and camera.find_by_stamp(10.06, 0.01) == camera.record(1)


def _feed(camera: Ros2Camera, stream: str, msg: Image) -> None:
    camera._on_image(stream, msg)  # the subscription's callback, called directly: deterministic counting


def test_unpaired_and_late_images_are_counted_not_fatal(graph: Graph) -> None:
    cfg = dataclasses.replace(graph.config().camera, sync_tolerance_s=0.01)
    camera = Ros2Camera(graph.node, cfg, fixed_mount(T_MOUNT))
    camera._on_info(intrinsics_to_camera_info(INTR, 0.0, "c"))

    def depth_at(t: float) -> Image:
        return depth_to_image(_depth_m(), t, "c")

    _feed(camera, "color", _color(1.000))
    _feed(camera, "color", _color(1.033))  # its depth never comes
    _feed(camera, "depth", depth_at(1.066))  # 33 ms from the nearest colour: no pair
    _feed(camera, "color", _color(1.067))  # pairs with it; the two older colours are dropped
    assert camera.stats.frames == 1 and camera.stats.dropped == 2
    _feed(camera, "depth", depth_at(1.033))  # arrives after a newer frame was made
    assert camera.stats.late == 1 and camera.stats.frames == 1
    assert camera.latest_frame().stamp == pytest.approx(1.067)


def test_no_camera_info_or_no_mount_drops_the_pair(graph: Graph) -> None:
    cfg = graph.config().camera
    positions: list[np.ndarray] = []
    camera = Ros2Camera(
        graph.node, cfg, mount_from_joints(lambda _t: positions[-1] if positions else None, lambda q: T_MOUNT)
    )
    _feed(camera, "color", _color(2.0))
    _feed(camera, "depth", depth_to_image(_depth_m(), 2.0, "c"))
    assert camera.stats.no_info == 1
    with pytest.raises(SensorDropout, match="no synchronised frame"):
        camera.latest_frame()
    camera._on_info(intrinsics_to_camera_info(INTR, 0.0, "c"))
    _feed(camera, "color", _color(2.1))
    _feed(camera, "depth", depth_to_image(_depth_m(), 2.1, "c"))
    assert camera.stats.no_mount == 1
    positions.append(np.zeros(6))
    _feed(camera, "color", _color(2.2))
    _feed(camera, "depth", depth_to_image(_depth_m(), 2.2, "c"))
    assert camera.stats.frames == 1


def test_a_stalled_stream_raises_sensor_dropout(graph: Graph) -> None:
    cfg = dataclasses.replace(graph.config().camera, stale_after_s=0.05)
    camera = Ros2Camera(graph.node, cfg, fixed_mount(T_MOUNT))
    camera._on_info(intrinsics_to_camera_info(INTR, 0.0, "c"))
    _feed(camera, "color", _color(3.0))
    _feed(camera, "depth", depth_to_image(_depth_m(), 3.0, "c"))
    camera.latest_frame()
    wait_until(lambda: _stale(camera), timeout_s=2.0, what="the frame to go stale")


def _stale(camera: Ros2Camera) -> bool:
    try:
        camera.latest_frame()
    except SensorDropout as exc:
        assert "stalled" in str(exc)
        return True
    return False


def test_the_default_config_is_realsense2_camera_s() -> None:
    cfg = CameraConfig()
    assert cfg.color.name == "/camera/camera/color/image_raw"
    assert cfg.depth.name == "/camera/camera/aligned_depth_to_color/image_raw"
    assert cfg.info.name == "/camera/camera/color/camera_info"
