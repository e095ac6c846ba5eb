"""The bench command runs both presets side by side and prints the README table (a smoke test, not timed)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from memory.bench import add_bench_memory_arguments, run_bench_memory
from memory.synthetic import write_tour_log


def test_bench_prints_the_table_and_writes_json(tmp_path: Path, capsys) -> None:
    log = write_tour_log(tmp_path / "tour", n_frames=24, shape=(60, 80), laps=1.0)
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    out = tmp_path / "bench.json"
    args = parser.parse_args([str(log), "--keyframes", "4", "--json", str(out), "--no-progress"])
    assert run_bench_memory(args) == 0
    text = capsys.readouterr().out
    assert "| dream |" in text and "| dynamem |" in text and "footprint dynamem / dream" in text
    data = json.loads(out.read_text())
    assert data["frames_first_pass"] == 24 and data["frames_replayed"] == 47
    assert data["reintegration"]["branch"] == "global" and data["reintegration"]["ok"]
    dream, dyn = data["presets"]["dream"], data["presets"]["dynamem"]
    assert dream["frames"] == dyn["frames"] == 47
    assert dyn["footprint_mb"]["final"] > dream["footprint_mb"]["final"]
    assert data["ratio"]["final"] > 1


def test_bench_rejects_a_missing_log(tmp_path: Path, capsys) -> None:
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    assert run_bench_memory(parser.parse_args([str(tmp_path / "none"), "--no-progress"])) == 2
    assert "is not a directory" in capsys.readouterr().err


def test_bench_applies_a_pose_graph_and_counts_the_refreshes(tmp_path: Path, capsys) -> None:
    import numpy as np

    from memory.logformat import LogReader, PoseGraphUpdate, write_pose_graph

    log = write_tour_log(tmp_path / "tour", n_frames=12, shape=(60, 80), laps=1.0)
    reader = LogReader(log)
    shift = np.eye(4)
    shift[0, 3] = 0.3
    graph = tmp_path / "graph.jsonl"
    write_pose_graph(graph, [PoseGraphUpdate(8, {i: shift @ reader.pose(i) for i in (0, 4, 8)})])
    parser = argparse.ArgumentParser()
    add_bench_memory_arguments(parser)
    out = tmp_path / "bench.json"
    argv = [str(log), "--keyframes", "3", "--posegraph", str(graph), "--json", str(out), "--no-progress"]
    assert run_bench_memory(parser.parse_args(argv)) == 0
    text = capsys.readouterr().out
    data = json.loads(out.read_text())
    dream, dyn = data["presets"]["dream"], data["presets"]["dynamem"]
    assert dream["rmp"]["global"]["count"] == 1 and dream["rmp"]["global"]["seconds"] > 0
    assert dyn["rmp"]["global"]["count"] == 0  # DynaMem records the poses only
    assert "RMP refreshes (total time)" in text and "global 1 (" in text
