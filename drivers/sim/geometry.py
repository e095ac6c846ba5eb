"""Triangle meshes and boxes for the simulated world: primitives, furniture, containers, and 2D footprints.

Meshes are plain numpy arrays (vertices (N, 3) float64, triangles (M, 3) int32) so that they can be merged and
moved cheaply; the renderer hands the merged mesh to Open3D.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from drivers.sim.scene import (
    CHAIR_SEAT_HEIGHT,
    CHAIR_SEAT_THICKNESS,
    SHELF_BOARD_THICKNESS,
    TABLE_TOP_THICKNESS,
    Furniture,
    ObjectSpec,
    Wall,
)

Mesh = tuple[NDArray[np.float64], NDArray[np.int32]]


@dataclass(frozen=True)
class Box:
    """An oriented box: 4x4 pose of its centre (world frame) and half extents."""

    pose: NDArray[np.float64]
    half: tuple[float, float, float]
    owner: str = ""

    @property
    def center(self) -> NDArray[np.float64]:
        return self.pose[:3, 3]


def pose_xyz_yaw(x: float, y: float, z: float, yaw: float) -> NDArray[np.float64]:
    """A 4x4 transform: rotation `yaw` about z, then translation (x, y, z)."""
    c, s = math.cos(yaw), math.sin(yaw)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:3, 3] = (x, y, z)
    return m


def transform(mesh: Mesh, pose: NDArray[np.float64]) -> Mesh:
    """The mesh with its vertices moved by a 4x4 pose."""
    v, t = mesh
    return v @ pose[:3, :3].T + pose[:3, 3], t


def merge(meshes: list[Mesh]) -> Mesh:
    """One mesh holding all `meshes`."""
    if not meshes:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32)
    vs, ts, off = [], [], 0
    for v, t in meshes:
        vs.append(v)
        ts.append(t + off)
        off += len(v)
    return np.concatenate(vs), np.concatenate(ts).astype(np.int32)


_BOX_TRIS = np.array(
    [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
     [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]],
    dtype=np.int32,
)  # fmt: skip


def box_mesh(half: tuple[float, float, float], pose: NDArray[np.float64] | None = None) -> Mesh:
    """A box of half extents `half`, centred at the origin (or at `pose`)."""
    hx, hy, hz = half
    v = np.array(
        [[-hx, -hy, -hz], [hx, -hy, -hz], [hx, hy, -hz], [-hx, hy, -hz],
         [-hx, -hy, hz], [hx, -hy, hz], [hx, hy, hz], [-hx, hy, hz]]
    )  # fmt: skip
    m: Mesh = (v, _BOX_TRIS.copy())
    return transform(m, pose) if pose is not None else m


def lathe(profile: list[tuple[float, float]], segments: int = 24, rx: float = 1.0, ry: float = 1.0) -> Mesh:
    """Revolve a (radius, z) polyline about z; radii are scaled by (rx, ry) along x and y."""
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ca, sa = np.cos(ang), np.sin(ang)
    verts = []
    for r, z in profile:
        verts.append(np.stack([r * rx * ca, r * ry * sa, np.full(segments, z)], axis=1))
    v = np.concatenate(verts)
    tris = []
    for i in range(len(profile) - 1):
        a = i * segments
        b = (i + 1) * segments
        for j in range(segments):
            k = (j + 1) % segments
            tris.append((a + j, a + k, b + k))
            tris.append((a + j, b + k, b + j))
    return v, np.array(tris, dtype=np.int32)


def ellipsoid_mesh(ext: tuple[float, float, float], rings: int = 10, segments: int = 18) -> Mesh:
    """An ellipsoid with full extents `ext`, centred at the origin."""
    phis = np.linspace(0, np.pi, rings + 1)
    profile = [(math.sin(p), -math.cos(p)) for p in phis]
    v, t = lathe(profile, segments)
    return v * np.array(ext) / 2, t


def cylinder_mesh(ext: tuple[float, float, float], segments: int = 20) -> Mesh:
    """A closed cylinder along z with full extents `ext` (an elliptic section when ext[0] != ext[1])."""
    h = ext[2] / 2
    profile = [(0.0, -h), (1.0, -h), (1.0, h), (0.0, h)]
    return lathe(profile, segments, ext[0] / 2, ext[1] / 2)


def bowl_mesh(diameter: float, height: float, wall: float) -> Mesh:
    """An open bowl standing on z = 0: a truncated cone with a wall and a flat bottom."""
    r_top = diameter / 2
    r_bot = 0.55 * r_top
    profile = [(0.0, 0.0), (r_bot, 0.0), (r_top, height), (r_top - wall, height), (r_bot - wall, wall), (0.0, wall)]
    return lathe(profile, 24)


def basket_mesh(ext: tuple[float, float, float], wall: float) -> Mesh:
    """An open box (floor and four walls) standing on z = 0, with full extents `ext`."""
    x, y, z = ext[0] / 2, ext[1] / 2, ext[2]
    parts = [
        box_mesh((x, y, wall / 2), pose_xyz_yaw(0, 0, wall / 2, 0)),
        box_mesh((wall / 2, y, z / 2), pose_xyz_yaw(x - wall / 2, 0, z / 2, 0)),
        box_mesh((wall / 2, y, z / 2), pose_xyz_yaw(-x + wall / 2, 0, z / 2, 0)),
        box_mesh((x, wall / 2, z / 2), pose_xyz_yaw(0, y - wall / 2, z / 2, 0)),
        box_mesh((x, wall / 2, z / 2), pose_xyz_yaw(0, -y + wall / 2, z / 2, 0)),
    ]
    return merge(parts)


def object_local_mesh(spec: ObjectSpec) -> Mesh:
    """The mesh of an object in its own frame: origin at the centre of its extents (containers too)."""
    if spec.container == "bowl":
        v, t = bowl_mesh(spec.extents[0], spec.extents[2], spec.wall)
        return v - np.array([0, 0, spec.extents[2] / 2]), t
    if spec.container == "basket":
        v, t = basket_mesh(spec.extents, spec.wall)
        return v - np.array([0, 0, spec.extents[2] / 2]), t
    ext = spec.extents
    if spec.shape == "box":
        return box_mesh((ext[0] / 2, ext[1] / 2, ext[2] / 2))
    if spec.shape == "cylinder":
        return cylinder_mesh(ext)
    return ellipsoid_mesh(ext)


def furniture_boxes(f: Furniture) -> list[Box]:
    """The solid parts of a piece of furniture, as oriented boxes in the world frame."""
    sx, sy, sz = f.size
    p = f.pose
    out: list[Box] = []

    def part(lx: float, ly: float, lz: float, hx: float, hy: float, hz: float) -> None:
        c, s = math.cos(p.theta), math.sin(p.theta)
        out.append(Box(pose_xyz_yaw(p.x + c * lx - s * ly, p.y + s * lx + c * ly, lz, p.theta), (hx, hy, hz), f.name))

    if f.type == "counter":
        part(0, 0, sz / 2, sx / 2, sy / 2, sz / 2)
    elif f.type == "table":
        t = TABLE_TOP_THICKNESS
        part(0, 0, sz - t / 2, sx / 2, sy / 2, t / 2)
        leg = 0.025
        for ux in (-1, 1):
            for uy in (-1, 1):
                part(ux * (sx / 2 - 0.06), uy * (sy / 2 - 0.06), (sz - t) / 2, leg, leg, (sz - t) / 2)
    elif f.type == "shelf":
        b = SHELF_BOARD_THICKNESS
        side = 0.02
        part(-sx / 2 + side / 2, 0, sz / 2, side / 2, sy / 2, sz / 2)
        part(sx / 2 - side / 2, 0, sz / 2, side / 2, sy / 2, sz / 2)
        part(0, sy / 2 - side / 2, sz / 2, sx / 2, side / 2, sz / 2)  # back panel on the local +y side
        tops = sorted({*f.levels, sz})
        for lv in tops:
            zc = max(lv - b / 2, b / 2)
            part(0, 0, zc, sx / 2 - side, sy / 2 - side / 2, b / 2)
    else:  # chair: seat, backrest and legs
        seat = CHAIR_SEAT_HEIGHT
        st = CHAIR_SEAT_THICKNESS
        part(0, 0, seat - st / 2, sx / 2, sy / 2, st / 2)
        part(0, sy / 2 - 0.025, (seat + sz) / 2, sx / 2, 0.025, (sz - seat) / 2)
        for ux in (-1, 1):
            for uy in (-1, 1):
                part(ux * (sx / 2 - 0.03), uy * (sy / 2 - 0.03), (seat - st) / 2, 0.02, 0.02, (seat - st) / 2)
    return out


def _touches(x: float, y: float, other: Wall) -> bool:
    """Whether the point (x, y) lies on `other`: within its half thickness of its centre line."""
    dx, dy = other.x2 - other.x1, other.y2 - other.y1
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, ((x - other.x1) * dx + (y - other.y1) * dy) / length2))
    return math.hypot(x - (other.x1 + t * dx), y - (other.y1 + t * dy)) <= other.thickness / 2 + 1e-6


def wall_box(w: Wall, others: Sequence[Wall] = ()) -> Box:
    """A wall as a box, from end to end; an end that meets one of `others` grows by half the thickness, so that
    corners and T-joints close, while a free end (a door's jamb) stays where the scene file puts it."""
    dx, dy = w.x2 - w.x1, w.y2 - w.y1
    length = math.hypot(dx, dy)
    ux, uy = (dx / length, dy / length) if length > 0 else (1.0, 0.0)
    grow = [
        w.thickness / 2 if any(_touches(x, y, o) for o in others if o is not w) else 0.0
        for x, y in ((w.x1, w.y1), (w.x2, w.y2))
    ]
    # The box runs from (x1, y1) - grow[0] u to (x2, y2) + grow[1] u.
    shift = (grow[1] - grow[0]) / 2
    return Box(
        pose_xyz_yaw((w.x1 + w.x2) / 2 + shift * ux, (w.y1 + w.y2) / 2 + shift * uy, w.height / 2, math.atan2(dy, dx)),
        ((length + grow[0] + grow[1]) / 2, w.thickness / 2, w.height / 2),
        "wall",
    )


def wall_boxes(walls: Sequence[Wall]) -> list[Box]:
    """The boxes of a scene's walls (`Scene.all_walls`), each end grown only where it meets another wall."""
    return [wall_box(w, walls) for w in walls]


# --------------------------------------------------------------------------------------------------------------
# 2D footprints (separating-axis test between oriented rectangles)
# --------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Rect:
    """An oriented rectangle in the plane: centre, half extents, heading."""

    cx: float
    cy: float
    hx: float
    hy: float
    yaw: float
    owner: str = ""

    def corners(self) -> NDArray[np.float64]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        ax = np.array([c, s]) * self.hx
        ay = np.array([-s, c]) * self.hy
        ctr = np.array([self.cx, self.cy])
        return np.array([ctr - ax - ay, ctr + ax - ay, ctr + ax + ay, ctr - ax + ay])


def rect_of_box(b: Box) -> Rect:
    """The footprint of a box with a vertical axis."""
    yaw = math.atan2(b.pose[1, 0], b.pose[0, 0])
    return Rect(float(b.pose[0, 3]), float(b.pose[1, 3]), b.half[0], b.half[1], yaw, b.owner)


def rects_overlap(a: Rect, b: Rect) -> bool:
    """Whether two oriented rectangles overlap (touching counts as overlap)."""
    ca, cb = a.corners(), b.corners()
    for r in (a, b):
        c, s = math.cos(r.yaw), math.sin(r.yaw)
        for axis in (np.array([c, s]), np.array([-s, c])):
            pa, pb = ca @ axis, cb @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True
