"""The small interfaces behind which the localizer's models sit, and the data they exchange.

Every model sees an `ImageView`: a stored image with its id, colour, depth, intrinsics and camera pose. Real models
use only the colour; the simulated ones (`memory.localizer.sim_models`) also use the id to find the rendered
frame's instance-id image, the one piece of simulator output they may read.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from memory.features import FeatureMap


@dataclass(frozen=True)
class ImageView:
    """One image as the models see it.

    Attributes:
        image_id: the memory's observation id (the frame id in the simulator).
        rgb: (H, W, 3) uint8 RGB.
        depth: (H, W) depth in metres (0: no measurement), or None.
        intrinsics: 3x3 K.
        pose: 4x4 camera-to-world (OpenCV axes).
    """

    image_id: int
    rgb: np.ndarray
    depth: np.ndarray | None
    intrinsics: np.ndarray
    pose: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W)."""
        return int(self.rgb.shape[0]), int(self.rgb.shape[1])


@dataclass(frozen=True)
class Detection:
    """One detector proposal.

    Attributes:
        box: (x0, y0, x1, y1) in pixels, x0 < x1, y0 < y1 (columns, rows).
        score: confidence in [0, 1].
        label: the text the box was detected for.
    """

    box: tuple[float, float, float, float]
    score: float
    label: str

    @property
    def centre(self) -> tuple[float, float]:
        """(u, v) pixel coordinates of the box centre."""
        x0, y0, x1, y1 = self.box
        return (x0 + x1) / 2.0, (y0 + y1) / 2.0


@dataclass(frozen=True)
class Verdict:
    """The verifier's judgement of one candidate.

    Attributes:
        accepted: whether the box shows the queried object (False for a malformed answer).
        caption: the short caption the verifier gave ("" if none).
        raw: the verifier's full answer text, for the event log.
        malformed: True when the answer did not end in a parsable `Answer: True|False`.
    """

    accepted: bool
    caption: str
    raw: str
    malformed: bool = False


@runtime_checkable
class TextEncoder(Protocol):
    """Text to unit feature vectors in the image encoder's space."""

    @property
    def dim(self) -> int:
        """Feature length D."""
        ...

    def encode(self, texts: Sequence[str]) -> np.ndarray:
        """(N, D) float32 rows of unit length, one per text."""
        ...


@runtime_checkable
class ImageEncoder(Protocol):
    """An image to a per-patch feature map (SigLIP, CLIP, or simulated)."""

    @property
    def dim(self) -> int:
        """Feature length D."""
        ...

    def encode_patches(self, image: ImageView) -> FeatureMap:
        """Per-patch features of the image (the grid tiles the whole image)."""
        ...


@runtime_checkable
class Detector(Protocol):
    """An open-vocabulary detector (OWLv2, or simulated)."""

    def detect(self, image: ImageView, query: str) -> list[Detection]:
        """Boxes for `query`, best first (every score; the localizer applies its threshold)."""
        ...


@runtime_checkable
class Verifier(Protocol):
    """A multimodal LLM that confirms or rejects one candidate box."""

    def verify(self, image: ImageView, box: tuple[float, float, float, float], query: str) -> Verdict:
        """Whether the box shows `query`, with a caption."""
        ...


@runtime_checkable
class Segmenter(Protocol):
    """An object segmenter for grasping (SAM-style: prompted by a box)."""

    def segment(self, image: ImageView, box: tuple[float, float, float, float]) -> np.ndarray:
        """(H, W) bool mask of the object in the box."""
        ...


def clip_box(box: Sequence[float], shape: tuple[int, int]) -> tuple[float, float, float, float]:
    """The box clipped to an image of `shape` (H, W), kept at least one pixel wide and high."""
    h, w = shape
    x0 = float(min(max(box[0], 0.0), w - 1))
    y0 = float(min(max(box[1], 0.0), h - 1))
    x1 = float(min(max(box[2], x0 + 1.0), w))
    y1 = float(min(max(box[3], y0 + 1.0), h))
    return x0, y0, x1, y1
