"""``LivePage``: the run view that feeds the live page, on the tick thread, and cheaply.

Each status change is appended to the timeline as the event log writes it (a small dict: that is all the
page costs while no browser is open, besides the map snapshots of ``viz/``). While a page is connected, the
statuses, the running leaves' feedback and the blackboard are copied at most ``push_hz`` times a second, and
the map and the camera at most ``map_hz`` times; the pictures are encoded on a worker thread.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from dream_bt.clock import Clock
from dream_bt.eventlog import tree_record
from dream_bt.livepage.server import LiveServer
from dream_bt.livepage.snapshots import Job, SnapshotWorker
from dream_bt.livepage.sources import CameraFrame, MapFrame, SceneSource
from dream_bt.livepage.state import LiveState
from dream_bt.nodes.base import BTNode, Status, status_name

if TYPE_CHECKING:
    from dream_bt.builder import BuiltTree
    from dream_bt.result import RunResult

#: The longest blackboard value shown (longer ones are cut, with an ellipsis).
MAX_VALUE_CHARS = 160


def blackboard_text(tree: BuiltTree) -> dict[str, str]:
    """The root blackboard's entries as short text (a Target reads as its words and place)."""
    entries: dict[str, str] = {}
    for key, value in sorted(tree.blackboard().items()):
        text = str(value)
        entries[str(key)] = text if len(text) <= MAX_VALUE_CHARS else text[: MAX_VALUE_CHARS - 1] + "…"
    return entries


def running_feedback(tree: BuiltTree) -> dict[str, str]:
    """The running nodes' feedback by path (what a snapshot adds to the event log's)."""
    return {n.bt.path: str(n.feedback_message) for n in tree.nodes if n.status == Status.RUNNING and n.feedback_message}


def tree_state(tree: BuiltTree, robot_time: float, tick: int) -> dict[str, Any]:
    """Every node's status, every node's non-empty feedback and the blackboard, now."""
    statuses: dict[str, str] = {}
    feedback: dict[str, str] = {}
    for node in tree.nodes:
        statuses[node.bt.path] = status_name(node.status)
        if node.feedback_message:
            feedback[node.bt.path] = str(node.feedback_message)
    return {
        "t": round(robot_time, 3),
        "tick": tick,
        "statuses": statuses,
        "feedback": feedback,
        "blackboard": blackboard_text(tree),
    }


class LivePage:
    """A :class:`~dream_bt.runner.RunView` that feeds a :class:`LiveState` (and closes its server at the end).

    Args:
        state: what the server shows.
        server: the server to close when the run ends (None: the caller closes it).
        source: the map and the camera (None: the page shows the tree only).
        viz_dir: where map snapshots are recorded for ``dream-bt view`` (None: none are).
        push_hz: the most tree updates a second while a page is open.
        map_hz: the most map and camera updates a second while a page is open.
        record_every_s: robot seconds between recorded snapshots.
        record_min_wall_s: wall seconds at least between them: a simulated run faster than the clock records
            fewer (reading the maps and encoding them costs some 20 ms each), so that its tick rate stays.
    """

    def __init__(
        self,
        state: LiveState,
        server: LiveServer | None = None,
        source: SceneSource | None = None,
        viz_dir: Path | None = None,
        push_hz: float = 4.0,
        map_hz: float = 1.0,
        record_every_s: float = 2.0,
        record_min_wall_s: float = 1.0,
    ) -> None:
        self.state = state
        self.server = server
        self.source = source
        self.push_period = 1.0 / push_hz
        self.map_period = 1.0 / map_hz
        self.record_every_s = record_every_s
        self.record_min_wall_s = record_min_wall_s
        self._recorded_wall = -1e9
        self.worker = SnapshotWorker(state, viz_dir)
        self.recording = viz_dir is not None
        #: What went wrong in the source (the page then shows the tree only).
        self.errors: list[str] = []
        self._clock: Clock | None = None
        self._tick = 0
        self._pushed = -1e9
        self._mapped = -1e9
        self._recorded = -1e9

    def start(self, tree: BuiltTree) -> None:
        """Show ``tree``'s structure."""
        self._clock = tree.context.clock
        self.state.set_tree(tree_record(tree))
        self.state.set_state(tree_state(tree, 0.0, 0))

    def _now(self) -> float:
        """The robot time of the tick under way (the runner reads the clock before ticking)."""
        return float(self._clock.now()) if self._clock is not None else 0.0

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Append the change to the timeline, in the event log's form (stamped with the tick under way)."""
        self.state.add_event(
            {
                "event": "status",
                "t": round(self._now(), 6),
                "tick": self._tick + 1,
                "node": node.bt.path,
                "id": node.BT_ID if node.bt.spec is None else node.bt.spec.id,
                "from": status_name(old),
                "to": status_name(new),
                "feedback": node.feedback_message or "",
            }
        )

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        """After a tick: copy the tree's state and gather frames when a page looks or a snapshot is due."""
        self._tick = tick
        wall = time.monotonic()
        looking = self.state.clients > 0
        if looking and wall - self._pushed >= self.push_period:
            self.state.set_state(tree_state(tree, robot_time, tick))
            self._pushed = wall
        record = (
            self.recording
            and robot_time - self._recorded >= self.record_every_s
            and wall - self._recorded_wall >= self.record_min_wall_s
        )
        show = looking and self.source is not None and wall - self._mapped >= self.map_period
        if (record or show) and not self.worker.busy():
            self.worker.submit(self._job(tree, robot_time, tick, show, record))
            self._mapped = wall if show else self._mapped
            if record:
                self._recorded, self._recorded_wall = robot_time, wall

    def _frames(self, tree: BuiltTree) -> tuple[MapFrame | None, CameraFrame | None]:
        """The source's map and camera; a source that raises is dropped (the run goes on, the page says so).

        A picture is not worth stopping the robot for: unlike a wrong tree, a missing map misleads no one.
        """
        source = self.source
        if source is None:
            return None, None
        try:
            return source.map_frame(tree), source.camera_frame(tree)
        except Exception as exc:
            self.source = None
            self.errors.append(f"the map and camera source raised {type(exc).__name__}: {exc}")
            print(f"warning: the live page shows no more maps: {self.errors[-1]}", file=sys.stderr)
            return None, None

    def _job(self, tree: BuiltTree, robot_time: float, tick: int, publish: bool, record: bool) -> Job:
        map_frame, camera_frame = self._frames(tree)
        return Job(
            robot_time,
            tick,
            map_frame,
            camera_frame,
            blackboard_text(tree) if record else None,
            running_feedback(tree) if record else None,
            publish=publish,
            record=record,
        )

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        """Show the final state and the result, record a last snapshot, and stop the server."""
        try:
            self.state.set_state(tree_state(tree, result.robot_time_s, result.ticks))
            if self.recording or self.state.clients:
                self.worker.submit(self._job(tree, result.robot_time_s, result.ticks, True, self.recording), True)
            self.worker.close()
            self.state.set_result(result.to_dict())
            if self.state.clients and self.server is not None:
                time.sleep(2 * self.server.push_hz**-1)  # the open pages get the result before the stream ends
        finally:
            if self.server is not None:
                self.server.close()
