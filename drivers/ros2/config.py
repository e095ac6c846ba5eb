"""The ROS 2 backend's settings: topic names, frame ids, QoS profiles and timeouts.

The defaults are those of the drivers the robot runs (realsense2_camera 4.x, rtabmap_ros, xarm_ros2, AgileX's
ranger_ros2), written out in ``drivers/ros2/topics.yaml`` beside this module; a robot with other names copies
that file and changes what differs (a key left out keeps its default). The dataclasses below hold the same
defaults, so that code and tests can build a configuration without a file.

The file is read with `dream_bt.userfile` (hostile YAML is refused before composing) and every problem is a
`Ros2ConfigError` naming the file, the line, the key and what was expected. This module imports no ROS package:
`drivers.ros2.node` turns a `QosSpec` into an rclpy profile.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dream_bt.userfile import UserFileError, load_yaml_file, node_line

DEFAULT_TOPICS_FILE = Path(__file__).resolve().parent / "topics.yaml"
"""The shipped configuration (package data): the defaults below, written out."""


class Ros2ConfigError(UserFileError):
    """A ROS 2 topics file that cannot be used: ``path:line: key: what is wrong; what was expected``."""


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile in words (rclpy's names, lower case).

    Attributes:
        reliability: ``reliable`` or ``best_effort``. A best-effort subscription matches both kinds of
            publisher, so sensor streams are subscribed best-effort; commands are published reliable.
        durability: ``volatile`` or ``transient_local``.
        depth: the history depth (keep-last).
    """

    reliability: str = "reliable"
    durability: str = "volatile"
    depth: int = 10


CHOICES: dict[str, tuple[str, ...]] = {
    "reliability": ("reliable", "best_effort"),
    "durability": ("volatile", "transient_local"),
    "pose_type": ("odometry", "pose_stamped"),
    "pose_frame": ("base", "camera"),
    "mode": ("servo", "velocity"),
}
"""The allowed values of the text settings that are choices, by key."""

SENSOR_QOS = QosSpec("best_effort", "volatile", 5)
COMMAND_QOS = QosSpec("reliable", "volatile", 10)


@dataclass(frozen=True)
class Topic:
    """A topic name (absolute, so that a node's namespace does not move it) and its QoS."""

    name: str
    qos: QosSpec = field(default_factory=QosSpec)


@dataclass(frozen=True)
class FramesConfig:
    """Frame ids, as the messages' ``header.frame_id`` carry them (docs/ros2.md: no /tf is read)."""

    map: str = "map"
    odom: str = "odom"
    base: str = "base_link"
    camera: str = "camera_color_optical_frame"


@dataclass(frozen=True)
class BaseConfig:
    """The Ranger Mini (AgileX ranger_ros2: ``/cmd_vel`` in, ``/odom`` out)."""

    cmd_vel: Topic = Topic("/cmd_vel", COMMAND_QOS)
    odom: Topic = Topic("/odom", SENSOR_QOS)
    command_timeout_s: float = 0.5
    watchdog_hz: float = 20.0
    odom_timeout_s: float = 0.5
    max_vx: float = 0.8
    max_vy: float = 0.5
    max_wz: float = 1.0
    stall_timeout_s: float = 0.6
    stall_fraction: float = 0.25


@dataclass(frozen=True)
class CameraConfig:
    """The wrist D435i (realsense2_camera 4.x: namespace ``camera``, name ``camera``, ``align_depth.enable``)."""

    color: Topic = Topic("/camera/camera/color/image_raw", SENSOR_QOS)
    depth: Topic = Topic("/camera/camera/aligned_depth_to_color/image_raw", SENSOR_QOS)
    info: Topic = Topic("/camera/camera/color/camera_info", SENSOR_QOS)
    rate_hz: float = 15.0
    sync_tolerance_s: float = 0.015
    stale_after_s: float = 0.5
    frames_kept: int = 600
    max_depth_m: float = 10.0


@dataclass(frozen=True)
class SlamConfig:
    """RTAB-Map (rtabmap_ros: odometry ``/rtabmap/odom``, graph path ``/rtabmap/mapPath``)."""

    pose: Topic = Topic("/rtabmap/odom", QosSpec("best_effort", "volatile", 50))
    pose_type: str = "odometry"
    path: Topic = Topic("/rtabmap/mapPath", QosSpec("reliable", "volatile", 1))
    pose_frame: str = "base"
    keyframe_tolerance_s: float = 0.015
    history_s: float = 30.0
    max_extrapolation_s: float = 0.2
    moved_m: float = 0.001
    moved_rad: float = 0.002
    loop_closure_min_keyframes: int = 5
    loop_closure_min_shift_m: float = 0.05


@dataclass(frozen=True)
class ArmConfig:
    """The xArm6 through xarm_ros2's ros2_control joint trajectory controller."""

    joint_states: Topic = Topic("/xarm/joint_states", QosSpec("best_effort", "volatile", 10))
    trajectory: Topic = Topic("/xarm6_traj_controller/joint_trajectory", COMMAND_QOS)
    joint_names: tuple[str, ...] = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
    start_tolerance_rad: float = 0.05
    goal_tolerance_rad: float = 0.02
    goal_time_s: float = 1.0
    state_timeout_s: float = 0.5
    history_s: float = 5.0


@dataclass(frozen=True)
class GripperConfig:
    """The xArm gripper through xarm_ros2's gripper trajectory controller (``xarm_gripper_traj_controller``, one
    joint, ``drive_joint``: 0 open to ``closed_position`` closed), its state in the arm's joint states."""

    joint_states: Topic = Topic("/xarm/joint_states", QosSpec("best_effort", "volatile", 10))
    trajectory: Topic = Topic("/xarm_gripper_traj_controller/joint_trajectory", COMMAND_QOS)
    joint_name: str = "drive_joint"
    closed_position: float = 0.85
    speed_mps: float = 0.1
    tolerance_m: float = 0.002
    stall_s: float = 0.3
    state_timeout_s: float = 0.5


@dataclass(frozen=True)
class SimPerceptionConfig:
    """The perception sidecar of ``dream-bt sim-node`` (docs/ros2.md): per-frame instance-id images, stamped as the
    colour frames, and the instance table, which the simulated perception models read in place of a camera."""

    instance_ids: Topic = Topic("/dream_bt/sim/instance_ids", SENSOR_QOS)
    labels: Topic = Topic("/dream_bt/sim/instance_labels", QosSpec("reliable", "transient_local", 1))


@dataclass(frozen=True)
class MonitorConfig:
    """The executive's own topics (docs/ros2.md, Monitoring and commands): what ``dream-bt run --backend ros2`` and
    ``dream-bt serve`` publish about the running tree, and what ``dream-bt serve`` takes instructions on."""

    state: Topic = Topic("/dream_bt/state", QosSpec("reliable", "volatile", 10))
    map: Topic = Topic("/dream_bt/map", QosSpec("reliable", "transient_local", 1))
    plan: Topic = Topic("/dream_bt/plan", QosSpec("reliable", "volatile", 1))
    result: Topic = Topic("/dream_bt/result", QosSpec("reliable", "transient_local", 10))
    instruction: Topic = Topic("/dream_bt/instruction", QosSpec("reliable", "volatile", 10))
    cancel: Topic = Topic("/dream_bt/cancel", QosSpec("reliable", "volatile", 10))
    state_hz: float = 4.0
    map_hz: float = 1.0


@dataclass(frozen=True)
class XArmConfig:
    """The xArm6 and its gripper through ``xarm-python-sdk`` (`drivers.ros2.xarm_sdk`)."""

    ip: str = "192.168.1.185"
    mode: str = "servo"
    servo_rate_hz: float = 100.0
    velocity_gain: float = 2.0
    start_tolerance_rad: float = 0.05
    gripper_speed: int = 3000
    gripper_max_pulse: int = 850
    gripper_tolerance_m: float = 0.002
    gripper_stall_s: float = 0.3


@dataclass(frozen=True)
class Ros2Config:
    """Everything the ROS 2 backend reads: the node, frames, and one section per device."""

    node_name: str = "dream_bt"
    startup_timeout_s: float = 5.0
    use_sim_time: bool = False
    perception_hz: float = 5.0
    frames: FramesConfig = FramesConfig()
    base: BaseConfig = BaseConfig()
    camera: CameraConfig = CameraConfig()
    slam: SlamConfig = SlamConfig()
    arm: ArmConfig = ArmConfig()
    gripper: GripperConfig = GripperConfig()
    sim_perception: SimPerceptionConfig = SimPerceptionConfig()
    monitor: MonitorConfig = MonitorConfig()
    xarm: XArmConfig = XArmConfig()

    def with_prefix(self, prefix: str) -> Ros2Config:
        """The same configuration with every topic name under ``prefix`` (``/robot1`` + ``/odom``).

        Used for a second robot on one graph, and by the tests to keep concurrent runs apart.
        """
        return typing.cast(Ros2Config, _map_topics(self, lambda t: Topic(prefix.rstrip("/") + t.name, t.qos)))


def _map_topics(value: Any, fn: typing.Callable[[Topic], Topic]) -> Any:
    if isinstance(value, Topic):
        return fn(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        changes = {f.name: _map_topics(getattr(value, f.name), fn) for f in dataclasses.fields(value)}
        return dataclasses.replace(value, **changes)
    return value


# --------------------------------------------------------------------------------------------------------------
# Reading the file
# --------------------------------------------------------------------------------------------------------------


def load_ros2_config(path: Path | None = None) -> Ros2Config:
    """Read a topics file (the shipped ``topics.yaml`` when `path` is None).

    Args:
        path: the file; keys it leaves out keep their defaults.

    Raises:
        Ros2ConfigError: a missing or malformed file, an unknown key, a value of the wrong type or out of range
            (the message names the file, the line, the key and what was expected).
    """
    file = path if path is not None else DEFAULT_TOPICS_FILE
    try:
        root = load_yaml_file(file, "ROS 2 topics file")
    except UserFileError as exc:
        raise Ros2ConfigError(exc.message, exc.path, exc.line) from None
    if root is None:
        return Ros2Config()
    return typing.cast(Ros2Config, _read_dataclass(Ros2Config, Ros2Config(), root, "", file))


def _fail(node: yaml.Node, key: str, message: str, path: Path) -> Ros2ConfigError:
    return Ros2ConfigError(f"{key or 'the file'}: {message}", path, node_line(node))


def _read_dataclass(cls: type, default: Any, node: yaml.Node, key: str, path: Path) -> Any:
    """A dataclass instance from a mapping node: the default's values, overridden by the keys given."""
    if not isinstance(node, yaml.MappingNode):
        raise _fail(node, key, "expected a mapping of settings", path)
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    changes: dict[str, Any] = {}
    for key_node, value_node in node.value:
        name = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
        where = f"{key}.{name}" if key else str(name)
        if name not in names:
            raise _fail(key_node, where, f"unknown key; expected one of {', '.join(names)}", path)
        if name in changes:
            raise _fail(key_node, where, "given twice", path)
        changes[name] = _read_value(hints[name], getattr(default, name), value_node, where, path)
    return dataclasses.replace(default, **changes)


def _read_value(hint: Any, default: Any, node: yaml.Node, key: str, path: Path) -> Any:
    """One value of the type the dataclass field declares."""
    if dataclasses.is_dataclass(hint):
        if hint is Topic and isinstance(node, yaml.ScalarNode):  # `odom: /odom` keeps the default QoS
            return Topic(_read_topic_name(node, key, path), default.qos)
        value = _read_dataclass(typing.cast(type, hint), default, node, key, path)
        if isinstance(value, Topic):
            _check_topic_name(value.name, node, key, path)
        return value
    if typing.get_origin(hint) is tuple:
        if not isinstance(node, yaml.SequenceNode) or not node.value:
            raise _fail(node, key, "expected a non-empty list of names", path)
        return tuple(_read_scalar(str, item, key, path) for item in node.value)
    return _read_scalar(hint, node, key, path)


def _read_scalar(hint: type, node: yaml.Node, key: str, path: Path) -> Any:
    if not isinstance(node, yaml.ScalarNode):
        raise _fail(node, key, f"expected a single {_describe(hint)}", path)
    value = yaml.SafeLoader("").construct_object(node)
    leaf = key.rpartition(".")[2]
    if hint is str:
        if not isinstance(value, str) or not value:
            raise _fail(node, key, f"expected non-empty text; got {value!r}", path)
        if leaf in CHOICES and value not in CHOICES[leaf]:
            raise _fail(node, key, f"expected one of {', '.join(CHOICES[leaf])}; got {value!r}", path)
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise _fail(node, key, f"expected true or false; got {value!r}", path)
        return value
    if isinstance(value, bool) or not isinstance(value, int | float) or (hint is int and not isinstance(value, int)):
        raise _fail(node, key, f"expected {_describe(hint)}; got {value!r}", path)
    if value < 0 or (value == 0 and leaf not in ("max_depth_m",)):
        raise _fail(node, key, f"expected a positive {_describe(hint)}; got {value!r}", path)
    return hint(value)


def _describe(hint: type) -> str:
    return {str: "text value", int: "whole number", float: "number", bool: "true or false"}.get(hint, "value")


def _read_topic_name(node: yaml.Node, key: str, path: Path) -> str:
    name = _read_scalar(str, node, key, path)
    _check_topic_name(name, node, key, path)
    return typing.cast(str, name)


def _check_topic_name(name: str, node: yaml.Node, key: str, path: Path) -> None:
    if not name.startswith("/") or name.endswith("/") or " " in name:
        raise _fail(node, key, f"expected an absolute topic name such as /odom; got {name!r}", path)
