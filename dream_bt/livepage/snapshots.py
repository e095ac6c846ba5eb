"""The run folder's ``viz/``: periodic snapshots of the map, the camera and the blackboard, for scrubbing.

Each snapshot is one small JSON file (``000012.json``: ``t``, ``tick``, ``map``, ``camera``, ``blackboard``,
the running nodes' ``feedback``, with the pictures as data URLs), and ``index.jsonl`` lists them in order (``i``,
``t``, ``tick``, ``file``), so ``dream-bt view`` shows the map as it was at the scrubbed time. The encoding and
the writing run on a worker thread: the tick thread only hands over the frames, and a frame that comes while the
worker is busy is dropped rather than waited for.
"""

from __future__ import annotations

import json
import queue
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dream_bt.livepage.encode import camera_payload, map_payload
from dream_bt.livepage.sources import CameraFrame, MapFrame
from dream_bt.livepage.state import LiveState

INDEX = "index.jsonl"


@dataclass
class Job:
    """Frames gathered on the tick thread, for the worker to encode, publish and (or) record."""

    t: float
    tick: int
    map: MapFrame | None
    camera: CameraFrame | None
    blackboard: dict[str, str] | None = None
    feedback: dict[str, str] | None = None
    publish: bool = True
    record: bool = False


def read_index(viz_dir: Path) -> list[dict[str, Any]]:
    """The snapshots listed in ``viz_dir/index.jsonl`` whose file exists (none when there is no index)."""
    index = viz_dir / INDEX
    if not index.is_file():
        return []
    entries = []
    for line in index.read_text(encoding="utf-8").splitlines():
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:  # a run cut short mid-line: the lines before it still count
            continue
        if isinstance(entry, dict) and (viz_dir / str(entry.get("file", ""))).is_file():
            entries.append(entry)
    return entries


class SnapshotWorker:
    """Encodes frames off the tick thread; publishes them to the page and writes them to ``viz/``.

    Args:
        state: where published frames go.
        viz_dir: where recorded snapshots go (None: nothing is recorded).
        width: the camera pictures' width in pixels.
    """

    def __init__(self, state: LiveState, viz_dir: Path | None, width: int = 256) -> None:
        self.state = state
        self.viz_dir = viz_dir
        self.width = width
        self.written = 0
        self.errors: list[str] = []
        self._jobs: queue.Queue[Job | None] = queue.Queue(maxsize=1)
        self._thread = threading.Thread(target=self._work, name="dream-bt-livepage-frames", daemon=True)
        self._started = False
        if viz_dir is not None:
            viz_dir.mkdir(parents=True, exist_ok=True)
            (viz_dir / INDEX).write_text("", encoding="utf-8")

    def busy(self) -> bool:
        """Whether a job is waiting (the tick thread then skips gathering frames)."""
        return self._jobs.full()

    def submit(self, job: Job, wait: bool = False) -> bool:
        """Hand a job over; without ``wait``, drop it when one is already waiting. Returns whether it was taken."""
        if not self._started:
            self._thread.start()
            self._started = True
        try:
            self._jobs.put(job, block=wait, timeout=5.0 if wait else None)
        except queue.Full:
            return False
        return True

    def close(self, timeout: float = 10.0) -> None:
        """Finish the waiting job and stop the thread."""
        if self._started:
            try:
                self._jobs.put(None, timeout=timeout)
            except queue.Full:
                return
            self._thread.join(timeout)

    def _work(self) -> None:
        while True:
            job = self._jobs.get()
            if job is None:
                return
            try:
                self._do(job)
            except Exception as exc:  # a picture that cannot be encoded must not end the run: it is reported
                self.errors.append(f"{type(exc).__name__}: {exc}")

    def _do(self, job: Job) -> None:
        map_json = map_payload(job.map) if job.map is not None else None
        camera_json = camera_payload(job.camera, self.width) if job.camera is not None else None
        for payload in (map_json, camera_json):
            if payload is not None:
                payload.update(t=round(job.t, 3), tick=job.tick)
        if job.publish:
            if map_json is not None:
                self.state.set_map(map_json)
            if camera_json is not None:
                self.state.set_camera(camera_json)
        if job.record and self.viz_dir is not None:
            self._write(job, map_json, camera_json)

    def _write(self, job: Job, map_json: dict[str, Any] | None, camera_json: dict[str, Any] | None) -> None:
        assert self.viz_dir is not None
        name = f"{self.written:06d}.json"
        record = {"t": round(job.t, 3), "tick": job.tick, "map": map_json, "camera": camera_json}
        record["blackboard"] = job.blackboard or {}
        record["feedback"] = job.feedback or {}  # the event log has feedback only where a status changed
        tmp = self.viz_dir / (name + ".tmp")
        tmp.write_text(json.dumps(record, separators=(",", ":")), encoding="utf-8")
        tmp.replace(self.viz_dir / name)
        entry = {"i": self.written, "t": round(job.t, 3), "tick": job.tick, "file": name}
        with (self.viz_dir / INDEX).open("a", encoding="utf-8") as index:
            index.write(json.dumps(entry) + "\n")
        self.written += 1
        self.state.add_viz(entry)
