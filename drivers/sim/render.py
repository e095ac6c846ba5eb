# ruff: noqa: N803, N806 - math names (T_world_camera, R, K) follow the robotics convention
"""Ray-cast rendering of the world with Open3D: z-depth, instance ids, normals, and a shaded colour image.

The whole world (static and movable) is merged into one triangle mesh with a per-triangle instance id, so that one
`RaycastingScene` holds it; the scene is rebuilt only when an object moved (`World.layout_version`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import open3d as o3d
from numpy.typing import NDArray

from drivers.interfaces import CameraIntrinsics
from drivers.sim.geometry import Mesh, box_mesh, merge, transform
from drivers.sim.world import FLOOR_ID, World


def _tensor(a: Any) -> Any:
    """An Open3D tensor of a numpy array (the stubs' overloads do not cover plain arrays)."""
    ctor: Any = o3d.core.Tensor
    return ctor(a)


Layout = tuple[int, dict[str, NDArray[np.float64]]]
"""A snapshot of the movable objects: (the world's layout version, object name -> 4x4 pose)."""


@dataclass(frozen=True)
class RenderResult:
    """One noiseless rendering.

    Attributes:
        depth: float32 (H, W) z-depth in metres, inf where a ray hit nothing.
        instance: int32 (H, W) instance ids, 0 where nothing was hit.
        normals: float32 (H, W, 3) world-frame surface normals facing the camera.
        ray_dirs: float32 (H, W, 3) world-frame ray directions, scaled to unit z in the camera (so that the hit
            point is origin + ray_dirs * depth).
        points: float32 (H, W, 3) world-frame hit points (undefined where missed).
        color: uint8 (H, W, 3) shaded colour.
        cos_view: float32 (H, W) |cosine| of the angle between each ray and the surface normal.
    """

    depth: NDArray[np.float32]
    instance: NDArray[np.int32]
    normals: NDArray[np.float32]
    ray_dirs: NDArray[np.float32]
    points: NDArray[np.float32]
    color: NDArray[np.uint8]
    cos_view: NDArray[np.float32]


class Renderer:
    """Ray-casts a `World` from a camera pose."""

    def __init__(self, world: World, texture_seed: int = 0) -> None:
        self.world = world
        self._built_version = -1
        self._scene: o3d.t.geometry.RaycastingScene | None = None
        self._tri_instance = np.zeros(0, dtype=np.int32)
        self._tri_instance_ext = np.zeros(1, dtype=np.int32)
        n_ids = max(world.instances) + 1
        self._albedo = np.zeros((n_ids + 1, 3), dtype=np.float32)
        for inst in world.instances.values():
            self._albedo[inst.id] = np.array(inst.colour, dtype=np.float32) / 255.0
        self._sky = np.array([0.6, 0.65, 0.7], dtype=np.float32)
        rng = np.random.default_rng(texture_seed)
        # A per-instance brightness pattern (stuck to the surface through the hit point): cheap texture.
        self._tex_gain = rng.uniform(0.03, 0.07, size=n_ids + 1).astype(np.float32)
        self._tex_gain[FLOOR_ID] = 0.06
        self._static_mesh, self._static_inst = self._build_static()
        self._ray_cache: dict[tuple[int, int, float, float, float, float], NDArray[np.float32]] = {}
        self._inv_norm_cache: dict[tuple[int, int, float, float, float, float], NDArray[np.float32]] = {}

    def _build_static(self) -> tuple[Mesh, NDArray[np.int32]]:
        w = self.world
        sx, sy = w.scene.size
        meshes: list[Mesh] = []
        ids: list[NDArray[np.int32]] = []
        floor = box_mesh((sx / 2 + 0.5, sy / 2 + 0.5, 0.01))
        floor = (floor[0] + np.array([sx / 2, sy / 2, -0.01]), floor[1])
        meshes.append(floor)
        ids.append(np.full(len(floor[1]), FLOOR_ID, dtype=np.int32))
        for b, iid in zip(w.static_boxes, w.static_box_ids, strict=True):
            m = box_mesh(b.half, b.pose)
            meshes.append(m)
            ids.append(np.full(len(m[1]), iid, dtype=np.int32))
        return merge(meshes), np.concatenate(ids)

    def _ensure_scene(self, layout: Layout | None = None) -> o3d.t.geometry.RaycastingScene:
        """The ray-casting scene of the current object poses, or of a snapshot `layout` (version, poses)."""
        version = self.world.layout_version if layout is None else layout[0]
        if self._scene is not None and self._built_version == version:
            return self._scene
        meshes: list[Mesh] = [self._static_mesh]
        ids = [self._static_inst]
        for st in self.world.objects.values():
            pose = st.pose if layout is None else layout[1][st.name]
            m = transform(self.world.local_mesh(st.name), pose)
            meshes.append(m)
            ids.append(np.full(len(m[1]), st.instance_id, dtype=np.int32))
        v, t = merge(meshes)
        mesh = o3d.t.geometry.TriangleMesh()
        mesh.vertex.positions = _tensor(v.astype(np.float32))
        mesh.triangle.indices = _tensor(t.astype(np.int32))
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(mesh)
        self._scene = scene
        self._tri_instance = np.concatenate(ids)
        self._tri_instance_ext = np.concatenate([self._tri_instance, np.zeros(1, dtype=np.int32)])
        self._built_version = version
        return scene

    def _camera_rays(self, intr: CameraIntrinsics) -> NDArray[np.float32]:
        """Unit ray directions in the camera frame, and the factor turning ray length into z-depth."""
        key = (intr.width, intr.height, intr.fx, intr.fy, intr.cx, intr.cy)
        if key not in self._ray_cache:
            u, v = np.meshgrid(np.arange(intr.width) + 0.5, np.arange(intr.height) + 0.5)
            d = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u)], axis=-1)
            self._ray_cache[key] = d.astype(np.float32)  # z component 1: t along these rays is z-depth
            self._inv_norm_cache[key] = (1.0 / np.linalg.norm(d, axis=-1)).astype(np.float32)
        return self._ray_cache[key]

    def cast(
        self, T_world_camera: NDArray[np.float64], intr: CameraIntrinsics, layout: Layout | None = None
    ) -> dict[str, Any]:
        """Cast the camera's rays; returns t_hit (z-depth, inf on miss), instance ids, normals and directions."""
        scene = self._ensure_scene(layout)
        self._camera_rays(intr)  # fills the per-pixel norm cache
        o = T_world_camera[:3, 3].astype(np.float32)
        # Open3D builds the pinhole rays in C++ (directions with unit z in the camera: t_hit is z-depth).
        extrinsic = np.linalg.inv(T_world_camera)
        rays_t = o3d.t.geometry.RaycastingScene.create_rays_pinhole(
            _tensor(intr.K), _tensor(extrinsic), intr.width, intr.height
        )
        ans = scene.cast_rays(rays_t)
        d_world = rays_t.numpy()[..., 3:]
        t_hit = ans["t_hit"].numpy()
        prim = ans["primitive_ids"].numpy()
        # primitive ids of misses are INVALID_ID (2**32 - 1): map them to instance 0 through one extra slot
        inst = self._tri_instance_ext[np.minimum(prim, np.uint32(len(self._tri_instance_ext) - 1))]
        return {
            "t_hit": t_hit,
            "instance": inst,
            "normals": ans["primitive_normals"].numpy(),
            "dirs": d_world,
            "origin": o,
        }

    def render(
        self, T_world_camera: NDArray[np.float64], intr: CameraIntrinsics, layout: Layout | None = None
    ) -> RenderResult:
        """Render depth, instance ids, normals and a Lambert-shaded colour image (ambient + headlight + sky).

        Args:
            T_world_camera: camera optical frame to world.
            intr: the pinhole model (any resolution).
            layout: object poses to render (a snapshot taken at capture); None for the current ones.
        """
        c = self.cast(T_world_camera, intr, layout)
        t_hit = c["t_hit"]
        inst = c["instance"]
        n = c["normals"]
        d = c["dirs"]
        hit = np.isfinite(t_hit)
        depth = t_hit.astype(np.float32, copy=False)
        inv_norm = self._inv_norm_cache[(intr.width, intr.height, intr.fx, intr.fy, intr.cx, intr.cy)]
        cos_s = np.einsum("hwc,hwc->hw", n, d) * inv_norm  # signed cosine between normal and ray
        flip = np.where(cos_s > 0, np.float32(-1.0), np.float32(1.0))
        n *= flip[..., None]  # normals face the camera
        cos_v = np.abs(cos_s)
        t_safe = np.where(hit, t_hit, np.float32(0.0))
        points = c["origin"] + d * t_safe[..., None]
        # Texture: a blocky brightness pattern fixed to world coordinates (5 cm cells), hashed per instance; the
        # cells are offset by a quarter so that faces at round heights do not lie on a cell boundary.
        cell = np.floor(points * np.float32(20.0) + np.float32(0.25)).astype(np.int32).view(np.uint32)
        h = cell[..., 0] * np.uint32(73856093) ^ cell[..., 1] * np.uint32(19349663)
        h ^= cell[..., 2] * np.uint32(83492791) ^ inst.view(np.uint32) * np.uint32(1640531527)
        h ^= h >> np.uint32(13)
        h *= np.uint32(1274126177)
        h ^= h >> np.uint32(16)
        tex = (h & np.uint32(1023)).astype(np.float32) * np.float32(2.0 / 1023.0) - np.float32(1.0)
        tex *= np.take(self._tex_gain, inst)
        light = np.float32(0.35) + np.float32(0.45) * cos_v + np.float32(0.25) * np.clip(n[..., 2], 0.0, 1.0) + tex
        rgb = np.take(self._albedo, inst, axis=0) * (light * np.float32(255.0))[..., None]
        rgb[~hit] = self._sky * 255.0
        color = np.clip(rgb, 0.0, 255.0).astype(np.uint8)
        return RenderResult(depth, inst, n, d, points, color, cos_v)

    def visible(
        self,
        T_world_camera: NDArray[np.float64],
        intr: CameraIntrinsics,
        point: NDArray[np.float64],
        instance_id: int,
        max_range: float,
    ) -> bool:
        """Whether a world point projects into the image, within range, and its ray first hits `instance_id`.

        With `instance_id` < 0 the point is empty space: it is visible when the ray reaches it unobstructed.
        """
        T_cw = np.linalg.inv(T_world_camera)
        pc = T_cw[:3, :3] @ point + T_cw[:3, 3]
        if pc[2] <= 0.1 or pc[2] > max_range:
            return False
        px = intr.fx * pc[0] / pc[2] + intr.cx
        py = intr.fy * pc[1] / pc[2] + intr.cy
        if not (0 <= px < intr.width and 0 <= py < intr.height):
            return False
        scene = self._ensure_scene()
        o = T_world_camera[:3, 3]
        dvec = point - o
        ray = np.concatenate([o, dvec / np.linalg.norm(dvec)]).astype(np.float32)[None]
        ans = scene.cast_rays(_tensor(ray))
        t_hit = float(ans["t_hit"].numpy()[0])
        if instance_id < 0:  # an empty point: visible when nothing lies between the camera and it
            return t_hit >= float(np.linalg.norm(dvec)) - 0.05
        if not np.isfinite(t_hit):
            return False
        return int(self._tri_instance[int(ans["primitive_ids"].numpy()[0])]) == instance_id
