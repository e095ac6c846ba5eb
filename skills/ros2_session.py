"""A robot over ROS 2 as the robot of a run: the drivers of `drivers.ros2` on one node, and perception on a thread.

``dream-bt run --backend ros2`` builds a `Ros2Session` (the `skills.backend.Session` seam, as `SimSession` is for
the simulator):

* one `drivers.ros2.node.RosNode` and the topics file make the `drivers.interfaces.Robot` (base, arm, gripper
  over xarm_ros2's trajectory controllers, wrist camera, SLAM, the ROS clock); the session waits for every
  subscribed topic for ``startup_timeout_s`` and raises `SilentTopics` naming those that said nothing;
* `Ros2Perception` integrates the newest camera frame into the memory at ``perception_hz`` with SLAM's estimate,
  and hands SLAM's pose-graph updates to RMP, on a thread of its own: the tree keeps its 10 Hz whatever the
  memory does. The memory is shared under one lock: the tick thread holds it from `Ros2Session.step` (before
  the tick) to `Ros2Session.end_tick` (after it), perception between ticks (it waits for the gap, so that an
  integration fills the time the runner sleeps instead of delaying the next tick), so neither sees the memory
  half changed;
* `stop` zeroes the base and holds the arm and gripper; `close` ends perception and destroys the node.

The perception models (``models``): ``sim``, the simulated models of docs/localizer.md, which read a frame's
instance-id image and the instance table; over ROS 2 those come from `dream-bt sim-node`'s perception sidecar
(``sim_perception`` topics: a mono16 image per frame, stamped as the colour image, and a latched JSON table), the
one simplification of the end-to-end path; ``real``, the real adapters from the configuration's local model
folders and verifier endpoint (SigLIP or CLIP, OWLv2, SAM, a chat-completions mLLM).
"""

from __future__ import annotations

import bisect
import dataclasses
import json
import threading
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from std_msgs.msg import String

from drivers.interfaces import Robot, SensorDropout
from drivers.ros2.arm import Ros2Arm
from drivers.ros2.base import Ros2Base
from drivers.ros2.camera import Ros2Camera, mount_from_joints
from drivers.ros2.config import Ros2Config, load_ros2_config
from drivers.ros2.gripper import Ros2Gripper
from drivers.ros2.node import RosClock, RosNode
from drivers.ros2.slam import Ros2Slam
from memory.config import MemoryConfig
from memory.localizer.config import LocalizerConfig
from memory.localizer.interfaces import Detector, ImageEncoder, ImageView, Segmenter, TextEncoder, Verifier
from memory.localizer.pipeline import HybridLocalizer
from memory.localizer.sim_models import RenderedFrames, normalise_label
from memory.spatial_memory import SpatialMemory
from skills.backend import draw_session_maps, stop_devices

MODELS = ("sim", "real")
INSTANCE_IMAGES_KEPT = 30
"""Sidecar instance images waiting for their colour frame (6 s at 5 Hz)."""


class InstanceSidecar:
    """The perception sidecar's messages: instance-id images by stamp, and the instance table.

    Args:
        node: the session's node.
        cfg: the topics file (its ``sim_perception`` section).
    """

    def __init__(self, node: RosNode, cfg: Ros2Config) -> None:
        from sensor_msgs.msg import Image

        self._lock = threading.Lock()
        self._stamps: deque[float] = deque()
        self._images: deque[Any] = deque()
        self.instances: dict[int, dict[str, str]] | None = None
        topics = cfg.sim_perception
        node.subscribe(topics.instance_ids, Image, self._on_image, "perception", "sim-node instance-id images")
        node.subscribe(topics.labels, String, self._on_labels, "perception", "sim-node instance table")

    def _on_image(self, msg: Any) -> None:
        from drivers.ros2.messages import stamp_to_sec

        stamp = stamp_to_sec(msg.header.stamp)
        with self._lock:
            if self._stamps and stamp <= self._stamps[-1]:
                return
            self._stamps.append(stamp)
            self._images.append(msg)
            while len(self._stamps) > INSTANCE_IMAGES_KEPT:
                self._stamps.popleft()
                self._images.popleft()

    def _on_labels(self, msg: String) -> None:
        table = json.loads(msg.data)["instances"]
        with self._lock:
            self.instances = {int(k): dict(v) for k, v in table.items()}

    def labels(self) -> dict[int, str]:
        """Instance id -> label, as a detector's vocabulary names it ("table_2" -> "table")."""
        with self._lock:
            return {i: normalise_label(v["name"]) for i, v in (self.instances or {}).items()}

    def stuff_ids(self) -> list[int]:
        """The ids of the floor, walls and furniture (what a segmenter prompt should not pick)."""
        with self._lock:
            return [i for i, v in (self.instances or {}).items() if v.get("kind") in ("floor", "wall", "furniture")]

    def image_at(self, stamp: float, tolerance_s: float = 0.005) -> np.ndarray | None:
        """The (H, W) instance-id image stamped `stamp`, or None (not arrived, or dropped)."""
        with self._lock:
            i = bisect.bisect_left(self._stamps, stamp - tolerance_s)
            if i >= len(self._stamps) or abs(self._stamps[i] - stamp) > tolerance_s:
                return None
            msg = self._images[i]
        rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)[:, : msg.width * 2]
        return np.ascontiguousarray(rows).view("<u2").reshape(msg.height, msg.width)


@dataclass
class PerceptionStats:
    """What the perception thread did."""

    integrated: int = 0
    updates: int = 0
    no_estimate: int = 0
    no_instances: int = 0
    seconds: float = 0.0


class Ros2Perception:
    """Feeds the memory from the robot's camera and SLAM on a thread of its own.

    Args:
        robot: the devices (camera and SLAM are read).
        memory: the memory to feed.
        encoder: the image encoder.
        lock: held while the memory changes (the tick thread holds it during each tick).
        hz: integrations per second at most.
        window: set while the tick thread sleeps between ticks: perception waits for it before taking the lock,
            so that an integration fills the gap between ticks instead of delaying the next one (None: no wait).
        frames: the simulated models' rendered frames (filled from the sidecar), or None for real models.
        sidecar: the instance-id images (with `frames`).
    """

    def __init__(
        self,
        robot: Robot,
        memory: SpatialMemory,
        encoder: ImageEncoder,
        lock: threading.Lock,
        hz: float,
        frames: RenderedFrames | None = None,
        sidecar: InstanceSidecar | None = None,
        window: threading.Event | None = None,
    ) -> None:
        self.robot, self.memory, self.encoder, self.lock, self.window = robot, memory, encoder, lock, window
        self.period = 1.0 / hz
        self.frames, self.sidecar = frames, sidecar
        self.last_frame_id: int | None = None
        self.stats = PerceptionStats()
        self.error: BaseException | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="dream-bt perception", daemon=True)

    @property
    def integrated(self) -> int:
        """Frames integrated so far."""
        return self.stats.integrated

    def start(self) -> None:
        """Start the thread."""
        self._thread.start()

    def close(self) -> None:
        """Stop the thread (after the integration under way)."""
        self._stop.set()
        if self.window is not None:
            self.window.set()
        if self._thread.is_alive():
            self._thread.join(timeout=10.0)

    def _loop(self) -> None:
        while not self._stop.is_set():
            started = time.monotonic()
            try:
                self.update()
            except Exception as exc:  # the tick thread raises it in the next step (the backend failed)
                self.error = exc
                return
            self._stop.wait(max(0.0, self.period - (time.monotonic() - started)))

    def _wait_for_window(self) -> None:
        """Wait until the tick thread is between ticks (or perception is closing)."""
        if self.window is not None:
            self.window.wait()

    def update(self) -> int | None:
        """Apply SLAM's new pose-graph updates, and integrate the newest frame if it is new and has an estimate.

        Returns:
            the id of the frame integrated, or None.
        """
        slam, camera = self.robot.slam, self.robot.camera
        updates = slam.poll_updates()
        if updates:
            self._wait_for_window()
            with self.lock:
                for update in updates:
                    self.memory.apply_pose_graph_update(update.poses)
            self.stats.updates += len(updates)
        try:
            frame = camera.latest_frame()
        except SensorDropout:
            return None
        if frame.frame_id == self.last_frame_id:
            return None
        try:
            estimate = slam.estimate(frame.frame_id)
        except SensorDropout:
            self.stats.no_estimate += 1  # the pose stream does not cover it yet: the next round tries again
            return None
        started = time.monotonic()
        if self.frames is not None and self.sidecar is not None:
            instance = self.sidecar.image_at(frame.stamp)
            if instance is None:
                self.stats.no_instances += 1
                self.last_frame_id = frame.frame_id
                return None
            self.frames.add(frame.frame_id, instance)
        view = ImageView(frame.frame_id, frame.color, frame.depth, frame.K, estimate.T_map_camera)
        features = self.encoder.encode_patches(view)
        self._wait_for_window()
        with self.lock:
            self.memory.add_frame(
                frame.color,
                frame.depth,
                frame.K,
                estimate.T_map_camera,
                frame.stamp,
                features,
                is_keyframe=estimate.is_keyframe,
                obs_id=frame.frame_id,
            )
            if self.frames is not None:  # the simulated models need only the frames whose image is stored
                stored = {o.obs_id for o in self.memory.observations if o.color_jpeg is not None}
                self.frames.forget([i for i in self.frames.ids() if i not in stored])
        self.last_frame_id = frame.frame_id
        self.stats.integrated += 1
        self.stats.seconds += time.monotonic() - started
        return frame.frame_id


def build_robot(node: RosNode, cfg: Ros2Config) -> Robot:
    """The whole `drivers.interfaces.Robot` from one node and the topics file (docs/ros2.md)."""
    from drivers.robot.model import RobotModel

    clock = RosClock(node)
    model = RobotModel.load()
    arm = Ros2Arm(node, cfg.arm, clock, (model.lower, model.upper), model.velocity_limits)
    camera_model = RobotModel.load()  # the executor thread's own (RobotModel is not thread-safe)
    camera = Ros2Camera(node, cfg.camera, mount_from_joints(arm.positions_at, camera_model.camera_pose_in_base))
    slam = Ros2Slam(node, cfg.slam, cfg.frames, camera)
    return Robot(Ros2Base(node, cfg.base), arm, Ros2Gripper(node, cfg.gripper), camera, slam, clock)


@dataclass
class Ros2Session:
    """A robot over ROS 2 with its perception, memory and localizer (`skills.backend.Session`)."""

    node: RosNode
    robot: Robot
    memory: SpatialMemory
    localizer: HybridLocalizer
    perception: Ros2Perception
    config: Any = None
    models: str = "sim"
    path: list[tuple[float, float, float]] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)
    window: threading.Event = field(default_factory=threading.Event)
    started_at: float = 0.0
    lock_waits: list[float] = field(default_factory=list)
    """Seconds each tick waited for the memory (perception was integrating), for the summary."""
    _tick_holds: bool = False

    @classmethod
    def start(
        cls,
        topics: Path | Ros2Config | None = None,
        memory_config: MemoryConfig | None = None,
        localizer_config: LocalizerConfig | None = None,
        config: Any = None,
        models: str = "sim",
        domain_id: int | None = None,
    ) -> Ros2Session:
        """Start the node, build the robot, wait for its topics and start perception.

        Args:
            topics: the topics file (None: the shipped one), or a configuration.
            memory_config: the memory's parameters (its feature dimension becomes the encoder's).
            localizer_config: the localizer's parameters (and the real models' folders).
            config: the whole configuration, handed to the leaves as ``config``.
            models: ``sim`` (the simulated models, fed by the sim node's sidecar) or ``real``.
            domain_id: the ROS domain (None: ``ROS_DOMAIN_ID``).

        Raises:
            Ros2ConfigError: a topics file that cannot be used.
            SilentTopics: topics that said nothing within ``startup_timeout_s`` (named); the node is closed.
            ModelFolderError: a real model's folder is missing (``models="real"``).
        """
        import torch

        if models not in MODELS:
            raise ValueError(f"models must be one of {', '.join(MODELS)}, not {models!r}")
        cfg = topics if isinstance(topics, Ros2Config) else load_ros2_config(topics)
        torch.set_num_threads(1)  # as SimSession: the memory's small chunks gain nothing from intra-op threads
        node = RosNode.start(cfg.node_name, domain_id=domain_id)
        try:
            if cfg.use_sim_time:
                from rclpy.parameter import Parameter

                node.node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
            robot = build_robot(node, cfg)
            sidecar = InstanceSidecar(node, cfg) if models == "sim" else None
            node.wait_for_topics(cfg.startup_timeout_s)
            lconf = localizer_config or LocalizerConfig()
            frames = RenderedFrames(sidecar.labels()) if sidecar is not None else None
            text, encoder, detector, verifier, segmenter = _models(models, lconf, frames, sidecar)
            memory = SpatialMemory(dataclasses.replace(memory_config or MemoryConfig(), feature_dim=encoder.dim))
            localizer = HybridLocalizer(memory, text, detector, verifier, lconf, segmenter=segmenter)
        except BaseException:
            node.close()
            raise
        lock, window = threading.Lock(), threading.Event()
        window.set()  # until the first tick
        perception = Ros2Perception(robot, memory, encoder, lock, cfg.perception_hz, frames, sidecar, window)
        session = cls(node, robot, memory, localizer, perception, config, models, lock=lock, window=window)
        session.started_at = robot.clock.now()
        perception.start()
        return session

    def resources(self) -> dict[str, Any]:
        """What the leaves receive in ``setup(**resources)``."""
        return {"robot": self.robot, "memory": self.memory, "localizer": self.localizer, "config": self.config}

    def step(self, dt: float) -> None:
        """Take the memory for the tick and record the base's path (the robot moves on its own clock).

        Raises:
            RuntimeError: the perception thread failed (the backend's fault, named).
        """
        if self.perception.error is not None:
            exc = self.perception.error
            raise RuntimeError(f"perception failed: {type(exc).__name__}: {exc}") from exc
        if not self._tick_holds:
            self.window.clear()
            waited = time.monotonic()
            self.lock.acquire()
            self.lock_waits.append(time.monotonic() - waited)
            self._tick_holds = True
        try:
            pose = self.robot.slam.base_pose()
        except SensorDropout:
            return
        self.path.append((self.robot.clock.now() - self.started_at, float(pose.x), float(pose.y)))

    def end_tick(self) -> None:
        """Give the memory back to perception until the next tick."""
        if self._tick_holds:
            self._tick_holds = False
            self.lock.release()
            self.window.set()

    def stop(self, reason: str) -> None:
        """Zero the base and hold the arm and gripper; one that fails to stop does not keep the others moving.

        Raises:
            RuntimeError: naming each device that failed to stop (after all were told to).
        """
        stop_devices(self.robot)

    def close(self) -> None:
        """End perception, then close the node (its hooks send a last zero velocity and hold the arm)."""
        self.end_tick()
        self.perception.close()
        self.node.close()

    def relocations(self) -> list[dict[str, Any]]:
        """A real robot has no simulated human: nothing is known to have moved."""
        return []

    def save_map(
        self,
        path: Path,
        dock_times: Sequence[float] = (),
        targets: Sequence[tuple[str, tuple[float, float]]] = (),
        query: str = "",
    ) -> bool:
        """Draw the memory's final maps with the robot's path (`skills.run_maps`) as a PNG."""
        return draw_session_maps(self.memory, self.path, self.localizer.text_encoder, path, dock_times, targets, query)

    def summary(self) -> dict[str, Any]:
        """What the run's result records about the robot's topics and the memory."""
        stats = self.perception.stats
        camera = getattr(self.robot.camera, "stats", None)
        return {
            "backend": "ros2",
            "models": self.models,
            "robot_time_s": round(self.robot.clock.now() - self.started_at, 3),
            "frames_integrated": stats.integrated,
            "pose_graph_updates": stats.updates,
            "integration_ms": round(1000 * stats.seconds / max(1, stats.integrated), 1),
            "tick_lock_wait_ms": {
                "mean": round(1000 * float(np.mean(self.lock_waits)), 1) if self.lock_waits else 0.0,
                "p99": round(1000 * float(np.percentile(self.lock_waits, 99)), 1) if self.lock_waits else 0.0,
                "max": round(1000 * max(self.lock_waits, default=0.0), 1),
            },
            "voxels": len(self.memory),
            "memory_mb": round(self.memory.footprint_bytes() / 1e6, 1),
            "camera": dataclasses.asdict(camera) if camera is not None else {},
            "relocations": [],
        }


def _models(
    models: str, config: LocalizerConfig, frames: RenderedFrames | None, sidecar: InstanceSidecar | None
) -> tuple[TextEncoder, ImageEncoder, Detector, Verifier, Segmenter]:
    """The text encoder, image encoder, detector, verifier and segmenter."""
    if models == "real":
        from memory.localizer.real_models import Owlv2Detector, SamSegmenter, VisionLanguageEncoder
        from memory.localizer.verifier_client import ChatCompletionsVerifier

        vle = VisionLanguageEncoder(config)
        return vle, vle, Owlv2Detector(config), ChatCompletionsVerifier(config), SamSegmenter(config)
    from memory.localizer.minilm import MiniLMTextEncoder
    from memory.localizer.sim_models import SimDetector, SimImageEncoder, SimSegmenter, SimVerifier

    assert frames is not None and sidecar is not None
    text = MiniLMTextEncoder()
    return (
        text,
        SimImageEncoder(text, frames),
        SimDetector(text, frames),
        SimVerifier(frames, text_encoder=text),
        SimSegmenter(frames, stuff_ids=sidecar.stuff_ids()),
    )
