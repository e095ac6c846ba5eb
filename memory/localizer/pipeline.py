"""The hybrid localizer (DREAM Sec. III-B.1): a language query becomes a verified 3D target, or "not found".

1. Coarse retrieval: the query's text embedding against every voxel feature; the best voxel must reach
   `retrieval_threshold`; its most recent stored image is fetched.
2. Detection on that image (boxes of confidence `detector_threshold` or more); each box centre is back-projected
   with the image's depth and pose into a 3D candidate.
3. Verification: the verifier sees each candidate (best score first) and answers `Answer: True/False`; the first
   accepted candidate is the target. A malformed answer counts as a rejection and is logged.
4. When no candidate of an image survives, the next-best voxels' images are tried (up to `max_images` distinct
   images) before "not found".

Every stage's output is kept in a `LocalizationTrace`, so that the ablation can score retrieval alone (the best
voxel's position) and retrieval + detector (the first back-projected detection) from the same run.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from memory.localizer.config import LocalizerConfig
from memory.localizer.interfaces import Detection, Detector, ImageView, Segmenter, TextEncoder, Verdict, Verifier
from memory.spatial_memory import SpatialMemory

LOG = logging.getLogger("memory.localizer")


@dataclass(frozen=True)
class Candidate:
    """A detection back-projected to 3D, with the verifier's verdict once asked.

    Attributes:
        image_id: the image it was detected in.
        detection: the box, score and label.
        position: (3,) world point of the box centre (None: no valid depth there).
        verdict: the verifier's verdict (None: not asked).
    """

    image_id: int
    detection: Detection
    position: np.ndarray | None
    verdict: Verdict | None = None


@dataclass
class ImageTrial:
    """What happened on one retrieved image.

    Attributes:
        image_id: the image.
        retrieval_score: the inner product of the voxel that brought it.
        voxel_position: that voxel's position.
        detections: the detections at or above the detector threshold, best first.
        candidates: the candidates handed to the verifier (or, without verifier, the one taken).
    """

    image_id: int
    retrieval_score: float
    voxel_position: np.ndarray
    detections: list[Detection] = field(default_factory=list)
    candidates: list[Candidate] = field(default_factory=list)


@dataclass
class LocalizationTrace:
    """Every stage's output for one query.

    Attributes:
        query: the query text.
        best_score: the best voxel's inner product (None: empty memory).
        best_position: the best voxel's position (retrieval alone answers this).
        best_image_id: the newest stored image that saw the best voxel (-1: none).
        trials: the images tried, in order.
        first_candidate: the first back-projected detection over the tried images (retrieval + detector alone
            answers this).
    """

    query: str
    best_score: float | None = None
    best_position: np.ndarray | None = None
    best_image_id: int = -1
    trials: list[ImageTrial] = field(default_factory=list)
    first_candidate: Candidate | None = None

    @property
    def images_tried(self) -> list[int]:
        """The ids of the images tried, in order."""
        return [t.image_id for t in self.trials]


@dataclass(frozen=True)
class LocalizationResult:
    """A verified target.

    Attributes:
        query: the query text.
        position: (3,) world point (the back-projected box centre).
        image_id: the image the target was found in.
        box: the detection box in that image.
        retrieval_score: inner product of the voxel that brought the image.
        detector_score: the detection's confidence.
        caption: the verifier's caption ("" without a verifier).
        images_tried: every image id tried, in order.
        trace: every stage's output.
    """

    query: str
    position: np.ndarray
    image_id: int
    box: tuple[float, float, float, float]
    retrieval_score: float
    detector_score: float
    caption: str
    images_tried: list[int]
    trace: LocalizationTrace

    found = True

    def to_event(self) -> dict[str, Any]:
        """The result as JSON-able values for the event log."""
        return {
            "query": self.query,
            "found": True,
            "position": [float(v) for v in self.position],
            "image_id": self.image_id,
            "box": [float(v) for v in self.box],
            "retrieval_score": self.retrieval_score,
            "detector_score": self.detector_score,
            "caption": self.caption,
            "images_tried": list(self.images_tried),
        }


@dataclass(frozen=True)
class NotFound:
    """The query is not grounded in the memory: the tree answers by exploring.

    Attributes:
        query: the query text.
        reason: one sentence saying which stage gave up.
        images_tried: every image id tried, in order.
        trace: every stage's output.
    """

    query: str
    reason: str
    images_tried: list[int]
    trace: LocalizationTrace

    found = False

    def to_event(self) -> dict[str, Any]:
        """The outcome as JSON-able values for the event log."""
        return {"query": self.query, "found": False, "reason": self.reason, "images_tried": list(self.images_tried)}


def backproject_pixel(
    depth: np.ndarray | None,
    intrinsics: np.ndarray,
    pose: np.ndarray,
    u: float,
    v: float,
    window: int,
    max_depth: float,
    box: tuple[float, float, float, float] | None = None,
    min_pixels: int = 0,
) -> np.ndarray | None:
    """The world point of image point (u, v) (pixel-edge coordinates, as detector boxes use).

    The depth is the median of the valid depths (0 < d < `max_depth`) in a (2 window + 1)² pixel window around the
    point, within the box if one is given (a window wider than a small box reads what lies around the object);
    when the window has none (a specular object's hole), the median over the box's central half, then the 25th
    percentile over the whole box (the object is nearer than what lies behind it). None when no depth is found,
    or when the box holds fewer than `min_pixels` valid depths: the box of an object beyond the depth range reads
    only what stands in front of it (on S3 a mug 8.4 m away, a 3 x 4 pixel box, took an orange's depth 1.9 m
    away and was localized 7 m off).
    """
    if depth is None:
        return None
    h, w = depth.shape
    col, row = int(np.floor(u)), int(np.floor(v))
    if not (0 <= col < w and 0 <= row < h):
        return None

    def valid(a: np.ndarray) -> np.ndarray:
        return a[(a > 0) & (a < max_depth) & np.isfinite(a)]

    r0, r1, c0, c1 = row - window, row + window + 1, col - window, col + window + 1
    if box is not None:
        x0, y0, x1, y1 = box
        whole = valid(depth[int(max(0, y0)) : int(min(h, np.ceil(y1))), int(max(0, x0)) : int(min(w, np.ceil(x1)))])
        if whole.size < min_pixels:
            return None
        r0, r1 = max(r0, int(np.floor(y0))), min(r1, max(int(np.ceil(y1)), row + 1))
        c0, c1 = max(c0, int(np.floor(x0))), min(c1, max(int(np.ceil(x1)), col + 1))
    vals = valid(depth[max(0, r0) : max(r1, 0), max(0, c0) : max(c1, 0)])
    if vals.size == 0 and box is not None:
        qx, qy = (x1 - x0) / 4.0, (y1 - y0) / 4.0
        q0, q1 = int(max(0, y0 + qy)), int(min(h, np.ceil(y1 - qy)))
        p0, p1 = int(max(0, x0 + qx)), int(min(w, np.ceil(x1 - qx)))
        vals = valid(depth[q0 : max(q1, q0 + 1), p0 : max(p1, p0 + 1)])
        if vals.size == 0 and whole.size:
            vals = np.array([np.percentile(whole, 25)])
    if vals.size == 0:
        return None
    z = float(np.median(vals))
    k = np.asarray(intrinsics, dtype=np.float64)
    # the memory's convention puts pixel (h, w)'s centre at (w, h); box coordinates put it at (w + 0.5, h + 0.5)
    x = (u - 0.5 - k[0, 2]) / k[0, 0] * z
    y = (v - 0.5 - k[1, 2]) / k[1, 1] * z
    cam = np.array([x, y, z, 1.0])
    return (np.asarray(pose, dtype=np.float64) @ cam)[:3]


class HybridLocalizer:
    """Retrieve → detect → verify on a `SpatialMemory`.

    Args:
        memory: the spatio-semantic memory (its features must live in `text_encoder`'s space).
        text_encoder: the query encoder.
        detector: the open-vocabulary detector.
        verifier: the mLLM verifier (None, or `config.verify` False: the first detection is taken).
        config: thresholds and limits (default: the paper's).
        segmenter: the box-prompted segmenter the grasping skills use on a localized box (kept here so that one
            object hands every perception model to the leaves; localizing does not use it).
    """

    def __init__(
        self,
        memory: SpatialMemory,
        text_encoder: TextEncoder,
        detector: Detector,
        verifier: Verifier | None = None,
        config: LocalizerConfig | None = None,
        *,
        segmenter: Segmenter | None = None,
    ) -> None:
        self.memory = memory
        self.text_encoder = text_encoder
        self.detector = detector
        self.verifier = verifier
        self.config = config or LocalizerConfig()
        self.segmenter = segmenter

    @property
    def verifying(self) -> bool:
        """Whether candidates go through the verifier."""
        return self.verifier is not None and self.config.verify

    def image_view(self, image_id: int) -> ImageView | None:
        """The stored image as the models see it (None if it is gone or has no colour)."""
        try:
            obs = self.memory.get_image(image_id)
        except KeyError:
            return None
        if obs.color is None:
            return None
        return ImageView(obs.obs_id, obs.color, obs.depth, obs.intrinsics, obs.pose)

    def _candidate_images(self, trace: LocalizationTrace, query_feature: np.ndarray) -> list[tuple[int, float, Any]]:
        cfg = self.config
        hits = self.memory.best_voxels(query_feature, cfg.retrieval_k)
        if hits.scores.size == 0:
            return []
        trace.best_score = float(hits.scores[0])
        trace.best_position = np.asarray(hits.positions[0], dtype=np.float64)
        trace.best_image_id = int(hits.image_ids[0])
        out: list[tuple[int, float, Any]] = []
        seen: set[int] = set()
        for score, pos, image_id in zip(hits.scores.tolist(), hits.positions, hits.image_ids.tolist(), strict=True):
            if score < cfg.retrieval_threshold:
                break
            if image_id < 0 or image_id in seen:
                continue
            seen.add(image_id)
            out.append((int(image_id), float(score), np.asarray(pos, dtype=np.float64)))
            if len(out) >= cfg.max_images:
                break
        return out

    def localize(
        self, query: str, exclude: Sequence[tuple[float, float]] = (), exclude_radius: float = 0.5
    ) -> LocalizationResult | NotFound:
        """Localize the object that `query` names.

        Args:
            query: what to find.
            exclude: floor-plan places (x, y) where the caller knows the object is not (a stale cache):
                candidates within `exclude_radius` of one are passed over before verification.
            exclude_radius: metres.

        Returns:
            a `LocalizationResult` with the verified target, or `NotFound` saying which stage gave up.
        """
        cfg = self.config
        query = query.strip()
        trace = LocalizationTrace(query)
        feature = np.asarray(self.text_encoder.encode([query]), dtype=np.float32)[0]
        images = self._candidate_images(trace, feature)
        if trace.best_score is None:
            return NotFound(query, "the memory is empty", [], trace)
        if trace.best_score < cfg.retrieval_threshold:
            return NotFound(
                query,
                f"no voxel matches: the best inner product {trace.best_score:.3f} is under {cfg.retrieval_threshold}",
                [],
                trace,
            )
        if not images:
            return NotFound(query, "the matching voxels have no stored image left", [], trace)
        result = self._first_verified(query, images, trace, exclude, exclude_radius)
        if result is not None:
            return result
        stage = "verified" if self.verifying else "detected"
        return NotFound(
            query, f"no candidate was {stage} in {len(trace.trials)} retrieved image(s)", trace.images_tried, trace
        )

    def localize_in_images(
        self,
        query: str,
        image_ids: list[int],
        exclude: Sequence[tuple[float, float]] = (),
        exclude_radius: float = 0.5,
    ) -> LocalizationResult | NotFound:
        """Detect and verify `query` in the given stored images only, newest first, without retrieval.

        This is the focused verification of a cached target (DREAM Sec. III-B): near the target the robot looks
        at it, and the images it just took answer whether the object is still there. The result's
        `retrieval_score` is 0 (no voxel brought the image).

        `exclude` and `exclude_radius` are those of `localize`.

        Returns:
            the first verified candidate, or `NotFound` ("no stored image" when none of the ids is kept).
        """
        query = query.strip()
        trace = LocalizationTrace(query)
        images = [(image_id, 0.0, np.zeros(3)) for image_id in image_ids]
        result = self._first_verified(query, images, trace, exclude, exclude_radius)
        if result is not None:
            return result
        if not trace.trials:
            return NotFound(query, f"none of the images {image_ids} is stored with its colour", [], trace)
        stage = "verified" if self.verifying else "detected"
        return NotFound(query, f"not {stage} in the {len(trace.trials)} latest image(s)", trace.images_tried, trace)

    def _first_verified(
        self,
        query: str,
        images: list[tuple[int, float, Any]],
        trace: LocalizationTrace,
        exclude: Sequence[tuple[float, float]],
        exclude_radius: float,
    ) -> LocalizationResult | None:
        """Try the (image id, retrieval score, voxel position) images in order; the first verified candidate."""
        for image_id, score, voxel_pos in images:
            view = self.image_view(image_id)
            if view is None:
                continue
            trial = ImageTrial(image_id, score, voxel_pos)
            trace.trials.append(trial)
            found = self._try_image(view, trial, trace, query, exclude, exclude_radius)
            if found is not None:
                cand, caption = found
                assert cand.position is not None
                return LocalizationResult(
                    query,
                    cand.position,
                    image_id,
                    cand.detection.box,
                    score,
                    cand.detection.score,
                    caption,
                    trace.images_tried,
                    trace,
                )
        return None

    def _try_image(
        self,
        view: ImageView,
        trial: ImageTrial,
        trace: LocalizationTrace,
        query: str,
        exclude: Sequence[tuple[float, float]] = (),
        exclude_radius: float = 0.5,
    ) -> tuple[Candidate, str] | None:
        cfg = self.config
        dets = [d for d in self.detector.detect(view, query) if d.score >= cfg.detector_threshold]
        dets.sort(key=lambda d: -d.score)
        trial.detections = dets
        for det in dets[: cfg.max_candidates_per_image]:
            u, v = det.centre
            pos = backproject_pixel(
                view.depth,
                view.intrinsics,
                view.pose,
                u,
                v,
                cfg.depth_window,
                cfg.max_depth,
                det.box,
                cfg.min_depth_pixels,
            )
            if pos is None:
                continue
            if any(math.hypot(pos[0] - x, pos[1] - y) <= exclude_radius for x, y in exclude):
                continue  # where the caller knows the object is not: a look-alike there is not it
            cand = Candidate(view.image_id, det, pos)
            if trace.first_candidate is None:
                trace.first_candidate = cand
            if not self.verifying:
                trial.candidates.append(cand)
                return cand, ""
            assert self.verifier is not None
            verdict = self.verifier.verify(view, det.box, query)
            if verdict.malformed:
                LOG.warning(
                    "verifier answer for %r on image %d is malformed (counted as False): %r",
                    query,
                    view.image_id,
                    verdict.raw[:200],
                )
            trial.candidates.append(Candidate(view.image_id, det, pos, verdict))
            if verdict.accepted:
                return cand, verdict.caption
        return None
