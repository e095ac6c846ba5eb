"""``dream-bt bench memory``: the memory benchmark, on a log of the built-in simulator by default.

With a LOG_DIR it is :mod:`memory.bench` as it stands. Without one, a scripted tour of a simulator scene (S1 by
default, the paper's 8 x 8 m lab) is recorded at 640 x 480 in the replay layout, SLAM's estimated poses and
pose-graph updates included: the tour visits every viewpoint and comes back the same way to the start (SLAM closes
loops on the places it saw, and its odometry slips now and then), and the scene's human relocates its target
once after the robot saw it (`--relocations`). Both memory presets replay that log with SLAM's pose graph
(`pose-graph.jsonl`, passed as `--posegraph`). The recording's own DREAM memory took the same pose-graph updates
after the same frames as they came: the report adds its RMP refreshes per branch with their time, and, from the
simulator's truth (scoring only), how many voxels it holds where the relocated object stood when it was moved and
at the end. The memory room cannot import the simulator, so this glue lives here, where both may be used.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from memory import bench
from memory.features import FeatureMap
from memory.localizer.interfaces import ImageView
from memory.rmp import RmpBranch
from memory.spatial_memory import RmpReport
from skills.bench.tour import OLD_PLACE_MARGIN_M, TourConfig, TourRecord, record_tour

BRANCHES = (RmpBranch.GLOBAL, RmpBranch.REGIONAL, RmpBranch.LOCAL, RmpBranch.NONE)


def add_bench_memory_arguments(parser: argparse.ArgumentParser) -> None:
    """The memory benchmark's options, plus the scene, seed and relocations of the default simulated tour."""
    bench.add_bench_memory_arguments(parser)
    parser.add_argument("--scene", default="S1", help="without LOG_DIR: the scene of the simulated tour (S1)")
    parser.add_argument("--seed", type=int, default=0, help="without LOG_DIR: the simulator's seed")
    parser.add_argument(
        "--relocations", type=int, default=1, help="without LOG_DIR: moves of the scene's human during the tour (1)"
    )


@dataclass
class _NoFeatures:
    """The tour only records images; the memory it builds on the way needs some feature, so a tiny one."""

    dim: int = 4

    def encode_patches(self, view: ImageView) -> FeatureMap:
        return FeatureMap(np.zeros((2, 2, self.dim), dtype=np.float32), view.shape)


def bench_tour_config() -> TourConfig:
    """The tour the benchmark records: 640 x 480, the simulator's full SLAM drift, there and back."""
    return TourConfig(width=640, height=480, slam_drift=1.0, travel_record_s=0.2, return_pass=True)


def rmp_summary(reports: list[RmpReport]) -> dict[str, Any]:
    """Pose-graph updates by RMP branch: how many, and their time (ms: total, median, max)."""
    out: dict[str, Any] = {}
    for branch in BRANCHES:
        ms = [r.seconds * 1000.0 for r in reports if r.branch is branch]
        out[branch.value] = {
            "count": len(ms),
            "ms_total": round(sum(ms), 1),
            "ms_median": round(float(np.median(ms)), 1) if ms else None,
            "ms_max": round(max(ms), 1) if ms else None,
        }
    return out


def relocation_summary(record: TourRecord) -> list[dict[str, Any]]:
    """Each move of the human and the recording memory's voxels at its old place (when it moved, at the end) and
    at its new place (at the end); true places, scoring only."""
    return [
        {
            "object": c.relocation.name,
            "time_s": round(c.relocation.time, 1),
            "from": c.relocation.from_support,
            "to": c.relocation.to_support,
            "old_place_voxels_at_move": c.voxels_before,
            "old_place_voxels_at_end": c.voxels_after,
            "new_place_voxels_at_end": c.voxels_new_place,
        }
        for c in record.relocations
    ]


def format_rmp(rmp: dict[str, Any], moves: list[dict[str, Any]], updates: int) -> str:
    """The RMP and relocation lines of the report."""
    parts = []
    for name, b in rmp.items():
        if not b["count"]:
            parts.append(f"{name} 0")
            continue
        parts.append(
            f"{name} {b['count']}, {b['ms_total']:.0f} ms in all (median {b['ms_median']:.0f}, max {b['ms_max']:.0f})"
        )
    lines = [f"RMP of the recording's memory on SLAM's {updates} pose-graph updates: " + "; ".join(parts)]
    lines.append(f"human relocations: {len(moves)}")
    for m in moves:
        lines.append(
            f"  {m['object']} {m['from']} -> {m['to']} at {m['time_s']:.1f} s: voxels at the old place "
            f"{m['old_place_voxels_at_move']} when it moved, {m['old_place_voxels_at_end']} at the end; "
            f"{m['new_place_voxels_at_end']} at the new place (within {OLD_PLACE_MARGIN_M:.2f} m, true places)"
        )
    return "\n".join(lines)


def run_bench_memory(args: argparse.Namespace) -> int:
    """Record the simulated tour when no log is given, then run the memory benchmark on it."""
    if args.log_dir is not None:
        return bench.run_bench_memory(args)
    if args.relocations < 0:
        print(f"dream-bt bench memory: --relocations is {args.relocations}; expected 0 or more", file=sys.stderr)
        return 2
    if getattr(args, "posegraph", None) is not None:
        print("dream-bt bench memory: --posegraph needs a LOG_DIR; the simulated tour brings its own", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="dream-bt-sim-tour-") as tmp:
        log_dir = Path(tmp) / "tour"
        print(f"recording a simulated tour of {args.scene} at 640 x 480 ...", file=sys.stderr)
        try:
            record = record_tour(
                args.scene,
                lambda frames: _NoFeatures(),
                seed=args.seed,
                cfg=replace(bench_tour_config(), relocations=args.relocations),
                log_dir=log_dir,
            )
        except ValueError as exc:
            print(f"dream-bt bench memory: {exc}", file=sys.stderr)
            return 2
        print(f"recorded {record.n_frames} frames", file=sys.stderr)
        args.log_dir = log_dir
        args.posegraph = log_dir / "pose-graph.jsonl"
        args.log_label = f"simulated tour of {args.scene} (seed {args.seed}, {record.n_frames} frames)"
        code = bench.run_bench_memory(args)
    if code != 0:
        return code
    rmp = rmp_summary(record.rmp)
    moves = relocation_summary(record)
    slam = record.sim.slam
    print(format_rmp(rmp, moves, len(record.rmp)))
    print(
        f"SLAM: {slam.path_m:.1f} m, {len(slam.keyframes)} keyframes, {slam.loop_closures} loop closures, "
        f"{slam.slips} odometry slips ({slam.slip_corrections} caught by local registration)"
    )
    if args.json is not None:
        result = json.loads(args.json.read_text())
        result["tour"] = {
            "rmp_updates": len(record.rmp),
            "rmp": rmp,
            "relocations": moves,
            "slam": {
                "path_m": round(slam.path_m, 1),
                "keyframes": len(slam.keyframes),
                "loop_closures": slam.loop_closures,
                "slips": slam.slips,
                "slips_caught": slam.slip_corrections,
            },
        }
        args.json.write_text(json.dumps(result, indent=1))
    return 0
