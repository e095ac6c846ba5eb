# ruff: noqa: N803, N806 - math names (T_base_camera, R) follow the robotics convention
"""The object as the wrist camera sees it: the masked depth of one image, back-projected into the robot base frame.

DREAM Sec. III-C: once the base has docked, the queried object is detected in the wrist camera's image, a
segmenter (SAM, prompted by the detection's box) gives its mask, and the masked depth pixels become a point cloud
in the robot base frame, from which the grasp (`skills.manipulation.grasp`) or the placement point
(`skills.manipulation.placement`) is computed.

The camera's pose in the base frame comes from the arm's joint encoders and the robot model (forward kinematics
of the camera frame), never from SLAM: the grasp must be right relative to the robot, whatever the map's drift.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ObjectCloud:
    """The segmented object's points.

    Attributes:
        points: (N, 3) in the robot base frame (m).
        image_id: the stored image they come from.
        box: the detection box (x0, y0, x1, y1) in pixels.
        mask_pixels: how many pixels the mask had (before invalid depths were dropped).
        segmented: False when no segmenter was configured and the box's depth was used instead.
        support_z: the height of what the object stands on, from the depth around the mask (None: not seen).
        mask: the (H, W) mask in that image (for the grasp server's proposals, kept only where they lie on it).
    """

    points: FloatArray
    image_id: int
    box: tuple[float, float, float, float]
    mask_pixels: int
    segmented: bool = True
    support_z: float | None = None
    mask: NDArray[np.bool_] | None = None

    def __len__(self) -> int:
        return int(self.points.shape[0])


def backproject_mask(
    depth: NDArray[np.floating[Any]],
    mask: NDArray[np.bool_],
    intrinsics: FloatArray,
    T_base_camera: FloatArray,
    min_depth: float = 0.1,
    max_depth: float = 2.0,
) -> FloatArray:
    """The base-frame points of the masked pixels that have a valid depth.

    Pixel (row r, column c) is the ray through (c, r) in the memory's convention (`memory.frame_voxels`).

    Args:
        depth: (H, W) depth in metres (0: no measurement).
        mask: (H, W) bool mask of the object.
        intrinsics: 3x3 K.
        T_base_camera: 4x4 camera optical frame in the robot base frame.
        min_depth, max_depth: depths outside this range are not used (m).

    Raises:
        ValueError: the mask and the depth differ in shape.
    """
    if mask.shape != depth.shape:
        raise ValueError(f"the mask is {mask.shape} but the depth image is {depth.shape}")
    rows, cols = np.nonzero(mask)
    z = np.asarray(depth[rows, cols], np.float64)
    ok = np.isfinite(z) & (z > min_depth) & (z < max_depth)
    rows, cols, z = rows[ok], cols[ok], z[ok]
    k = np.asarray(intrinsics, np.float64)
    cam = np.stack([(cols - k[0, 2]) / k[0, 0] * z, (rows - k[1, 2]) / k[1, 1] * z, z], axis=1)
    T = np.asarray(T_base_camera, np.float64)
    return cam @ T[:3, :3].T + T[:3, 3]


def box_mask(
    depth: NDArray[np.floating[Any]], box: tuple[float, float, float, float], band: float = 0.08
) -> NDArray[np.bool_]:
    """A mask for when no segmenter is configured: the box's pixels whose depth lies within `band` metres of the
    nearest quartile of the box's valid depths (the object stands in front of what the box also frames).

    Args:
        depth: (H, W) depth in metres.
        box: (x0, y0, x1, y1) in pixels.
        band: how far behind that depth a pixel still counts as the object (m).
    """
    h, w = depth.shape
    x0, y0, x1, y1 = box
    r0, r1 = int(max(0, np.floor(y0))), int(min(h, np.ceil(y1)))
    c0, c1 = int(max(0, np.floor(x0))), int(min(w, np.ceil(x1)))
    mask = np.zeros((h, w), bool)
    patch = np.asarray(depth[r0:r1, c0:c1], np.float64)
    valid = np.isfinite(patch) & (patch > 0)
    if not valid.any():
        return mask
    near = float(np.percentile(patch[valid], 25))
    mask[r0:r1, c0:c1] = valid & (np.abs(patch - near) <= band)
    return mask


def support_height(
    depth: NDArray[np.floating[Any]],
    mask: NDArray[np.bool_],
    intrinsics: FloatArray,
    T_base_camera: FloatArray,
    object_points: FloatArray,
    ring_px: int = 8,
    radius: float = 0.15,
) -> float | None:
    """The height of the surface the object stands on: the median height of the depth pixels in a ring around its
    mask that lie within `radius` (m, on the floor plan) of it and below its middle (a table top, a basket's
    floor). A camera looking down sees the object's top, not its bottom, so its own points put the bottom too high.

    Returns None when the ring shows no such surface.
    """
    if len(object_points) == 0:
        return None
    grown = cv2.dilate(mask.astype(np.uint8), np.ones((2 * ring_px + 1,) * 2, np.uint8)) > 0
    ring = backproject_mask(depth, grown & ~mask, intrinsics, T_base_camera)
    centre = np.median(object_points, axis=0)
    near = np.hypot(ring[:, 0] - centre[0], ring[:, 1] - centre[1]) <= radius
    low = ring[near & (ring[:, 2] < centre[2])]
    return float(np.median(low[:, 2])) if len(low) >= 10 else None


def drop_stray_points(points: FloatArray, radius: float = 0.15) -> FloatArray:
    """The points within `radius` (m, on the floor plan) of their median: a mask that bleeds onto what stands
    behind the object reads depths far from it, which would stretch its footprint."""
    if len(points) == 0:
        return points
    centre = np.median(points[:, :2], axis=0)
    return points[np.linalg.norm(points[:, :2] - centre, axis=1) <= radius]


__all__ = ["ObjectCloud", "backproject_mask", "box_mask", "drop_stray_points", "support_height"]
