"""The observation store: what each observation keeps, and the l_mc / l_k bounds."""

from __future__ import annotations

import numpy as np

from memory.spatial_memory import SpatialMemory
from tests.memory.conftest import BLUE, RED, add, camera_at, image, small_config, wall_depth


def fill(mem: SpatialMemory, encoder, n: int, keyframe_every: int) -> None:
    for i in range(n):
        add(mem, encoder, image(RED), wall_depth(2.0), camera_at(), t=float(i), keyframe=i % keyframe_every == 0)


def test_every_frame_is_stored_with_pose_time_flag_and_intrinsics(encoder) -> None:
    mem = SpatialMemory(small_config())
    add(mem, encoder, image(BLUE), wall_depth(1.5), camera_at(0.2), t=3.0, keyframe=True)
    view = mem.get_image(0)
    assert view.timestamp == 3.0 and view.is_keyframe
    assert np.allclose(view.pose, camera_at(0.2))
    assert view.intrinsics[0, 0] == 60.0
    assert view.color is not None and np.abs(view.color.astype(int) - BLUE).max() < 8  # JPEG
    assert view.depth is not None and np.allclose(view.depth, 1.5, atol=1e-3)


def test_features_only_for_keyframes_and_the_last_w_rt(encoder) -> None:
    mem = SpatialMemory(small_config(w_rt=3))
    fill(mem, encoder, 12, keyframe_every=5)  # keyframes 0, 5, 10
    with_features = [o.obs_id for o in mem.observations if o.features is not None]
    assert with_features == [0, 5, 9, 10, 11]
    with_colour = [o.obs_id for o in mem.observations if o.color_jpeg is not None]
    assert with_colour == [0, 5, 9, 10, 11]
    with_depth = [o.obs_id for o in mem.observations if o.depth_png is not None]
    assert with_depth == list(range(12))  # every stored frame keeps its strided depth, for RMP to rebuild it
    assert all(o.pose.shape == (4, 4) and o.intrinsics.shape == (3, 3) for o in mem.observations)
    assert len(mem.observations) == 12
    inter = mem.observations.get(3)
    assert inter is not None and inter.reference == 0 and inter.relative is not None
    without = SpatialMemory(small_config(w_rt=3, retain_old_depth=False))
    fill(without, encoder, 12, keyframe_every=5)
    assert [o.obs_id for o in without.observations if o.depth_png is not None] == [0, 5, 9, 10, 11]


def test_dynamem_keeps_everything(encoder) -> None:
    mem = SpatialMemory(small_config("dynamem", w_rt=3, l_mc=5, l_k=2))
    fill(mem, encoder, 12, keyframe_every=5)
    assert len(mem.observations) == 12
    assert all(o.features is not None and o.color_jpeg is not None for o in mem.observations)


def test_history_is_bounded_non_keyframes_first(encoder) -> None:
    mem = SpatialMemory(small_config(w_rt=2, l_mc=8, l_k=3))
    fill(mem, encoder, 20, keyframe_every=4)  # keyframes 0, 4, 8, 12, 16
    ids = [o.obs_id for o in mem.observations]
    kfs = [o.obs_id for o in mem.observations if o.is_keyframe]
    assert len(ids) == 8
    assert kfs == [8, 12, 16]  # at most l_k, the oldest went first
    assert ids == [8, 12, 14, 15, 16, 17, 18, 19]  # older non-keyframes went before any kept keyframe


def test_latest_image_falls_back_to_the_last_keyframe(encoder) -> None:
    mem = SpatialMemory(small_config(w_rt=2))
    fill(mem, encoder, 6, keyframe_every=100)  # only frame 0 is a keyframe
    slots = mem.voxels.slots[:3]
    assert np.all(mem.voxels.image_ids(slots) == 5)
    assert np.all(mem.latest_image_ids(slots) == 5)
    add(mem, encoder, image(RED), wall_depth(1.0), camera_at(), t=9.0)  # the wall is now hidden
    add(mem, encoder, image(RED), wall_depth(1.0), camera_at(), t=10.0)
    add(mem, encoder, image(RED), wall_depth(1.0), camera_at(), t=11.0)
    wall, _ = mem.points_in_box((-2, -2, 1.9), (2, 2, 2.1))
    assert np.all(mem.voxels.image_ids(wall) == 5)  # frame 5 dropped its colour
    assert np.all(mem.latest_image_ids(wall) == 0)


def test_footprint_counts_what_is_kept(encoder) -> None:
    dream = SpatialMemory(small_config(w_rt=2))
    dyn = SpatialMemory(small_config("dynamem"))
    for mem in (dream, dyn):
        fill(mem, encoder, 20, keyframe_every=10)
    parts_dream, parts_dyn = dream.footprint(), dyn.footprint()
    assert parts_dyn["features"] == 20 * parts_dyn["features"] // 20
    assert parts_dream["features"] * 5 == parts_dyn["features"]  # 2 keyframes + 2 recent of 20
    assert parts_dream["total"] < parts_dyn["total"]
    assert parts_dream["voxels"] == parts_dyn["voxels"]


def test_footprint_counts_removals_scratch_buffers_and_map_caches(encoder) -> None:
    mem = SpatialMemory(small_config(w_rt=2))
    fill(mem, encoder, 4, keyframe_every=2)
    add(mem, encoder, image(RED), wall_depth(2.5), camera_at(), t=9.0)  # sees through the wall at 2 m
    before = mem.footprint()
    assert before["removals"] > 0 and before["workspace"] > 0 and before["maps2d"] == 0
    mem.grid_maps()
    parts = mem.footprint()
    assert parts["maps2d"] > 0
    summed = sum(v for k, v in parts.items() if k not in ("total", "old_depth"))  # old_depth is part of images
    assert parts["total"] == mem.footprint_bytes() == summed
    assert 0 < parts["old_depth"] < parts["images"]  # frames 1 and 3 keep only their strided depth
