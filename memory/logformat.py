"""The replay log layout (7-Scenes / tsdf-fusion) and the pose-graph JSON-lines format.

A log directory:

    LOG_DIR/camera-intrinsics.txt          3x3 K, whitespace-separated, one row per line
    LOG_DIR/frames/frame-NNNNNN.color.jpg  (or .color.png) 8-bit colour
    LOG_DIR/frames/frame-NNNNNN.depth.png  16-bit depth in millimetres; 0 and 65535 mean no depth
    LOG_DIR/frames/frame-NNNNNN.pose.txt   4x4 camera-to-world, metres, OpenCV camera axes

Frame numbers have no gaps; they usually start at 0, but a segment of a longer sequence may start later (the
first number found is the first frame); the frame number is the observation id. Optional:
`LOG_DIR/timestamps.txt` (one time in seconds per frame; default frame / fps).

A pose-graph file has one JSON object per line (blank lines and lines starting with `#` are skipped):

    {"after_frame": 120, "poses": {"0": [16 numbers, row-major], "15": [[4 rows of 4]], ...}}

meaning: once frame 120 is integrated, the pose graph gives these keyframes (by frame number) these optimised
camera-to-world poses. Every frame number named anywhere in the file is a keyframe (a pose-graph node).
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from memory.geometry import orthonormalize_pose


class LogFormatError(ValueError):
    """A log or pose-graph file is missing or malformed; `str()` is `path:line: what; expected`."""

    def __init__(self, path: Path | str, line: int | None, problem: str, expected: str) -> None:
        where = f"{path}:{line}" if line is not None else f"{path}"
        super().__init__(f"{where}: {problem}; expected {expected}")
        self.path = Path(path)
        self.line = line


def read_matrix(path: Path, rows: int, cols: int) -> np.ndarray:
    """A whitespace-separated rows x cols matrix from a text file.

    Raises:
        LogFormatError: if the file is missing, has the wrong shape, or holds a non-number.
    """
    try:
        text = path.read_text()
    except OSError as exc:
        raise LogFormatError(path, None, f"cannot be read ({exc.strerror or exc})", f"a {rows}x{cols} matrix") from exc
    lines = [(i + 1, ln.split()) for i, ln in enumerate(text.splitlines()) if ln.strip()]
    if len(lines) != rows:
        raise LogFormatError(path, None, f"has {len(lines)} non-empty lines", f"{rows} lines of {cols} numbers")
    out = np.empty((rows, cols))
    for r, (lineno, parts) in enumerate(lines):
        if len(parts) != cols:
            raise LogFormatError(path, lineno, f"has {len(parts)} numbers", f"{cols} numbers per line")
        try:
            out[r] = [float(p) for p in parts]
        except ValueError as exc:
            raise LogFormatError(path, lineno, f"holds a non-number ({exc})", f"{cols} numbers per line") from exc
        if not np.all(np.isfinite(out[r])):
            raise LogFormatError(path, lineno, "holds a non-finite number", "finite numbers")
    return out


@dataclass
class LogFrame:
    """One frame of a log: RGB uint8, depth in metres (0: none), the camera-to-world pose, time."""

    index: int
    color: np.ndarray
    depth: np.ndarray
    pose: np.ndarray
    timestamp: float


class LogReader:
    """Reads a log directory frame by frame.

    Args:
        root: the log directory.
        fps: frame rate used for the timestamps when `timestamps.txt` is absent.

    Raises:
        LogFormatError: if the directory, its intrinsics or its frames are missing or malformed.
    """

    def __init__(self, root: Path | str, fps: float = 30.0) -> None:
        self.root = Path(root)
        if not self.root.is_dir():
            raise LogFormatError(self.root, None, "is not a directory", "a log directory (see docs/memory.md)")
        self.intrinsics = read_matrix(self.root / "camera-intrinsics.txt", 3, 3)
        frames = self.root / "frames"
        if not frames.is_dir():
            raise LogFormatError(frames, None, "is missing", "a frames/ folder with frame-NNNNNN.* files")
        numbers = []
        for path in frames.glob("frame-*.pose.txt"):
            digits = path.name[len("frame-") : -len(".pose.txt")]
            if digits.isdigit():
                numbers.append(int(digits))
        if not numbers:
            raise LogFormatError(frames, None, "holds no frame-NNNNNN.pose.txt", "frames numbered without gaps")
        self.first = min(numbers)
        n = 0
        while (frames / f"frame-{self.first + n:06d}.pose.txt").exists():
            n += 1
        self.n_frames = n
        self._frames = frames
        # a segment's time starts at its first frame's number (frame / fps), as in the whole sequence
        self.timestamps = (self.first + np.arange(n)) / float(fps)
        ts = self.root / "timestamps.txt"
        if ts.exists():
            vals = read_matrix(ts, n, 1)[:, 0] if n else np.zeros(0)
            self.timestamps = vals

    def __len__(self) -> int:
        return self.n_frames

    @property
    def frame_numbers(self) -> range:
        """The frame numbers of the log, in order (from `first`, without gaps)."""
        return range(self.first, self.first + self.n_frames)

    @property
    def last(self) -> int:
        """The last frame number."""
        return self.first + self.n_frames - 1

    def timestamp(self, index: int) -> float:
        """The time of frame `index` in seconds."""
        return float(self.timestamps[index - self.first])

    def path(self, index: int, kind: str) -> Path:
        """The file of frame `index` of kind "pose.txt", "depth.png", "color.jpg" or "color.png"."""
        return self._frames / f"frame-{index:06d}.{kind}"

    def pose(self, index: int) -> np.ndarray:
        """The frame's camera-to-world pose, re-orthonormalised."""
        return orthonormalize_pose(read_matrix(self.path(index, "pose.txt"), 4, 4))

    def frame(self, index: int) -> LogFrame:
        """Read frame `index` (colour as RGB).

        Raises:
            LogFormatError: if a file is missing or unreadable.
        """
        cpath = self.path(index, "color.jpg")
        if not cpath.exists():
            cpath = self.path(index, "color.png")
        bgr = cv2.imread(str(cpath), cv2.IMREAD_COLOR)
        if bgr is None:
            raise LogFormatError(cpath, None, "is missing or not an image", "an 8-bit colour JPEG or PNG")
        dpath = self.path(index, "depth.png")
        raw = cv2.imread(str(dpath), cv2.IMREAD_UNCHANGED)
        if raw is None or raw.ndim != 2 or raw.dtype != np.uint16:
            raise LogFormatError(dpath, None, "is missing or not a 16-bit single-channel PNG", "depth in mm as uint16")
        depth = raw.astype(np.float32) * np.float32(0.001)
        depth[raw == 65535] = 0.0
        if depth.shape != bgr.shape[:2]:
            raise LogFormatError(dpath, None, f"is {depth.shape} but the colour is {bgr.shape[:2]}", "equal sizes")
        return LogFrame(index, cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), depth, self.pose(index), self.timestamp(index))

    def __iter__(self) -> Iterator[LogFrame]:
        for i in self.frame_numbers:
            yield self.frame(i)


def write_frame(root: Path, index: int, color: np.ndarray, depth: np.ndarray, pose: np.ndarray) -> None:
    """Write one frame in the log layout (colour RGB uint8 as PNG, depth metres → uint16 mm)."""
    frames = root / "frames"
    frames.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(frames / f"frame-{index:06d}.color.png"), cv2.cvtColor(color, cv2.COLOR_RGB2BGR))
    mm = np.clip(np.rint(np.nan_to_num(depth) * 1000.0), 0, 65535).astype(np.uint16)
    cv2.imwrite(str(frames / f"frame-{index:06d}.depth.png"), mm)
    np.savetxt(frames / f"frame-{index:06d}.pose.txt", pose)


def write_intrinsics(root: Path, k: np.ndarray) -> None:
    """Write `camera-intrinsics.txt`."""
    root.mkdir(parents=True, exist_ok=True)
    np.savetxt(root / "camera-intrinsics.txt", k)


@dataclass
class PoseGraphUpdate:
    """One line of a pose-graph file: after frame `after_frame`, these keyframes have these optimised poses."""

    after_frame: int
    poses: dict[int, np.ndarray]
    line: int = 0


def _parse_pose(value: object, path: Path, line: int, key: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64) if isinstance(value, list) else None
    if arr is None or arr.size != 16 or arr.dtype == object:
        raise LogFormatError(path, line, f"the pose of frame {key} is not 16 numbers", "a 4x4 matrix or 16 numbers")
    pose = arr.reshape(4, 4)
    if not np.all(np.isfinite(pose)):
        raise LogFormatError(path, line, f"the pose of frame {key} has non-finite numbers", "finite numbers")
    return orthonormalize_pose(pose)


def read_pose_graph(path: Path | str) -> list[PoseGraphUpdate]:
    """Parse a pose-graph JSON-lines file, sorted by `after_frame` (stable).

    Raises:
        LogFormatError: if the file is missing or a line is not a valid update.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise LogFormatError(
            path, None, f"cannot be read ({exc.strerror or exc})", "a pose-graph JSON-lines file"
        ) from exc
    out: list[PoseGraphUpdate] = []
    expected = 'a JSON object {"after_frame": N, "poses": {"<frame>": [16 numbers]}}'
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            raise LogFormatError(path, lineno, f"is not JSON ({exc.msg})", expected) from exc
        if not isinstance(obj, dict) or "after_frame" not in obj or "poses" not in obj:
            raise LogFormatError(path, lineno, "lacks 'after_frame' or 'poses'", expected)
        after = obj["after_frame"]
        if not isinstance(after, int) or isinstance(after, bool) or after < 0:
            raise LogFormatError(path, lineno, f"after_frame is {after!r}", "a frame number ≥ 0")
        poses_obj = obj["poses"]
        if not isinstance(poses_obj, dict):
            raise LogFormatError(path, lineno, "'poses' is not an object", expected)
        poses: dict[int, np.ndarray] = {}
        for key, value in poses_obj.items():
            try:
                frame = int(key)
            except ValueError as exc:
                raise LogFormatError(path, lineno, f"pose key {key!r} is not a frame number", expected) from exc
            if frame < 0:
                raise LogFormatError(path, lineno, f"pose key {key!r} is negative", "frame numbers ≥ 0")
            poses[frame] = _parse_pose(value, path, lineno, key)
        out.append(PoseGraphUpdate(after, poses, lineno))
    out.sort(key=lambda u: u.after_frame)
    return out


def write_pose_graph(path: Path, updates: list[PoseGraphUpdate]) -> None:
    """Write updates as a pose-graph JSON-lines file."""
    with path.open("w") as fh:
        for upd in updates:
            poses = {str(k): [float(x) for x in np.asarray(v).reshape(-1)] for k, v in upd.poses.items()}
            fh.write(json.dumps({"after_frame": upd.after_frame, "poses": poses}) + "\n")
