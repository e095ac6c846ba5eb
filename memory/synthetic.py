"""A procedurally generated room and a camera tour through it, rendered as an RGB-D log (for tests and the bench).

The room (floor, four walls, a table, coloured boxes; z up) is ray-cast with open3d's RaycastingScene at any
resolution; colour is the object's base colour with a checker texture and Lambert shading, depth is exact and
quantised to millimetres when written. The tour walks `laps` times around the table at 1.2 m height, looking
towards the room's centre; one box moves at `move_at` (a fraction of the tour) to exercise removal.

This stands in for the simulator (drivers/sim) as the default log of `dream-bt bench memory` until the simulator
writes its runs in the replay layout.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import open3d as o3d

from memory.logformat import write_frame, write_intrinsics


@dataclass(frozen=True)
class Box:
    """An axis-aligned box: min corner, size (metres), RGB colour 0-255."""

    corner: tuple[float, float, float]
    size: tuple[float, float, float]
    colour: tuple[int, int, int]


def default_room(moved: bool = False) -> list[Box]:
    """A 6 x 5 m room with a table and three boxes; `moved` puts the red box at its second place."""
    red = (2.2, -1.6, 0.0) if moved else (-2.2, 1.4, 0.0)
    return [
        Box((-3.0, -2.5, -0.05), (6.0, 5.0, 0.05), (150, 140, 120)),  # floor
        Box((-3.05, -2.5, 0.0), (0.05, 5.0, 2.5), (200, 200, 190)),
        Box((3.0, -2.5, 0.0), (0.05, 5.0, 2.5), (190, 200, 200)),
        Box((-3.0, -2.55, 0.0), (6.0, 0.05, 2.5), (200, 190, 200)),
        Box((-3.0, 2.5, 0.0), (6.0, 0.05, 2.5), (190, 190, 210)),
        Box((-0.6, -0.4, 0.0), (1.2, 0.8, 0.75), (120, 80, 40)),  # table
        Box((-0.15, -0.1, 0.75), (0.2, 0.2, 0.2), (40, 160, 60)),  # green box on the table
        Box(red, (0.4, 0.4, 0.4), (200, 30, 30)),  # red box, moves
        Box((1.8, 1.5, 0.0), (0.6, 0.5, 1.0), (40, 60, 180)),  # blue cupboard
    ]


class RoomRenderer:
    """Ray-casts a list of boxes into colour and depth images."""

    def __init__(self, boxes: list[Box]) -> None:
        self.scene = o3d.t.geometry.RaycastingScene()
        self.colours = []
        for box in boxes:
            mesh = o3d.geometry.TriangleMesh.create_box(*box.size)
            mesh.translate(box.corner)
            self.scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
            self.colours.append(box.colour)
        self._palette = np.array([*self.colours, (0, 0, 0)], dtype=np.float32)

    def render(self, k: np.ndarray, pose: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """(RGB uint8, depth metres float32; 0 where nothing is hit) seen from camera-to-world `pose`."""
        h, w = shape
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        dirs_cam = np.stack([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], np.ones_like(u)], -1).reshape(-1, 3)
        dirs = dirs_cam @ pose[:3, :3].T.astype(np.float32)
        origin = np.broadcast_to(pose[:3, 3].astype(np.float32), dirs.shape)
        rays = o3d.core.Tensor.from_numpy(np.ascontiguousarray(np.concatenate([origin, dirs], 1), dtype=np.float32))
        hit = self.scene.cast_rays(rays)
        t = hit["t_hit"].numpy()
        gid = hit["geometry_ids"].numpy().astype(np.int64)
        normals = hit["primitive_normals"].numpy()
        valid = np.isfinite(t)
        gid = np.where(valid, gid, len(self.colours))
        depth = np.where(valid, t, 0.0).astype(np.float32)
        pts = origin + dirs * np.where(valid, t, 0.0)[:, None]
        checker = ((np.floor(pts[:, 0] * 5) + np.floor(pts[:, 1] * 5) + np.floor(pts[:, 2] * 5)) % 2) * 0.12 + 0.88
        light = np.array([0.3, 0.2, 0.93], np.float32)
        shade = 0.55 + 0.45 * np.abs(normals @ light)
        rgb = self._palette[gid] * (checker * shade)[:, None]
        rgb = np.clip(rgb, 0, 255).astype(np.uint8).reshape(h, w, 3)
        return rgb, depth.reshape(h, w)


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray | None = None) -> np.ndarray:
    """Camera-to-world pose (OpenCV axes: z forward, y down) at `eye` looking at `target` (world up: +z)."""
    up = np.array([0.0, 0.0, 1.0]) if up is None else up
    z = target - eye
    z = z / np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, z, eye
    return pose


def tour_poses(n_frames: int, laps: float = 2.0) -> list[np.ndarray]:
    """Poses walking `laps` times around an ellipse (2.0 x 1.6 m) at 1.2 m height, looking past the centre."""
    poses = []
    for i in range(n_frames):
        a = 2 * np.pi * laps * i / max(n_frames, 1)
        eye = np.array([2.0 * np.cos(a), 1.6 * np.sin(a), 1.2])
        target = np.array([-1.2 * np.cos(a + 0.6), -1.0 * np.sin(a + 0.6), 0.5])
        poses.append(look_at(eye, target))
    return poses


def tour_intrinsics(shape: tuple[int, int] = (480, 640)) -> np.ndarray:
    """A 60°-ish pinhole for the tour (fx = fy = 0.82 W)."""
    h, w = shape
    f = 0.82 * w
    return np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])


def write_tour_log(
    root: Path, n_frames: int = 600, shape: tuple[int, int] = (480, 640), laps: float = 2.0, move_at: float = 0.5
) -> Path:
    """Render the tour into `root` in the replay layout and return `root`.

    Args:
        root: the log directory to create.
        n_frames: frames in the tour.
        shape: (H, W) of the images.
        laps: laps around the room.
        move_at: fraction of the tour after which the red box is at its second place.
    """
    root = Path(root)
    k = tour_intrinsics(shape)
    write_intrinsics(root, k)
    before, after = RoomRenderer(default_room(False)), RoomRenderer(default_room(True))
    for i, pose in enumerate(tour_poses(n_frames, laps)):
        renderer = before if i < move_at * n_frames else after
        rgb, depth = renderer.render(k, pose, shape)
        write_frame(root, i, rgb, depth, pose)
    return root
