"""Adding frames builds voxels where the depth says; removal follows Eq. (1)-(2)."""

from __future__ import annotations

import numpy as np
import pytest

from memory.spatial_memory import SpatialMemory
from tests.memory.conftest import BLUE, RED, K, add, camera_at, image, small_config, wall_depth

BOX = (slice(16, 32), slice(24, 40))


def test_a_wall_becomes_one_layer_of_voxels_at_its_depth(encoder) -> None:
    mem = SpatialMemory(small_config())
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=1.5)
    pos = mem.voxels.positions()
    assert len(mem) > 50
    assert np.allclose(pos[:, 2], 2.0, atol=1e-5)  # the mean point of each voxel lies on the wall
    assert np.all(np.floor(mem.voxels.centres()[:, 2] / 0.05) == np.floor(2.0 / 0.05))
    assert mem.voxels.counts().sum() == pytest.approx(48 * 64)
    assert np.all(mem.last_seen() == 1.5) and np.all(mem.voxels.image_ids() == 0)


def test_the_pose_puts_the_voxels_in_the_world(encoder) -> None:
    mem = SpatialMemory(small_config())
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(1.0, -0.5, 0.3), t=0.0)
    pos = mem.voxels.positions()
    assert np.allclose(pos[:, 2], 2.3, atol=1e-5)
    centre = pos.mean(axis=0)
    assert centre[0] == pytest.approx(1.0 + (31.5 - 32) / 60 * 2.0, abs=0.02)
    assert centre[1] == pytest.approx(-0.5 + (23.5 - 24) / 60 * 2.0, abs=0.02)


def test_features_are_count_weighted_means(encoder) -> None:
    mem = SpatialMemory(small_config(feature_dtype="float32"))
    red, blue = encoder.colour_feature(RED), encoder.colour_feature(BLUE)
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=0.0)
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=1.0)
    add(mem, encoder, image(BLUE), wall_depth(2.0), camera_at(), t=2.0)
    feats = mem.voxels.features()
    expected = (2 * red + blue) / 3  # each frame gives every voxel the same number of points
    assert np.allclose(feats, expected[None, :], atol=1e-4)
    assert np.all(mem.voxels.image_ids() == 2)


def test_best_voxels_rank_by_inner_product(encoder) -> None:
    mem = SpatialMemory(small_config())
    add(mem, encoder, image(RED, BOX, BLUE), wall_depth(2.0), camera_at(), t=0.0)
    hits = mem.best_voxels(encoder.colour_feature(BLUE), k=5)
    assert hits.scores.shape == (5,) and np.all(np.diff(hits.scores) <= 1e-6)
    assert hits.scores[0] > 0.9
    # the blue rectangle spans columns 24..39 → x in [-0.27, 0.27] m at 2 m
    assert np.all(np.abs(hits.positions[:, 0]) < 0.3)
    assert np.all(hits.image_ids == 0)
    assert mem.best_voxels(encoder.colour_feature(RED), k=1).scores[0] > 0.9


def test_a_moved_object_disappears_and_the_occluded_wall_stays(encoder) -> None:
    mem = SpatialMemory(small_config())
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=0.0)
    wall = len(mem)
    add(mem, encoder, image(RED, BOX, BLUE), wall_depth(2.0, BOX, 1.0), camera_at(), t=1.0)
    box_slots, _ = mem.points_in_box((-1, -1, 0.9), (1, 1, 1.1))
    assert box_slots.size > 0
    wall_slots, _ = mem.points_in_box((-2, -2, 1.9), (2, 2, 2.1))
    assert wall_slots.size == wall  # the wall behind the box is occluded, not removed
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=2.0)  # the box is gone
    assert mem.points_in_box((-1, -1, 0.9), (1, 1, 1.1))[0].size == 0
    assert len(mem) == wall


def test_removal_follows_eq_2_around_epsilon() -> None:
    cfg = small_config(removal_epsilon=-0.05)
    mem = SpatialMemory(cfg)
    # voxels on the optical axis at several depths, built directly
    pts = np.array([[0.0, 0.0, z] for z in (0.5, 1.90, 1.97, 2.5, 3.5)], np.float32) + 0.001
    from memory.voxel_map import aggregate_frame

    mem.voxels.merge(aggregate_frame(pts, None, None, cfg.voxel_size), 0, False, 0.0)
    depth = wall_depth(2.0)
    slots = mem.voxels.removal_slots(depth, K, camera_at(), cfg.max_depth, cfg.removal_epsilon)
    removed_z = sorted(float(z) for z in mem.voxels.positions(slots)[:, 2])
    # removed: 0 < d < min(3, 2.0 - 0.05); kept: 1.97 (within ε of the surface), 2.5 (behind), 3.5 (too far)
    assert removed_z == pytest.approx([0.501, 1.901], abs=1e-4)
    # no measurement removes nothing; beyond 3 m the limit is 3 m
    assert mem.voxels.removal_slots(np.zeros_like(depth), K, camera_at(), 3.0, -0.05).size == 0
    far = mem.voxels.removal_slots(wall_depth(5.0), K, camera_at(), 3.0, -0.05)
    assert sorted(float(z) for z in mem.voxels.positions(far)[:, 2]) == pytest.approx([0.501, 1.901, 1.971, 2.501])


def test_voxels_outside_the_image_or_behind_the_camera_stay(encoder) -> None:
    mem = SpatialMemory(small_config())
    add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=0.0)
    n = len(mem)
    # looking the other way (rotated 180° about y) at a near wall: nothing of the first wall is in view
    back = camera_at()
    back[:3, :3] = np.diag([-1.0, 1.0, -1.0])
    add(mem, encoder, image(BLUE), wall_depth(0.5), back, t=1.0)
    assert mem.points_in_box((-2, -2, 1.9), (2, 2, 2.1))[0].size == n


def test_bad_frames_are_rejected(encoder) -> None:
    mem = SpatialMemory(small_config())
    with pytest.raises(ValueError, match="colour must be"):
        mem.add_frame(np.zeros((10, 10, 3), np.uint8), wall_depth(), K, camera_at(), 0.0)
    with pytest.raises(ValueError, match="pose"):
        mem.add_frame(image(RED), wall_depth(), K, np.eye(3), 0.0)
    wrong = __import__("memory.features", fromlist=["RandomColourProjection"]).RandomColourProjection(dim=8, patch=8)
    with pytest.raises(ValueError, match="feature_dim"):
        mem.add_frame(image(RED), wall_depth(), K, camera_at(), 0.0, wrong.encode_image(image(RED)))
