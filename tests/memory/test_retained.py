"""The floor plan a global reset keeps: geometry last seen by pruned observations stays on the 2D maps.

Keyframe-guided pruning bounds the stored history, and loop-aware global reintegration rebuilds the voxels from
that history alone. Without a record, the floor seen by pruned keyframes would turn unknown again at every large
loop closure, and exploration would reopen frontiers it had closed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from memory.config import MemoryConfig
from memory.features import RandomColourProjection
from memory.rmp import RmpBranch
from memory.spatial_memory import SpatialMemory
from memory.synthetic import Box, RoomRenderer, look_at

FLOOR = Box((-2.0, -2.0, -0.05), (12.0, 4.0, 0.05), (120, 120, 120))
CRATE = Box((0.4, -0.2, 0.0), (0.4, 0.4, 0.5), (220, 20, 20))
K = np.array([[80.0, 0, 40], [0, 80.0, 30], [0, 0, 1]])
ENCODER = RandomColourProjection(dim=32, patch=8, seed=1)
FIRST_PLACE = np.array([0.6, 0.0, 0.0])  # the crate
SECOND_PLACE = np.array([8.0, 0.0, 0.0])  # 8 m away: no frame sees both


def _config() -> MemoryConfig:
    # two keyframes and three observations at most: the third keyframe prunes the first place's
    return MemoryConfig(feature_dim=32, depth_stride=1, floor_height=0.0, map_cell_size=0.1, l_k=2, l_mc=3, w_rt=1)


def _look(mem: SpatialMemory, boxes: list[Box], at: np.ndarray, t: float) -> int:
    pose = look_at(at + np.array([-1.5, 0.0, 1.5]), at)
    rgb, depth = RoomRenderer(boxes).render(K, pose, (60, 80))
    return mem.add_frame(rgb, depth, K, pose, t, ENCODER.encode_image(rgb), True).obs_id


def _cell(mem: SpatialMemory, point: np.ndarray) -> tuple[int, int]:
    g = mem.grid_maps()
    i, j = g.to_cell(point[None])[0]
    return int(i), int(j)


def _reset(mem: SpatialMemory, dx: float) -> None:
    """A large loop closure: every stored keyframe moves by `dx` along x."""
    poses = {}
    for o in mem.observations:
        pose = o.pose.copy()
        pose[0, 3] += dx
        poses[o.obs_id] = pose
    assert mem.apply_pose_graph_update(poses).branch == RmpBranch.GLOBAL


def _memory_that_moved_on() -> SpatialMemory:
    """Two looks at the crate (pruned later), then three at the second place."""
    mem = SpatialMemory(_config())
    for t in (0.0, 1.0):
        _look(mem, [FLOOR, CRATE], FIRST_PLACE, t)
    for t in (10.0, 11.0, 12.0):
        _look(mem, [FLOOR, CRATE], SECOND_PLACE, t)
    assert all(o.timestamp >= 10.0 for o in mem.observations)  # the crate's frames are pruned
    return mem


def test_a_global_reset_keeps_the_floor_that_pruned_keyframes_saw() -> None:
    mem = _memory_that_moved_on()
    crate = _cell(mem, FIRST_PLACE)
    assert mem.grid_maps().obstacle[crate]  # the pruned frames' voxels are still in the map before any reset
    _reset(mem, dx=0.3)
    g = mem.grid_maps()
    crate = _cell(mem, FIRST_PLACE)
    assert g.obstacle[crate] and not g.unknown[crate]  # kept on the floor plan where it was integrated
    floor_near_crate = _cell(mem, np.array([0.0, 0.5, 0.0]))
    assert g.navigable[floor_near_crate]
    # geometry only: the voxels (what the localizer searches) hold the second place alone, and V_S is NaN there
    assert mem.points_in_box((-1, -1, -1), (2, 1, 1))[0].size == 0
    assert np.isnan(mem.semantic_map(ENCODER.colour_feature((220, 20, 20)))[crate])
    # the last-seen map still says when that place was seen (before the second place)
    assert mem.last_seen_map()[crate] <= 1.0


def test_what_the_memory_sees_again_replaces_the_record() -> None:
    mem = _memory_that_moved_on()
    _reset(mem, dx=0.3)
    _look(mem, [FLOOR], FIRST_PLACE, 20.0)  # the crate has gone
    crate = _cell(mem, FIRST_PLACE)
    g = mem.grid_maps()
    assert g.navigable[crate] and not g.obstacle[crate]
    assert mem.last_seen_map()[crate] == 20.0


def test_the_record_stays_bounded_by_the_floor_seen() -> None:
    mem = _memory_that_moved_on()
    _reset(mem, dx=0.3)
    kept = len(mem.retained)
    assert kept > 0
    for t in (20.0, 21.0, 22.0):  # back at the first place: its frames supersede the record there
        _look(mem, [FLOOR, CRATE], FIRST_PLACE, t)
    _reset(mem, dx=0.2)
    # the second place's frames are pruned now and retained; the first place's old entries are dropped
    positions = mem.retained.positions
    assert not np.any(np.abs(positions[:, 0] - FIRST_PLACE[0]) < 1.0)
    assert np.any(np.abs(positions[:, 0] - SECOND_PLACE[0]) < 1.0)


def test_a_snapshot_keeps_the_record(tmp_path: Path) -> None:
    mem = _memory_that_moved_on()
    _reset(mem, dx=0.3)
    mem.save(tmp_path / "memory.npz")
    loaded = SpatialMemory.load(tmp_path / "memory.npz")
    assert np.array_equal(loaded.grid_maps().obstacle, mem.grid_maps().obstacle)
    assert loaded.footprint()["retained"] == mem.footprint()["retained"] > 0
