"""Feature sources: what turns a colour image into a per-patch semantic feature map.

The memory takes any `FeatureSource`: SigLIP/CLIP per-patch features later, a simulated encoder in the simulator,
and here `RandomColourProjection`, a fixed random projection of each patch's mean colour. It has no semantic
meaning but the shape, cost and statistics of a real encoder's output, so the benchmark measures the memory and not
a network; and uniform colours map to distinct unit features, so tests can query "the red box".
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol, runtime_checkable

import cv2
import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class FeatureMap:
    """Features at patch resolution for one image.

    Attributes:
        features: (gh, gw, D) array; patch (i, j) covers the image rows [i H/gh, (i+1) H/gh) and the columns
            [j W/gw, (j+1) W/gw).
        image_shape: (H, W) of the image the patches tile.
    """

    features: np.ndarray
    image_shape: tuple[int, int]

    @property
    def grid_shape(self) -> tuple[int, int]:
        """(gh, gw): patch rows and columns."""
        return int(self.features.shape[0]), int(self.features.shape[1])

    @property
    def dim(self) -> int:
        """Feature length D."""
        return int(self.features.shape[2])


@runtime_checkable
class FeatureSource(Protocol):
    """An image encoder with per-patch output (SigLIP, CLIP, simulated, or a fixed projection)."""

    dim: int

    def encode_image(self, color: NDArray[np.uint8]) -> FeatureMap:
        """Per-patch features of an (H, W, 3) RGB uint8 image."""
        ...


@lru_cache(maxsize=16)
def _patch_index(height: int, width: int, stride: int, gh: int, gw: int) -> np.ndarray:
    rows = np.arange(0, height, stride) * gh // height
    cols = np.arange(0, width, stride) * gw // width
    idx = (rows[:, None] * gw + cols[None, :]).astype(np.int64)
    idx.setflags(write=False)
    return idx


def patch_index(image_shape: tuple[int, int], grid_shape: tuple[int, int], stride: int) -> np.ndarray:
    """Flat patch index (i gw + j) of each pixel of the strided pixel grid (cached, read-only)."""
    return _patch_index(int(image_shape[0]), int(image_shape[1]), int(stride), int(grid_shape[0]), int(grid_shape[1]))


class RandomColourProjection:
    """A fixed random projection of each patch's mean colour to a unit feature of length `dim`.

    A patch's mean RGB (in [0, 1]) is expanded into soft memberships of a 4x4x4 grid of colour anchors (Gaussian,
    σ = 0.18), projected by a fixed Gaussian matrix (seeded) to `dim` and L2-normalised. The same colour always
    gives the same feature; clearly different colours give near-orthogonal ones.

    Args:
        dim: feature length (1152 like SigLIP so400m).
        patch: patch edge in pixels (20 px ≈ SigLIP so400m's 14-px patches of a 384-px input on a 640-px image).
        seed: seed of the projection matrix.
    """

    def __init__(self, dim: int = 1152, patch: int = 20, seed: int = 0) -> None:
        if dim < 1 or patch < 1:
            raise ValueError(f"RandomColourProjection needs dim ≥ 1 and patch ≥ 1; got dim={dim}, patch={patch}")
        self.dim = dim
        self.patch = patch
        levels = np.linspace(0.0, 1.0, 4, dtype=np.float32)
        self._anchors = np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), -1).reshape(-1, 3)
        rng = np.random.default_rng(seed)
        self._proj = rng.standard_normal((self._anchors.shape[0], dim)).astype(np.float32)
        self._sigma = 0.18

    def _embed(self, colours: np.ndarray) -> np.ndarray:
        d2 = ((colours[:, None, :] - self._anchors[None, :, :]) ** 2).sum(-1)
        member = np.exp(-d2 / (2 * self._sigma**2)).astype(np.float32)
        feats = member @ self._proj
        feats /= np.linalg.norm(feats, axis=1, keepdims=True) + 1e-12
        return feats

    def encode_image(self, color: NDArray[np.uint8]) -> FeatureMap:
        """Per-patch features: the patch grid is ceil(H / patch) x ceil(W / patch)."""
        height, width = color.shape[:2]
        gh, gw = -(-height // self.patch), -(-width // self.patch)
        means = cv2.resize(color, (gw, gh), interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0
        feats = self._embed(means.reshape(-1, 3)).reshape(gh, gw, self.dim)
        return FeatureMap(feats, (height, width))

    def colour_feature(self, rgb: tuple[float, float, float]) -> np.ndarray:
        """The feature of a uniform patch of colour `rgb` (0-255): a stand-in for a text query."""
        colour = np.asarray(rgb, dtype=np.float32).reshape(1, 3) / 255.0
        return self._embed(colour)[0]
