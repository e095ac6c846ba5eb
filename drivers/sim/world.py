"""The simulated world's state: static geometry, movable objects with their true poses, and instance ids.

This is ground truth. The skills never see it; the simulated perception models and the scoring may
(`drivers.sim.Simulator.ground_truth`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from drivers.sim.geometry import (
    Box,
    Mesh,
    Rect,
    furniture_boxes,
    object_local_mesh,
    pose_xyz_yaw,
    rect_of_box,
    wall_boxes,
)
from drivers.sim.scene import COLOURS, ObjectSpec, Scene, surface_height

FLOOR_ID = 1
FIRST_WALL_ID = 2


@dataclass(frozen=True)
class Instance:
    """One entry of the instance table: what a rendered instance id stands for."""

    id: int
    name: str
    kind: str  # "floor", "wall", "furniture", "object", "container"
    colour: tuple[int, int, int]
    specular: bool = False


@dataclass
class ObjectState:
    """A movable object's true state."""

    spec: ObjectSpec
    instance_id: int
    pose: NDArray[np.float64]  # 4x4 world pose of the centre of its extents
    support: str  # "floor", a furniture name, a container name, "robot_basket", or "gripper" while held
    held: bool = False

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def position(self) -> NDArray[np.float64]:
        return self.pose[:3, 3].copy()


@dataclass
class World:
    """Everything that exists in the simulated room, with true poses."""

    scene: Scene
    instances: dict[int, Instance] = field(default_factory=dict)
    static_boxes: list[Box] = field(default_factory=list)  # walls and furniture parts
    static_box_ids: list[int] = field(default_factory=list)
    obstacle_rects: list[Rect] = field(default_factory=list)  # 2D footprints the base cannot enter
    objects: dict[str, ObjectState] = field(default_factory=dict)
    layout_version: int = 0  # bumped whenever an object moves (the renderer rebuilds then)
    _local_meshes: dict[str, Mesh] = field(default_factory=dict)

    @staticmethod
    def from_scene(scene: Scene) -> World:
        """Build the world in its initial state."""
        w = World(scene)
        w.instances[FLOOR_ID] = Instance(FLOOR_ID, "floor", "floor", (175, 170, 160))
        next_id = FIRST_WALL_ID
        for i, b in enumerate(wall_boxes(scene.all_walls)):
            w.instances[next_id] = Instance(next_id, f"wall_{i}", "wall", COLOURS["cream"])
            w.static_boxes.append(b)
            w.static_box_ids.append(next_id)
            w.obstacle_rects.append(rect_of_box(b))
            next_id += 1
        for f in scene.furniture:
            w.instances[next_id] = Instance(next_id, f.name, "furniture", f.colour)
            for b in furniture_boxes(f):
                w.static_boxes.append(b)
                w.static_box_ids.append(next_id)
            # The base cannot drive under furniture: its whole footprint is an obstacle.
            w.obstacle_rects.append(Rect(f.pose.x, f.pose.y, f.size[0] / 2, f.size[1] / 2, f.pose.theta, f.name))
            next_id += 1
        for spec in scene.objects:
            kind = "container" if spec.container else "object"
            w.instances[next_id] = Instance(next_id, spec.name, kind, spec.colour, spec.specular)
            z = surface_height(scene, spec) + spec.extents[2] / 2
            pose = pose_xyz_yaw(spec.at[0], spec.at[1], z, spec.yaw)
            w.objects[spec.name] = ObjectState(spec, next_id, pose, spec.on)
            w._local_meshes[spec.name] = object_local_mesh(spec)
            if spec.container == "basket" and spec.on == "floor":
                w.obstacle_rects.append(
                    Rect(spec.at[0], spec.at[1], spec.extents[0] / 2, spec.extents[1] / 2, spec.yaw, spec.name)
                )
            next_id += 1
        return w

    def local_mesh(self, name: str) -> Mesh:
        """An object's mesh in its own frame."""
        return self._local_meshes[name]

    def move_object(self, name: str, pose: NDArray[np.float64], support: str) -> None:
        """Set an object's true pose and support (bumps the layout version)."""
        st = self.objects[name]
        st.pose = np.array(pose, dtype=float)
        st.support = support
        self.layout_version += 1

    def instance_by_name(self, name: str) -> Instance:
        """The instance entry of an entity. Raises KeyError."""
        for inst in self.instances.values():
            if inst.name == name:
                return inst
        raise KeyError(name)

    def containers(self) -> list[ObjectState]:
        """The container objects."""
        return [o for o in self.objects.values() if o.spec.container]

    def support_below(self, x: float, y: float, z_top: float, exclude: str = "") -> tuple[float, str]:
        """The highest surface below height `z_top` at (x, y): (its height, what it is).

        Containers give their inner floor (when (x, y) lies inside the rim) or their rim; furniture gives its top
        or a shelf board; otherwise the floor at 0.
        """
        best_z, best = 0.0, "floor"
        for f in self.scene.furniture:
            if not f.levels or not f.contains_xy(x, y):
                continue
            for lv in f.levels:
                if best_z < lv <= z_top:
                    best_z, best = lv, f.name
        for c in self.containers():
            if c.name == exclude or c.held:
                continue
            cx, cy, cz = c.pose[:3, 3]
            bottom = cz - c.spec.extents[2] / 2
            if c.spec.container == "bowl":
                inside = math.hypot(x - cx, y - cy) < c.spec.extents[0] / 2 - c.spec.wall
            else:
                yaw = math.atan2(c.pose[1, 0], c.pose[0, 0])
                lx = math.cos(yaw) * (x - cx) + math.sin(yaw) * (y - cy)
                ly = -math.sin(yaw) * (x - cx) + math.cos(yaw) * (y - cy)
                inside = abs(lx) < c.spec.extents[0] / 2 - c.spec.wall and abs(ly) < c.spec.extents[1] / 2 - c.spec.wall
            floor_z = bottom + c.spec.wall
            if inside and best_z < floor_z <= z_top:
                best_z, best = floor_z, c.name
        return best_z, best

    def where_is(self, name: str) -> str:
        """What an object rests on ("floor", a furniture or container name, "robot_basket", or "gripper")."""
        return self.objects[name].support
