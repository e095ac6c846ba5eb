"""The event log of a run: one JSON object per line, written as things happen, flushed on every tick.

Lines, each with ``"event"``:

* ``tree``: the tree's structure once at the start (every node's path, type, category and parent), so a
  viewer can redraw the tree at any moment from the log alone;
* ``status``: a node changed status: ``t`` (robot time, s), ``tick``, ``node`` (its path), ``id`` (its
  type), ``from``, ``to`` (BehaviorTree.CPP status names) and ``feedback`` (the leaf's feedback message);
* ``tick``: the end of a tick, with the root's result;
* ``note``: something the runner wants on record (a signal, a fault), with ``message``;
* ``result``: the end of the run (the same object as ``result.json``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import IO, Any

from dream_bt.builder import BuiltTree
from dream_bt.nodes.base import BTNode, Status, status_name


def tree_record(tree: BuiltTree) -> dict[str, Any]:
    """The ``tree`` line of a log: every node's path, name, type, category, parent and line, in pre-order."""
    nodes = []
    for node in tree.nodes:
        parent = node.parent.bt.path if isinstance(node.parent, BTNode) else None
        spec = node.bt.spec
        nodes.append(
            {
                "path": node.bt.path,
                "name": node.name,
                "id": spec.id if spec is not None else node.BT_ID,
                "category": node.BT_CATEGORY,
                "parent": parent,
                "line": spec.location.line if spec is not None else None,
            }
        )
    return {"event": "tree", "tree": tree.tree_id, "file": str(tree.library.path or ""), "nodes": nodes}


class EventLog:
    """Writes a run's events to a JSON-lines file (or keeps them in memory when no path is given).

    Args:
        path: the ``events.jsonl`` file; ``None`` keeps events in :attr:`events` only.
    """

    def __init__(self, path: Path | None = None) -> None:
        self.path = path
        self.events: list[dict[str, Any]] = []
        self._file: IO[str] | None = None
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._file = path.open("w", encoding="utf-8")
        self.tick = 0
        self.time = 0.0
        self._wall_start = time.monotonic()

    def attach(self, tree: BuiltTree) -> None:
        """Record the tree's structure and start observing its status changes (for use without a runner).

        The runner calls :meth:`record_tree` and hands :meth:`on_status` the changes itself, so that a log
        that raises cannot break a tick halfway.
        """
        self.record_tree(tree)
        tree.context.observers.append(self.on_status)

    def record_tree(self, tree: BuiltTree) -> None:
        """Record the tree's structure: every node's path, name, type, category, parent and line."""
        self.write(tree_record(tree))

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        """Record one status change of a node, stamped with the current tick and robot time."""
        self.write(
            {
                "event": "status",
                "t": round(self.time, 6),
                "tick": self.tick,
                "node": node.bt.path,
                "id": node.BT_ID if node.bt.spec is None else node.bt.spec.id,
                "from": status_name(old),
                "to": status_name(new),
                "feedback": node.feedback_message or "",
            }
        )

    def begin_tick(self, tick: int, robot_time: float) -> None:
        """Stamp the events that follow with this tick and robot time."""
        self.tick = tick
        self.time = robot_time

    def end_tick(self, root_status: str) -> None:
        """Record the tick's result and flush the file, so a crash loses at most one tick."""
        self.write({"event": "tick", "t": round(self.time, 6), "tick": self.tick, "root": root_status})
        self.flush()

    def note(self, message: str, **fields: Any) -> None:
        """Record a remark (a signal, a fault)."""
        self.write({"event": "note", "t": round(self.time, 6), "tick": self.tick, "message": message, **fields})

    def write(self, event: dict[str, Any]) -> None:
        """Append one event."""
        event.setdefault("wall", round(time.monotonic() - self._wall_start, 6))
        self.events.append(event)
        if self._file is not None:
            self._file.write(json.dumps(event, default=str) + "\n")

    def flush(self) -> None:
        """Push written events to disk."""
        if self._file is not None:
            self._file.flush()

    def close(self) -> None:
        """Flush and close the file."""
        if self._file is not None:
            self._file.flush()
            self._file.close()
            self._file = None

    def last_failure(self) -> dict[str, Any] | None:
        """The deepest node that failed most recently: the answer to 'which node failed and why'."""
        parents: set[str] = set()
        for event in self.events:
            if event.get("event") == "tree":
                parents |= {n["parent"] for n in event["nodes"] if n["parent"]}
        failures = [e for e in self.events if e.get("event") == "status" and e["to"] == "FAILURE"]
        for event in reversed(failures):
            if event["node"] not in parents:
                return event
        return failures[-1] if failures else None
