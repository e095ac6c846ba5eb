"""Camera geometry the memory needs: pose hygiene, pose differences, pixel rays and projection.

Conventions: a pose is a 4x4 camera-to-world matrix with OpenCV camera axes (x right, y down, z forward); pixel
(h, w) has its centre at image coordinates (u, v) = (w, h).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def orthonormalize_pose(pose: NDArray[np.floating]) -> FloatArray:
    """The pose with its rotation replaced by the nearest rotation matrix (SVD), last row set to (0, 0, 0, 1).

    Recorded poses are often orthonormal only to ~1e-4 (7-Scenes); the memory's rotation angles need better.
    """
    pose = np.asarray(pose, dtype=np.float64)
    u, _, vt = np.linalg.svd(pose[:3, :3])
    rot = u @ vt
    if np.linalg.det(rot) < 0:
        u[:, -1] *= -1
        rot = u @ vt
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = pose[:3, 3]
    return out


def pose_difference(a: NDArray[np.floating], b: NDArray[np.floating]) -> tuple[float, float]:
    """Translation (metres) and rotation (degrees) between two poses: ‖t_a − t_b‖ and the angle of R_aᵀ R_b."""
    dt = float(np.linalg.norm(np.asarray(a)[:3, 3] - np.asarray(b)[:3, 3]))
    rel = np.asarray(a)[:3, :3].T @ np.asarray(b)[:3, :3]
    cos = (np.trace(rel) - 1.0) / 2.0
    return dt, float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def check_pose(pose: NDArray[np.floating]) -> None:
    """Raise ValueError unless `pose` is a finite 4x4 matrix."""
    arr = np.asarray(pose)
    if arr.shape != (4, 4) or not np.all(np.isfinite(arr)):
        raise ValueError(f"a pose must be a finite 4x4 matrix; got shape {arr.shape}")


def check_intrinsics(k: NDArray[np.floating]) -> None:
    """Raise ValueError unless `k` is a 3x3 pinhole matrix with positive focal lengths."""
    arr = np.asarray(k)
    if arr.shape != (3, 3) or not np.all(np.isfinite(arr)) or arr[0, 0] <= 0 or arr[1, 1] <= 0:
        raise ValueError(f"intrinsics must be a 3x3 matrix with positive fx, fy; got {arr.tolist()}")


@lru_cache(maxsize=16)
def _pixel_rays(height: int, width: int, stride: int, fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    rows = np.arange(0, height, stride, dtype=np.float32)
    cols = np.arange(0, width, stride, dtype=np.float32)
    x = (cols[None, :] - cx) / fx
    y = (rows[:, None] - cy) / fy
    rays = np.empty((rows.size, cols.size, 2), dtype=np.float32)
    rays[..., 0] = np.broadcast_to(x, (rows.size, cols.size))
    rays[..., 1] = np.broadcast_to(y, (rows.size, cols.size))
    rays.setflags(write=False)
    return rays


def pixel_rays(shape: tuple[int, int], k: NDArray[np.floating], stride: int = 1) -> np.ndarray:
    """(rows, cols, 2) array of (x/z, y/z) for the pixels at the given stride (cached, read-only)."""
    return _pixel_rays(
        int(shape[0]), int(shape[1]), int(stride), float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2])
    )


def backproject(
    depth: NDArray[np.floating], k: NDArray[np.floating], pose: NDArray[np.floating], stride: int, max_depth: float
) -> tuple[np.ndarray, np.ndarray]:
    """World points of the valid pixels of a depth image (metres), at a pixel stride.

    Args:
        depth: (H, W) depth in metres; 0, NaN and values ≥ `max_depth` are ignored.
        k: 3x3 intrinsics of the full-resolution image.
        pose: camera-to-world 4x4.
        stride: keep every stride-th row and column.
        max_depth: pixels at or beyond this depth are ignored.

    Returns:
        (points (N, 3) float32 in the world frame, flat indices (N,) of the used pixels in the strided grid).
    """
    sub = depth[::stride, ::stride]
    rays = pixel_rays(depth.shape[:2], k, stride)
    flat = sub.reshape(-1)
    valid = np.flatnonzero((flat > 0) & (flat < max_depth))
    z = flat[valid].astype(np.float32)
    r = rays.reshape(-1, 2)[valid]
    cam = np.empty((valid.size, 3), dtype=np.float32)
    cam[:, 0] = r[:, 0] * z
    cam[:, 1] = r[:, 1] * z
    cam[:, 2] = z
    rot = np.asarray(pose[:3, :3], dtype=np.float32)
    trans = np.asarray(pose[:3, 3], dtype=np.float32)
    world = cam @ rot.T
    world += trans
    return world, valid


def project(
    points: NDArray[np.floating], k: NDArray[np.floating], pose: NDArray[np.floating]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Project world points into a camera.

    Returns:
        (row h, column w, depth d): integer pixel indices (nearest pixel centre) and the depth along the optical
        axis; entries with d ≤ 0 have meaningless pixel indices.
    """
    inv_rot = np.asarray(pose[:3, :3], dtype=np.float32).T
    cam_t = -(inv_rot @ np.asarray(pose[:3, 3], dtype=np.float32))
    cam = points.astype(np.float32, copy=False) @ inv_rot.T
    cam += cam_t
    d = cam[:, 2]
    safe = np.where(d > 1e-6, d, np.float32(1.0))
    u = cam[:, 0] / safe * np.float32(k[0, 0]) + np.float32(k[0, 2])
    v = cam[:, 1] / safe * np.float32(k[1, 1]) + np.float32(k[1, 2])
    w = np.floor(u + 0.5)
    h = np.floor(v + 0.5)
    big = np.float32(2**30)
    return np.clip(h, -big, big).astype(np.int64), np.clip(w, -big, big).astype(np.int64), d
