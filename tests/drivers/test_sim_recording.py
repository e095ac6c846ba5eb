"""The replay-layout writer: frames, estimated poses, keyframes and pose-graph updates as JSON lines."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from drivers.sim import make_sim
from drivers.sim.recording import RecordingFormatError, ReplayWriter, read_keyframes
from drivers.sim.scene import HumanSpec


def test_writes_the_replay_layout(tmp_path: Path) -> None:
    sim = make_sim("S1", seed=0, width=64, height=48, human=HumanSpec(mode="never"))
    with ReplayWriter(tmp_path, write_true_poses=True) as w:
        for _ in range(30):
            sim.robot.base.set_velocity(0.4, 0.0, 0.3)
            sim.step(0.2)  # 5 Hz
            f = sim.robot.camera.latest_frame()
            w.add_frame(f, sim.robot.slam.estimate(f.frame_id), sim.ground_truth.camera_pose(f.frame_id))
            w.add_updates(sim.robot.slam.poll_updates())
    k = np.loadtxt(tmp_path / "camera-intrinsics.txt")
    assert k.shape == (3, 3) and k[0, 0] == sim.intrinsics.fx
    stems = sorted(p.name[: len("frame-000000")] for p in (tmp_path / "frames").glob("*.color.png"))
    assert stems == [f"frame-{n:06d}" for n in range(30)]  # numbered without gaps
    first = tmp_path / "frames" / stems[0]
    depth = np.asarray(Image.open(f"{first}.depth.png"))
    assert depth.dtype == np.uint16 and depth.shape == (48, 64)
    pose = np.loadtxt(f"{first}.pose.txt")
    assert pose.shape == (4, 4)
    assert len((tmp_path / "timestamps.txt").read_text().split()) == 30
    keyframes = [int(x) for x in (tmp_path / "keyframes.txt").read_text().split()]
    assert keyframes and all(0 <= k < 30 for k in keyframes)
    lines = [json.loads(x) for x in (tmp_path / "pose-graph.jsonl").read_text().splitlines()]
    named: set[int] = set()
    for obj in lines:
        assert set(obj) == {"after_frame", "poses"}
        for key, m in obj["poses"].items():
            assert 0 <= int(key) <= obj["after_frame"] and len(m) == 16
            named.add(int(key))
    assert set(keyframes) <= named  # every keyframe is a pose-graph node
    truth = [json.loads(x) for x in (tmp_path / "true-poses.jsonl").read_text().splitlines()]
    assert len(truth) == 30 and len(truth[0]["pose"]) == 16


def test_the_memory_reader_reads_it(tmp_path: Path) -> None:
    """The log reads back with the memory's own reader, when that module is present."""
    logformat = pytest.importorskip("memory.logformat")
    sim = make_sim("S1", seed=0, width=64, height=48, human=HumanSpec(mode="never"))
    with ReplayWriter(tmp_path) as w:
        for _ in range(10):
            sim.robot.base.set_velocity(0.4, 0.0, 0.3)
            sim.step(0.2)
            f = sim.robot.camera.latest_frame()
            w.add_frame(f, sim.robot.slam.estimate(f.frame_id))
            w.add_updates(sim.robot.slam.poll_updates())
    if not hasattr(logformat, "LogReader") or not hasattr(logformat, "read_pose_graph"):
        pytest.skip("memory.logformat has no LogReader/read_pose_graph")
    log = logformat.LogReader(tmp_path)
    assert len(log) == 10
    fr = log.frame(3)
    assert np.allclose(fr.pose, np.loadtxt(tmp_path / "frames" / "frame-000003.pose.txt"), atol=1e-6)
    graph = logformat.read_pose_graph(tmp_path / "pose-graph.jsonl")
    assert graph and all(u.after_frame < 10 for u in graph)


def test_keyframes_read_back_and_a_bad_line_names_its_place(tmp_path: Path) -> None:
    good = tmp_path / "keyframes.txt"
    good.write_text("0\n3\n\n7\n")
    assert read_keyframes(good) == {0, 3, 7}
    bad = tmp_path / "bad.txt"
    bad.write_text("0\nthree\n")
    with pytest.raises(RecordingFormatError, match=r"bad.txt:2: 'three' is no frame number; expected an integer"):
        read_keyframes(bad)
    with pytest.raises(RecordingFormatError, match="cannot be read"):
        read_keyframes(tmp_path / "missing.txt")
