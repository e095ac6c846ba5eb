"""The simulated tour as a replay log: what `dream-bt bench memory` replays when no log is given."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from memory.logformat import LogReader, read_pose_graph
from skills.bench.memory import _NoFeatures, add_bench_memory_arguments
from skills.bench.tour import TourConfig, record_tour


def test_a_recorded_tour_reads_back_as_a_replay_log(tmp_path: Path) -> None:
    log_dir = tmp_path / "tour"
    cfg = TourConfig(width=160, height=120, slam_drift=1.0, travel_record_s=0.4, max_viewpoints=2)
    record = record_tour("S1", lambda frames: _NoFeatures(), cfg=cfg, log_dir=log_dir)
    log = LogReader(log_dir)
    assert len(log) == record.n_frames > 10
    frame = log.frame(0)
    assert frame.color.shape == (120, 160, 3) and frame.depth.shape == (120, 160)
    keyframes = {int(line) for line in (log_dir / "keyframes.txt").read_text().split()}
    graph = read_pose_graph(log_dir / "pose-graph.jsonl")
    named = {i for update in graph for i in update.poses}
    assert keyframes and named == keyframes  # every pose-graph node is a keyframe SLAM announced
    true_poses = [json.loads(line) for line in (log_dir / "true-poses.jsonl").read_text().splitlines()]
    assert len(true_poses) == record.n_frames


def test_the_bench_takes_the_memory_options_and_a_scene() -> None:
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    args = parser.parse_args(["--scene", "S2", "--no-return"])
    assert args.scene == "S2" and args.log_dir is None and args.no_return
