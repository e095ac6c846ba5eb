# ruff: noqa: N803, N806 - math names (T_map_camera, T_odom_base) follow the robotics convention
"""SLAM over ROS 2: RTAB-Map's odometry and graph path turned into estimates, keyframes and pose-graph updates.

Two inputs, both standard messages (no ``/tf``: the tf2 message wheels are not on PyPI, docs/ros2.md):

* the pose stream (``nav_msgs/Odometry`` or ``geometry_msgs/PoseStamped``, ``/rtabmap/odom``): the base (or
  camera) pose in the odometry frame, kept for ``history_s`` so that a frame's pose is read at its stamp
  (interpolated between the two poses around it). A pose whose header names the map frame is used as it is.
* the graph path (``nav_msgs/Path``, ``/rtabmap/mapPath``): the optimised map-frame pose of every graph node,
  stamped with the stamp of the data the node was made from. A node whose stamp matches a camera frame within
  ``keyframe_tolerance_s`` makes that frame a keyframe.

The map <- odom correction is what RTAB-Map itself publishes on ``/tf``, derived here from the path: the newest
node's optimised pose times the inverse of the odometry pose at its stamp. Each new path is compared with the
keyframe poses known so far; the keyframes that moved (by ``moved_m`` or ``moved_rad``) make one
`PoseGraphUpdate`, a loop closure when at least ``loop_closure_min_keyframes`` moved and one by
``loop_closure_min_shift_m`` (RTAB-Map's loop-closure ids are in its own ``rtabmap_msgs/Info``, which is not a
standard message).
"""

from __future__ import annotations

import bisect
import math
import threading
from collections import OrderedDict, deque
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from numpy.typing import NDArray

from drivers.interfaces import Pose2D, PoseGraphUpdate, SensorDropout, SlamEstimate
from drivers.ros2.camera import FrameRecord, Ros2Camera
from drivers.ros2.config import FramesConfig, SlamConfig
from drivers.ros2.messages import interpolate_pose, path_poses, pose_to_matrix, rotation_angle, stamp_to_sec
from drivers.ros2.node import RosNode

FloatArray = NDArray[np.float64]

ESTIMATES_KEPT = 600
"""Estimates handed out, kept so that a frame's estimate does not change when asked again."""


class PoseHistory:
    """Stamped 4x4 poses in increasing stamp order, read at any stamp inside (or a little past) the span."""

    def __init__(self, span_s: float) -> None:
        self._span = span_s
        self._stamps: deque[float] = deque()
        self._poses: deque[FloatArray] = deque()

    def add(self, stamp: float, T: FloatArray) -> None:
        """Append a pose; an out-of-order one is ignored (a replayed or duplicated message)."""
        if self._stamps and stamp <= self._stamps[-1]:
            return
        self._stamps.append(stamp)
        self._poses.append(T)
        while self._stamps and self._stamps[0] < stamp - self._span:
            self._stamps.popleft()
            self._poses.popleft()

    def newest(self) -> tuple[float, FloatArray] | None:
        """The newest (stamp, pose), or None when empty."""
        return (self._stamps[-1], self._poses[-1]) if self._stamps else None

    def at(self, stamp: float, max_extrapolation_s: float) -> FloatArray | None:
        """The pose at `stamp`: interpolated inside the span, the newest a little after it, else None."""
        if not self._stamps or stamp < self._stamps[0]:
            return None
        if stamp >= self._stamps[-1]:
            return self._poses[-1] if stamp - self._stamps[-1] <= max_extrapolation_s else None
        i = bisect.bisect_right(self._stamps, stamp)  # stamps[i-1] <= stamp < stamps[i]
        t0, t1 = self._stamps[i - 1], self._stamps[i]
        return interpolate_pose(self._poses[i - 1], self._poses[i], (stamp - t0) / (t1 - t0))


class Ros2Slam:
    """The `drivers.interfaces.Slam` protocol over a pose stream and RTAB-Map's graph path.

    Args:
        node: the backend's node.
        cfg: topics, the pose frame and the thresholds.
        frames: frame ids of the messages (the map frame's name).
        camera: the frames' stamps and mounts (`Ros2Camera.record`, `find_by_stamp`).
    """

    def __init__(self, node: RosNode, cfg: SlamConfig, frames: FramesConfig, camera: Ros2Camera) -> None:
        self._cfg = cfg
        self._map_frame = frames.map
        self._camera = camera
        self._lock = threading.Lock()
        self._odom = PoseHistory(cfg.history_s)  # pose in the odom frame
        self._map_from_odom = np.eye(4)
        self._keyframes: dict[int, FloatArray] = {}  # frame id -> optimised T_map_camera
        self._estimates: OrderedDict[int, SlamEstimate] = OrderedDict()
        self._updates: list[PoseGraphUpdate] = []
        self.unmatched_nodes = 0
        """Graph nodes whose stamp matched no kept camera frame (their poses still correct the odometry)."""
        if cfg.pose_type == "odometry":
            node.subscribe(cfg.pose, Odometry, self._on_pose, "slam", "SLAM odometry")
        else:
            node.subscribe(cfg.pose, PoseStamped, self._on_pose, "slam", "SLAM pose")
        node.subscribe(cfg.path, Path, self._on_path, "slam", "SLAM graph path")

    # ------------------------------------------------------------------------------------------ callbacks
    def _on_pose(self, msg: Any) -> None:
        pose = msg.pose.pose if isinstance(msg, Odometry) else msg.pose
        T = pose_to_matrix(pose)
        stamp = stamp_to_sec(msg.header.stamp)
        with self._lock:
            if msg.header.frame_id == self._map_frame:  # already in the map frame: no correction to apply
                self._map_from_odom = np.eye(4)
            self._odom.add(stamp, T)

    def _on_path(self, msg: Path) -> None:
        nodes = path_poses(msg)
        if not nodes:
            return
        newest = self._camera.newest_record()
        with self._lock:
            self._update_correction(nodes[-1])
            moved: dict[int, FloatArray] = {}
            shifts: list[float] = []
            for stamp, T_map_x in nodes:
                record = self._camera.find_by_stamp(stamp, self._cfg.keyframe_tolerance_s)
                if record is None:
                    self.unmatched_nodes += 1
                    continue
                T_new = T_map_x @ self._x_camera(record)
                T_old = self._keyframes.get(record.frame_id)
                if T_old is None:
                    given = self._estimates.get(record.frame_id)
                    T_old = given.T_map_camera if given is not None else None
                if T_old is None or self._moved(T_old, T_new):
                    moved[record.frame_id] = T_new
                    if record.frame_id in self._keyframes:
                        shifts.append(float(np.linalg.norm(T_new[:3, 3] - T_old[:3, 3])))  # type: ignore[index]
                self._keyframes[record.frame_id] = T_new
            if moved:
                loop = len(shifts) >= self._cfg.loop_closure_min_keyframes and max(shifts, default=0.0) >= (
                    self._cfg.loop_closure_min_shift_m
                )
                at = newest.frame_id if newest is not None else -1
                self._updates.append(PoseGraphUpdate(at, stamp_to_sec(msg.header.stamp), moved, loop))

    def _update_correction(self, newest_node: tuple[float, FloatArray]) -> None:
        """map <- odom from the newest graph node and the odometry at its stamp (kept when that is unknown)."""
        stamp, T_map_x = newest_node
        T_odom_x = self._odom.at(stamp, self._cfg.max_extrapolation_s)
        if T_odom_x is not None:
            self._map_from_odom = T_map_x @ np.linalg.inv(T_odom_x)

    def _x_camera(self, record: FrameRecord) -> FloatArray:
        """The camera in the frame the poses are of (the base: the frame's mount; the camera: identity)."""
        return record.T_base_camera if self._cfg.pose_frame == "base" else np.eye(4)

    def _moved(self, T_old: FloatArray, T_new: FloatArray) -> bool:
        shift = float(np.linalg.norm(T_new[:3, 3] - T_old[:3, 3]))
        turn = rotation_angle(T_old[:3, :3].T @ T_new[:3, :3])
        return shift > self._cfg.moved_m or turn > self._cfg.moved_rad

    # ----------------------------------------------------------------------------------------------- reads
    def estimate(self, frame_id: int) -> SlamEstimate:
        """The pose SLAM gives a camera frame: its optimised pose if it is a keyframe, else the odometry at its
        stamp corrected to the map frame (kept: asking again gives the same answer).

        Raises:
            SensorDropout: the frame is unknown or too old, or the odometry does not cover its stamp.
        """
        record = self._camera.record(frame_id)
        with self._lock:
            if frame_id in self._keyframes:
                stamp = record.stamp if record is not None else math.nan
                return SlamEstimate(frame_id, stamp, self._keyframes[frame_id].copy(), True)
            if frame_id in self._estimates:
                return self._estimates[frame_id]
            if record is None:
                raise SensorDropout("slam", f"no estimate for frame {frame_id} (not captured or too old)")
            T_x = self._odom.at(record.stamp, self._cfg.max_extrapolation_s)
            if T_x is None:
                newest = self._odom.newest()
                where = "no pose yet" if newest is None else f"the newest pose is at {newest[0]:.3f} s"
                raise SensorDropout(
                    "slam", f"no pose on {self._cfg.pose.name} for frame {frame_id} at {record.stamp:.3f} s ({where})"
                )
            estimate = SlamEstimate(frame_id, record.stamp, self._map_from_odom @ T_x @ self._x_camera(record), False)
            self._estimates[frame_id] = estimate
            while len(self._estimates) > ESTIMATES_KEPT:
                self._estimates.popitem(last=False)
            return estimate

    def base_pose(self) -> Pose2D:
        """The base pose in the map frame now: the newest odometry pose, corrected.

        Raises:
            SensorDropout: no pose yet (or, with camera poses, no frame to take the camera's mount from).
        """
        with self._lock:
            newest = self._odom.newest()
            correction = self._map_from_odom.copy()
        if newest is None:
            raise SensorDropout("slam", f"no pose on {self._cfg.pose.name} yet")
        T = correction @ newest[1]
        if self._cfg.pose_frame == "camera":
            record = self._camera.newest_record()
            if record is None:
                raise SensorDropout("slam", "camera poses need a camera frame for the camera's mount; none yet")
            T = T @ np.linalg.inv(record.T_base_camera)
        return Pose2D.from_matrix(T)

    def poll_updates(self) -> list[PoseGraphUpdate]:
        """The pose-graph updates since the last call, oldest first."""
        with self._lock:
            out, self._updates = self._updates, []
        return out

    def keyframe_poses(self) -> dict[int, FloatArray]:
        """Every keyframe's newest optimised camera-to-map pose, by frame id (nodes RTAB-Map moved to its
        long-term memory keep their last pose)."""
        with self._lock:
            return {k: v.copy() for k, v in self._keyframes.items()}
