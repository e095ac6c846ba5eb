"""The map-repair experiment (issue 9, 1b): do RMP's branches repair a map built with slipped poses?

The log is replayed there and back (frames 0..N-1, then N-2..0). From position `slip_from` on, every pose slips
by `slip_m` metres and `slip_deg` degrees (a world-frame error, as when odometry jumps); every `keyframe_every`-th
position is a keyframe (a pose-graph node, as RTAB-Map makes one at a fixed detection rate). After the last frame
one pose-graph update gives every keyframe its true pose. Three memories are built side by side, each frame read
and encoded once: the true-pose map (no slip, no update), the slipped map repaired with the default
configuration (the regional branch on redkitchen-300) and the slipped map repaired with global reintegration
forced (`rho_l = 0`). For each repaired map: the share of its voxels within `radius` of a voxel of the true-pose
map, and its voxel count against the true-pose map's, before and after the update, and the update's time.

`dream-bt bench memory LOG_DIR --repair [--json OUT]` runs it (see docs/memory.md).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from memory.config import MemoryConfig
from memory.features import RandomColourProjection
from memory.logformat import LogReader
from memory.spatial_memory import SpatialMemory


@dataclass(frozen=True)
class SlipExperiment:
    """The experiment's parameters (defaults: the issue's numbers on redkitchen-300).

    Attributes:
        frames: the frame numbers of the forward pass (default: all); the return pass reverses them.
        slip_from: the first position (in the there-and-back sequence) whose pose slips.
        slip_m: the slip's translation in metres (along the camera-independent world x).
        slip_deg: the slip's rotation in degrees (about the world axis `slip_axis`).
        slip_axis: the rotation axis (world; redkitchen's up is about -y).
        keyframe_every: every n-th position is a keyframe.
        radius: the distance that counts as "at the same place" (metres).
        feature_dim: feature length of the random colour projection.
    """

    frames: tuple[int, ...] | None = None
    slip_from: int = 346
    slip_m: float = 0.15
    slip_deg: float = 2.0
    slip_axis: tuple[float, float, float] = (0.0, 1.0, 0.0)
    keyframe_every: int = 12
    radius: float = 0.05
    feature_dim: int = 1152


def slip_transform(metres: float, degrees: float, axis: tuple[float, float, float]) -> np.ndarray:
    """The 4x4 world-frame slip: a rotation by `degrees` about `axis`, then `metres` along x."""
    a = np.asarray(axis, np.float64)
    a = a / np.linalg.norm(a)
    theta = np.radians(degrees)
    cross = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    out = np.eye(4)
    out[:3, :3] = np.eye(3) + np.sin(theta) * cross + (1 - np.cos(theta)) * cross @ cross
    out[0, 3] = metres
    return out


def agreement(repaired: SpatialMemory, truth: SpatialMemory, radius: float) -> dict[str, float]:
    """Share of `repaired`'s voxels within `radius` of a voxel of `truth`, and the voxel count ratio."""
    pos = repaired.voxels.positions()
    ref = truth.voxels.positions()
    if pos.shape[0] == 0 or ref.shape[0] == 0:
        return {"within": 0.0, "voxel_ratio": 0.0, "voxels": float(pos.shape[0])}
    dist, _ = cKDTree(ref).query(pos, k=1, distance_upper_bound=radius * 1.0001)
    return {
        "within": round(float(np.mean(dist <= radius)), 4),
        "voxel_ratio": round(pos.shape[0] / ref.shape[0], 4),
        "voxels": float(pos.shape[0]),
    }


def run_slip_experiment(
    log: LogReader,
    exp: SlipExperiment,
    base: MemoryConfig | None = None,
    progress: Callable[[int, int], None] | None = None,
    repairs: tuple[str, ...] = ("regional", "global"),
) -> dict[str, Any]:
    """Run the experiment (see the module docstring) and return its measurements.

    Args:
        log: the log.
        exp: the parameters.
        base: the configuration of the repaired maps (default: the DREAM preset at `exp.feature_dim`); the forced
            global one is the same with `rho_l = 0`.
        progress: called with (position, total) after each frame.
        repairs: which repaired maps to build: "regional" (the default configuration) and/or "global".
    """
    forward = list(exp.frames) if exp.frames is not None else list(log.frame_numbers)
    sequence = forward + forward[::-1][1:]
    cfg = base or MemoryConfig.preset("dream", feature_dim=exp.feature_dim)
    configs = {"truth": cfg, "regional": cfg, "global": dataclasses.replace(cfg, rho_l=0.0)}
    memories = {name: SpatialMemory(c) for name, c in configs.items() if name == "truth" or name in repairs}
    enc = RandomColourProjection(dim=cfg.feature_dim)
    slip = slip_transform(exp.slip_m, exp.slip_deg, exp.slip_axis)
    step = 1.0 / 30.0
    true_kf: dict[int, np.ndarray] = {}
    add_ms: dict[str, list[float]] = {name: [] for name in memories}
    for position, index in enumerate(sequence):
        frame = log.frame(index)
        features = enc.encode_image(frame.color)
        is_kf = position % exp.keyframe_every == 0
        if is_kf:
            true_kf[position] = frame.pose
        slipped = slip @ frame.pose if position >= exp.slip_from else frame.pose
        for name, mem in memories.items():
            pose = frame.pose if name == "truth" else slipped
            start = time.perf_counter()
            mem.add_frame(frame.color, frame.depth, log.intrinsics, pose, position * step, features, is_kf, position)
            add_ms[name].append((time.perf_counter() - start) * 1000.0)
        if progress is not None:
            progress(position + 1, len(sequence))
    truth = memories["truth"]
    out: dict[str, Any] = {
        "frames": len(sequence),
        "keyframes": len(true_kf),
        "slipped_keyframes": sum(1 for p in true_kf if p >= exp.slip_from),
        "experiment": dataclasses.asdict(exp) | {"frames": None if exp.frames is None else list(exp.frames)},
        "truth_voxels": len(truth.voxels),
        "add_ms_median": {k: round(float(np.median(v)), 2) for k, v in add_ms.items()},
    }
    for name in repairs:
        mem = memories[name]
        before = agreement(mem, truth, exp.radius)
        report = mem.apply_pose_graph_update(true_kf)
        after = agreement(mem, truth, exp.radius)
        out[name] = {
            "branch": report.branch.value,
            "reintegrated": report.n_reintegrated,
            "intermediate": report.n_intermediate,
            "seconds": round(report.seconds, 3),
            "before": before,
            "after": after,
            "footprint_mb": round(mem.footprint_bytes() / 1e6, 2),
            "old_depth_mb": round(mem.footprint()["old_depth"] / 1e6, 2),
        }
    return out


def format_slip_result(result: dict[str, Any]) -> str:
    """The experiment's table (markdown)."""
    rows = [
        f"there-and-back replay of {result['frames']} frames, {result['keyframes']} keyframes "
        f"({result['slipped_keyframes']} slipped), true-pose map {result['truth_voxels']} voxels",
        "",
        "| repair | branch | observations rebuilt (intermediate) | update (s) | within 5 cm before | after "
        "| voxels vs true before | after |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in ("regional", "global"):
        if name not in result:
            continue
        r = result[name]
        rows.append(
            f"| {name} | {r['branch']} | {r['reintegrated']} ({r['intermediate']}) | {r['seconds']:.2f} "
            f"| {100 * r['before']['within']:.1f} % | {100 * r['after']['within']:.1f} % "
            f"| {100 * (r['before']['voxel_ratio'] - 1):+.1f} % | {100 * (r['after']['voxel_ratio'] - 1):+.1f} % |"
        )
    return "\n".join(rows)
