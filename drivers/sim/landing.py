# ruff: noqa: N803, N806 - math names (T_world_base, R) follow the robotics convention
"""Where a loose object comes to rest: the supports under a point, the robot's rear basket, and settling.

Every object that leaves the gripper (released or slipped) and every object pushed off its surface lands by one
rule (docs/simulator.md, "Base, arm, gripper, grasping"): on the highest support under its centre (a container's
inner floor, a furniture top or shelf board, the robot's rear basket, or the floor), resting on its lowest point,
upright with its yaw kept unless it lies on its side (it tipped over).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from drivers.sim.grasping import extent_along
from drivers.sim.world import ObjectState, World

FloatArray = NDArray[np.float64]

ROBOT_BASKET = "robot_basket"
"""The support name of an object lying in the robot's rear basket (`GroundTruth.object_support`)."""

_UP = np.array([0.0, 0.0, 1.0])

UPRIGHT_COS = math.cos(math.radians(45.0))
"""An object whose own z axis is within 45° of vertical settles upright; beyond, it settles on its side."""


@dataclass(frozen=True)
class RobotBasket:
    """The rear basket on the base as a support: its floor's centre and inner half extents in ``base_link``.

    Attributes:
        centre: the floor's centre in the base frame (the URDF frame ``basket``).
        inner_half: half the inner length (x) and width (y) between the walls.
        wall_height: the walls' height above the floor.
    """

    centre: tuple[float, float, float] = (-0.22, 0.0, 0.30)
    inner_half: tuple[float, float] = (0.13, 0.19)
    wall_height: float = 0.15

    @staticmethod
    def from_urdf(urdf: Path) -> RobotBasket:
        """The basket of a robot description: the frame ``basket`` and the four wall boxes of its link.

        Raises:
            ValueError: the description has no ``basket`` link with four box walls.
        """
        import coal

        from drivers.robot.model import neutral_geometry

        model, geom, data = neutral_geometry(urdf)
        if not model.existFrame("basket"):
            raise ValueError(f"{urdf}:1: no frame 'basket'; expected dream-bt's robot description")
        centre = np.asarray(data.oMf[model.getFrameId("basket")].translation)
        walls = [g for g in geom.geometryObjects if str(g.name).startswith("basket_")]
        if len(walls) != 4 or not all(isinstance(g.geometry, coal.Box) for g in walls):
            raise ValueError(f"{urdf}:1: the basket link has {len(walls)} collision shapes; expected four box walls")
        # Each wall's inner face: its offset from the centre minus half its thickness, along its thin axis.
        hx, hy, top = math.inf, math.inf, 0.0
        for g in walls:
            off = np.asarray(g.placement.translation) - centre
            half = np.asarray(g.geometry.halfSide)
            if half[0] < half[1]:
                hx = min(hx, abs(off[0]) - half[0])
            else:
                hy = min(hy, abs(off[1]) - half[1])
            top = max(top, off[2] + half[2])
        return RobotBasket((float(centre[0]), float(centre[1]), float(centre[2])), (float(hx), float(hy)), float(top))

    def local_xy(self, T_world_base: FloatArray, x: float, y: float) -> tuple[float, float]:
        """A world point's offset from the basket's floor centre, in the base's axes."""
        d = np.array([x, y, 0.0]) - T_world_base[:3, 3]
        lx, ly = T_world_base[:3, 0] @ d, T_world_base[:3, 1] @ d
        return float(lx - self.centre[0]), float(ly - self.centre[1])

    def contains(self, T_world_base: FloatArray, x: float, y: float) -> bool:
        """Whether the world point (x, y) lies over the basket's inner floor."""
        lx, ly = self.local_xy(T_world_base, x, y)
        return abs(lx) < self.inner_half[0] and abs(ly) < self.inner_half[1]

    def floor_z(self, T_world_base: FloatArray) -> float:
        """The basket floor's height in the world."""
        return float(T_world_base[2, 3] + self.centre[2])

    def clamp(self, T_world_base: FloatArray, x: float, y: float, margin: tuple[float, float]) -> tuple[float, float]:
        """The world point (x, y) moved inside the walls, `margin` (half the object's footprint, base axes) clear."""
        lx, ly = self.local_xy(T_world_base, x, y)
        mx = max(self.inner_half[0] - margin[0], 0.0)
        my = max(self.inner_half[1] - margin[1], 0.0)
        cx, cy = float(np.clip(lx, -mx, mx)), float(np.clip(ly, -my, my))
        if (cx, cy) == (lx, ly):
            return x, y
        ax, ay = T_world_base[:3, 0], T_world_base[:3, 1]
        p = T_world_base[:3, 3] + ax * (cx + self.centre[0]) + ay * (cy + self.centre[1])
        return float(p[0]), float(p[1])


def half_height(st: ObjectState, R: FloatArray) -> float:
    """Half the object's vertical extent in orientation `R`."""
    return extent_along(st.spec.shape, st.spec.extents, R, _UP) / 2


def bottom_z(st: ObjectState) -> float:
    """The height of the object's lowest point now."""
    return float(st.pose[2, 3]) - half_height(st, st.pose[:3, :3])


def is_upright(R: FloatArray) -> bool:
    """Whether an object in orientation `R` stands on its own base (its z axis near vertical)."""
    return abs(float(R[2, 2])) >= UPRIGHT_COS


def settle(R: FloatArray) -> FloatArray:
    """The resting orientation nearest to `R`: upright with its yaw, or on its side with its axis horizontal."""
    if is_upright(R):
        yaw = math.atan2(R[1, 0], R[0, 0]) if abs(R[2, 0]) < 0.99 else math.atan2(-R[0, 1], R[1, 1])
        return Rotation.from_euler("z", yaw).as_matrix()
    axis = R[:, 2]
    flat = np.array([axis[0], axis[1], 0.0])
    flat /= np.linalg.norm(flat)
    # The smallest rotation that lays the object's axis flat (an object lying on its side keeps its heading).
    turn, _ = Rotation.align_vectors([flat], [axis])
    out: FloatArray = turn.as_matrix() @ R
    return out


def support_under(
    world: World, basket: RobotBasket, T_world_base: FloatArray, x: float, y: float, z_top: float, exclude: str
) -> tuple[float, str]:
    """The highest support at (x, y) at or below `z_top`: (its height, its name), the robot's basket included."""
    z, name = world.support_below(x, y, z_top, exclude=exclude)
    floor = basket.floor_z(T_world_base)
    if z < floor <= z_top and basket.contains(T_world_base, x, y):
        return floor, ROBOT_BASKET
    return z, name


def rest_pose(st: ObjectState, R: FloatArray, x: float, y: float, support_z: float) -> FloatArray:
    """The pose of the object at (x, y) in orientation `R` with its lowest point on a surface at `support_z`."""
    pose = np.eye(4)
    pose[:3, :3] = R
    pose[:3, 3] = (x, y, support_z + half_height(st, R))
    return pose


def land(
    world: World, basket: RobotBasket, T_world_base: FloatArray, name: str, slack_m: float = 0.02
) -> tuple[FloatArray, str, float]:
    """Where a loose object comes to rest from its pose now: (its pose, its support, how far it fell).

    Args:
        world: the world (the object's current pose is where it starts falling from).
        basket: the robot's rear basket.
        T_world_base: the base pose now.
        name: the object.
        slack_m: surfaces up to this far above the object's lowest point still catch it (it was just lifted or
            it sinks into a soft rim).
    """
    st = world.objects[name]
    x, y = float(st.pose[0, 3]), float(st.pose[1, 3])
    R = settle(st.pose[:3, :3])
    bottom = bottom_z(st)
    support_z, support = support_under(world, basket, T_world_base, x, y, bottom + slack_m, exclude=name)
    return rest_pose(st, R, x, y, support_z), support, max(0.0, bottom - support_z)
