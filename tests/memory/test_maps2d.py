"""2D maps: obstacle / navigable / frontier cells with the 0.2 m ground threshold, V_T, the last-seen map and V_S."""

from __future__ import annotations

import numpy as np
import pytest

from memory.config import MemoryConfig
from memory.features import RandomColourProjection
from memory.spatial_memory import SpatialMemory
from memory.synthetic import Box, RoomRenderer, look_at

FLOOR = Box((-2.0, -2.0, -0.05), (4.0, 4.0, 0.05), (120, 120, 120))
CRATE = Box((0.4, -0.2, 0.0), (0.4, 0.4, 0.5), (220, 20, 20))
LOW = Box((-0.6, -0.2, 0.0), (0.3, 0.3, 0.1), (20, 20, 220))  # 10 cm high: under the ground threshold


def scene_memory(t: float = 0.0) -> tuple[SpatialMemory, RandomColourProjection]:
    enc = RandomColourProjection(dim=32, patch=8, seed=1)
    cfg = MemoryConfig(
        feature_dim=32, depth_stride=1, floor_height=0.0, map_cell_size=0.1, mu_t=5.0, beta_t=1.0, mu_s=0.5
    )
    mem = SpatialMemory(cfg)
    renderer = RoomRenderer([FLOOR, CRATE, LOW])
    k = np.array([[80.0, 0, 40], [0, 80.0, 30], [0, 0, 1]])
    pose = look_at(np.array([-1.5, 0.0, 1.5]), np.array([0.3, 0.0, 0.0]))
    rgb, depth = renderer.render(k, pose, (60, 80))
    mem.add_frame(rgb, depth, k, pose, t, enc.encode_image(rgb), True)
    return mem, enc


def test_obstacles_navigable_and_frontier_cells() -> None:
    mem, _ = scene_memory()
    g = mem.grid_maps()
    crate = g.to_cell(np.array([[0.62, 0.02, 0.0]]))[0]
    low = g.to_cell(np.array([[-0.45, -0.05, 0.0]]))[0]
    floor = g.to_cell(np.array([[-0.2, 0.3, 0.0]]))[0]
    assert g.obstacle[tuple(crate)] and not g.navigable[tuple(crate)]
    assert g.navigable[tuple(low)] and not g.obstacle[tuple(low)]  # 0.1 m < 0.2 m ground threshold
    assert g.navigable[tuple(floor)]
    assert not np.any(g.obstacle & g.navigable)
    assert np.array_equal(g.unknown, ~(g.obstacle | g.navigable))
    assert g.frontier.any() and not np.any(g.frontier & ~g.unknown)
    # every frontier cell touches a navigable cell
    nav = np.pad(g.navigable, 1)
    near = nav[:-2, 1:-1] | nav[2:, 1:-1] | nav[1:-1, :-2] | nav[1:-1, 2:]
    assert np.all(near[g.frontier])
    # behind the crate (seen from x = -1.5) the floor is hidden: unknown, not navigable
    shadow = g.to_cell(np.array([[0.95, 0.0, 0.0]]))[0]
    assert g.unknown[tuple(shadow)]
    assert np.allclose(g.to_world(crate[None])[0, :2], [0.65, 0.05], atol=0.051)


def test_maps_are_cached_until_the_memory_changes() -> None:
    mem, enc = scene_memory()
    first = mem.grid_maps()
    assert mem.grid_maps() is first
    assert mem.grid_maps(cell_size=0.2) is not first
    rgb = np.zeros((60, 80, 3), np.uint8)
    k = np.array([[80.0, 0, 40], [0, 80.0, 30], [0, 0, 1]])
    mem.add_frame(rgb, np.full((60, 80), 1.0, np.float32), k, np.eye(4), 1.0, enc.encode_image(rgb))
    assert mem.grid_maps(cell_size=0.2) is not first


def test_recency_map_grows_with_time_since_seen() -> None:
    mem, _ = scene_memory(t=0.0)
    g = mem.grid_maps()
    v_now = mem.recency_map(now=0.0)
    v_later = mem.recency_map(now=10.0)
    seen = ~np.isnan(v_now)
    assert np.array_equal(seen, ~g.unknown)
    # V_T = σ(β_T (T* − μ_T)) with β_T = 1, μ_T = 5
    assert np.allclose(v_now[seen], 1 / (1 + np.exp(5.0)))
    assert np.allclose(v_later[seen], 1 / (1 + np.exp(-5.0)))


def test_last_seen_map_holds_the_newest_sighting_of_each_cell() -> None:
    # Given the scene seen at t = 0, then the crate's side seen again at t = 7 from another place
    mem, enc = scene_memory(t=0.0)
    renderer = RoomRenderer([FLOOR, CRATE, LOW])
    k = np.array([[80.0, 0, 40], [0, 80.0, 30], [0, 0, 1]])
    pose = look_at(np.array([0.6, -1.6, 1.2]), np.array([0.6, 0.0, 0.2]))
    rgb, depth = renderer.render(k, pose, (60, 80))
    mem.add_frame(rgb, depth, k, pose, 7.0, enc.encode_image(rgb), True)
    # When the last-seen map is read
    last = mem.last_seen_map()
    g = mem.grid_maps()
    # Then each known cell holds 0 or 7, the crate 7, and unknown cells nothing
    seen = ~np.isnan(last)
    assert np.array_equal(seen, ~g.unknown)
    assert set(np.unique(last[seen]).tolist()) <= {0.0, 7.0}
    crate = tuple(g.to_cell(np.array([[0.6, 0.0, 0.0]]))[0])
    assert last[crate] == 7.0
    assert (last[seen] == 0.0).any(), "the far side of the floor was seen only at t = 0"


def test_semantic_map_is_high_where_the_query_matches() -> None:
    mem, enc = scene_memory()
    g = mem.grid_maps()
    v_s = mem.semantic_map(enc.colour_feature((220, 20, 20)))
    crate = tuple(g.to_cell(np.array([[0.6, 0.0, 0.0]]))[0])
    floor = tuple(g.to_cell(np.array([[-0.2, 0.3, 0.0]]))[0])
    assert v_s[crate] > 0.99 and v_s[floor] < 0.1  # σ(20 (S* − 0.5)): S* ≈ 1 on the red crate
    assert np.nanmax(v_s) == pytest.approx(v_s[crate], abs=0.01)
    assert np.isnan(v_s[g.unknown]).all()


def test_floor_height_is_estimated_when_not_given() -> None:
    mem, _ = scene_memory()
    est = SpatialMemory(MemoryConfig(feature_dim=32, depth_stride=1))
    est.voxels = mem.voxels
    assert est.grid_maps().floor_height == pytest.approx(-0.025, abs=0.03)


def test_support_cells_are_the_tops_of_tables_and_counters_not_their_faces() -> None:
    # Given a table top (a slab 0.75 m up, the floor seen under its near edge) and a counter (a solid 0.9 m box: its
    # top, and its face towards the camera), seen from above and to one side
    table = Box((0.0, -0.8, 0.72), (0.6, 0.6, 0.03), (120, 80, 40))
    counter = Box((0.0, 0.2, 0.0), (0.6, 0.6, 0.9), (200, 200, 200))
    enc = RandomColourProjection(dim=32, patch=8, seed=1)
    mem = SpatialMemory(MemoryConfig(feature_dim=32, depth_stride=1, floor_height=0.0, map_cell_size=0.1))
    k = np.array([[80.0, 0, 40], [0, 80.0, 30], [0, 0, 1]])
    pose = look_at(np.array([-1.5, 0.0, 1.5]), np.array([0.3, 0.0, 0.0]))
    rgb, depth = RoomRenderer([FLOOR, table, counter]).render(k, pose, (60, 80))
    mem.add_frame(rgb, depth, k, pose, 0.0, enc.encode_image(rgb), True)
    g = mem.grid_maps()
    assert g.support is not None

    def support_at(x: float, y: float) -> bool:
        i, j = g.to_cell(np.array([[x, y, 0.0]]))[0]
        return bool(g.support[i, j])

    # Then the table's and the counter's tops are support, where objects rest
    assert support_at(0.35, -0.45) and support_at(0.15, 0.55)
    # and the counter's face (voxels from the floor up to its top) and the open floor are not
    assert g.obstacle[tuple(g.to_cell(np.array([[0.05, 0.55, 0.0]]))[0])] and not support_at(0.05, 0.55)
    assert not support_at(-0.5, 0.0)
    assert not np.any(g.support & ~g.obstacle)
