"""The replay layout and the pose-graph format: reading, writing, and one-paragraph errors for bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from memory.logformat import (
    LogFormatError,
    LogReader,
    PoseGraphUpdate,
    read_pose_graph,
    write_frame,
    write_intrinsics,
    write_pose_graph,
)
from memory.replay import add_replay_arguments, run_replay
from tests.memory.conftest import K, camera_at


def tiny_log(root: Path, n: int = 3) -> Path:
    write_intrinsics(root, K)
    for i in range(n):
        rgb = np.full((48, 64, 3), 40 * i, np.uint8)
        write_frame(root, i, rgb, np.full((48, 64), 1.0 + 0.5 * i, np.float32), camera_at(0.1 * i))
    return root


def test_written_logs_read_back(tmp_path: Path) -> None:
    log = LogReader(tiny_log(tmp_path / "log"))
    assert len(log) == 3
    assert np.allclose(log.intrinsics, K)
    f = log.frame(2)
    assert f.color.shape == (48, 64, 3) and f.color[0, 0, 0] == 80
    assert np.allclose(f.depth, 2.0)
    assert np.allclose(f.pose, camera_at(0.2))
    assert f.timestamp == pytest.approx(2 / 30)


def test_invalid_depth_reads_as_zero(tmp_path: Path) -> None:
    import cv2

    root = tiny_log(tmp_path / "log", 1)
    raw = np.full((48, 64), 1500, np.uint16)
    raw[0, :10] = 65535
    cv2.imwrite(str(root / "frames" / "frame-000000.depth.png"), raw)
    depth = LogReader(root).frame(0).depth
    assert np.all(depth[0, :10] == 0) and depth[1, 0] == pytest.approx(1.5)


def test_malformed_pose_names_the_file_and_line(tmp_path: Path) -> None:
    root = tiny_log(tmp_path / "log")
    (root / "frames" / "frame-000001.pose.txt").write_text("1 0 0 0\n0 1 0 0\n0 0 x 0\n0 0 0 1\n")
    with pytest.raises(LogFormatError) as err:
        LogReader(root).frame(1)
    msg = str(err.value)
    assert msg.startswith(f"{root / 'frames' / 'frame-000001.pose.txt'}:3: ")
    assert "expected 4 numbers per line" in msg and "\n" not in msg
    (root / "frames" / "frame-000001.pose.txt").write_text("1 0 0 0\n0 1 0 0\n")
    with pytest.raises(LogFormatError, match="has 2 non-empty lines; expected 4 lines"):
        LogReader(root).pose(1)


def test_pose_graph_round_trip_and_errors(tmp_path: Path) -> None:
    path = tmp_path / "graph.jsonl"
    write_pose_graph(
        path, [PoseGraphUpdate(5, {0: camera_at(0.1), 3: camera_at(0.2)}), PoseGraphUpdate(2, {1: np.eye(4)})]
    )
    ups = read_pose_graph(path)
    assert [u.after_frame for u in ups] == [2, 5]
    assert np.allclose(ups[1].poses[3], camera_at(0.2))
    nested = {"after_frame": 1, "poses": {"0": camera_at(0.3).tolist()}}
    path.write_text("# comment\n\n" + json.dumps(nested) + "\n")
    assert np.allclose(read_pose_graph(path)[0].poses[0], camera_at(0.3))
    bad_lines = {
        '{"after_frame": 1, "poses": {"0": [1, 2, 3]}}': "is not 16 numbers",
        '{"after_frame": -1, "poses": {}}': "after_frame is -1",
        '{"poses": {}}': "lacks 'after_frame' or 'poses'",
        '{"after_frame": 1, "poses": {"a": []}}': "is not a frame number",
        "{not json": "is not JSON",
    }
    for line, problem in bad_lines.items():
        path.write_text(json.dumps(nested) + "\n" + line + "\n")
        with pytest.raises(LogFormatError) as err:
            read_pose_graph(path)
        assert str(err.value).startswith(f"{path}:2: ") and problem in str(err.value)
        assert "; expected " in str(err.value)


def _run(argv: list[str]) -> int:
    import argparse

    parser = argparse.ArgumentParser()
    add_replay_arguments(parser)
    return run_replay(parser.parse_args(argv))


def test_replay_reports_bad_input_without_a_traceback(tmp_path: Path, capsys) -> None:
    assert _run([str(tmp_path / "nowhere"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "nowhere: is not a directory; expected a log directory" in err
    assert "Traceback" not in err and err.count("\n") == 1
    root = tiny_log(tmp_path / "log")
    graph = tmp_path / "g.jsonl"
    graph.write_text('{"after_frame": 0, "poses": {"0": [1]}}\n')
    assert _run([str(root), "--posegraph", str(graph), "--no-progress"]) == 2
    assert f"{graph}:1: " in capsys.readouterr().err
    assert _run([str(root), "--every", "0", "--no-progress"]) == 2
    assert "--every is 0" in capsys.readouterr().err


def test_replay_writes_the_measurements(tmp_path: Path, capsys) -> None:
    root = tiny_log(tmp_path / "log")
    out = tmp_path / "out.json"
    snap = tmp_path / "mem.npz"
    assert _run([str(root), "--feature-dim", "32", "--json", str(out), "--snapshot", str(snap), "--no-progress"]) == 0
    data = json.loads(out.read_text())
    assert data["frames"] == 3 and data["preset"] == "dream"
    for key in ("median", "p95", "max", "series"):
        assert key in data["update_ms"]
    assert len(data["update_ms"]["series"]) == 3
    assert data["footprint_mb"]["final"] == data["footprint_mb"]["series"][-1] > 0
    assert data["footprint_mb"]["peak"] >= data["footprint_mb"]["final"]
    assert data["voxels"] > 0 and data["observations"] == 3 and data["keyframes"] >= 1
    assert data["rss_mb"]["final"] > 0
    assert snap.exists()
    assert "dream: 3 frames" in capsys.readouterr().out


def segment_log(root: Path, first: int, n: int) -> Path:
    """A log whose frames are numbered first .. first + n - 1 (a segment of a longer sequence)."""
    write_intrinsics(root, K)
    for i in range(first, first + n):
        rgb = np.full((48, 64, 3), 10 * (i - first), np.uint8)
        write_frame(root, i, rgb, np.full((48, 64), 1.5, np.float32), camera_at(0.1 * (i - first)))
    return root


def test_a_segment_starts_at_its_first_frame(tmp_path: Path, capsys) -> None:
    root = segment_log(tmp_path / "seg", first=120, n=4)
    log = LogReader(root)
    assert (log.first, log.last, len(log)) == (120, 123, 4)
    assert list(log.frame_numbers) == [120, 121, 122, 123]
    assert log.frame(121).timestamp == pytest.approx(121 / 30)
    out = tmp_path / "out.json"
    assert _run([str(root), "--feature-dim", "32", "--json", str(out), "--no-progress"]) == 0
    assert json.loads(out.read_text())["frames"] == 4
    assert _run([str(root), "--feature-dim", "32", "--start", "122", "--json", str(out), "--no-progress"]) == 0
    assert json.loads(out.read_text())["frames"] == 2
    assert _run([str(root), "--start", "5", "--no-progress"]) == 2
    assert "--start is 5; expected a frame number in [120, 123]" in capsys.readouterr().err


def test_replay_reports_pose_graph_names_it_cannot_use(tmp_path: Path, capsys) -> None:
    root = tiny_log(tmp_path / "log", 3)
    graph = tmp_path / "g.jsonl"
    moved = camera_at(0.5)
    write_pose_graph(graph, [PoseGraphUpdate(1, {0: moved, 1: moved, 7: moved}), PoseGraphUpdate(9, {0: moved})])
    out = tmp_path / "out.json"
    argv = [str(root), "--feature-dim", "32", "--posegraph", str(graph), "--json", str(out), "--no-progress"]
    assert _run(argv) == 0
    captured = capsys.readouterr()
    data = json.loads(out.read_text())
    assert any("frame(s) 7 outside the log's frames 0..2" in p for p in data["pose_graph_problems"])
    assert any("after_frame 9 is after the last replayed frame" in p for p in data["pose_graph_problems"])
    assert "warning" in captured.err and "frame(s) 7" in captured.err
    # the usable part was applied and counted: both keyframes moved by 0.5 m, so the global branch
    assert [u["branch"] for u in data["pose_graph_updates"]] == ["global"]
    assert data["rmp"]["global"]["count"] == 1 and data["rmp"]["regional"]["count"] == 0
    assert "RMP refreshes: global 1" in captured.out
