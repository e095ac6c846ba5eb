"""Simulated perception models for the simulator: SIMULATED, not learned, and built to fail like real ones.

They see only what a rendered frame carries: the colour, depth and pose of the stored image, and the frame's
instance-id image with the instance → label table that the simulator renders with it (`RenderedFrames`). They
never read the world state (object poses, what exists where).

- `SimImageEncoder`: each patch's feature is the text embedding (from a real text encoder, MiniLM here) of the
  label most of its pixels show, plus Gaussian noise, normalised. Retrieval therefore confuses what embeds alike
  (MiniLM puts red, green and yellow pepper at cosine 0.8; the bowls at 0.8; the mugs at 0.77) and small objects
  vanish into the patch of what surrounds them.
- `SimDetector`: boxes for every instance in view whose label embeds close to the query (cosine at least
  `min_similarity`); the score is the similarity scaled down with distance and with visibility (pixels in view,
  truncation at the image border), plus noise; a box is missed with a probability that grows with distance and
  occlusion. So a nearer, fully visible look-alike can outscore the queried object.
- `SimSegmenter`: for a box prompt, the mask of the object instance covering most of the box (not the floor, a
  wall or furniture, unless nothing else is there), like SAM picking the object in its box; its boundary eroded
  or dilated by a few pixels, and now and then bleeding onto a touching neighbour.
- `SimVerifier`: judges from the true label of the instance the box frames; it takes a look-alike for the target
  with a probability that grows with the two labels' text-embedding cosine (`SimVerifierConfig`), rejects the
  target with `false_reject_rate`, answers malformed with `malformed_rate`, and writes the mLLM's text format
  (parsed by the same strict parser as the real client).

All randomness is seeded by (seed, image id, query, ...), so results do not depend on call order.
"""

from __future__ import annotations

import re
import zlib
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass

import cv2
import numpy as np

from memory.features import FeatureMap
from memory.localizer.interfaces import Detection, ImageView, TextEncoder, Verdict, clip_box
from memory.localizer.verifier_client import parse_answer


def _rng(*parts: object) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32("|".join(str(p) for p in parts).encode()))


def normalise_label(text: str) -> str:
    """Lower case, single spaces, no trailing instance number: "Table_2" → "table", "a hot dog" → "hot dog"."""
    t = re.sub(r"[_\s]+", " ", text.strip().lower())
    t = re.sub(r"\s*\d+$", "", t)
    return re.sub(r"^(a|an|the)\s+", "", t)


class RenderedFrames:
    """The instance-id images of rendered frames, by image id, and the instance → label table.

    This is the simulator's render output that the simulated models may read (a real robot has no such image). The
    bench adds each frame as it stores it in the memory and may forget frames the memory dropped.

    Args:
        labels: instance id → label ("hot dog", "table", "floor"); ids not in it show nothing.
    """

    def __init__(self, labels: Mapping[int, str]) -> None:
        self.labels = {int(k): str(v) for k, v in labels.items()}
        self._frames: dict[int, np.ndarray] = {}

    def add(self, image_id: int, instance: np.ndarray) -> None:
        """Keep the (H, W) instance-id image of a frame."""
        self._frames[int(image_id)] = np.ascontiguousarray(instance, dtype=np.uint16)

    def get(self, image_id: int) -> np.ndarray:
        """The instance-id image of a frame.

        Raises:
            KeyError: if the frame was never added or was forgotten.
        """
        try:
            return self._frames[int(image_id)]
        except KeyError:
            msg = f"no rendered frame {image_id}: the simulated models see only frames they were given"
            raise KeyError(msg) from None

    def forget(self, image_ids: Iterable[int]) -> None:
        """Drop frames (e.g. those the memory no longer stores an image of)."""
        for i in image_ids:
            self._frames.pop(int(i), None)

    def ids(self) -> list[int]:
        """The ids kept."""
        return list(self._frames)

    def instance_image(self, image: ImageView) -> np.ndarray:
        """The instance image of `image`, at its size (nearest-neighbour resize if the sizes differ)."""
        inst = self.get(image.image_id)
        h, w = image.shape
        if inst.shape != (h, w):
            inst = cv2.resize(inst, (w, h), interpolation=cv2.INTER_NEAREST)
        return inst


class _LabelEmbeddings:
    """Text embeddings of the instance labels, by instance id (row 0 and unlabelled ids: zero)."""

    def __init__(self, encoder: TextEncoder, labels: Mapping[int, str]) -> None:
        self.encoder = encoder
        n = max(labels, default=0) + 1
        self.table = np.zeros((n, encoder.dim), np.float32)
        ids = sorted(labels)
        if ids:
            self.table[ids] = encoder.encode([labels[i] for i in ids])

    def similarity(self, query: str) -> np.ndarray:
        """Cosine of each instance's label embedding with the query's."""
        q = self.encoder.encode([query])[0]
        return self.table @ q


class SimImageEncoder:
    """SIMULATED image encoder: per patch, the text embedding of the majority label plus Gaussian noise.

    Args:
        text_encoder: the real text encoder whose space the features live in.
        frames: the rendered frames (instance-id images and labels).
        patch: patch edge in pixels.
        noise: standard deviation of the noise per feature dimension (before normalisation; 0.05 at 384-d is a
            noise vector of about the embedding's length).
        seed: noise seed (combined with the image id).
    """

    def __init__(
        self, text_encoder: TextEncoder, frames: RenderedFrames, patch: int = 10, noise: float = 0.05, seed: int = 0
    ) -> None:
        if patch < 1 or noise < 0:
            raise ValueError(f"SimImageEncoder needs patch ≥ 1 and noise ≥ 0; got patch={patch}, noise={noise}")
        self.frames = frames
        self.patch = patch
        self.noise = noise
        self.seed = seed
        self._emb = _LabelEmbeddings(text_encoder, frames.labels)

    @property
    def dim(self) -> int:
        """The text encoder's dimension."""
        return int(self._emb.table.shape[1])

    def majority_labels(self, image: ImageView) -> np.ndarray:
        """(gh, gw) instance id most pixels of each patch show (0: nothing)."""
        inst = self.frames.instance_image(image).astype(np.int64)
        h, w = inst.shape
        p = self.patch
        gh, gw = -(-h // p), -(-w // p)
        n_ids = self._emb.table.shape[0]
        inst = np.where(inst < n_ids, inst, 0)
        padded = np.zeros((gh * p, gw * p), np.int64)
        padded[:h, :w] = inst
        cells = padded.reshape(gh, p, gw, p).transpose(0, 2, 1, 3).reshape(gh * gw, p * p)
        # one bincount over (patch, id) pairs: the same counts as np.add.at, an order of magnitude faster
        flat = np.repeat(np.arange(gh * gw) * n_ids, p * p) + cells.reshape(-1)
        counts = np.bincount(flat, minlength=gh * gw * n_ids).reshape(gh * gw, n_ids)
        counts[:, 0] = 0  # nothing hit: only when nothing else is in the patch
        return np.argmax(counts, axis=1).reshape(gh, gw)

    def encode_patches(self, image: ImageView) -> FeatureMap:
        """The patch feature map of a rendered frame."""
        ids = self.majority_labels(image)
        feats = self._emb.table[ids]
        if self.noise > 0:
            feats = feats + _rng("encoder", self.seed, image.image_id).normal(0.0, self.noise, feats.shape).astype(
                np.float32
            )
        feats /= np.linalg.norm(feats, axis=-1, keepdims=True) + 1e-12
        return FeatureMap(feats.astype(np.float32), image.shape)


@dataclass(frozen=True)
class SimDetectorConfig:
    """How the simulated detector scores and misses.

    Attributes:
        min_similarity: labels whose embedding's cosine with the query is below this are never proposed.
        near_m: no distance penalty up to this depth.
        decay_m: the score falls by exp(-(d - near_m) / decay_m) beyond it.
        full_view_fraction: an instance covering this fraction of the image counts as fully visible; smaller
            (farther, occluded, truncated) ones count as partly visible.
        score_noise: standard deviation of the score noise.
        miss_base, miss_per_m, miss_hidden: miss probability = base + per_m (d - near_m)+ + hidden (1 - visibility).
        min_pixels: instances with fewer pixels in view are never detected.
    """

    min_similarity: float = 0.5
    near_m: float = 1.0
    decay_m: float = 4.0
    full_view_fraction: float = 0.004
    score_noise: float = 0.08
    miss_base: float = 0.03
    miss_per_m: float = 0.08
    miss_hidden: float = 0.35
    min_pixels: int = 6


class SimDetector:
    """SIMULATED open-vocabulary detector: proposes look-alikes, scores them by similarity, distance and visibility.

    Args:
        text_encoder: the real text encoder that decides what "looks alike" (label embeddings).
        frames: the rendered frames.
        config: scoring and miss parameters.
        seed: seed (combined with image id, query and instance).
    """

    def __init__(
        self,
        text_encoder: TextEncoder,
        frames: RenderedFrames,
        config: SimDetectorConfig | None = None,
        seed: int = 0,
    ) -> None:
        self.frames = frames
        self.config = config or SimDetectorConfig()
        self.seed = seed
        self._emb = _LabelEmbeddings(text_encoder, frames.labels)

    def visibility(self, npix: int, box: tuple[float, float, float, float], shape: tuple[int, int]) -> float:
        """How visible an instance is, in [0, 1]: pixel share of the image against `full_view_fraction`, times 0.6
        if it is cut by the image border."""
        h, w = shape
        vis = min(1.0, npix / (self.config.full_view_fraction * h * w))
        x0, y0, x1, y1 = box
        if x0 <= 0 or y0 <= 0 or x1 >= w or y1 >= h:
            vis *= 0.6
        return vis

    def detect(self, image: ImageView, query: str) -> list[Detection]:
        """Boxes for the look-alikes of `query` in view, best first."""
        cfg = self.config
        inst = self.frames.instance_image(image)
        sims = self._emb.similarity(normalise_label(query))
        h, w = inst.shape
        ids, counts = np.unique(inst, return_counts=True)
        out: list[Detection] = []
        for iid, npix in zip(ids.tolist(), counts.tolist(), strict=True):
            if iid == 0 or iid >= sims.size or sims[iid] < cfg.min_similarity or npix < cfg.min_pixels:
                continue
            rows, cols = np.nonzero(inst == iid)
            box = (float(cols.min()), float(rows.min()), float(cols.max() + 1), float(rows.max() + 1))
            depth = None
            if image.depth is not None:
                d = image.depth[rows, cols]
                d = d[(d > 0) & np.isfinite(d)]
                depth = float(np.median(d)) if d.size else None
            dist = depth if depth is not None else 3.0
            vis = self.visibility(npix, box, (h, w))
            rng = _rng("detector", self.seed, image.image_id, normalise_label(query), iid)
            far = max(0.0, dist - cfg.near_m)
            p_miss = min(0.95, cfg.miss_base + cfg.miss_per_m * far + cfg.miss_hidden * (1.0 - vis))
            if rng.random() < p_miss:
                continue
            score = float(sims[iid]) * float(np.exp(-far / cfg.decay_m)) * (0.5 + 0.5 * vis)
            score = float(np.clip(score + rng.normal(0.0, cfg.score_noise), 0.0, 1.0))
            jitter = rng.normal(0.0, 0.05, 4) * np.array([box[2] - box[0], box[3] - box[1]] * 2)
            out.append(Detection(clip_box(np.asarray(box) + jitter, (h, w)), score, query))
        return sorted(out, key=lambda d: -d.score)


@dataclass(frozen=True)
class SimVerifierConfig:
    """How often the simulated verifier errs, as a function of how alike the framed object and the query are.

    Likeness s is the cosine of the two labels' text embeddings (MiniLM here: red / green pepper 0.82, orange /
    mandarin orange 0.78, cup / white mug 0.57, green pepper / green bowl 0.55, orange / tangerine 0.40). A box
    framing something other than the query is accepted (a false accept) with probability

        p(s) = false_accept_floor + (false_accept_peak - false_accept_floor) * t ** exponent,
        t = clip((s - alike_from) / (1 - alike_from), 0, 1),

    so an unrelated object (s <= alike_from) or an empty box is taken for the target at the floor rate and a
    near-synonym up to the peak rate. With the defaults: 0.17 for the other pepper, 0.15 for the mandarin orange
    asked as the orange, 0.05 for the white mug asked as the cup or the green bowl asked as the green pepper, 0.015
    for the tangerine asked as the orange (docs/localizer.md has the table).

    Attributes:
        false_accept_floor: false-accept probability for an unrelated object.
        false_accept_peak: false-accept probability for an object whose label embeds like the query's.
        alike_from: the cosine from which objects start to count as alike.
        exponent: how sharply the error rises with likeness (1: linearly).
        false_reject_rate: probability of answering False for a box that frames the target.
        malformed_rate: probability that the answer lacks a parsable `Answer:` line.
    """

    false_accept_floor: float = 0.01
    false_accept_peak: float = 0.3
    alike_from: float = 0.3
    exponent: float = 2.0
    false_reject_rate: float = 0.02
    malformed_rate: float = 0.0

    def __post_init__(self) -> None:
        rates = {
            "false_accept_floor": self.false_accept_floor,
            "false_accept_peak": self.false_accept_peak,
            "false_reject_rate": self.false_reject_rate,
            "malformed_rate": self.malformed_rate,
        }
        for name, rate in rates.items():
            if not 0.0 <= rate <= 1.0:
                raise ValueError(f"SimVerifierConfig.{name} is {rate}; expected a probability in [0, 1]")
        if self.false_accept_peak < self.false_accept_floor:
            raise ValueError(
                f"SimVerifierConfig.false_accept_peak ({self.false_accept_peak}) is under false_accept_floor "
                f"({self.false_accept_floor}); expected the error to grow with likeness"
            )
        if not -1.0 <= self.alike_from < 1.0:
            raise ValueError(f"SimVerifierConfig.alike_from is {self.alike_from}; expected a cosine in [-1, 1)")
        if not self.exponent > 0:
            raise ValueError(f"SimVerifierConfig.exponent is {self.exponent}; expected a positive number")

    def false_accept_probability(self, likeness: float) -> float:
        """p(s): the probability of accepting an object of label cosine `likeness` with the query."""
        t = min(1.0, max(0.0, (likeness - self.alike_from) / (1.0 - self.alike_from)))
        return self.false_accept_floor + (self.false_accept_peak - self.false_accept_floor) * t**self.exponent


class SimVerifier:
    """SIMULATED mLLM verifier: the true label of what the box frames, with likeness-dependent errors.

    Args:
        frames: the rendered frames.
        config: the error model (`SimVerifierConfig`; default: its defaults).
        text_encoder: the text encoder whose label cosines define likeness. Without one every other label counts
            as unrelated (false accepts at the floor rate only).
        seed: seed (combined with image id, query and box).
    """

    def __init__(
        self,
        frames: RenderedFrames,
        config: SimVerifierConfig | None = None,
        text_encoder: TextEncoder | None = None,
        seed: int = 0,
    ) -> None:
        self.frames = frames
        self.config = config or SimVerifierConfig()
        self.text_encoder = text_encoder
        self.seed = seed

    def likeness(self, seen: str, query: str) -> float:
        """The cosine of the two labels' embeddings (1 for the same label, 0 without a text encoder or label)."""
        a, b = normalise_label(seen), normalise_label(query)
        if a == b:
            return 1.0
        if not a or self.text_encoder is None:
            return 0.0
        emb = self.text_encoder.encode([a, b])
        return float(emb[0] @ emb[1])

    def seen_label(self, image: ImageView, box: tuple[float, float, float, float]) -> str:
        """The label of what the box frames ("" for nothing).

        That is the instance with the most pixels in the box among those lying mostly (at least half of their
        pixels) inside it: an object framed by its box, not the table it stands on. If none, the label most pixels
        of the box's central half show.
        """
        inst = self.frames.instance_image(image)
        x0, y0, x1, y1 = clip_box(box, inst.shape)
        r0, r1 = int(y0), max(int(np.ceil(y1)), int(y0) + 1)
        c0, c1 = int(x0), max(int(np.ceil(x1)), int(x0) + 1)
        inside = inst[r0:r1, c0:c1].reshape(-1)
        ids, counts = np.unique(inside[inside > 0], return_counts=True)
        if ids.size:
            total = np.bincount(inst.reshape(-1), minlength=int(ids.max()) + 1)[ids]
            framed = counts >= 0.5 * total
            if framed.any():
                return self.frames.labels.get(int(ids[framed][np.argmax(counts[framed])]), "")
        qx, qy = (x1 - x0) / 4.0, (y1 - y0) / 4.0
        r0, r1 = int(y0 + qy), max(int(np.ceil(y1 - qy)), int(y0 + qy) + 1)
        c0, c1 = int(x0 + qx), max(int(np.ceil(x1 - qx)), int(x0 + qx) + 1)
        region = inst[r0:r1, c0:c1].reshape(-1)
        region = region[region > 0]
        if region.size == 0:
            return ""
        ids, counts = np.unique(region, return_counts=True)
        return self.frames.labels.get(int(ids[np.argmax(counts)]), "")

    def verify(self, image: ImageView, box: tuple[float, float, float, float], query: str) -> Verdict:
        """A caption and `Answer: True/False`, parsed strictly."""
        cfg = self.config
        seen = self.seen_label(image, box)
        truth = bool(seen) and normalise_label(seen) == normalise_label(query)
        p_wrong = cfg.false_reject_rate if truth else cfg.false_accept_probability(self.likeness(seen, query))
        rng = _rng("verifier", self.seed, image.image_id, normalise_label(query), *(round(v) for v in box))
        wrong = rng.random() < p_wrong
        malformed = rng.random() < cfg.malformed_rate
        answer = truth != wrong
        what = f"a {seen}" if seen else "nothing recognisable"
        if wrong:
            caption = f"The box seems to show a {query}." if answer else f"The box shows {what}, not clearly a {query}."
        else:
            caption = f"The box shows {what}."
        text = caption if malformed else f"{caption}\nAnswer: {answer}"
        return parse_answer(text)


STUFF_WORDS = frozenset({"floor", "wall", "table", "counter", "shelf", "chair", "bench", "cabinet", "island"})
"""Words that make a label "stuff" (a surface or structure, not an object) for `SimSegmenter` by default."""


@dataclass(frozen=True)
class SimSegmenterConfig:
    """How the simulated segmenter's masks err.

    Attributes:
        max_boundary_px: the boundary is eroded or dilated by a whole number of pixels drawn uniformly from
            [-max, max] (a dilation bleeds onto the support and the neighbours, an erosion loses the rim; an erosion
            that would empty the mask is not applied).
        bleed_probability: the probability that the mask also takes a touching neighbour's pixels (the instance
            with most pixels next to it; an object before a surface).
        bleed_px: how far from the mask the neighbour's pixels are taken.
    """

    max_boundary_px: int = 2
    bleed_probability: float = 0.05
    bleed_px: int = 4

    def __post_init__(self) -> None:
        if self.max_boundary_px < 0 or self.bleed_px < 1 or not 0.0 <= self.bleed_probability <= 1.0:
            raise ValueError(
                f"SimSegmenterConfig needs max_boundary_px >= 0, bleed_px >= 1 and a probability; got {self}"
            )


class SimSegmenter:
    """SIMULATED box-prompted segmenter (SAM-like): the object's instance mask in the box, with boundary noise.

    Args:
        frames: the rendered frames.
        config: the noise model (`SimSegmenterConfig`).
        stuff_ids: instance ids that are surfaces or structure (floor, walls, furniture); by default the labels
            holding a word of `STUFF_WORDS`.
        seed: seed (combined with image id and box).
    """

    def __init__(
        self,
        frames: RenderedFrames,
        config: SimSegmenterConfig | None = None,
        stuff_ids: Collection[int] | None = None,
        seed: int = 0,
    ) -> None:
        self.frames = frames
        self.config = config or SimSegmenterConfig()
        self.seed = seed
        if stuff_ids is None:
            stuff_ids = [i for i, lab in frames.labels.items() if STUFF_WORDS & set(normalise_label(lab).split())]
        self.stuff_ids = frozenset(int(i) for i in stuff_ids)

    def target_instance(self, inst: np.ndarray, box: tuple[float, float, float, float]) -> int:
        """The instance the box prompts: most pixels in it among labelled objects, else among everything (0: none)."""
        r0, r1, c0, c1 = _box_slices(box, inst.shape)
        ids, counts = np.unique(inst[r0:r1, c0:c1], return_counts=True)
        keep = ids > 0
        ids, counts = ids[keep], counts[keep]
        objects = np.array([int(i) in self.frames.labels and int(i) not in self.stuff_ids for i in ids], dtype=bool)
        pool = (ids[objects], counts[objects]) if objects.any() else (ids, counts)
        return int(pool[0][np.argmax(pool[1])]) if pool[0].size else 0

    def segment(self, image: ImageView, box: tuple[float, float, float, float]) -> np.ndarray:
        """(H, W) bool mask of the object in the box (all False when the box shows nothing)."""
        cfg = self.config
        inst = self.frames.instance_image(image)
        r0, r1, c0, c1 = _box_slices(box, inst.shape)
        in_box = np.zeros(inst.shape, dtype=bool)
        in_box[r0:r1, c0:c1] = True
        target = self.target_instance(inst, box)
        mask = (inst == target) & in_box if target else np.zeros(inst.shape, dtype=bool)
        if not mask.any():
            return mask
        rng = _rng("segmenter", self.seed, image.image_id, r0, r1, c0, c1)
        k = int(rng.integers(-cfg.max_boundary_px, cfg.max_boundary_px + 1))
        bleed = rng.random() < cfg.bleed_probability
        m8 = mask.astype(np.uint8)
        kernel = np.ones((3, 3), np.uint8)
        if k > 0:
            mask = cv2.dilate(m8, kernel, iterations=k).astype(bool) & in_box
        elif k < 0:
            eroded = cv2.erode(m8, kernel, iterations=-k).astype(bool)
            mask = eroded if eroded.any() else mask
        if bleed:
            mask |= self._neighbour(inst, mask, target) & in_box
        return mask

    def _neighbour(self, inst: np.ndarray, mask: np.ndarray, target: int) -> np.ndarray:
        """The pixels of the instance most present next to the mask (objects first), within `bleed_px` of it."""
        k = 2 * self.config.bleed_px + 1
        ring = cv2.dilate(mask.astype(np.uint8), np.ones((k, k), np.uint8)).astype(bool) & ~mask
        ids, counts = np.unique(inst[ring], return_counts=True)
        keep = (ids > 0) & (ids != target)
        ids, counts = ids[keep], counts[keep]
        if not ids.size:
            return np.zeros_like(mask)
        objects = np.array([int(i) not in self.stuff_ids for i in ids], dtype=bool)
        ids, counts = (ids[objects], counts[objects]) if objects.any() else (ids, counts)
        return ring & (inst == ids[np.argmax(counts)])


def _box_slices(box: tuple[float, float, float, float], shape: tuple[int, ...]) -> tuple[int, int, int, int]:
    """(r0, r1, c0, c1): the rows and columns a box covers, at least one pixel."""
    x0, y0, x1, y1 = clip_box(box, (int(shape[0]), int(shape[1])))
    r0, c0 = int(y0), int(x0)
    return r0, max(int(np.ceil(y1)), r0 + 1), c0, max(int(np.ceil(x1)), c0 + 1)
