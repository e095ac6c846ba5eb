"""The live page's map and camera from a simulator session (``dream-bt run --viz``).

:class:`SessionSource` reads only what the session, its memory and localizer, and the tree's leaves expose:

* the memory's obstacle / navigable / frontier grid, its recency map V_T and the semantic map V_S for the
  task's object (the same maps as ``maps.png``, `skills.run_maps`);
* the base's pose (SLAM's estimate) and path (``SimSession.path``);
* the planned path of the running leaf that drives the base (its ``motion.waypoints`` ahead of the base), and
  the docking point when a Navigate leaf follows its last leg (``final``);
* the cached target the blackboard holds (the newest ``Target``), and the image it was verified in, with the
  detection box and the verifier's caption;
* the wrist camera's newest frame in the memory (colour and depth).

Everything is what the robot believed, not the simulator's truth, as in ``maps.png``. It runs on the tick
thread when the live page asks (a few times a second at most).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dream_bt.builder import BuiltTree
from dream_bt.livepage.sources import RECENCY, SEMANTIC, CameraFrame, MapFrame
from dream_bt.nodes.base import Status


def _occupancy(maps: Any) -> np.ndarray:
    """-1 unknown, 0 navigable, 1 obstacle, 2 frontier (the page's classes)."""
    grid = np.full(maps.shape, -1, np.int8)
    grid[maps.navigable] = 0
    grid[maps.frontier] = 2
    grid[maps.obstacle] = 1
    return grid


def newest_target(tree: BuiltTree) -> Any:
    """The blackboard's target seen most recently (a value with ``query`` and ``position``), or None."""
    targets = [v for v in tree.blackboard().values() if hasattr(v, "query") and hasattr(v, "position")]
    return max(targets, key=lambda t: float(getattr(t, "seen_at", 0.0)), default=None)


def running_plan(tree: BuiltTree) -> tuple[np.ndarray, tuple[float, float] | None]:
    """The waypoints ahead of the running leaf that drives the base, and its docking point if it has one."""
    for node in reversed(tree.nodes):  # the deepest running leaf first
        motion = getattr(node, "motion", None)
        if node.status != Status.RUNNING or motion is None or not hasattr(motion, "waypoints"):
            continue
        waypoints = np.asarray(motion.waypoints, np.float64).reshape(-1, 2)
        ahead = waypoints[int(getattr(motion, "index", 0)) :]
        dock = None
        if getattr(node, "final", False) and len(waypoints):
            dock = (float(waypoints[-1][0]), float(waypoints[-1][1]))
        return ahead, dock
    return np.zeros((0, 2)), None


class SessionSource:
    """A :class:`~dream_bt.livepage.sources.SceneSource` over a ``skills.session.SimSession``.

    Args:
        session: the running simulator session.
        query: the task's object, whose semantic map is drawn ("" for none).
    """

    def __init__(self, session: Any, query: str = "") -> None:
        self.session = session
        self.query = query
        self._feature: np.ndarray | None = None
        # The image the target was verified in, kept once seen: the memory may prune it (RMP) while the tree
        # still holds the target, and the page should still show where it was found.
        self._verified: tuple[int, Any] | None = None
        if query:
            encoder = session.localizer.text_encoder
            self._feature = np.asarray(encoder.encode([query]), np.float32)[0]

    def map_frame(self, tree: BuiltTree) -> MapFrame | None:
        """The memory's maps with the base, its path, the plan, the target and the docking point."""
        memory = self.session.memory
        if len(memory) == 0:
            return None
        maps = memory.grid_maps()
        values = {RECENCY: np.asarray(memory.recency_map(), np.float32)}
        if self._feature is not None:
            values[SEMANTIC] = np.asarray(memory.semantic_map(self._feature), np.float32)
        pose = self.session.robot.slam.base_pose()
        path = np.array([(x, y) for _, x, y in self.session.path]) if self.session.path else np.zeros((0, 2))
        plan, dock = running_plan(tree)
        target = newest_target(tree)
        return MapFrame(
            origin=(float(maps.origin[0]), float(maps.origin[1])),
            resolution=float(maps.cell_size),
            occupancy=_occupancy(maps),
            values=values,
            pose=(float(pose.x), float(pose.y), float(pose.theta)),
            path=path,
            plan=np.vstack([[pose.x, pose.y], plan]) if len(plan) else plan,
            target=target.xy if target is not None and hasattr(target, "xy") else None,
            dock=dock,
            label=str(getattr(target, "query", "") or self.query) if target is not None else "",
        )

    def _image(self, image_id: int | None) -> Any:
        if image_id is None or image_id < 0:
            return None
        try:
            image = self.session.memory.get_image(int(image_id))
        except KeyError:  # pruned, or never stored
            return None
        return image if image.color is not None else None

    def _verified_image(self, image_id: int | None) -> Any:
        if self._verified is not None and self._verified[0] == image_id:
            return self._verified[1]
        image = self._image(image_id)
        if image is not None and image_id is not None:
            self._verified = (int(image_id), image)
        return image

    def camera_frame(self, tree: BuiltTree) -> CameraFrame | None:
        """The newest frame in the memory, and the image the cached target was verified in."""
        latest = self._image(self.session.perception.last_frame_id)
        target = newest_target(tree)
        seen = self._verified_image(getattr(target, "image_id", None)) if target is not None else None
        if latest is None and seen is None:
            return None
        box = getattr(target, "box", None) if seen is not None else None
        return CameraFrame(
            rgb=latest.color if latest is not None else None,
            depth=latest.depth if latest is not None else None,
            stamp=float(latest.timestamp) if latest is not None else 0.0,
            detection=seen.color if seen is not None else None,
            box=tuple(float(v) for v in box) if box is not None else None,  # type: ignore[arg-type]
            answer=str(getattr(target, "caption", "")) if seen is not None else "",
            query=str(getattr(target, "query", "")) if target is not None else "",
        )
