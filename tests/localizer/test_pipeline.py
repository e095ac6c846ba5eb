"""The hybrid localizer's pipeline on a tiny synthetic memory: found, not found, fallback, malformed answers."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from localizer_helpers import HashTextEncoder

from memory.config import MemoryConfig
from memory.features import FeatureMap
from memory.localizer import (
    Detection,
    HybridLocalizer,
    ImageView,
    LocalizationResult,
    LocalizerConfig,
    NotFound,
    Verdict,
    backproject_pixel,
)
from memory.localizer.verifier_client import parse_answer
from memory.spatial_memory import SpatialMemory

H, W, F = 48, 64, 50.0
K = np.array([[F, 0, W / 2], [0, F, H / 2], [0, 0, 1.0]])
TARGET_BOX = (24.0, 16.0, 40.0, 32.0)  # the "cup" patch region in every frame


def _pose(x: float) -> np.ndarray:
    p = np.eye(4)
    p[0, 3] = x
    return p


def build_memory(enc: HashTextEncoder, cup_noise: tuple[float, float] = (0.0, 0.3)) -> SpatialMemory:
    """Two keyframes 6 m apart, each facing a wall 1 m away with a "cup" in the middle of the image.

    The cup of frame 1 is noisier than frame 0's, so retrieval ranks frame 0's image first.
    """
    mem = SpatialMemory(MemoryConfig(feature_dim=enc.dim, feature_dtype="float32", depth_stride=1))
    wall, cup = enc.encode(["wall", "cup"])
    rng = np.random.default_rng(0)
    for i, noise in enumerate(cup_noise):
        grid = np.tile(wall, (H // 8, W // 8, 1)).astype(np.float32)
        c = cup + noise * rng.standard_normal(enc.dim).astype(np.float32)
        grid[2:4, 3:5] = c / np.linalg.norm(c)
        colour = np.full((H, W, 3), 120, np.uint8)
        depth = np.full((H, W), 1.0, np.float32)
        mem.add_frame(colour, depth, K, _pose(6.0 * i), float(i), FeatureMap(grid, (H, W)), is_keyframe=True, obs_id=i)
    return mem


class ScriptedDetector:
    """Returns the cup's box in every image (score 0.6) and a weak box under the threshold."""

    def __init__(self, score: float = 0.6) -> None:
        self.score = score
        self.calls: list[int] = []

    def detect(self, image: ImageView, query: str) -> list[Detection]:
        self.calls.append(image.image_id)
        return [Detection(TARGET_BOX, self.score, query), Detection((0.0, 0.0, 8.0, 8.0), 0.1, query)]


class ScriptedVerifier:
    """Answers with a scripted text per image id (default: accept)."""

    def __init__(self, answers: dict[int, str] | None = None) -> None:
        self.answers = answers or {}
        self.calls: list[int] = []

    def verify(self, image: ImageView, box: tuple[float, float, float, float], query: str) -> Verdict:
        self.calls.append(image.image_id)
        return parse_answer(self.answers.get(image.image_id, f"A {query} on a wall.\nAnswer: True"))


def test_found_returns_position_image_scores_and_caption(hash_encoder: HashTextEncoder) -> None:
    mem = build_memory(hash_encoder)
    loc = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ScriptedVerifier())
    res = loc.localize("cup")
    assert isinstance(res, LocalizationResult) and res.found
    assert res.image_id == 0 and res.images_tried == [0]
    # the box centre (32, 24) back-projects to the camera axis, 1 m ahead of frame 0
    np.testing.assert_allclose(res.position, [-0.01, -0.01, 1.0], atol=0.02)
    assert res.detector_score == pytest.approx(0.6)
    assert res.retrieval_score >= LocalizerConfig().retrieval_threshold
    assert res.caption == "A cup on a wall."
    event = res.to_event()
    assert event["found"] is True and event["image_id"] == 0 and len(event["position"]) == 3
    # the stages are recorded for the ablation
    assert res.trace.best_position is not None and res.trace.first_candidate is not None
    assert [d.score for d in res.trace.trials[0].detections] == [0.6]  # the 0.1 box is under the threshold


def test_absent_object_is_not_found(hash_encoder: HashTextEncoder) -> None:
    mem = build_memory(hash_encoder)
    loc = HybridLocalizer(
        mem, hash_encoder, ScriptedDetector(), ScriptedVerifier(), LocalizerConfig(retrieval_threshold=0.9)
    )
    res = loc.localize("pineapple")
    assert isinstance(res, NotFound) and not res.found
    assert "under 0.9" in res.reason and res.images_tried == []
    assert res.to_event()["found"] is False


def test_rejected_everywhere_is_not_found_after_every_image(hash_encoder: HashTextEncoder) -> None:
    mem = build_memory(hash_encoder)
    ver = ScriptedVerifier({0: "A mug.\nAnswer: False", 1: "A mug.\nAnswer: False"})
    res = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ver).localize("cup")
    assert isinstance(res, NotFound)
    assert res.images_tried == [0, 1] and ver.calls == [0, 1]
    assert "verified" in res.reason


def test_next_best_image_is_tried_when_the_first_candidate_is_rejected(hash_encoder: HashTextEncoder) -> None:
    mem = build_memory(hash_encoder)
    ver = ScriptedVerifier({0: "That is a mug.\nAnswer: False"})
    res = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ver).localize("cup")
    assert isinstance(res, LocalizationResult)
    assert res.images_tried == [0, 1] and res.image_id == 1
    np.testing.assert_allclose(res.position, [5.99, -0.01, 1.0], atol=0.02)
    # without the verifier, the first detection (in image 0) is what retrieval + detector returns
    assert res.trace.first_candidate is not None and res.trace.first_candidate.image_id == 0


def test_max_images_limits_the_fallback(hash_encoder: HashTextEncoder) -> None:
    mem = build_memory(hash_encoder)
    ver = ScriptedVerifier({0: "A mug.\nAnswer: False"})
    res = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ver, LocalizerConfig(max_images=1)).localize("cup")
    assert isinstance(res, NotFound) and res.images_tried == [0]


def test_malformed_answer_counts_as_false_and_is_logged(
    hash_encoder: HashTextEncoder, caplog: pytest.LogCaptureFixture
) -> None:
    mem = build_memory(hash_encoder)
    ver = ScriptedVerifier({0: "Yes, definitely a cup!"})
    with caplog.at_level(logging.WARNING, logger="memory.localizer"):
        res = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ver).localize("cup")
    assert isinstance(res, LocalizationResult) and res.image_id == 1
    first = res.trace.trials[0].candidates[0]
    assert first.verdict is not None and first.verdict.malformed and not first.verdict.accepted
    assert any("malformed" in r.getMessage() and "image 0" in r.getMessage() for r in caplog.records)


def test_without_verifier_the_first_detection_is_taken(hash_encoder: HashTextEncoder) -> None:
    mem = build_memory(hash_encoder)
    res = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), None).localize("cup")
    assert isinstance(res, LocalizationResult) and res.image_id == 0 and res.caption == ""


def test_detections_under_threshold_fall_back_to_not_found(hash_encoder: HashTextEncoder) -> None:
    mem = build_memory(hash_encoder)
    det = ScriptedDetector(score=0.14)
    res = HybridLocalizer(mem, hash_encoder, det, ScriptedVerifier()).localize("cup")
    assert isinstance(res, NotFound) and det.calls == [0, 1]


def test_empty_memory_is_not_found(hash_encoder: HashTextEncoder) -> None:
    mem = SpatialMemory(MemoryConfig(feature_dim=hash_encoder.dim))
    res = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ScriptedVerifier()).localize("cup")
    assert isinstance(res, NotFound) and "empty" in res.reason


def test_backprojection_uses_window_then_box_fallback() -> None:
    depth = np.zeros((H, W), np.float32)
    assert backproject_pixel(depth, K, np.eye(4), 32.5, 24.5, 2, 3.0, None) is None
    depth[20:28, 30:36] = 2.0  # a hole at the centre is filled from the box
    depth[23:26, 31:35] = 0.0
    p = backproject_pixel(depth, K, np.eye(4), 32.5, 24.5, 1, 3.0, (28.0, 18.0, 38.0, 30.0))
    assert p is not None and p[2] == pytest.approx(2.0)
    assert backproject_pixel(None, K, np.eye(4), 1.0, 1.0, 1, 3.0) is None
    assert backproject_pixel(depth, K, np.eye(4), -5.0, 1.0, 1, 3.0) is None


def test_a_small_box_reads_its_own_pixels_and_an_object_beyond_the_depth_range_is_not_localized() -> None:
    # a small object far away (no return: beyond the sensor's range) in front of a nearer table edge
    depth = np.zeros((H, W), np.float32)
    depth[26:, :] = 1.9  # the table edge below the object, 1.9 m away
    box = (31.0, 22.0, 34.0, 26.0)  # 3 x 4 pixels, all beyond the range
    assert backproject_pixel(depth, K, np.eye(4), 32.5, 24.0, 3, 3.0, box) is None  # the window stays in the box
    box = (31.0, 22.0, 34.0, 28.0)  # the box's lower rows hold 6 pixels of the table edge
    p = backproject_pixel(depth, K, np.eye(4), 32.5, 25.0, 3, 3.0, box)
    assert p is not None and p[2] == pytest.approx(1.9)  # without a minimum, the edge's depth is taken
    assert backproject_pixel(depth, K, np.eye(4), 32.5, 25.0, 3, 3.0, box, min_pixels=8) is None
    # a near object of the same size in pixels keeps its position: its own pixels hold the depth
    depth[22:28, 31:34] = 2.5
    p = backproject_pixel(depth, K, np.eye(4), 32.5, 25.0, 3, 3.0, box, min_pixels=8)
    assert p is not None and p[2] == pytest.approx(2.5)


def test_a_target_in_full_view_across_the_room_is_localized_beyond_the_memorys_depth_range(
    hash_encoder: HashTextEncoder,
) -> None:
    # The memory integrates depth up to its 3 m only; the localizer back-projects a box up to the sensor's 6 m, so
    # a frame that shows the cup 4.2 m away (what a look across S1 gives) yields a target to drive to, not another
    # search.
    mem = SpatialMemory(MemoryConfig(feature_dim=hash_encoder.dim, feature_dtype="float32", depth_stride=1))
    wall = hash_encoder.encode(["wall"])[0]
    grid = np.tile(wall, (H // 8, W // 8, 1)).astype(np.float32)
    depth = np.full((H, W), 4.2, np.float32)
    colour = np.full((H, W, 3), 120, np.uint8)
    mem.add_frame(colour, depth, K, np.eye(4), 0.0, FeatureMap(grid, (H, W)), is_keyframe=True, obs_id=0)
    assert mem.config.max_depth == 3.0 and LocalizerConfig().max_depth == 6.0
    found = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ScriptedVerifier()).localize_in_images("cup", [0])
    assert isinstance(found, LocalizationResult) and found.position[2] == pytest.approx(4.2)
    near_only = LocalizerConfig(max_depth=3.0)
    missed = HybridLocalizer(mem, hash_encoder, ScriptedDetector(), ScriptedVerifier(), near_only)
    assert isinstance(missed.localize_in_images("cup", [0]), NotFound)
