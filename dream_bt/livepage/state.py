"""What the live page shows, shared between the tick thread (which writes it) and the server (which reads it).

The tick thread only swaps in new values under a lock; the server's streams poll the version numbers a few
times a second and send what changed. So the tick thread never waits on a browser, and with no page open it
does no more than append each status change to a list.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: The page's two modes: a running tree, or a finished run read from its log folder.
LIVE = "live"
REPLAY = "replay"


@dataclass
class _Versioned:
    """A value with the number of times it was replaced (0: never set)."""

    value: Any = None
    version: int = 0


@dataclass
class Delta:
    """What changed for one client since its last look (see :meth:`LiveState.delta`)."""

    tree: dict[str, Any] | None = None
    state: dict[str, Any] | None = None
    events: list[dict[str, Any]] = field(default_factory=list)
    map: dict[str, Any] | None = None
    camera: dict[str, Any] | None = None
    viz: list[dict[str, Any]] = field(default_factory=list)
    result: dict[str, Any] | None = None

    def empty(self) -> bool:
        """Whether there is nothing to send."""
        parts = (self.tree, self.state, self.map, self.camera, self.result)
        return all(p is None for p in parts) and not self.events and not self.viz


@dataclass
class Cursor:
    """How far one client has been sent each part."""

    tree: int = 0
    state: int = 0
    events: int = 0
    map: int = 0
    camera: int = 0
    viz: int = 0
    result: bool = False


class LiveState:
    """The tree, the timeline, the latest statuses, map and camera, and who is looking.

    Args:
        mode: :data:`LIVE` or :data:`REPLAY`.
        viz_dir: the folder of the map snapshots (``viz/`` in the run folder), or None.
    """

    def __init__(self, mode: str = LIVE, viz_dir: Path | None = None) -> None:
        self.mode = mode
        self.viz_dir = viz_dir
        self.title = ""
        self._lock = threading.Lock()
        self._tree = _Versioned({"tree": "", "nodes": []})
        self._events: list[dict[str, Any]] = []
        self._viz: list[dict[str, Any]] = []
        self._state = _Versioned({})
        self._map = _Versioned()
        self._camera = _Versioned()
        self._result: dict[str, Any] | None = None
        self._clients = 0
        self.closed = threading.Event()

    # ------------------------------------------------------------------ written by the run (or the replay)
    def set_tree(self, tree: dict[str, Any]) -> None:
        """The tree's structure: the event log's ``tree`` line (``tree``, ``nodes`` with path, name, id...)."""
        with self._lock:
            self._tree = _Versioned(tree, self._tree.version + 1)

    def add_event(self, event: dict[str, Any]) -> None:
        """Append one timeline event (a status change, a note) in the event log's form."""
        with self._lock:
            self._events.append(event)

    def add_events(self, events: list[dict[str, Any]]) -> None:
        """Append timeline events."""
        with self._lock:
            self._events.extend(events)

    def set_state(self, state: dict[str, Any]) -> None:
        """The latest statuses, feedback and blackboard (``t``, ``tick``, ``statuses``, ``feedback``...)."""
        with self._lock:
            self._state = _Versioned(state, self._state.version + 1)

    def set_map(self, payload: dict[str, Any]) -> None:
        """The latest encoded map (:func:`dream_bt.livepage.encode.map_payload`)."""
        with self._lock:
            self._map = _Versioned(payload, self._map.version + 1)

    def set_camera(self, payload: dict[str, Any]) -> None:
        """The latest encoded camera images (:func:`dream_bt.livepage.encode.camera_payload`)."""
        with self._lock:
            self._camera = _Versioned(payload, self._camera.version + 1)

    def add_viz(self, entry: dict[str, Any]) -> None:
        """A map snapshot written to :attr:`viz_dir` (``i``, ``t``, ``tick``, ``file``)."""
        with self._lock:
            self._viz.append(entry)

    def set_result(self, result: dict[str, Any]) -> None:
        """The run's result: the run is over."""
        with self._lock:
            self._result = result

    # ------------------------------------------------------------------ read by the server
    @property
    def clients(self) -> int:
        """How many pages are connected to the stream now."""
        return self._clients

    def connect(self) -> None:
        """A page opened the stream."""
        with self._lock:
            self._clients += 1

    def disconnect(self) -> None:
        """A page closed the stream."""
        with self._lock:
            self._clients = max(0, self._clients - 1)

    @property
    def finished(self) -> bool:
        """Whether the run is over (its result is known)."""
        return self._result is not None

    def hello(self) -> dict[str, Any]:
        """Everything a page needs when it opens: the mode, the tree, the timeline so far, the latest values."""
        with self._lock:
            return {
                "mode": self.mode,
                "title": self.title,
                "tree": self._tree.value,
                "events": list(self._events),
                "state": self._state.value,
                "map": self._map.value,
                "camera": self._camera.value,
                "viz": list(self._viz),
                "result": self._result,
            }

    def cursor_now(self) -> Cursor:
        """A cursor for a page that was just sent :meth:`hello`."""
        with self._lock:
            return Cursor(
                self._tree.version,
                self._state.version,
                len(self._events),
                self._map.version,
                self._camera.version,
                len(self._viz),
                self._result is not None,
            )

    def delta(self, cursor: Cursor) -> Delta:
        """What changed since ``cursor``; the cursor is moved on."""
        delta = Delta()
        with self._lock:
            if self._tree.version != cursor.tree:
                delta.tree, cursor.tree = self._tree.value, self._tree.version
            if self._state.version != cursor.state:
                delta.state, cursor.state = self._state.value, self._state.version
            if len(self._events) > cursor.events:
                delta.events, cursor.events = self._events[cursor.events :], len(self._events)
            if self._map.version != cursor.map:
                delta.map, cursor.map = self._map.value, self._map.version
            if self._camera.version != cursor.camera:
                delta.camera, cursor.camera = self._camera.value, self._camera.version
            if len(self._viz) > cursor.viz:
                delta.viz, cursor.viz = self._viz[cursor.viz :], len(self._viz)
            if self._result is not None and not cursor.result:
                delta.result, cursor.result = self._result, True
        return delta

    def viz_entry(self, index: int) -> dict[str, Any] | None:
        """The snapshot index entry ``index``, or None."""
        with self._lock:
            return self._viz[index] if 0 <= index < len(self._viz) else None
