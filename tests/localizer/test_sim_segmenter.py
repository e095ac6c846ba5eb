"""The simulated segmenter picks the object in a box prompt, like SAM, with a few pixels of seeded boundary noise."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from memory.localizer.interfaces import ImageView, Segmenter
from memory.localizer.sim_models import RenderedFrames, SimSegmenter, SimSegmenterConfig

H, W = 60, 80
LABELS = {1: "floor", 2: "table", 5: "orange", 6: "tangerine", 7: "hot dog"}


def scene(image_id: int = 0) -> tuple[RenderedFrames, ImageView]:
    """A table (2) on the floor (1), an orange (5) on it, and a tangerine (6) touching the orange's right side."""
    inst = np.ones((H, W), np.uint16)
    inst[20:60, 0:80] = 2
    yy, xx = np.mgrid[0:H, 0:W]
    inst[(yy - 30) ** 2 + (xx - 30) ** 2 <= 10**2] = 5
    inst[(yy - 30) ** 2 + (xx - 47) ** 2 <= 7**2] = 6
    frames = RenderedFrames(LABELS)
    frames.add(image_id, inst)
    return frames, ImageView(image_id, np.zeros((H, W, 3), np.uint8), None, np.eye(3), np.eye(4))


def truth(frames: RenderedFrames, view: ImageView, iid: int) -> np.ndarray:
    return frames.get(view.image_id) == iid


def test_a_box_around_the_orange_gives_the_orange_not_the_table_that_fills_more_of_the_box() -> None:
    frames, view = scene()
    seg = SimSegmenter(frames, SimSegmenterConfig(max_boundary_px=0, bleed_probability=0.0))
    box = (14.0, 14.0, 46.0, 46.0)  # the table covers more of it than the orange does
    inst = frames.get(0)[14:46, 14:46]
    assert (inst == 2).sum() > (inst == 5).sum()
    assert isinstance(seg, Segmenter)
    mask = seg.segment(view, box)
    assert mask.shape == (H, W) and mask.dtype == bool
    assert np.array_equal(mask, truth(frames, view, 5))


def test_only_stuff_in_the_box_falls_back_to_the_dominant_instance_and_nothing_gives_an_empty_mask() -> None:
    frames, _ = scene()
    seg = SimSegmenter(frames, SimSegmenterConfig(max_boundary_px=0, bleed_probability=0.0))
    assert seg.target_instance(frames.get(0), (60.0, 40.0, 80.0, 60.0)) == 2  # table only
    empty = RenderedFrames(LABELS)
    empty.add(1, np.zeros((H, W), np.uint16))
    blank = ImageView(1, np.zeros((H, W, 3), np.uint8), None, np.eye(3), np.eye(4))
    assert not SimSegmenter(empty).segment(blank, (0.0, 0.0, 20.0, 20.0)).any()


def test_stuff_defaults_to_floor_wall_and_furniture_words_and_can_be_given_as_ids() -> None:
    frames, _ = scene()
    assert SimSegmenter(frames).stuff_ids == {1, 2}
    assert SimSegmenter(frames, stuff_ids=[1]).stuff_ids == {1}


def test_the_boundary_is_eroded_or_dilated_by_at_most_two_pixels_and_sometimes_bleeds_onto_the_neighbour() -> None:
    frames, view = scene()
    orange = truth(frames, view, 5)
    box = (18.0, 18.0, 43.0, 43.0)
    seg = SimSegmenter(frames, seed=3)
    kernel = np.ones((3, 3), np.uint8)
    outer = cv2.dilate(orange.astype(np.uint8), kernel, iterations=2).astype(bool)
    inner = cv2.erode(orange.astype(np.uint8), kernel, iterations=2).astype(bool)
    sizes, bled = set(), 0
    for image_id in range(200):
        frames.add(image_id, frames.get(0))
        v = ImageView(image_id, view.rgb, None, view.intrinsics, view.pose)
        mask = seg.segment(v, box)
        tangerine = mask & truth(frames, v, 6) & ~outer  # beyond what a dilation reaches
        if tangerine.any():
            bled += 1
            mask = mask & ~tangerine
        assert not (mask & ~outer).any()  # never more than 2 px beyond the orange
        assert (inner & ~mask).sum() == 0  # and never more than 2 px into it
        sizes.add(int(mask.sum()))
    assert len(sizes) >= 4  # eroded, exact and dilated masks all occur
    assert 1 <= bled <= 30  # the neighbour bleeds in now and then (5 %), not always


def test_the_mask_is_deterministic_by_seed_image_and_box() -> None:
    frames, view = scene()
    box = (18.0, 18.0, 43.0, 43.0)
    a = SimSegmenter(frames, seed=1).segment(view, box)
    assert np.array_equal(a, SimSegmenter(frames, seed=1).segment(view, box))
    others = [SimSegmenter(frames, seed=s).segment(view, box) for s in range(2, 12)]
    assert any(not np.array_equal(a, o) for o in others)


def test_the_config_rejects_nonsense() -> None:
    with pytest.raises(ValueError):
        SimSegmenterConfig(max_boundary_px=-1)
    with pytest.raises(ValueError):
        SimSegmenterConfig(bleed_probability=1.5)
