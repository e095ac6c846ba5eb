"""Small synthetic scenes for the memory tests: a pinhole camera, planar depth images, a tiny feature source."""

from __future__ import annotations

import numpy as np
import pytest

from memory.config import MemoryConfig
from memory.features import FeatureMap, RandomColourProjection
from memory.spatial_memory import SpatialMemory

H, W = 48, 64
K = np.array([[60.0, 0.0, 32.0], [0.0, 60.0, 24.0], [0.0, 0.0, 1.0]])
DIM = 32
RED, BLUE, GREEN = (220, 20, 20), (20, 20, 220), (20, 200, 20)


@pytest.fixture
def encoder() -> RandomColourProjection:
    """A 32-d colour projection with 8-px patches."""
    return RandomColourProjection(dim=DIM, patch=8, seed=1)


def small_config(preset: str = "dream", **overrides: object) -> MemoryConfig:
    """The preset at the test feature length, every pixel used."""
    values: dict[str, object] = {"feature_dim": DIM, "depth_stride": 1}
    values.update(overrides)
    return MemoryConfig.preset(preset, **values)


def image(colour: tuple[int, int, int], box: tuple[slice, slice] | None = None, box_colour=BLUE) -> np.ndarray:
    """An (H, W, 3) image of one colour, optionally with a rectangle of another."""
    img = np.empty((H, W, 3), np.uint8)
    img[:] = colour
    if box is not None:
        img[box] = box_colour
    return img


def wall_depth(z: float = 2.0, box: tuple[slice, slice] | None = None, box_z: float = 1.0) -> np.ndarray:
    """Depth of a fronto-parallel wall at `z`, optionally with a nearer rectangle at `box_z`."""
    depth = np.full((H, W), z, np.float32)
    if box is not None:
        depth[box] = box_z
    return depth


def camera_at(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """A camera-to-world pose looking along +z from (x, y, z)."""
    pose = np.eye(4)
    pose[:3, 3] = (x, y, z)
    return pose


def add(
    memory: SpatialMemory,
    encoder: RandomColourProjection,
    color: np.ndarray,
    depth: np.ndarray,
    pose: np.ndarray,
    t: float,
    keyframe: bool = False,
) -> int:
    """Add a frame with its colour features; returns its observation id."""
    feats: FeatureMap = encoder.encode_image(color)
    return memory.add_frame(color, depth, K, pose, t, feats, keyframe).obs_id
