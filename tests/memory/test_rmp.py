"""RMP: the pose-consistency test, each branch with its thresholds, and what each branch does to the memory."""

from __future__ import annotations

import numpy as np
import pytest

from memory.config import MemoryConfig
from memory.rmp import RmpBranch, decide, is_inconsistent
from memory.spatial_memory import SpatialMemory
from tests.memory.conftest import RED, add, camera_at, image, small_config, wall_depth


def shifted(pose: np.ndarray, dx: float = 0.0, yaw_deg: float = 0.0) -> np.ndarray:
    out = pose.copy()
    a = np.radians(yaw_deg)
    rot = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    out[:3, :3] = rot @ pose[:3, :3]
    out[0, 3] += dx
    return out


def test_consistency_thresholds() -> None:
    cfg = MemoryConfig()
    p = np.eye(4)
    assert not is_inconsistent(p, shifted(p, dx=0.099), cfg)
    assert is_inconsistent(p, shifted(p, dx=0.101), cfg)
    assert not is_inconsistent(p, shifted(p, yaw_deg=4.9), cfg)
    assert is_inconsistent(p, shifted(p, yaw_deg=5.1), cfg)


def _decide(n_kf: int, moved: list[int], cfg: MemoryConfig, dx: float = 0.2):
    ids = list(range(n_kf))
    integ = {i: np.eye(4) for i in ids}
    opt = {i: shifted(np.eye(4), dx=dx if i in moved else 0.0) for i in ids}
    return decide(ids, integ, opt, cfg)


def test_global_branch_above_two_thirds() -> None:
    cfg = MemoryConfig()
    d = _decide(60, list(range(41)), cfg)  # 41/60 > 2/3
    assert d.branch == RmpBranch.GLOBAL and d.refresh == list(range(60))
    assert _decide(60, list(range(40)), cfg).branch != RmpBranch.GLOBAL  # 40/60 = 2/3 is not above


def test_regional_branch_needs_a_third_of_the_short_window_and_one_in_the_real_time_window() -> None:
    cfg = MemoryConfig()  # 120 keyframes: K_sm = 70..119, K_rt = 110..119
    moved = list(range(99, 116))  # 17 of the 50 in K_sm (> 1/3), 6 in K_rt
    d = _decide(120, moved, cfg)
    assert d.branch == RmpBranch.REGIONAL
    assert d.refresh == moved
    assert _decide(120, list(range(100, 116)), cfg).branch == RmpBranch.LOCAL  # 16/50 is not above 1/3
    assert _decide(120, list(range(80, 105)), cfg).branch == RmpBranch.NONE  # none in K_rt


def test_local_branch_refreshes_the_real_time_window_only() -> None:
    cfg = MemoryConfig()
    d = _decide(120, [50, 115], cfg)
    assert d.branch == RmpBranch.LOCAL
    assert d.refresh == [115]  # 50 is inconsistent but outside K_rt
    assert d.inconsistent == [50, 115]


def test_nothing_below_the_thresholds_and_disabled_for_dynamem() -> None:
    assert _decide(30, list(range(30)), MemoryConfig(), dx=0.05).branch == RmpBranch.NONE
    assert _decide(30, list(range(30)), MemoryConfig.preset("dynamem")).branch == RmpBranch.DISABLED


def _memory_with_keyframes(encoder, n: int, preset: str = "dream") -> SpatialMemory:
    mem = SpatialMemory(small_config(preset, w_rt=2, w_sm=4))
    for i in range(n):
        add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=float(i), keyframe=True)
    return mem


def test_global_reintegration_rebuilds_the_map_at_the_optimised_poses(encoder) -> None:
    mem = _memory_with_keyframes(encoder, 3)
    before = mem.voxels.positions().copy()
    report = mem.apply_pose_graph_update({i: camera_at(0.5, 0, 0) for i in range(3)})
    assert report.branch == RmpBranch.GLOBAL and report.n_reintegrated == 3
    after = mem.voxels.positions()
    assert np.isclose(after[:, 0].mean(), before[:, 0].mean() + 0.5, atol=0.01)
    assert mem.voxels.counts().sum() == pytest.approx(3 * 48 * 64)
    assert all(np.allclose(o.pose, camera_at(0.5, 0, 0)) for o in mem.observations)
    # the stored poses are now the integration poses: the same update again changes nothing
    assert mem.apply_pose_graph_update({i: camera_at(0.5, 0, 0) for i in range(3)}).branch == RmpBranch.NONE


def test_global_reintegration_moves_intermediate_frames_with_their_keyframe(encoder) -> None:
    mem = SpatialMemory(small_config(w_rt=2, w_sm=4))
    add(mem, encoder, image(RED), wall_depth(1.0), camera_at(0, 0, 8.0), t=0.0)  # before any keyframe: no reference
    for i in range(1, 4):
        add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=float(i), keyframe=True)
    add(mem, encoder, image(RED), wall_depth(1.0), camera_at(0, 0, 5.0), t=10.0)  # attached to keyframe 3
    wall = mem.points_in_box((-2, -2, 5.9), (2, 2, 6.1))[1]
    report = mem.apply_pose_graph_update({i: camera_at(0.3, 0, 0) for i in range(1, 4)})
    assert report.branch == RmpBranch.GLOBAL and report.n_reintegrated == 4 and report.n_intermediate == 1
    moved = mem.points_in_box((-2, -2, 5.9), (2, 2, 6.1))[1]
    assert moved.shape == wall.shape and np.isclose(moved[:, 0].mean(), wall[:, 0].mean() + 0.3, atol=0.01)
    assert np.allclose(mem.get_image(4).pose, camera_at(0.3, 0, 5.0))
    assert mem.points_in_box((-2, -2, 8.9), (2, 2, 9.1))[0].size == 0  # its pose cannot be rebuilt: forgotten


def test_local_refresh_moves_only_the_refreshed_keyframe(encoder) -> None:
    mem = SpatialMemory(small_config(w_rt=1, w_sm=4))
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=0.0, keyframe=True)
    for i in range(1, 4):  # keyframes at x = 0, 3, 6, 9 m: disjoint walls
        add(mem, encoder, image(RED), wall_depth(2.0), camera_at(3.0 * i), t=float(i), keyframe=True)
    n = len(mem)
    report = mem.apply_pose_graph_update({3: camera_at(9.0, 0.0, 1.0)})  # the newest keyframe, 1 m back
    assert report.branch == RmpBranch.LOCAL and report.decision.refresh == [3]
    assert len(mem) == n
    assert mem.points_in_box((8, -2, 2.9), (11, 2, 3.1))[0].size > 0  # now at z = 3
    assert mem.points_in_box((8, -2, 1.9), (11, 2, 2.1))[0].size == 0
    assert mem.points_in_box((-2, -2, 1.9), (2, 2, 2.1))[0].size > 0  # the others stay
    assert np.allclose(mem.observations.get(3).pose, camera_at(9.0, 0.0, 1.0))  # type: ignore[union-attr]
    assert np.allclose(mem.observations.get(0).pose, camera_at())  # type: ignore[union-attr]


def test_regional_refresh_keeps_shared_voxels_of_other_frames(encoder) -> None:
    mem = SpatialMemory(small_config(w_rt=2, w_sm=3))
    for i in range(3):
        add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=float(i), keyframe=True)
    # two of the last three keyframes were 0.4 m off: 2/3 > 1/3 and both in K_rt, but 2/3 of all is not > 2/3
    report = mem.apply_pose_graph_update({1: camera_at(0.4), 2: camera_at(0.4)})
    assert report.branch == RmpBranch.REGIONAL and report.n_reintegrated == 2
    only0 = SpatialMemory(small_config())
    add(only0, encoder, image(RED), wall_depth(2.0), camera_at(), t=0.0, keyframe=True)
    lo, hi = (-2, -2, 1.9), (-0.7, 2, 2.1)  # the shifted frames start at x = 0.4 - 1.07
    left, _ = mem.points_in_box(lo, hi)
    left0, _ = only0.points_in_box(lo, hi)
    assert left.size == left0.size > 0
    assert np.allclose(np.sort(mem.voxels.counts(left)), np.sort(only0.voxels.counts(left0)))  # keyframe 0's own
    assert mem.voxels.counts().sum() == pytest.approx(3 * 48 * 64)
    assert mem.points_in_box((1.2, -2, 1.9), (1.6, 2, 2.1))[0].size > 0  # the shifted frames reach x = 1.47


def test_dynamem_records_poses_but_leaves_the_memory(encoder) -> None:
    mem = _memory_with_keyframes(encoder, 3, preset="dynamem")
    before = mem.voxels.positions().copy()
    report = mem.apply_pose_graph_update({i: camera_at(0.5) for i in range(3)})
    assert report.branch == RmpBranch.DISABLED
    assert np.allclose(mem.voxels.positions(), before)
    assert np.allclose(mem.get_image(0).pose, camera_at(0.5))
