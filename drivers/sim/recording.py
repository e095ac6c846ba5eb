"""Write a simulated run in the replay layout that the memory reads (log-and-replay, `memory.logformat`).

Layout under the run's folder::

    camera-intrinsics.txt            3x3 camera matrix, one row per line
    frames/frame-NNNNNN.color.png    RGB, 8 bit
    frames/frame-NNNNNN.depth.png    depth, 16 bit, millimetres, 0 = invalid
    frames/frame-NNNNNN.pose.txt     4x4 camera-to-world pose as SLAM estimated it at the frame
    timestamps.txt                   robot time of each frame, one per line
    sim-frame-ids.txt                the simulator's frame id of each log frame, one per line
    keyframes.txt                    the log frame numbers SLAM made keyframes, one per line
    pose-graph.jsonl                 one pose-graph update per line:
                                     {"after_frame": N,
                                      "poses": {"<keyframe frame number>": [16 floats, row-major], ...}}
    true-poses.jsonl                 optional, for scoring: {"frame": N, "pose": [16 floats]} per frame

NNNNNN is the log frame number: frames are numbered 0, 1, 2, ... in the order written, without gaps, whatever
camera frames were skipped (the memory's reader requires this). Pose-graph keys and ``after_frame`` use the same
numbers (the format of `memory.logformat.read_pose_graph`, docs/memory.md). Keyframes of the SLAM model that
were not written are left out of the updates. When a written frame is a keyframe, a line announcing its pose is
written too (``announce_keyframes``), so that every keyframe is a pose-graph node for the reader.
"""

from __future__ import annotations

import json
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import IO

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from drivers.interfaces import PoseGraphUpdate, RGBDFrame, SlamEstimate


def _save_pngs(stem: Path, color: Image.Image, depth: Image.Image) -> None:
    color.save(f"{stem}.color.png", compress_level=PNG_LEVEL)
    depth.save(f"{stem}.depth.png", compress_level=PNG_LEVEL)


PNG_LEVEL = 1
"""The PNGs' zlib compression level (0-9)."""
MAX_PENDING = 32
"""Frames waiting to be encoded at most; the next waits for the oldest."""


def _matrix_text(m: NDArray[np.float64]) -> str:
    return "\n".join(" ".join(f"{v:.9g}" for v in row) for row in np.asarray(m)) + "\n"


def _flat(m: NDArray[np.float64]) -> list[float]:
    return [float(v) for v in np.asarray(m, dtype=float).reshape(-1)]


def depth_to_png_mm(depth_m: NDArray[np.float32]) -> NDArray[np.uint16]:
    """Depth in metres (0 = invalid) as uint16 millimetres (0 = invalid, clipped at 65.535 m)."""
    mm = np.round(np.nan_to_num(depth_m, nan=0.0, posinf=0.0) * 1000.0)
    return np.clip(mm, 0, 65535).astype(np.uint16)


class RecordingFormatError(ValueError):
    """A side file of a recorded run is malformed; `str()` is `path:line: what; expected`."""


def read_keyframes(path: str | Path) -> set[int]:
    """The log frame numbers in a `keyframes.txt` (one per line; blank lines are skipped).

    Raises:
        RecordingFormatError: the file cannot be read, or a line is not a frame number >= 0.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise RecordingFormatError(
            f"{path}: cannot be read ({exc.strerror or exc}); expected a keyframes.txt with one frame number a line"
        ) from exc
    out: set[int] = set()
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            n = int(line)
        except ValueError:
            n = -1
        if n < 0:
            raise RecordingFormatError(
                f"{path}:{lineno}: {line.strip()!r} is no frame number; expected an integer >= 0"
            )
        out.add(n)
    return out


class ReplayWriter:
    """Writes frames, SLAM estimates and pose-graph updates of a run in the replay layout.

    Args:
        root: the run's folder (created).
        write_true_poses: also write `true-poses.jsonl` (for scoring; a real robot has none).
        announce_keyframes: write a pose-graph line with a keyframe's own pose when it is written.
    """

    def __init__(self, root: str | Path, write_true_poses: bool = False, announce_keyframes: bool = True) -> None:
        self.root = Path(root)
        (self.root / "frames").mkdir(parents=True, exist_ok=True)
        self._intrinsics_written = False
        self._announce = announce_keyframes
        self._graph: IO[str] = (self.root / "pose-graph.jsonl").open("w", encoding="utf-8")
        self._keyframes: IO[str] = (self.root / "keyframes.txt").open("w", encoding="utf-8")
        self._stamps: IO[str] = (self.root / "timestamps.txt").open("w", encoding="utf-8")
        self._ids: IO[str] = (self.root / "sim-frame-ids.txt").open("w", encoding="utf-8")
        self._true: IO[str] | None = (
            (self.root / "true-poses.jsonl").open("w", encoding="utf-8") if write_true_poses else None
        )
        self._index: dict[int, int] = {}  # simulator frame id -> log frame number
        self.frames_written = 0
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="replay-writer")
        self._pending: list[Future[None]] = []

    def add_frame(self, frame: RGBDFrame, estimate: SlamEstimate, true_pose: NDArray[np.float64] | None = None) -> int:
        """Write one frame with the pose SLAM attached to it (and its true pose when given).

        Returns:
            its log frame number.
        """
        if frame.frame_id in self._index:
            return self._index[frame.frame_id]
        if not self._intrinsics_written:
            (self.root / "camera-intrinsics.txt").write_text(_matrix_text(frame.K), encoding="utf-8")
            self._intrinsics_written = True
        n = self.frames_written
        stem = self.root / "frames" / f"frame-{n:06d}"
        # zlib level 1: a fifth of the default level's time (36 against 168 ms a 640 x 480 frame here), the files
        # a little larger. A run records every frame SLAM processes: the encoding runs on a thread of its own
        # (Pillow releases the GIL while it compresses), off the tick loop.
        color, depth = Image.fromarray(frame.color.copy()), Image.fromarray(depth_to_png_mm(frame.depth))
        self._pending = [f for f in self._pending if not f.done() or f.exception() is not None]
        if len(self._pending) >= MAX_PENDING:  # a disk slower than the frames: wait rather than fill the memory
            self._pending[0].exception()
        self._pending.append(self._pool.submit(_save_pngs, stem, color, depth))
        Path(f"{stem}.pose.txt").write_text(_matrix_text(estimate.T_map_camera), encoding="utf-8")
        self._stamps.write(f"{frame.stamp:.6f}\n")
        self._ids.write(f"{frame.frame_id}\n")
        self._index[frame.frame_id] = n
        if estimate.is_keyframe:
            self._keyframes.write(f"{n}\n")
            if self._announce:
                self._write_line(n, {n: estimate.T_map_camera})
        if self._true is not None and true_pose is not None:
            self._true.write(json.dumps({"frame": n, "pose": _flat(true_pose)}) + "\n")
        self.frames_written += 1
        return n

    def _write_line(self, at: int, poses: dict[int, NDArray[np.float64]]) -> None:
        line = {"after_frame": at, "poses": {str(k): _flat(v) for k, v in sorted(poses.items())}}
        self._graph.write(json.dumps(line) + "\n")

    def add_updates(self, updates: list[PoseGraphUpdate]) -> None:
        """Append pose-graph updates (renumbered to log frames), one JSON object per line."""
        if self.frames_written == 0:
            return
        for u in updates:
            poses = {self._index[k]: v for k, v in u.poses.items() if k in self._index}
            if not poses:
                continue
            written = [n for fid, n in self._index.items() if fid <= u.at_frame]
            at = max(written) if written else 0
            self._write_line(at, poses)

    def close(self) -> None:
        """Finish writing the frames, then flush and close the side files.

        Raises:
            OSError: a frame's PNG could not be written (the disk is full, the folder went away).
        """
        self._pool.shutdown(wait=True)
        failed = [f.exception() for f in self._pending if f.exception() is not None]
        self._pending = []
        for f in (self._graph, self._keyframes, self._stamps, self._ids, self._true):
            if f is not None:
                f.close()
        if failed:
            raise OSError(f"{len(failed)} frame(s) of the log in {self.root} could not be written: {failed[0]}")

    def __enter__(self) -> ReplayWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_single_frame(root: str | Path, frame: RGBDFrame, estimate: SlamEstimate) -> None:
    """Write one frame in the replay layout (what ``dream-bt scene S3 --frame DIR`` does)."""
    with ReplayWriter(root) as w:
        w.add_frame(frame, estimate)
