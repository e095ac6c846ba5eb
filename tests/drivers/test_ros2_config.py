"""The ROS 2 topics file: the shipped defaults, partial overrides, and errors naming the file, line and key."""

from __future__ import annotations

from pathlib import Path

import pytest

from drivers.ros2.config import (
    DEFAULT_TOPICS_FILE,
    QosSpec,
    Ros2Config,
    Ros2ConfigError,
    Topic,
    load_ros2_config,
)

ROOT = Path(__file__).resolve().parents[2]


def test_the_shipped_file_holds_the_drivers_defaults() -> None:
    cfg = load_ros2_config()
    assert cfg == Ros2Config()  # the file and the dataclasses say the same
    assert cfg.camera.color.name == "/camera/camera/color/image_raw"
    assert cfg.camera.depth.name == "/camera/camera/aligned_depth_to_color/image_raw"
    assert cfg.camera.info.name == "/camera/camera/color/camera_info"
    assert (cfg.slam.pose.name, cfg.slam.path.name) == ("/rtabmap/odom", "/rtabmap/mapPath")
    assert (cfg.arm.joint_states.name, cfg.arm.trajectory.name) == (
        "/xarm/joint_states",
        "/xarm6_traj_controller/joint_trajectory",
    )
    assert (cfg.base.cmd_vel.name, cfg.base.odom.name) == ("/cmd_vel", "/odom")
    assert cfg.camera.color.qos.reliability == "best_effort" and cfg.base.cmd_vel.qos.reliability == "reliable"


def test_every_default_topic_is_in_the_docs_table() -> None:
    doc = (ROOT / "docs" / "ros2.md").read_text(encoding="utf-8")
    cfg = Ros2Config()
    for section in (cfg.base, cfg.camera, cfg.slam, cfg.arm):
        for value in vars(section).values():
            if isinstance(value, Topic):
                assert f"`{value.name}`" in doc, value.name


def test_a_partial_file_overrides_only_what_it_names(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(
        "base:\n  odom: /ranger/odom\n  command_timeout_s: 0.3\n"
        "camera:\n  depth:\n    qos: {depth: 2}\n"
        "slam:\n  pose_type: pose_stamped\n",
        encoding="utf-8",
    )
    cfg = load_ros2_config(path)
    assert cfg.base.odom == Topic("/ranger/odom", Ros2Config().base.odom.qos)
    assert cfg.base.command_timeout_s == 0.3
    assert cfg.camera.depth.qos == QosSpec("best_effort", "volatile", 2)
    assert cfg.camera.depth.name == Ros2Config().camera.depth.name
    assert cfg.slam.pose_type == "pose_stamped"
    assert cfg.arm == Ros2Config().arm


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("base:\n  odometry: /odom\n", 2, "base.odometry: unknown key; expected one of cmd_vel, odom"),
        ("camera:\n  rate_hz: fast\n", 2, "camera.rate_hz: expected number; got 'fast'"),
        ("camera:\n  rate_hz: -15\n", 2, "camera.rate_hz: expected a positive number"),
        ("base:\n  odom: odom\n", 2, "base.odom: expected an absolute topic name"),
        ("slam:\n  path:\n    qos: {reliability: sometimes}\n", 3, "slam.path.qos.reliability: expected one of"),
        ("arm:\n  joint_names: joint1\n", 2, "arm.joint_names: expected a non-empty list"),
        ("base: 3\n", 1, "base: expected a mapping"),
        ("xarm:\n  gripper_max_pulse: 850.5\n", 2, "xarm.gripper_max_pulse: expected whole number"),
        ("a: &x 1\n", 1, "anchors and aliases are not allowed"),
    ],
)
def test_errors_name_the_file_line_and_key(tmp_path: Path, text: str, line: int, words: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(Ros2ConfigError) as info:
        load_ros2_config(path)
    assert str(info.value).startswith(f"{path}:{line}: ")
    assert words in str(info.value)
    assert isinstance(info.value, ValueError)


def test_a_missing_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(Ros2ConfigError, match="no such ROS 2 topics file"):
        load_ros2_config(tmp_path / "nope.yaml")


def test_with_prefix_moves_every_topic() -> None:
    cfg = Ros2Config().with_prefix("/robot1/")
    assert cfg.base.odom.name == "/robot1/odom"
    assert cfg.camera.color.name == "/robot1/camera/camera/color/image_raw"
    assert cfg.arm.trajectory.qos == Ros2Config().arm.trajectory.qos
    assert cfg.base.command_timeout_s == Ros2Config().base.command_timeout_s
    assert DEFAULT_TOPICS_FILE.is_file()
