"""``dream-bt run --bag DIR``: the run as a rosbag2 folder (MCAP storage), for Foxglove and ``ros2 bag``.

:class:`BagRecorder` is a run view (`dream_bt.runner.RunView`) that writes, in robot time, with `rosbags`
(no ROS install needed) and ROS 2 Jazzy's message definitions:

====================================================  ===========================  ==========================
topic                                                 type                         rate (robot time)
====================================================  ===========================  ==========================
``/camera/camera/color/image_raw``                    sensor_msgs/msg/Image rgb8   each new frame, <= 5 Hz
``/camera/camera/aligned_depth_to_color/image_raw``   sensor_msgs/msg/Image 32FC1  with the colour
``/camera/camera/color/camera_info``                  sensor_msgs/msg/CameraInfo   with the colour
``/rtabmap/odom``                                     nav_msgs/msg/Odometry        5 Hz (SLAM's base pose)
``/dream_bt/map``                                     nav_msgs/msg/OccupancyGrid   1 Hz (100 / 0 / -1)
``/dream_bt/path``                                    nav_msgs/msg/Path            1 Hz (the path so far)
``/dream_bt/plan``                                    nav_msgs/msg/Path            5 Hz while a leaf has one
``/dream_bt/tree_state``                              std_msgs/msg/String (JSON)   5 Hz, and at the end
====================================================  ===========================  ==========================

The camera and SLAM topics keep the names of the ROS 2 topics configuration (``drivers/ros2/topics.yaml``'s
defaults; over ROS 2 those of the ``--topics`` file, and its frame ids); the executive's own are under
``/dream_bt/``. Like the live page's source (`dream_bt.app.live_sources`), it reads only what the session
exposes (duck-typed), so the engine imports no skills, and it works for ``--backend sim`` and ``--backend ros2``
alike (with ``none`` only the tree state is written). Stamps are the robot's clock: the simulator's time, or on a
robot the ROS clock the camera's stamps are in. It runs on the tick thread, throttled; ``tick_seconds`` keeps
its cost.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from dream_bt.app.common import CommandError
from dream_bt.app.live_sources import running_plan
from dream_bt.builder import BuiltTree
from dream_bt.nodes.base import Status, status_name
from dream_bt.result import RunResult

COLOR = "/camera/camera/color/image_raw"
DEPTH = "/camera/camera/aligned_depth_to_color/image_raw"
INFO = "/camera/camera/color/camera_info"
ODOM = "/rtabmap/odom"
MAP = "/dream_bt/map"
PATH = "/dream_bt/path"
PLAN = "/dream_bt/plan"
TREE_STATE = "/dream_bt/tree_state"

TOPICS = {
    COLOR: "sensor_msgs/msg/Image",
    DEPTH: "sensor_msgs/msg/Image",
    INFO: "sensor_msgs/msg/CameraInfo",
    ODOM: "nav_msgs/msg/Odometry",
    MAP: "nav_msgs/msg/OccupancyGrid",
    PATH: "nav_msgs/msg/Path",
    PLAN: "nav_msgs/msg/Path",
    TREE_STATE: "std_msgs/msg/String",
}

#: Robot seconds between messages of each throttled stream.
STATE_PERIOD_S = 0.2
MAP_PERIOD_S = 1.0
CAMERA_PERIOD_S = 0.2

MAP_FRAME, BASE_FRAME, CAMERA_FRAME = "map", "base_link", "camera_color_optical_frame"


def check_bag_dir(path: Path) -> Path:
    """The folder ``--bag`` writes: one that does not exist yet, or an empty one.

    Raises:
        CommandError: a file, a folder that holds a bag already, or any other non-empty folder.
    """
    if path.is_file():
        raise CommandError(f"dream-bt run --bag: {path} is a file; give a folder for the bag (it is created)")
    if path.is_dir():
        entries = list(path.iterdir())
        if (path / "metadata.yaml").exists() or any(e.suffix in (".mcap", ".db3") for e in entries):
            raise CommandError(f"dream-bt run --bag: {path} holds a bag already; give a new folder")
        if entries:
            raise CommandError(f"dream-bt run --bag: {path} is not empty; give a new or an empty folder")
    return path


class BagRecorder:
    """A run view writing the run as a rosbag2 (MCAP) folder; see the module's table for what and how often.

    Args:
        path: the bag folder (checked by :func:`check_bag_dir`; created when the run starts).
        session: the backend's session (``robot.slam``, ``memory``, ``path``, ``perception``), or None.
        names: topic names instead of the defaults (by default name: a ``--topics`` file's camera and SLAM names).
        frames: the map, base and camera frame ids instead of ``map``, ``base_link`` and the camera's optical frame.
    """

    def __init__(
        self,
        path: Path,
        session: Any = None,
        names: dict[str, str] | None = None,
        frames: tuple[str, str, str] = (MAP_FRAME, BASE_FRAME, CAMERA_FRAME),
    ) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer  # imported here: only a run with --bag needs it
        from rosbags.typesys import Stores, get_typestore

        self.path = check_bag_dir(path)
        self.session = session
        self.names = {topic: (names or {}).get(topic, topic) for topic in TOPICS}
        self.map_frame, self.base_frame, self.camera_frame = frames
        self.store = get_typestore(Stores.ROS2_JAZZY)
        self._writer_type, self._plugin = Writer, StoragePlugin.MCAP
        self._writer: Any = None
        self._connections: dict[str, Any] = {}
        self._next = {"state": 0.0, "map": 0.0, "camera": 0.0}
        self._frame_id: int | None = None
        self._time = 0.0
        self.counts: dict[str, int] = dict.fromkeys(TOPICS, 0)
        self.tick_seconds: list[float] = []  # wall seconds each update took (the per-tick cost)

    # --- the run view -------------------------------------------------------------------------------------
    def start(self, tree: BuiltTree) -> None:
        """Open the bag and declare its topics."""
        if self.path.is_dir():  # an empty folder: the writer creates it itself
            self.path.rmdir()
        self._writer = self._writer_type(self.path, version=9, storage_plugin=self._plugin)
        self._writer.open()
        for topic, msgtype in TOPICS.items():
            self._connections[topic] = self._writer.add_connection(self.names[topic], msgtype, typestore=self.store)

    def on_status(self, node: Any, old: Status, new: Status) -> None:
        """Status changes reach the bag with the next tree-state message."""

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """Write what is due at this robot time."""
        if self._writer is None:
            return
        began = time.perf_counter()
        stamp = self._time = self._stamp(robot_time)
        if self._due("state", STATE_PERIOD_S, robot_time):
            self._write_state(tree, stamp, tick)
            if self.session is not None:
                self._write_odometry(stamp)
                self._write_plan(tree, stamp)
        if self.session is not None and self._due("map", MAP_PERIOD_S, robot_time):
            self._write_map(stamp)
            self._write_path(stamp)
        if self.session is not None and robot_time >= self._next["camera"] - 1e-6 and self._write_camera():
            self._due("camera", CAMERA_PERIOD_S, robot_time)
        self.tick_seconds.append(time.perf_counter() - began)

    def _stamp(self, robot_time: float) -> float:
        """The robot's clock (the simulator's time; on a robot the ROS clock, as the camera's), else the tick's."""
        clock = getattr(getattr(self.session, "robot", None), "clock", None)
        return float(clock.now()) if clock is not None else robot_time

    def _due(self, stream: str, period: float, t: float) -> bool:
        """Whether ``stream`` is due at robot time ``t``; if so, its next time on the grid of ``period``."""
        if t < self._next[stream] - 1e-6:  # robot time in floats: 0.1 + 0.1 + 0.1 is due at 0.3
            return False
        while self._next[stream] <= t + 1e-6:
            self._next[stream] += period
        return True

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """Write the final tree state, map and path, and close the bag (metadata.yaml)."""
        if self._writer is None:
            return
        t = self._time
        self._write_state(tree, t, -1, result=result)
        if self.session is not None:
            self._write_map(t)
            self._write_path(t)
        self._writer.close()
        self._writer = None
        print(f"dream-bt: the run as a bag in {self.path} ({sum(self.counts.values())} messages)", file=sys.stderr)

    # --- messages -----------------------------------------------------------------------------------------
    def _write(self, topic: str, msg: Any, stamp: float) -> None:
        data = self.store.serialize_cdr(msg, TOPICS[topic])
        self._writer.write(self._connections[topic], round(stamp * 1e9), data)
        self.counts[topic] += 1

    def _msg(self, name: str, **fields: Any) -> Any:
        return self.store.types[name](**fields)

    def _header(self, stamp: float, frame: str) -> Any:
        ns = round(stamp * 1e9)
        time_msg = self._msg("builtin_interfaces/msg/Time", sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        return self._msg("std_msgs/msg/Header", stamp=time_msg, frame_id=frame)

    def _pose(self, x: float, y: float, theta: float = 0.0) -> Any:
        point = self._msg("geometry_msgs/msg/Point", x=float(x), y=float(y), z=0.0)
        quat = self._msg(
            "geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=float(np.sin(theta / 2)), w=float(np.cos(theta / 2))
        )
        return self._msg("geometry_msgs/msg/Pose", position=point, orientation=quat)

    def _write_state(self, tree: BuiltTree, t: float, tick: int, result: RunResult | None = None) -> None:
        running = [n for n in tree.nodes if n.status == Status.RUNNING and not list(getattr(n, "children", []))]
        state: dict[str, Any] = {
            "time": round(t, 3),
            "tick": tick,
            "statuses": {n.bt.path: status_name(n.status) for n in tree.nodes},
            "current_leaf": running[-1].bt.path if running else None,
            "feedback": {n.bt.path: n.feedback_message for n in running if n.feedback_message},
        }
        if result is not None:
            state["result"] = {"status": result.status, "reason": getattr(result, "reason", "")}
        self._write(TREE_STATE, self._msg("std_msgs/msg/String", data=json.dumps(state)), t)

    def _write_odometry(self, t: float) -> None:
        pose = self.session.robot.slam.base_pose()
        vector = self.store.types["geometry_msgs/msg/Vector3"]
        twist = self._msg(
            "geometry_msgs/msg/TwistWithCovariance",
            twist=self._msg(
                "geometry_msgs/msg/Twist", linear=vector(x=0.0, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=0.0)
            ),
            covariance=np.zeros(36, np.float64),
        )
        msg = self._msg(
            "nav_msgs/msg/Odometry",
            header=self._header(t, self.map_frame),
            child_frame_id=self.base_frame,
            pose=self._msg(
                "geometry_msgs/msg/PoseWithCovariance",
                pose=self._pose(pose.x, pose.y, pose.theta),
                covariance=np.zeros(36, np.float64),
            ),
            twist=twist,
        )
        self._write(ODOM, msg, t)

    def _path_msg(self, t: float, points: Any) -> Any:
        header = self._header(t, self.map_frame)
        stamped = self.store.types["geometry_msgs/msg/PoseStamped"]
        poses = [stamped(header=header, pose=self._pose(x, y)) for x, y in points]
        return self._msg("nav_msgs/msg/Path", header=header, poses=poses)

    def _write_path(self, t: float) -> None:
        path = list(self.session.path)
        if path:
            self._write(PATH, self._path_msg(t, [(x, y) for _, x, y in path]), t)

    def _write_plan(self, tree: BuiltTree, t: float) -> None:
        plan, _ = running_plan(tree)
        if len(plan):
            pose = self.session.robot.slam.base_pose()
            points = [(pose.x, pose.y), *((float(x), float(y)) for x, y in plan)]
            self._write(PLAN, self._path_msg(t, points), t)

    def _write_map(self, t: float) -> None:
        memory = self.session.memory
        if len(memory) == 0:
            return
        maps = memory.grid_maps()
        grid = np.full(maps.shape, -1, np.int8)  # (ni, nj): i along x, j along y
        grid[maps.navigable | maps.frontier] = 0
        grid[maps.obstacle] = 100
        rows = np.ascontiguousarray(grid.T)  # OccupancyGrid is row-major with rows along y
        info = self._msg(
            "nav_msgs/msg/MapMetaData",
            map_load_time=self._header(t, "").stamp,
            resolution=float(maps.cell_size),
            width=int(rows.shape[1]),
            height=int(rows.shape[0]),
            origin=self._pose(float(maps.origin[0]), float(maps.origin[1])),
        )
        msg = self._msg(
            "nav_msgs/msg/OccupancyGrid", header=self._header(t, self.map_frame), info=info, data=rows.ravel()
        )
        self._write(MAP, msg, t)

    def _write_camera(self) -> bool:
        """The memory's newest frame, once; True when one was written."""
        perception = getattr(self.session, "perception", None)
        frame_id = getattr(perception, "last_frame_id", None)
        if frame_id is None or frame_id == self._frame_id:
            return False
        self._frame_id = frame_id
        try:
            image = self.session.memory.get_image(int(frame_id))
        except KeyError:  # pruned, or never stored
            return False
        if image.color is None:
            return False
        stamp = float(image.timestamp)
        color = np.ascontiguousarray(image.color, np.uint8)
        h, w = color.shape[:2]
        header = self._header(stamp, self.camera_frame)
        self._write(COLOR, self._image(header, color.reshape(h, w, -1)[..., :3], "rgb8"), stamp)
        if image.depth is not None:
            depth = np.ascontiguousarray(image.depth, np.float32)
            self._write(DEPTH, self._image(header, depth.reshape(depth.shape[0], depth.shape[1], 1), "32FC1"), stamp)
        k = np.asarray(image.intrinsics, np.float64).reshape(3, 3)
        p = np.zeros((3, 4))
        p[:, :3] = k
        info = self._msg(
            "sensor_msgs/msg/CameraInfo",
            header=header,
            height=h,
            width=w,
            distortion_model="plumb_bob",
            d=np.zeros(5, np.float64),
            k=k.ravel(),
            r=np.eye(3).ravel(),
            p=p.ravel(),
            binning_x=0,
            binning_y=0,
            roi=self._msg(
                "sensor_msgs/msg/RegionOfInterest", x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
            ),
        )
        self._write(INFO, info, stamp)
        return True

    def _image(self, header: Any, pixels: np.ndarray, encoding: str) -> Any:
        h, w, c = pixels.shape
        return self._msg(
            "sensor_msgs/msg/Image",
            header=header,
            height=h,
            width=w,
            encoding=encoding,
            is_bigendian=0,
            step=w * c * pixels.itemsize,
            data=np.frombuffer(np.ascontiguousarray(pixels).tobytes(), np.uint8),
        )


def start_bag(args: Any) -> BagRecorder | None:
    """With ``--bag DIR``: the recorder for this run, its folder checked before the session starts.

    Over ROS 2 the camera and SLAM topics and the frame ids are those of the topics file (``--topics``).

    Raises:
        CommandError: a ``--bag`` that is a file, a bag already, or a non-empty folder.
    """
    bag = getattr(args, "bag", None)
    if bag is None:
        return None
    if getattr(args, "backend", "sim") != "ros2":
        return BagRecorder(bag)
    from drivers.ros2.config import load_ros2_config  # the composition root's: only a ROS 2 run reads it

    config = load_ros2_config(getattr(args, "topics", None))
    names = {
        COLOR: config.camera.color.name,
        DEPTH: config.camera.depth.name,
        INFO: config.camera.info.name,
        ODOM: config.slam.pose.name,
    }
    frames = (config.frames.map, config.frames.base, config.frames.camera)
    return BagRecorder(bag, names=names, frames=frames)


def attach_bag(bag: BagRecorder | None, session: Any) -> BagRecorder | None:
    """Give the recorder the session it reads the camera, odometry, map and path from (None: the tree only)."""
    if bag is not None:
        bag.session = session
    return bag
