"""Replaying slices of the real redkitchen-300 sequence (7-Scenes): geometry and pose-graph correction."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from memory.config import MemoryConfig
from memory.logformat import LogReader, PoseGraphUpdate, write_intrinsics, write_pose_graph
from memory.replay import replay

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def kitchen(shared_dir: Path) -> Path:
    root = shared_dir / "data" / "redkitchen-300"
    if not root.is_dir():
        pytest.fail(f"{root} is missing: the shared test data should hold redkitchen-300")
    return root


def own_voxel_keys(root: Path, index: int, stride: int = 3) -> set[tuple[int, int, int]]:
    """The voxels of one frame computed independently of the memory's code (np.loadtxt, SVD, floor)."""
    import cv2

    frames = root / "frames"
    k = np.loadtxt(root / "camera-intrinsics.txt")
    pose = np.loadtxt(frames / f"frame-{index:06d}.pose.txt")
    u, _, vt = np.linalg.svd(pose[:3, :3])
    rot = u @ vt
    raw = cv2.imread(str(frames / f"frame-{index:06d}.depth.png"), cv2.IMREAD_UNCHANGED)[::stride, ::stride]
    rows, cols = np.mgrid[0:480:stride, 0:640:stride]
    z = raw.astype(np.float64) / 1000.0
    ok = (raw > 0) & (raw < 65535) & (z < 3.0)
    cam = np.stack([(cols[ok] - k[0, 2]) / k[0, 0] * z[ok], (rows[ok] - k[1, 2]) / k[1, 1] * z[ok], z[ok]], 1)
    world = cam @ rot.T + pose[:3, 3]
    return set(map(tuple, np.floor(world / 0.05).astype(int)))


def memory_keys(memory) -> set[tuple[int, int, int]]:
    c = memory.voxels.centres()
    return set(map(tuple, np.floor(c / 0.05).astype(int)))


def test_the_kitchen_lies_where_the_poses_put_it(kitchen: Path) -> None:
    log = LogReader(kitchen)
    stats = replay(log, ["dream"], frames=[0, 100, 200, 299], keyframes={0, 100, 200, 299}, progress=False)[0]
    mem = stats.memory
    last = own_voxel_keys(kitchen, 299)
    ours = memory_keys(mem)
    assert len(last & ours) / len(last) > 0.97  # the last frame's surface is in the memory, at the same place
    union = set().union(*(own_voxel_keys(kitchen, i) for i in (0, 100, 200, 299)))
    assert len(ours - union) / len(ours) < 0.03  # and nothing is where no frame put it
    # the voxels in view of the last camera lie on its observed surface or behind it, none in front
    f = log.frame(299)
    from memory.geometry import project

    h, w, d = project(mem.voxels.positions(), log.intrinsics, f.pose)
    inside = (d > 0.3) & (h >= 0) & (h < 480) & (w >= 0) & (w < 640)
    measured = f.depth[h[inside], w[inside]]
    valid = (measured > 0) & (d[inside] < 3.0)
    gap = d[inside][valid] - measured[valid]
    assert np.median(np.abs(gap[gap < 0.1])) < 0.03
    assert np.mean(gap < -0.1) < 0.02


def perturbed_log(kitchen: Path, tmp: Path, frames: list[int]) -> Path:
    """A copy of the log (images linked, not copied) whose poses drift: up to 0.3 m and 8° at the end."""
    out = tmp / "drifting"
    (out / "frames").mkdir(parents=True)
    write_intrinsics(out, np.loadtxt(kitchen / "camera-intrinsics.txt"))
    log = LogReader(kitchen)
    for i in range(len(log)):
        for kind in ("color.jpg", "depth.png"):
            os.symlink(log.path(i, kind), out / "frames" / f"frame-{i:06d}.{kind}")
        s = i / (len(log) - 1)
        a = np.radians(8.0 * s)
        drift = np.eye(4)
        drift[:3, :3] = [[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]]
        drift[:3, 3] = [0.3 * s, 0.0, -0.1 * s]
        np.savetxt(out / "frames" / f"frame-{i:06d}.pose.txt", drift @ log.pose(i))
    return out


def jaccard(a: set, b: set) -> float:
    return len(a & b) / len(a | b)


def test_a_pose_graph_correction_restores_the_unperturbed_memory(kitchen: Path, tmp_path: Path) -> None:
    frames = list(range(0, 300, 15))
    truth_log = LogReader(kitchen)
    drift_log = LogReader(perturbed_log(kitchen, tmp_path, frames))
    cfg = [MemoryConfig.preset("dream", feature_dtype="float32")]
    kfs = set(frames)
    truth = replay(truth_log, ["dream"], configs=cfg, frames=frames, keyframes=kfs, progress=False)[0].memory
    drifted = replay(drift_log, ["dream"], configs=cfg, frames=frames, keyframes=kfs, progress=False)[0].memory
    assert jaccard(memory_keys(drifted), memory_keys(truth)) < 0.5  # the drift really is visible

    graph = tmp_path / "graph.jsonl"
    write_pose_graph(graph, [PoseGraphUpdate(frames[-1], {i: truth_log.pose(i) for i in frames})])
    from memory.logformat import read_pose_graph

    stats = replay(drift_log, ["dream"], configs=cfg, frames=frames, pose_graph=read_pose_graph(graph), progress=False)
    corrected = stats[0].memory
    assert stats[0].updates[0]["branch"] == "global" and stats[0].updates[0]["reintegrated"] == len(frames)
    assert jaccard(memory_keys(corrected), memory_keys(truth)) > 0.97
    # the same voxels carry the same features and counts
    tk = truth.voxels.keys(truth.voxels.slots)
    found, slots = corrected.voxels.lookup(tk)
    assert found.mean() > 0.9
    a = truth.voxels.features(truth.voxels.slots[found])
    b = corrected.voxels.features(slots)
    cos = np.sum(a * b, 1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1) + 1e-9)
    assert np.median(cos) > 0.99
    ratio = corrected.voxels.counts(slots) / truth.voxels.counts(truth.voxels.slots[found])
    assert np.median(ratio) == pytest.approx(1.0, abs=0.05)
    assert all(np.allclose(corrected.get_image(i).pose, truth_log.pose(i), atol=1e-6) for i in frames)
