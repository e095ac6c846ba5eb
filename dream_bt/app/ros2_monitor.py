"""The running executive on ROS 2 topics (docs/ros2.md, Monitoring and commands).

:class:`Ros2Monitor` is a :class:`~dream_bt.runner.RunView` that publishes, on the ROS 2 session's node:

* ``monitor.state`` (``std_msgs/String``, JSON) at ``state_hz`` of wall time: the tick, the robot time, each
  node's path and status, the running leaves and their feedback; once more at the end with the result;
* ``monitor.map`` (``nav_msgs/OccupancyGrid``, frame ``map``) at ``map_hz``: the memory's grid (obstacle 100,
  free 0, unknown -1);
* ``monitor.plan`` (``nav_msgs/Path``, frame ``map``) with the state: the waypoints ahead of the running leaf
  that drives the base (Navigate, Explore), when there is one.

It runs on the tick thread after each tick, while the tick still holds the memory (before the session's end of
tick), and is throttled by the wall clock: a tick in between costs a clock read. Publishing is non-blocking.
"""

from __future__ import annotations

import json
import time
from typing import Any

import numpy as np

from dream_bt.app.live_sources import running_plan
from dream_bt.builder import BuiltTree
from dream_bt.nodes.base import BTNode, Status, status_name
from dream_bt.result import RunResult


def tree_state(tree: BuiltTree, robot_time: float, tick: int) -> dict[str, Any]:
    """The tree's state as JSON-able data: each node's status, the running leaves and their feedback."""
    nodes = [{"path": n.bt.path, "status": status_name(n.status)} for n in tree.nodes]
    running = [
        {"path": n.bt.path, "feedback": str(n.feedback_message or "")}
        for n in tree.nodes
        if n.status == Status.RUNNING and not getattr(n, "children", None)
    ]
    return {
        "event": "tick",
        "tree": tree.tree_id,
        "tick": tick,
        "robot_time": robot_time,
        "nodes": nodes,
        "running": running,
    }


def occupancy_data(maps: Any) -> np.ndarray:
    """The grid as OccupancyGrid values, row-major with x fastest: obstacle 100, free 0, unknown -1."""
    grid = np.full(maps.obstacle.shape, -1, np.int8)  # (ni, nj): i along x, j along y
    grid[maps.navigable] = 0
    grid[maps.obstacle] = 100
    return np.ascontiguousarray(grid.T).reshape(-1)


class Ros2Monitor:
    """Publish the running tree, the memory's map and the plan on a ROS 2 session's node.

    Args:
        session: a ``skills.ros2_session.Ros2Session`` (its ``node``, ``memory`` and the frames of ``cfg``).
        cfg: the session's ``drivers.ros2.config.Ros2Config``.
    """

    def __init__(self, session: Any, cfg: Any) -> None:
        from nav_msgs.msg import OccupancyGrid, Path
        from std_msgs.msg import String

        self.session = session
        self.cfg = cfg.monitor
        self.frame = cfg.frames.map
        node = session.node
        self._state = node.publisher(self.cfg.state, String)
        self._map = node.publisher(self.cfg.map, OccupancyGrid)
        self._plan = node.publisher(self.cfg.plan, Path)
        self._state_period = 1.0 / max(self.cfg.state_hz, 1e-3)
        self._map_period = 1.0 / max(self.cfg.map_hz, 1e-3)
        self._next_state = 0.0
        self._next_map = 0.0
        self.published = {"state": 0, "map": 0, "plan": 0}

    # ------------------------------------------------------------------------------------------ RunView
    def start(self, tree: BuiltTree) -> None:
        """Say the task started."""
        self.publish_state({"event": "start", "tree": tree.tree_id})

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Status changes go out with the next state."""

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """After a tick: the state and plan, and the map, when their period has passed."""
        now = time.monotonic()
        if now >= self._next_state:
            self._next_state = now + self._state_period
            self.publish_state(tree_state(tree, robot_time, tick))
            self._publish_plan(tree)
        if now >= self._next_map:
            self._next_map = now + self._map_period
            self._publish_map()

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """The last map, and the state with the result."""
        self._publish_map()
        self.publish_state({"event": "end", "tree": tree.tree_id, "result": result.to_dict()})

    # ------------------------------------------------------------------------------------------ messages
    def publish_state(self, state: dict[str, Any]) -> None:
        """One state message (JSON)."""
        from std_msgs.msg import String

        self._state.publish(String(data=json.dumps(state, default=str)))
        self.published["state"] += 1

    def _header(self, msg: Any) -> None:
        stamp = float(self.session.robot.clock.now())
        msg.header.frame_id = self.frame
        msg.header.stamp.sec = int(stamp)
        msg.header.stamp.nanosec = int((stamp - int(stamp)) * 1e9)

    def _publish_map(self) -> None:
        from nav_msgs.msg import OccupancyGrid

        memory = self.session.memory
        if len(memory) == 0:
            return
        maps = memory.grid_maps()
        msg = OccupancyGrid()
        self._header(msg)
        ni, nj = maps.obstacle.shape
        msg.info.resolution = float(maps.cell_size)
        msg.info.width, msg.info.height = int(ni), int(nj)
        msg.info.origin.position.x = float(maps.origin[0])
        msg.info.origin.position.y = float(maps.origin[1])
        msg.info.origin.orientation.w = 1.0
        msg.data = occupancy_data(maps).tolist()
        self._map.publish(msg)
        self.published["map"] += 1

    def _publish_plan(self, tree: BuiltTree) -> None:
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Path

        plan, _ = running_plan(tree)
        if not len(plan):
            return
        msg = Path()
        self._header(msg)
        for x, y in plan:
            pose = PoseStamped()
            pose.header = msg.header
            pose.pose.position.x, pose.pose.position.y = float(x), float(y)
            pose.pose.orientation.w = 1.0
            msg.poses.append(pose)
        self._plan.publish(msg)
        self.published["plan"] += 1


def ros2_monitor(args: Any, session: Any) -> Ros2Monitor | None:
    """``dream-bt run``'s monitor: one on the session's node with ``--backend ros2``, else None."""
    if getattr(args, "backend", None) != "ros2" or session is None:
        return None
    from drivers.ros2.config import load_ros2_config

    return Ros2Monitor(session, load_ros2_config(getattr(args, "topics", None)))
