"""The ray-cast renderer against analytic distances, and the D435i depth model's statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drivers.interfaces import D435I_640X480
from drivers.sim.depth_noise import DepthNoiseConfig, apply_depth_noise
from drivers.sim.render import Renderer
from drivers.sim.scene import parse_scene
from drivers.sim.world import World

BOX_SCENE = """size: [6, 6]
start: [1, 1, 0]
furniture:
  - {name: block, type: counter, size: [1.0, 1.0, 0.9], pose: [3, 3, 0]}
objects:
  - {name: can, shape: cylinder, size: [0.066, 0.122], colour: red, on: floor, at: [5, 5], specular: true}
"""


def look(eye: tuple[float, float, float], forward: tuple[float, float, float]) -> np.ndarray:
    """A camera-to-world pose (optical frame: z forward, x right, y down) at `eye` looking along `forward`."""
    z = np.array(forward, dtype=float)
    z /= np.linalg.norm(z)
    up = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2], t[:3, 3] = x, y, z, eye
    return t


@pytest.fixture(scope="module")
def box_world() -> World:
    return World.from_scene(parse_scene(BOX_SCENE, "box.yaml"))


def test_depth_matches_analytic_distance_to_a_box_face(box_world: World) -> None:
    r = Renderer(box_world)
    k = D435I_640X480
    res = r.render(look((1.0, 3.0, 0.5), (1, 0, 0)), k)  # full resolution, facing the box's -x face at x = 2.5
    u, v = np.meshgrid(np.arange(k.width) + 0.5, np.arange(k.height) + 0.5)
    z = 1.5
    y_w = 3.0 - z * (u - k.cx) / k.fx
    z_w = 0.5 - z * (v - k.cy) / k.fy
    on_face = (np.abs(y_w - 3.0) < 0.49) & (z_w > 0.01) & (z_w < 0.89)
    assert on_face.sum() > 50_000
    block_id = box_world.instance_by_name("block").id
    assert np.all(res.instance[on_face] == block_id)
    assert np.max(np.abs(res.depth[on_face] - z)) < 1e-4
    # above the box the rays reach the far wall, whose inner face is at x = 5.95 (z-depth 4.95)
    above = (z_w > 0.95) & (z_w < 2.4) & (np.abs(y_w - 3.0) < 0.4)
    wall = box_world.instance_by_name("wall_1").id
    assert np.all(res.instance[above] == wall)
    assert np.max(np.abs(res.depth[above] - 4.95)) < 1e-3
    assert res.color.dtype == np.uint8 and res.color.shape == (480, 640, 3)


def test_depth_to_the_top_face_from_above(box_world: World) -> None:
    r = Renderer(box_world)
    k = D435I_640X480.scaled(160, 120)
    res = r.render(look((3.0, 3.0, 2.0), (0, 0, -1)), k)
    centre = res.depth[50:70, 70:90]
    assert np.allclose(centre, 1.1, atol=1e-4)  # the top at 0.9 m, camera at 2.0 m
    assert res.normals[60, 80] == pytest.approx([0, 0, 1], abs=1e-5)


EMPTY_SCENE = """size: [{w}, {w}]
start: [1, 1, 0]
"""


def wall_depth(distance: float, seed: int, cfg: DepthNoiseConfig | None = None, room: float = 6.0) -> np.ndarray:
    w = World.from_scene(parse_scene(EMPTY_SCENE.format(w=room), "empty.yaml"))
    r = Renderer(w)
    k = D435I_640X480.scaled(320, 240)
    x_wall = room - 0.05
    res = r.render(look((x_wall - distance, room / 2, 1.2), (1, 0, 0)), k)
    cos_v = res.cos_view
    rng = np.random.default_rng(seed)
    return apply_depth_noise(res.depth, res.instance, cos_v, np.zeros(0, np.int32), rng, cfg or DepthNoiseConfig())


def test_depth_noise_grows_with_the_square_of_distance() -> None:
    d2 = wall_depth(2.0, seed=1)
    d1 = wall_depth(1.0, seed=2)
    v2, v1 = d2[d2 > 0], d1[d1 > 0]
    assert abs(v2.mean() - 2.0) < 0.005
    assert v2.std() == pytest.approx(0.04, rel=0.1)  # about 2 % at 2 m
    assert v1.std() == pytest.approx(0.01, rel=0.15)
    assert v2.std() / v1.std() == pytest.approx(4.0, rel=0.2)


def test_missing_pixels_and_the_zero_policy() -> None:
    d = wall_depth(2.0, seed=3)
    missing = float(np.mean(d == 0))
    assert 0.005 < missing < 0.02  # random dropout (no edges in this view)
    assert np.all(np.isfinite(d)) and d.dtype == np.float32
    assert np.allclose(d[d > 0] * 1000, np.round(d[d > 0] * 1000), atol=1e-2)  # 1 mm steps


def test_no_return_beyond_range() -> None:
    d = wall_depth(7.0, seed=4, room=10.0)
    assert np.all(d[:120] == 0)  # the upper half sees the wall (7 m) or nothing; the floor below is nearer
    near = wall_depth(0.2, seed=4)
    assert np.all(near == 0)


def test_edges_and_specular_objects_give_holes() -> None:
    w = World.from_scene(parse_scene(BOX_SCENE, "box.yaml"))
    r = Renderer(w)
    k = D435I_640X480.scaled(320, 240)
    can = w.objects["can"].position
    res = r.render(look((5.0 - 0.6, 5.0, 0.3), (1, 0, -0.3 / 0.6 * 0.0)), k)
    can_id = w.objects["can"].instance_id
    mask = res.instance == can_id
    assert mask.sum() > 500
    cos_v = res.cos_view
    spec = np.array([can_id], dtype=np.int32)
    d = apply_depth_noise(res.depth, res.instance, cos_v, spec, np.random.default_rng(0), DepthNoiseConfig())
    assert np.mean(d[mask] == 0) > 0.7
    assert math.isfinite(float(can[0]))
    # the box edge against the far wall: most edge pixels are missing
    res2 = r.render(look((1.0, 3.0, 0.5), (1, 0, 0)), k)
    cos2 = res2.cos_view
    d2 = apply_depth_noise(res2.depth, res2.instance, cos2, spec, np.random.default_rng(0), DepthNoiseConfig())
    edge = np.zeros_like(res2.instance, dtype=bool)
    edge[:, 1:] |= res2.instance[:, 1:] != res2.instance[:, :-1]
    assert np.mean(d2[edge] == 0) > 0.4
