"""The simulated tour as a replay log: what `dream-bt bench memory` replays when no log is given."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from drivers.sim.recording import read_keyframes
from memory.config import MemoryConfig
from memory.logformat import LogReader, read_pose_graph
from memory.replay import replay
from memory.rmp import RmpBranch
from skills.bench.memory import (
    _NoFeatures,
    add_bench_memory_arguments,
    format_rmp,
    relocation_summary,
    rmp_summary,
    run_bench_memory,
)
from skills.bench.tour import TourConfig, TourRecord, record_tour

TWO_TABLES = """
name: two-tables
description: "two tables, the orange on one of them"
size: [6, 5]
start: [3, 1.5, 90]
walls: []
furniture:
  - {name: table_a, type: table, size: [1.0, 0.6, 0.75], pose: [1.2, 4.2, 0]}
  - {name: table_b, type: table, size: [1.0, 0.6, 0.75], pose: [4.8, 4.2, 0]}
objects:
  - {name: orange, shape: sphere, size: [0.075], colour: orange, on: table_a, at: [1.2, 4.2]}
  - {name: cup, shape: cylinder, size: [0.07, 0.09], colour: [225, 215, 195], on: table_b, at: [4.8, 4.2]}
human: {target: orange, mode: after_seen, count: 1, delay_s: 3.0}
"""


def test_a_recorded_tour_reads_back_as_a_replay_log(tmp_path: Path) -> None:
    log_dir = tmp_path / "tour"
    cfg = TourConfig(width=160, height=120, slam_drift=1.0, travel_record_s=0.4, max_viewpoints=2)
    record = record_tour("S1", lambda frames: _NoFeatures(), cfg=cfg, log_dir=log_dir)
    log = LogReader(log_dir)
    assert len(log) == record.n_frames > 10
    frame = log.frame(0)
    assert frame.color.shape == (120, 160, 3) and frame.depth.shape == (120, 160)
    keyframes = read_keyframes(log_dir / "keyframes.txt")
    graph = read_pose_graph(log_dir / "pose-graph.jsonl")
    named = {i for update in graph for i in update.poses}
    assert keyframes and named == keyframes  # every pose-graph node is a keyframe SLAM announced
    true_poses = [json.loads(line) for line in (log_dir / "true-poses.jsonl").read_text().splitlines()]
    assert len(true_poses) == record.n_frames
    assert record.relocations == [] and not record.sim.ground_truth.relocations()  # nobody moves by default


@pytest.fixture(scope="module")
def there_and_back(tmp_path_factory: pytest.TempPathFactory) -> tuple[TourRecord, Path]:
    """A tour of two tables and back, with the human moving the orange once (80 x 60: poses matter, not pixels)."""
    root = tmp_path_factory.mktemp("two-tables")
    scene = root / "two-tables.yaml"
    scene.write_text(TWO_TABLES)
    cfg = TourConfig(width=80, height=60, slam_drift=1.0, travel_record_s=0.4, return_pass=True, relocations=1)
    record = record_tour(str(scene), lambda frames: _NoFeatures(), cfg=cfg, log_dir=root / "log")
    return record, root / "log"


def test_the_return_pass_sees_the_old_place_empty(there_and_back: tuple[TourRecord, Path]) -> None:
    record, _ = there_and_back
    assert [v.support for v in record.viewpoints] == ["table_a", "table_b"]
    (check,) = record.relocations
    assert check.relocation.name == "orange" and check.relocation.from_support == "table_a"
    # the memory held the orange when the human took it, and removal cleared its place on the way back
    assert check.voxels_before >= 3
    assert check.voxels_after == 0
    assert check.relocation.to_support == "table_b" and check.voxels_new_place >= 1  # and it saw the new place
    # back at the start, facing as at the beginning: SLAM closed loops on the way
    assert record.sim.slam.loop_closures >= 1


def test_the_log_replays_to_the_same_refreshes_and_the_report_counts_them(
    there_and_back: tuple[TourRecord, Path],
) -> None:
    record, log_dir = there_and_back
    graph = read_pose_graph(log_dir / "pose-graph.jsonl")
    keyframes = read_keyframes(log_dir / "keyframes.txt")
    assert {i for update in graph for i in update.poses} == keyframes
    config = MemoryConfig.preset("dream", feature_dim=16)
    (stats,) = replay(LogReader(log_dir), ["dream"], configs=[config], pose_graph=graph, progress=False)
    # the replay applies the log's updates after the same frames as the recording did: the same refreshes
    refreshes = [u["branch"] for u in stats.updates if u["branch"] != "none"]
    assert refreshes == [r.branch.value for r in record.rmp if r.branch is not RmpBranch.NONE]
    summary = rmp_summary(record.rmp)
    assert [b.value for b in (RmpBranch.GLOBAL, RmpBranch.REGIONAL, RmpBranch.LOCAL, RmpBranch.NONE)] == list(summary)
    assert sum(b["count"] for b in summary.values()) == len(record.rmp)
    (move,) = relocation_summary(record)
    assert move["old_place_voxels_at_move"] == record.relocations[0].voxels_before
    text = format_rmp(summary, [move], len(record.rmp))
    assert "human relocations: 1" in text and "orange table_a ->" in text


def test_the_bench_takes_the_memory_options_and_a_scene() -> None:
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    args = parser.parse_args(["--scene", "S2", "--no-return"])
    assert args.scene == "S2" and args.log_dir is None and args.no_return


def test_a_negative_relocation_count_is_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    assert run_bench_memory(parser.parse_args(["--relocations", "-1"])) == 2
    err = capsys.readouterr().err
    assert "--relocations is -1; expected 0 or more" in err and "Traceback" not in err


def test_a_pose_graph_without_a_log_is_bad_input(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    assert run_bench_memory(parser.parse_args(["--posegraph", str(tmp_path / "g.jsonl")])) == 2
    err = capsys.readouterr().err
    assert "--posegraph needs a LOG_DIR" in err and "Traceback" not in err
