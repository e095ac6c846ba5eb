"""Log-and-replay (DREAM Sec. IV-C): rebuild a memory from an empty map, frame by frame, and measure it.

`dream-bt replay LOG_DIR [--preset dream|dynamem] [--posegraph FILE] [--every N] [--json OUT]`. The log layout and
the pose-graph format are in `memory.logformat` and docs/memory.md. Without a pose-graph file, keyframes are chosen
as SLAM would: a frame becomes a keyframe when the camera moved more than `--kf-trans` metres or turned more than
`--kf-rot-deg` degrees since the last keyframe (RTAB-Map's defaults, 0.1 m and 0.1 rad).

Timed per frame: `SpatialMemory.add_frame` only (reading the log and running the encoder are excluded);
pose-graph updates are timed separately.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import resource
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from memory.config import PRESETS, MemoryConfig, MemoryConfigError
from memory.features import FeatureSource, RandomColourProjection
from memory.logformat import LogFormatError, LogReader, PoseGraphUpdate, read_pose_graph
from memory.rmp import RmpBranch
from memory.spatial_memory import RmpReport, SpatialMemory

MB = 1e6


class KeyframeSelector:
    """SLAM-like keyframe choice: a frame becomes a keyframe when it is farther than `trans` metres or `rot_deg`
    degrees from every keyframe so far (the first frame always is).

    Measuring against all keyframes rather than only the last one is what a SLAM with redundant-keyframe culling
    keeps (ORB-SLAM's local keyframe culling, RTAB-Map's proximity links): revisiting a covered place adds none.
    """

    def __init__(self, trans: float = 0.1, rot_deg: float = float(np.degrees(0.1))) -> None:
        self.trans = trans
        self.rot_deg = rot_deg
        self._positions: list[np.ndarray] = []
        self._rotations: list[np.ndarray] = []

    def __call__(self, pose: np.ndarray) -> bool:
        """Whether the frame with this camera-to-world pose is a keyframe (and remember it if so)."""
        if self._positions:
            dist = np.linalg.norm(np.asarray(self._positions) - pose[:3, 3], axis=1)
            near = np.flatnonzero(dist <= self.trans)
            if near.size:
                rots = np.asarray(self._rotations)[near]
                cos = (np.einsum("kij,ij->k", rots, pose[:3, :3]) - 1.0) / 2.0
                angles = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
                if np.any(angles <= self.rot_deg):
                    return False
        self._positions.append(pose[:3, 3].copy())
        self._rotations.append(pose[:3, :3].copy())
        return True


def process_rss() -> dict[str, float]:
    """Current and peak resident set size of this process in MB."""
    cur = peak = 0.0
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                cur = float(line.split()[1]) * 1024 / MB
            elif line.startswith("VmHWM:"):
                peak = float(line.split()[1]) * 1024 / MB
    except OSError:  # pragma: no cover - not Linux
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / MB
    return {"final": round(cur, 1), "peak": round(max(cur, peak), 1)}


@dataclass
class ReplayStats:
    """Measurements of one memory over a replay."""

    preset: str
    memory: SpatialMemory
    update_s: list[float] = field(default_factory=list)
    footprint_b: list[int] = field(default_factory=list)
    voxels: list[int] = field(default_factory=list)
    updates: list[dict[str, Any]] = field(default_factory=list)
    pose_graph_problems: list[str] = field(default_factory=list)

    def record_update(self, after_frame: int, report: RmpReport) -> None:
        """Remember what a pose-graph update did."""
        self.updates.append(
            {
                "after_frame": after_frame,
                "branch": report.branch.value,
                "keyframes": report.decision.n_keyframes,
                "inconsistent": len(report.decision.inconsistent),
                "reintegrated": report.n_reintegrated,
                "intermediate": report.n_intermediate,
                "ms": round(report.seconds * 1000, 2),
            }
        )

    def rmp_counts(self) -> dict[str, dict[str, float]]:
        """Per refreshing branch (global, regional, local): how many updates took it and their total time."""
        out: dict[str, dict[str, float]] = {}
        for branch in (RmpBranch.GLOBAL, RmpBranch.REGIONAL, RmpBranch.LOCAL):
            ms = [u["ms"] for u in self.updates if u["branch"] == branch.value]
            out[branch.value] = {"count": len(ms), "seconds": round(sum(ms) / 1000.0, 3)}
        return out

    def summary(self, series: bool = True) -> dict[str, Any]:
        """The JSON-able summary (with the per-frame series unless `series` is False)."""
        ms = np.asarray(self.update_s) * 1000.0
        fp = np.asarray(self.footprint_b, dtype=np.float64) / MB
        mem = self.memory
        parts = {k: round(v / MB, 3) for k, v in mem.footprint().items()}
        out: dict[str, Any] = {
            "preset": self.preset,
            "frames": len(self.update_s),
            "update_ms": {
                "median": round(float(np.median(ms)), 3) if ms.size else None,
                "p95": round(float(np.percentile(ms, 95)), 3) if ms.size else None,
                "max": round(float(ms.max()), 3) if ms.size else None,
            },
            "footprint_mb": {
                "final": round(float(fp[-1]), 3) if fp.size else 0.0,
                "peak": round(float(fp.max()), 3) if fp.size else 0.0,
                "parts": parts,
            },
            "voxels": len(mem.voxels),
            "observations": len(mem.observations),
            "keyframes": mem.observations.n_keyframes,
            "pose_graph_updates": self.updates,
            "rmp": self.rmp_counts(),
            "pose_graph_problems": self.pose_graph_problems,
        }
        if series:
            out["update_ms"]["series"] = [round(float(x), 3) for x in ms]
            out["footprint_mb"]["series"] = [round(float(x), 3) for x in fp]
            out["voxel_series"] = self.voxels
        return out


def replay(
    log: LogReader,
    presets: Sequence[str] = ("dream",),
    *,
    configs: Sequence[MemoryConfig] | None = None,
    frames: Sequence[int] | None = None,
    pose_graph: Sequence[PoseGraphUpdate] = (),
    keyframes: set[int] | None = None,
    selector: KeyframeSelector | None = None,
    encoder: FeatureSource | None = None,
    progress: bool = True,
) -> list[ReplayStats]:
    """Replay a log into one fresh memory per preset, side by side (each frame is read and encoded once).

    Args:
        log: the log.
        presets: preset names, one memory each.
        configs: explicit configurations instead of `MemoryConfig.preset(name)` (same length as `presets`).
        frames: the frame numbers to replay, in order (default: all, from the log's first frame).
        pose_graph: updates, applied once the first replayed frame at or after `after_frame` is integrated (for a
            sequence that is not increasing, once that position is reached).
        keyframes: the keyframe frame numbers (default: every frame a pose-graph update names, or `selector`).
        selector: keyframe choice when there is no pose graph (default: `KeyframeSelector()`).
        encoder: the feature source (default: `RandomColourProjection` of the configured feature length).
        progress: show a progress bar on stderr.
    """
    cfgs = list(configs) if configs is not None else [MemoryConfig.preset(p) for p in presets]
    stats = [ReplayStats(name, SpatialMemory(cfg)) for name, cfg in zip(presets, cfgs, strict=True)]
    enc = encoder or RandomColourProjection(dim=cfgs[0].feature_dim)
    order = list(frames) if frames is not None else list(log.frame_numbers)
    # a sequence that revisits frames (there and back) numbers its observations by position and keeps time going
    monotonic = all(b > a for a, b in itertools.pairwise(order))
    step = float(np.median(np.diff(log.timestamps))) if len(log) > 1 else 1.0 / 30.0
    latest_obs: dict[int, int] = {}
    if keyframes is None and pose_graph:
        keyframes = {i for upd in pose_graph for i in upd.poses}
    select = selector or KeyframeSelector()
    pending = sorted(pose_graph, key=lambda u: u.after_frame)
    problems = pose_graph_problems(log, order, pending, monotonic)
    for st in stats:
        st.pose_graph_problems = list(problems)
    bar: Any = None
    if progress:
        from tqdm import tqdm

        # On a terminal a live bar; in a log file (not a TTY) a line every 10 s instead of hundreds of redraws.
        interactive = sys.stderr.isatty()
        bar = tqdm(
            total=len(order), desc="replay", unit="frame", file=sys.stderr, mininterval=0.1 if interactive else 10.0
        )
    for position, index in enumerate(order):
        frame = log.frame(index)
        features = enc.encode_image(frame.color)
        is_kf = (index in keyframes) if keyframes is not None else select(frame.pose)
        obs_id = index if monotonic else position
        stamp = frame.timestamp if monotonic else position * step
        latest_obs[index] = obs_id
        for st in stats:
            start = time.perf_counter()
            st.memory.add_frame(
                frame.color, frame.depth, log.intrinsics, frame.pose, stamp, features, is_kf, obs_id=obs_id
            )
            st.update_s.append(time.perf_counter() - start)
            st.footprint_b.append(st.memory.footprint_bytes())
            st.voxels.append(len(st.memory.voxels))
        while pending and pending[0].after_frame <= (index if monotonic else position):
            upd = pending.pop(0)
            poses = {latest_obs[f]: p for f, p in upd.poses.items() if f in latest_obs}
            for st in stats:
                st.record_update(upd.after_frame, st.memory.apply_pose_graph_update(poses))
        if bar is not None:
            bar.update(1)
            bar.set_postfix(voxels=len(stats[0].memory.voxels), mb=f"{stats[0].footprint_b[-1] / MB:.0f}")
    if bar is not None:
        bar.close()
    return stats


def pose_graph_problems(
    log: LogReader, order: Sequence[int], updates: Sequence[PoseGraphUpdate], monotonic: bool
) -> list[str]:
    """What of a pose graph a replay cannot use, one line each: names of frames after the log's last frame (or
    before its first), names of frames that are not replayed, and updates after the last replayed position."""
    out: list[str] = []
    replayed = set(order)
    end = max(order) if monotonic and order else len(order) - 1
    for upd in updates:
        where = f"pose-graph line {upd.line}" if upd.line else f"pose-graph update after frame {upd.after_frame}"
        outside = sorted(f for f in upd.poses if not log.first <= f <= log.last)
        if outside:
            out.append(
                f"{where}: names frame(s) {_short(outside)} outside the log's frames {log.first}..{log.last}; "
                "those poses are ignored"
            )
        missing = sorted(f for f in upd.poses if log.first <= f <= log.last and f not in replayed)
        if missing:
            out.append(f"{where}: names frame(s) {_short(missing)} that are not replayed; those poses are ignored")
        if upd.after_frame > end:
            out.append(f"{where}: after_frame {upd.after_frame} is after the last replayed frame; never applied")
    return out


def _short(numbers: list[int]) -> str:
    text = ", ".join(str(n) for n in numbers[:5])
    return text + (f" and {len(numbers) - 5} more" if len(numbers) > 5 else "")


def add_replay_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `dream-bt replay`."""
    parser.add_argument("log_dir", type=Path, help="log directory in the 7-Scenes layout (docs/memory.md)")
    parser.add_argument("--preset", choices=PRESETS, default="dream", help="memory preset (default: dream)")
    parser.add_argument("--posegraph", type=Path, default=None, help="pose-graph JSON-lines file (docs/memory.md)")
    parser.add_argument("--every", type=int, default=1, metavar="N", help="replay every N-th frame (default: 1)")
    parser.add_argument(
        "--start", type=int, default=None, help="first frame number (default: the first frame of the log)"
    )
    parser.add_argument("--max-frames", type=int, default=None, help="stop after this many replayed frames")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="write the measurements as JSON")
    parser.add_argument("--snapshot", type=Path, default=None, help="save the final memory snapshot to this file")
    parser.add_argument("--fps", type=float, default=30.0, help="frame rate for timestamps (default: 30)")
    parser.add_argument("--kf-trans", type=float, default=0.1, help="keyframe distance in m (default: 0.1)")
    parser.add_argument(
        "--kf-rot-deg", type=float, default=float(np.degrees(0.1)), help="keyframe angle in degrees (default: 5.73)"
    )
    parser.add_argument("--feature-dim", type=int, default=1152, help="feature length (default: 1152)")
    add_replay_tuning_arguments(parser)


def add_replay_tuning_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that replay and the benchmark share: depth stride, torch threads, progress bar."""
    parser.add_argument(
        "--depth-stride",
        type=int,
        default=MemoryConfig().depth_stride,
        help=f"pixel stride when adding points (default: {MemoryConfig().depth_stride})",
    )
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads (default: 1)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def frame_selection(log: LogReader, start: int | None, every: int, max_frames: int | None) -> list[int]:
    """The frame numbers that `--start/--every/--max-frames` select (`start` None: the log's first frame).

    Raises:
        ValueError: for a non-positive `every` or a start outside the log's frames.
    """
    if every < 1:
        raise ValueError(f"--every is {every}; expected a positive integer")
    first = log.first if start is None else start
    if not log.first <= first <= log.last:
        raise ValueError(f"--start is {first}; expected a frame number in [{log.first}, {log.last}]")
    frames = list(range(first, log.last + 1, every))
    return frames[:max_frames] if max_frames is not None else frames


def run_replay(args: argparse.Namespace) -> int:
    """Run `dream-bt replay`; returns the exit code (2 for bad input, with the reason on stderr)."""
    try:
        torch.set_num_threads(max(1, int(args.threads)))
        log = LogReader(args.log_dir, fps=args.fps)
        frames = frame_selection(log, args.start, args.every, args.max_frames)
        updates = read_pose_graph(args.posegraph) if args.posegraph else []
        config = MemoryConfig.preset(args.preset, feature_dim=args.feature_dim, depth_stride=args.depth_stride)
        stats = replay(
            log,
            [args.preset],
            configs=[config],
            frames=frames,
            pose_graph=updates,
            selector=KeyframeSelector(args.kf_trans, args.kf_rot_deg),
            progress=not args.no_progress,
        )[0]
    except (LogFormatError, MemoryConfigError, ValueError) as exc:
        print(f"dream-bt replay: {exc}", file=sys.stderr)
        return 2
    result = {"log": str(args.log_dir), **stats.summary(series=True), "rss_mb": process_rss()}
    result["config"] = config.to_dict()
    s = result
    print(
        f"{args.preset}: {s['frames']} frames, update {s['update_ms']['median']:.1f} ms median "
        f"({s['update_ms']['p95']:.1f} p95, {s['update_ms']['max']:.1f} max), footprint "
        f"{s['footprint_mb']['final']:.1f} MB (peak {s['footprint_mb']['peak']:.1f}), {s['voxels']} voxels, "
        f"{s['observations']} observations, {s['keyframes']} keyframes, RSS {s['rss_mb']['final']:.0f} MB"
    )
    for upd in stats.updates:
        print(
            f"  pose-graph update after frame {upd['after_frame']}: {upd['branch']} ({upd['ms']:.0f} ms, "
            f"{upd['reintegrated']} observations rebuilt, {upd['intermediate']} of them intermediate frames)"
        )
    print("  RMP refreshes: " + format_rmp_counts(s["rmp"]))
    for problem in stats.pose_graph_problems:
        print(f"dream-bt replay: warning: {args.posegraph}: {problem}", file=sys.stderr)
    if args.json is not None:
        _write_json(args.json, result)
    if args.snapshot is not None:
        stats.memory.save(args.snapshot)
    return 0


def format_rmp_counts(rmp: dict[str, dict[str, float]]) -> str:
    """'global 1 (0.85 s), regional 0 (0.00 s), local 2 (0.04 s)'."""
    return ", ".join(f"{name} {int(v['count'])} ({v['seconds']:.2f} s)" for name, v in rmp.items())


def _write_json(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def main(argv: Sequence[str] | None = None) -> int:
    """`python -m memory.replay ...` (the same as `dream-bt replay ...`)."""
    parser = argparse.ArgumentParser(prog="dream-bt replay", description=__doc__.splitlines()[0])
    add_replay_arguments(parser)
    return run_replay(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
