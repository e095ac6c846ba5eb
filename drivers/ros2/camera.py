# ruff: noqa: N803, N806 - math names (T_base_camera, K) follow the robotics convention
"""The wrist D435i over ROS 2: colour, aligned depth and camera info, synchronised by stamp.

realsense2_camera publishes colour and depth aligned to it on two topics; one frame is a colour image and a depth
image whose stamps differ by at most ``sync_tolerance_s``. Pairing is exact-time-like (the ROS
``message_filters`` approximate policy is not needed: the aligned depth carries the stamp of its depth capture,
within a frame period of the colour). Nothing here is fatal: an image that finds no partner is counted
``dropped``, one older than the newest frame is counted ``late``, a pair before any camera info is counted
``no_info``; `Ros2Camera.stats` reports them and `latest_frame` raises `SensorDropout` only when no frame is
fresh.

Images are kept as messages and converted when `latest_frame` asks (the tree reads fewer frames than the camera
publishes); the camera's mount in the base frame is computed when the pair is made, from the joint state at the
frame's stamp (`mount_from_joints`), as the interfaces ask (``T_base_camera`` at capture).
"""

from __future__ import annotations

import bisect
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from sensor_msgs.msg import CameraInfo, Image

from drivers.interfaces import D435I_640X480, CameraIntrinsics, RGBDFrame, SensorDropout
from drivers.ros2.config import CameraConfig
from drivers.ros2.messages import camera_info_to_intrinsics, image_to_depth, image_to_rgb, stamp_to_sec
from drivers.ros2.node import RosNode

FloatArray = NDArray[np.float64]

CameraMount = Callable[[float], FloatArray | None]
"""Robot time -> the 4x4 pose of the camera's optical frame in the base frame then (None: not known)."""

PENDING = 4
"""Images of one stream waiting for their partner; an older one is dropped."""


def fixed_mount(T_base_camera: FloatArray) -> CameraMount:
    """A camera that does not move on the base (a test rig, or a camera on a mast)."""
    T = np.array(T_base_camera, dtype=float)
    return lambda _stamp: T


def mount_from_joints(
    positions_at: Callable[[float], FloatArray | None], camera_in_base: Callable[[FloatArray], FloatArray]
) -> CameraMount:
    """A wrist camera: the arm's joint positions at a stamp, through the robot model's kinematics.

    Args:
        positions_at: the arm's joint positions at a robot time (`drivers.ros2.arm.Ros2Arm.positions_at`).
        camera_in_base: joint positions -> camera pose in the base
            (`drivers.robot.model.RobotModel.camera_pose_in_base` of a model used by this thread only).
    """

    def mount(stamp: float) -> FloatArray | None:
        q = positions_at(stamp)
        return None if q is None else np.asarray(camera_in_base(q), dtype=float)

    return mount


@dataclass(frozen=True)
class FrameRecord:
    """What SLAM needs of a frame: its id, stamp and camera mount."""

    frame_id: int
    stamp: float
    T_base_camera: FloatArray


@dataclass
class CameraStats:
    """Counters of the streams, since start-up."""

    color: int = 0
    depth: int = 0
    frames: int = 0
    dropped: int = 0
    late: int = 0
    no_info: int = 0
    no_mount: int = 0


@dataclass
class _Frame:
    record: FrameRecord
    color: Image
    depth: Image
    intrinsics: CameraIntrinsics
    arrived: float  # monotonic
    converted: RGBDFrame | None = field(default=None)


class Ros2Camera:
    """The `drivers.interfaces.RGBDCamera` protocol over realsense2_camera's topics.

    Args:
        node: the backend's node.
        cfg: topics, synchronisation tolerance, staleness and history.
        mount: the camera's pose in the base frame at a stamp (`mount_from_joints`, `fixed_mount`).
        intrinsics: reported until the first camera info arrives.
    """

    def __init__(
        self,
        node: RosNode,
        cfg: CameraConfig,
        mount: CameraMount,
        intrinsics: CameraIntrinsics = D435I_640X480,
    ) -> None:
        self._cfg = cfg
        self._mount = mount
        self._lock = threading.Lock()
        self._intrinsics: CameraIntrinsics | None = None
        self._default_intrinsics = intrinsics
        self._pending: dict[str, deque[tuple[float, Image]]] = {"color": deque(), "depth": deque()}
        self._newest: _Frame | None = None
        self._next_id = 0
        self._records: OrderedDict[int, FrameRecord] = OrderedDict()
        self._stamps: list[float] = []  # of the kept records, increasing
        self._ids: list[int] = []
        self.stats = CameraStats()
        node.subscribe(cfg.color, Image, lambda m: self._on_image("color", m), "camera", "wrist colour image")
        node.subscribe(cfg.depth, Image, lambda m: self._on_image("depth", m), "camera", "wrist aligned depth")
        node.subscribe(cfg.info, CameraInfo, self._on_info, "camera", "wrist camera info")

    @property
    def intrinsics(self) -> CameraIntrinsics:
        """The pinhole model from the newest camera info (the given default before one arrived)."""
        with self._lock:
            return self._intrinsics or self._default_intrinsics

    @property
    def rate_hz(self) -> float:
        """The configured frame rate."""
        return self._cfg.rate_hz

    # ------------------------------------------------------------------------------------------ callbacks
    def _on_info(self, msg: CameraInfo) -> None:
        try:
            intr = camera_info_to_intrinsics(msg)
        except ValueError:
            return  # an uncalibrated info: keep the previous one
        with self._lock:
            self._intrinsics = intr

    def _on_image(self, stream: str, msg: Image) -> None:
        stamp = stamp_to_sec(msg.header.stamp)
        other = "depth" if stream == "color" else "color"
        with self._lock:
            setattr(self.stats, stream, getattr(self.stats, stream) + 1)
            if self._newest is not None and stamp <= self._newest.record.stamp:
                self.stats.late += 1  # older than a frame already made: its partner is gone
                return
            partner = self._take_partner(other, stamp)
            if partner is None:
                queue = self._pending[stream]
                queue.append((stamp, msg))
                while len(queue) > PENDING:
                    queue.popleft()
                    self.stats.dropped += 1
                return
            color, depth = (msg, partner) if stream == "color" else (partner, msg)
            color_stamp = stamp_to_sec(color.header.stamp)  # the frame's: RTAB-Map stamps its graph nodes so
            self._make_frame(max(stamp, color_stamp), color_stamp, color, depth)

    def _take_partner(self, stream: str, stamp: float) -> Image | None:
        """The waiting image of `stream` closest to `stamp` within tolerance; older ones are dropped."""
        queue = self._pending[stream]
        best = min(range(len(queue)), key=lambda i: abs(queue[i][0] - stamp), default=None)
        if best is None or abs(queue[best][0] - stamp) > self._cfg.sync_tolerance_s:
            return None
        for _ in range(best):  # images older than the partner will never be paired now
            queue.popleft()
            self.stats.dropped += 1
        return queue.popleft()[1]

    def _make_frame(self, newest: float, stamp: float, color: Image, depth: Image) -> None:
        """Record a synchronised pair as the newest frame (under the lock).

        Args:
            newest: the later of the pair's two stamps (what waits from before it is stale now).
            stamp: the frame's stamp (the colour image's).
        """
        for queue in self._pending.values():
            while queue and queue[0][0] <= newest:
                queue.popleft()
                self.stats.dropped += 1
        if self._intrinsics is None:
            self.stats.no_info += 1
            return
        T = self._mount(stamp)
        if T is None:
            self.stats.no_mount += 1
            return
        record = FrameRecord(self._next_id, stamp, T)
        self._next_id += 1
        self._newest = _Frame(record, color, depth, self._intrinsics, time.monotonic())
        self.stats.frames += 1
        self._records[record.frame_id] = record
        self._ids.append(record.frame_id)
        self._stamps.append(stamp)
        while len(self._records) > self._cfg.frames_kept:
            self._records.popitem(last=False)
            del self._ids[0], self._stamps[0]

    # ----------------------------------------------------------------------------------------------- reads
    def latest_frame(self) -> RGBDFrame:
        """The newest synchronised frame, converted (colour RGB uint8, depth float32 metres, 0.0 invalid).

        Raises:
            SensorDropout: no frame yet, or none for ``stale_after_s`` (the stream stalled), or an image that
                cannot be read (its encoding).
        """
        with self._lock:
            frame = self._newest
        if frame is None:
            raise SensorDropout(
                "camera", f"no synchronised frame yet on {self._cfg.color.name} and {self._cfg.depth.name}"
            )
        age = time.monotonic() - frame.arrived
        if age > self._cfg.stale_after_s:
            raise SensorDropout(
                "camera",
                f"no new frame for {age:.2f} s on {self._cfg.color.name} and {self._cfg.depth.name} (the stream "
                f"stalled after frame {frame.record.frame_id})",
            )
        if frame.converted is None:
            try:
                color = image_to_rgb(frame.color)
                depth = image_to_depth(frame.depth, self._cfg.max_depth_m)
            except ValueError as exc:
                raise SensorDropout("camera", f"frame {frame.record.frame_id} unreadable: {exc}") from None
            r = frame.record
            frame.converted = RGBDFrame(r.frame_id, r.stamp, color, depth, frame.intrinsics, r.T_base_camera.copy())
        return frame.converted

    def record(self, frame_id: int) -> FrameRecord | None:
        """A kept frame's stamp and mount, or None (unknown, or older than ``frames_kept``)."""
        with self._lock:
            return self._records.get(frame_id)

    def newest_record(self) -> FrameRecord | None:
        """The newest frame's record, or None before the first."""
        with self._lock:
            return self._newest.record if self._newest is not None else None

    def find_by_stamp(self, stamp: float, tolerance_s: float) -> FrameRecord | None:
        """The kept frame whose stamp is nearest `stamp`, if within `tolerance_s`."""
        with self._lock:
            i = bisect.bisect_left(self._stamps, stamp)
            best = min(
                (j for j in (i - 1, i) if 0 <= j < len(self._stamps)),
                key=lambda j: abs(self._stamps[j] - stamp),
                default=None,
            )
            if best is None or abs(self._stamps[best] - stamp) > tolerance_s:
                return None
            return self._records[self._ids[best]]
