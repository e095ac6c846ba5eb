"""The replay-layout writer: frames, estimated poses, keyframes and pose-graph updates as JSON lines."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from PIL import Image

from drivers.sim import make_sim
from drivers.sim.recording import ReplayWriter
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
    assert len(stems) == 30
    first = tmp_path / "frames" / stems[0]
    depth = np.asarray(Image.open(f"{first}.depth.png"))
    assert depth.dtype == np.uint16 and depth.shape == (48, 64)
    pose = np.loadtxt(f"{first}.pose.txt")
    assert pose.shape == (4, 4)
    keyframes = [int(x) for x in (tmp_path / "keyframes.txt").read_text().split()]
    assert keyframes and all(f"frame-{k:06d}" in stems for k in keyframes)
    lines = (tmp_path / "pose-graph.jsonl").read_text().splitlines()
    for line in lines:
        obj = json.loads(line)
        assert set(obj) == {"frame", "poses"}
        for key, m in obj["poses"].items():
            assert int(key) >= 0 and len(m) == 16
    truth = [json.loads(x) for x in (tmp_path / "true-poses.jsonl").read_text().splitlines()]
    assert len(truth) == 30 and len(truth[0]["pose"]) == 16
