"""The simulated models: seeded, honest about what they see, and failing the way real models do."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from localizer_helpers import HashTextEncoder

from memory.localizer import ImageView
from memory.localizer.sim_models import (
    RenderedFrames,
    SimDetector,
    SimImageEncoder,
    SimVerifier,
    SimVerifierConfig,
    normalise_label,
)

LABELS = {1: "floor", 5: "red pepper", 6: "green pepper", 7: "cup"}
H, W = 120, 160


def frame(
    image_id: int, depth_m: float = 1.0, size: int = 14, frames: RenderedFrames | None = None
) -> tuple[ImageView, RenderedFrames]:
    """A floor with a red pepper (size x size px) at `depth_m`, a green pepper and a cup nearby."""
    frames = frames or RenderedFrames(LABELS)
    inst = np.ones((H, W), np.int32)
    inst[50 : 50 + size, 40 : 40 + size] = 5
    inst[50:64, 80:94] = 6
    inst[90:104, 120:134] = 7
    frames.add(image_id, inst)
    depth = np.full((H, W), depth_m, np.float32)
    view = ImageView(image_id, np.zeros((H, W, 3), np.uint8), depth, np.eye(3), np.eye(4))
    return view, frames


@pytest.fixture()
def enc() -> HashTextEncoder:
    return HashTextEncoder(16, alike=[("red pepper", "green pepper")])


def test_labels_are_normalised() -> None:
    assert normalise_label("Table_2") == "table" and normalise_label(" a  Hot_dog ") == "hot dog"


def test_detector_proposes_look_alikes_and_is_seeded(enc: HashTextEncoder) -> None:
    view, frames = frame(3)
    dets = SimDetector(enc, frames, seed=1).detect(view, "red pepper")
    again = SimDetector(enc, frames, seed=1).detect(view, "red pepper")
    assert dets == again
    boxes = {round(d.box[0] / 40) for d in dets}
    assert boxes == {1, 2}  # the red pepper (x 40) and the look-alike green pepper (x 80), not the cup
    assert all(0.0 <= d.score <= 1.0 and d.label == "red pepper" for d in dets)
    other_seed = [SimDetector(enc, frames, seed=s).detect(view, "red pepper") for s in range(2, 6)]
    assert any(d != dets for d in other_seed)
    assert SimDetector(enc, frames).detect(view, "cup")[0].box[0] == pytest.approx(120, abs=3)


def test_misses_and_scores_degrade_with_distance_and_occlusion(enc: HashTextEncoder) -> None:
    def stats(depth_m: float, size: int) -> tuple[float, float]:
        found, scores = 0, []
        frames = RenderedFrames(LABELS)
        det = SimDetector(enc, frames, seed=0)
        for i in range(300):
            view, _ = frame(i, depth_m, size, frames)
            hit = [d for d in det.detect(view, "red pepper") if d.box[0] < 60]
            found += bool(hit)
            scores += [d.score for d in hit]
        return found / 300, float(np.mean(scores))

    near, near_score = stats(1.0, 14)
    far, far_score = stats(3.5, 14)
    hidden, hidden_score = stats(1.0, 5)
    assert near > 0.9 and far < near - 0.1 and hidden < near - 0.1
    assert far_score < near_score and hidden_score < near_score


def test_encoder_majority_label_plus_noise(enc: HashTextEncoder) -> None:
    view, frames = frame(4, size=20)
    clean = SimImageEncoder(enc, frames, patch=10, noise=0.0).encode_patches(view)
    assert clean.grid_shape == (12, 16) and clean.dim == 16
    np.testing.assert_allclose(clean.features[5, 4], enc.encode(["red pepper"])[0], atol=1e-5)
    np.testing.assert_allclose(clean.features[0, 0], enc.encode(["floor"])[0], atol=1e-5)
    a = SimImageEncoder(enc, frames, noise=0.05, seed=2).encode_patches(view).features
    b = SimImageEncoder(enc, frames, noise=0.05, seed=2).encode_patches(view).features
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(np.linalg.norm(a, axis=-1), 1.0, atol=1e-5)
    assert not np.allclose(a, clean.features)


def test_verifier_judges_what_the_box_frames(enc: HashTextEncoder) -> None:
    view, frames = frame(5)
    box = (38.0, 48.0, 56.0, 66.0)  # the red pepper with some floor around it
    exact = SimVerifierConfig(false_accept_floor=0.0, false_accept_peak=0.0, false_reject_rate=0.0)
    ver = SimVerifier(frames, exact, enc)
    yes = ver.verify(view, box, "red pepper")
    no = ver.verify(view, box, "green pepper")
    assert yes.accepted and not yes.malformed and "red pepper" in yes.caption
    assert not no.accepted and "red pepper" in no.caption and no.raw.endswith("Answer: False")
    always = SimVerifierConfig(false_accept_floor=1.0, false_accept_peak=1.0)
    assert SimVerifier(frames, always, enc).verify(view, box, "green pepper").accepted
    rejecting = SimVerifierConfig(false_reject_rate=1.0)
    assert not SimVerifier(frames, rejecting, enc).verify(view, box, "red pepper").accepted
    bad = SimVerifier(frames, SimVerifierConfig(malformed_rate=1.0), enc).verify(view, box, "red pepper")
    assert bad.malformed and not bad.accepted
    with pytest.raises(ValueError, match="false_reject_rate"):
        SimVerifierConfig(false_reject_rate=2.0)
    with pytest.raises(ValueError, match="grow with likeness"):
        SimVerifierConfig(false_accept_floor=0.5, false_accept_peak=0.1)


def test_false_accept_probability_is_the_documented_curve() -> None:
    cfg = SimVerifierConfig(false_accept_floor=0.01, false_accept_peak=0.3, alike_from=0.3, exponent=2.0)
    assert cfg.false_accept_probability(-0.2) == pytest.approx(0.01)
    assert cfg.false_accept_probability(0.3) == pytest.approx(0.01)
    assert cfg.false_accept_probability(0.65) == pytest.approx(0.01 + 0.29 * 0.25)
    assert cfg.false_accept_probability(1.0) == pytest.approx(0.3)
    curve = [cfg.false_accept_probability(x) for x in np.linspace(0.0, 1.0, 21)]
    assert all(b >= a for a, b in itertools.pairwise(curve))


def test_verifier_errs_more_on_look_alikes(enc: HashTextEncoder) -> None:
    """Asked for the green pepper, a box on the red pepper (cosine about 0.8) is accepted far more often than a box
    on the cup asked as the red pepper (unrelated labels)."""
    frames = RenderedFrames(LABELS)
    ver = SimVerifier(frames, SimVerifierConfig(), enc, seed=3)
    alike = unrelated = 0
    n = 600
    for i in range(n):
        view, _ = frame(i, frames=frames)
        alike += ver.verify(view, (38.0, 48.0, 56.0, 66.0), "green pepper").accepted
        unrelated += ver.verify(view, (118.0, 88.0, 136.0, 106.0), "red pepper").accepted
    cfg = SimVerifierConfig()
    for count, (a, b) in ((alike, ("red pepper", "green pepper")), (unrelated, ("cup", "red pepper"))):
        p = cfg.false_accept_probability(float(enc.encode([a])[0] @ enc.encode([b])[0]))
        # within the binomial 99.9 % band around the documented probability
        assert abs(count / n - p) < 3.3 * np.sqrt(p * (1 - p) / n), (a, b, count, p)
    assert alike > 3 * max(unrelated, 1)
    assert SimVerifier(frames, SimVerifierConfig(), None).likeness("red pepper", "green pepper") == 0.0


def test_models_see_only_frames_they_were_given(enc: HashTextEncoder) -> None:
    _, frames = frame(1)
    stranger = ImageView(99, np.zeros((H, W, 3), np.uint8), None, np.eye(3), np.eye(4))
    with pytest.raises(KeyError, match="no rendered frame 99"):
        SimDetector(enc, frames).detect(stranger, "cup")
    frames.forget([1])
    assert frames.ids() == []
