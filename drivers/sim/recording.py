"""Write a simulated run in the replay layout that the memory reads (log-and-replay).

Layout under the run's folder::

    camera-intrinsics.txt            3x3 camera matrix, one row per line
    frames/frame-NNNNNN.color.png    RGB, 8 bit
    frames/frame-NNNNNN.depth.png    depth, 16 bit, millimetres, 0 = invalid
    frames/frame-NNNNNN.pose.txt     4x4 camera-to-world pose as SLAM estimated it at the frame
    keyframes.txt                    the frame ids SLAM made keyframes, one per line
    pose-graph.jsonl                 one pose-graph update per line:
                                     {"frame": N, "poses": {"<keyframe frame id>": [16 floats, row-major], ...}}
    true-poses.jsonl                 optional, for scoring: {"frame": N, "pose": [16 floats]} per frame

NNNNNN is the frame id, zero-padded to six digits.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from drivers.interfaces import PoseGraphUpdate, RGBDFrame, SlamEstimate


def _matrix_text(m: NDArray[np.float64]) -> str:
    return "\n".join(" ".join(f"{v:.9g}" for v in row) for row in np.asarray(m)) + "\n"


def _flat(m: NDArray[np.float64]) -> list[float]:
    return [float(v) for v in np.asarray(m, dtype=float).reshape(-1)]


def depth_to_png_mm(depth_m: NDArray[np.float32]) -> NDArray[np.uint16]:
    """Depth in metres (0 = invalid) as uint16 millimetres (0 = invalid, clipped at 65.535 m)."""
    mm = np.round(np.nan_to_num(depth_m, nan=0.0, posinf=0.0) * 1000.0)
    return np.clip(mm, 0, 65535).astype(np.uint16)


class ReplayWriter:
    """Writes frames, SLAM estimates and pose-graph updates of a run in the replay layout.

    Args:
        root: the run's folder (created).
        write_true_poses: also write `true-poses.jsonl` (for scoring; a real robot has none).
    """

    def __init__(self, root: str | Path, write_true_poses: bool = False) -> None:
        self.root = Path(root)
        (self.root / "frames").mkdir(parents=True, exist_ok=True)
        self._intrinsics_written = False
        self._graph: IO[str] = (self.root / "pose-graph.jsonl").open("a", encoding="utf-8")
        self._keyframes: IO[str] = (self.root / "keyframes.txt").open("a", encoding="utf-8")
        self._true: IO[str] | None = (
            (self.root / "true-poses.jsonl").open("a", encoding="utf-8") if write_true_poses else None
        )
        self.frames_written = 0

    def add_frame(self, frame: RGBDFrame, estimate: SlamEstimate, true_pose: NDArray[np.float64] | None = None) -> None:
        """Write one frame with the pose SLAM attached to it (and its true pose when given)."""
        if not self._intrinsics_written:
            (self.root / "camera-intrinsics.txt").write_text(_matrix_text(frame.K), encoding="utf-8")
            self._intrinsics_written = True
        stem = self.root / "frames" / f"frame-{frame.frame_id:06d}"
        Image.fromarray(frame.color).save(f"{stem}.color.png")
        Image.fromarray(depth_to_png_mm(frame.depth)).save(f"{stem}.depth.png")
        Path(f"{stem}.pose.txt").write_text(_matrix_text(estimate.T_map_camera), encoding="utf-8")
        if estimate.is_keyframe:
            self._keyframes.write(f"{frame.frame_id}\n")
        if self._true is not None and true_pose is not None:
            self._true.write(json.dumps({"frame": frame.frame_id, "pose": _flat(true_pose)}) + "\n")
        self.frames_written += 1

    def add_updates(self, updates: list[PoseGraphUpdate]) -> None:
        """Append pose-graph updates, one JSON object per line."""
        for u in updates:
            line = {"frame": u.at_frame, "poses": {str(k): _flat(v) for k, v in sorted(u.poses.items())}}
            self._graph.write(json.dumps(line) + "\n")

    def close(self) -> None:
        """Flush and close the side files."""
        for f in (self._graph, self._keyframes, self._true):
            if f is not None:
                f.close()

    def __enter__(self) -> ReplayWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_single_frame(root: str | Path, frame: RGBDFrame, estimate: SlamEstimate) -> None:
    """Write one frame in the replay layout (what ``dream-bt scene S3 --frame DIR`` does)."""
    with ReplayWriter(root) as w:
        w.add_frame(frame, estimate)
