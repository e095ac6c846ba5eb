"""``dream-bt bench memory``: the memory benchmark, on a log of the built-in simulator by default.

With a LOG_DIR it is :mod:`memory.bench` as it stands. Without one, a scripted tour of a simulator scene (S1 by
default, the paper's 8 x 8 m lab) is recorded at 640 x 480 in the replay layout, SLAM's estimated poses and
pose-graph updates included, and both memory presets replay that log. The memory room cannot import the
simulator, so this glue lives here, where both may be used.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from memory import bench
from memory.features import FeatureMap
from memory.localizer.interfaces import ImageView
from skills.bench.tour import TourConfig, record_tour


def add_bench_memory_arguments(parser: argparse.ArgumentParser) -> None:
    """The memory benchmark's options, plus the scene of the default simulated tour."""
    bench.add_bench_memory_arguments(parser)
    parser.add_argument("--scene", default="S1", help="without LOG_DIR: the scene of the simulated tour (S1)")
    parser.add_argument("--seed", type=int, default=0, help="without LOG_DIR: the simulator's seed")


@dataclass
class _NoFeatures:
    """The tour only records images; the memory it builds on the way needs some feature, so a tiny one."""

    dim: int = 4

    def encode_patches(self, view: ImageView) -> FeatureMap:
        return FeatureMap(np.zeros((2, 2, self.dim), dtype=np.float32), view.shape)


def run_bench_memory(args: argparse.Namespace) -> int:
    """Record the simulated tour when no log is given, then run the memory benchmark on it."""
    if args.log_dir is not None:
        return bench.run_bench_memory(args)
    with tempfile.TemporaryDirectory(prefix="dream-bt-sim-tour-") as tmp:
        log_dir = Path(tmp) / "tour"
        print(f"recording a simulated tour of {args.scene} at 640 x 480 ...", file=sys.stderr)
        try:
            record = record_tour(
                args.scene,
                lambda frames: _NoFeatures(),
                seed=args.seed,
                cfg=TourConfig(width=640, height=480, slam_drift=1.0, travel_record_s=0.2),
                log_dir=log_dir,
            )
        except ValueError as exc:
            print(f"dream-bt bench memory: {exc}", file=sys.stderr)
            return 2
        print(f"recorded {record.n_frames} frames", file=sys.stderr)
        args.log_dir = log_dir
        args.log_label = f"simulated tour of {args.scene} (seed {args.seed}, {record.n_frames} frames)"
        return bench.run_bench_memory(args)
