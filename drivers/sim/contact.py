# ruff: noqa: N803, N806 - math names (T_world_tcp, R) follow the robotics convention
"""Contact between the moving gripper and loose objects: pushing, tipping over, rolling and falling.

Kinematic (docs/simulator.md, "Base, arm, gripper, grasping"): while the arm moves, the gripper's collision shapes
(the two finger pads at the current opening, the gripper body, the camera stand) are tested with coal against the
primitive of every free object near the TCP. An object they penetrate is pushed out along the horizontal part of
the contact normal, by the distance that clears it plus a margin, and stays on its support; a push high on a tall,
narrow object tips it over instead, and a sphere rolls on. An object whose centre leaves its support falls onto
what is below (`drivers.sim.landing`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from drivers.sim.grasping import extent_along
from drivers.sim.landing import ROBOT_BASKET, RobotBasket, bottom_z, half_height, is_upright, rest_pose, support_under
from drivers.sim.world import ObjectState, World

FloatArray = NDArray[np.float64]

GRIPPER_LINKS = ("left_finger", "right_finger", "gripper_base", "camera_mount")
"""The robot-description links whose collision shapes touch objects (the pads, the body, the camera stand)."""


@dataclass(frozen=True)
class ContactConfig:
    """How the moving gripper disturbs loose objects.

    Attributes:
        enabled: test contacts at all (off: the fingers pass through objects, as before issue 11).
        radius_m: only objects whose centre lies this close to the TCP are tested.
        substep_m: a tick in which the TCP travels farther is tested at intermediate poses this far apart, so that
            a fast finger does not pass through a small object between two ticks.
        max_substeps: at most this many intermediate poses per tick.
        push_margin_m: a pushed object ends this far clear of the shape that pushed it.
        friction: the object-support friction coefficient mu of the tipping test: a push at height h above the
            object's bottom tips it (rather than sliding it) when h lies above its centre of mass and
            mu * h > b / 2, b its footprint's width along the push (statics of a rigid block: the push needed to
            slide it, mu m g, turns it about its far bottom edge once its moment exceeds m g b / 2).
        roll_m: a pushed sphere rolls on this far beyond the push.
        fall_event_m: a push that drops an object farther than this onto the support below is a fall (`fell`).
        include_camera: test the camera stand too.
    """

    enabled: bool = True
    radius_m: float = 0.25
    substep_m: float = 0.01
    max_substeps: int = 8
    push_margin_m: float = 0.003
    friction: float = 0.5
    roll_m: float = 0.08
    fall_event_m: float = 0.02
    include_camera: bool = True


@dataclass(frozen=True)
class GripperShape:
    """One collision shape of the gripper, fixed in the TCP frame.

    Attributes:
        name: the shape's name in the robot description.
        geometry: the coal shape.
        T_tcp_shape: its pose in the TCP frame at full opening.
        finger: +1 for the left pad (TCP +y), -1 for the right pad, 0 for a shape that does not move with the
            fingers.
        radius: its bounding sphere's radius about its origin.
    """

    name: str
    geometry: coal.CollisionGeometry
    T_tcp_shape: FloatArray
    finger: int
    radius: float

    def in_world(self, T_world_tcp: FloatArray, closed_by: float) -> FloatArray:
        """The shape's world pose with the fingers closed by `closed_by` from full opening (each pad half)."""
        T = self.T_tcp_shape
        if self.finger:
            T = T.copy()
            T[1, 3] -= self.finger * closed_by / 2
        out: FloatArray = T_world_tcp @ T
        return out


def gripper_shapes(urdf: Path, include_camera: bool = True) -> list[GripperShape]:
    """The gripper's collision shapes from a robot description, placed in the TCP frame.

    Raises:
        ValueError: the description lacks a gripper link or the ``tcp`` frame.
    """
    from drivers.robot.model import neutral_geometry

    model, geom, data = neutral_geometry(urdf)
    if not model.existFrame("tcp"):
        raise ValueError(f"{urdf}:1: no frame 'tcp'; expected dream-bt's robot description")
    tcp_inv = data.oMf[model.getFrameId("tcp")].inverse()
    links = GRIPPER_LINKS if include_camera else GRIPPER_LINKS[:3]
    out: list[GripperShape] = []
    for g in geom.geometryObjects:
        link = str(model.frames[g.parentFrame].name)
        if link not in links:
            continue
        T = np.asarray((tcp_inv * data.oMi[g.parentJoint] * g.placement).homogeneous)
        finger = {"left_finger": 1, "right_finger": -1}.get(link, 0)
        g.geometry.computeLocalAABB()
        radius = float(g.geometry.aabb_radius) + float(np.linalg.norm(g.geometry.aabb_center))
        out.append(GripperShape(str(g.name), g.geometry, T, finger, radius))
    if {s.finger for s in out} != {-1, 0, 1}:
        raise ValueError(f"{urdf}:1: no finger pads and gripper body; expected links {', '.join(links)}")
    return out


def object_geometry(st: ObjectState) -> tuple[coal.CollisionGeometry, float]:
    """An object's coal primitive (centred on its pose) and its bounding radius."""
    ext = np.asarray(st.spec.extents, dtype=float)
    shape = st.spec.shape
    geometry: coal.CollisionGeometry
    if shape == "box":
        geometry = coal.Box(*ext)
    elif shape == "cylinder":
        geometry = coal.Cylinder(float(max(ext[0], ext[1])) / 2, float(ext[2]))
    elif shape == "sphere":
        geometry = coal.Sphere(float(ext[0]) / 2)
    else:
        geometry = coal.Ellipsoid(*(ext / 2))
    return geometry, float(np.linalg.norm(ext)) / 2


def _tf(T: FloatArray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


@dataclass(frozen=True)
class _Touch:
    shape: GripperShape
    T_shape: FloatArray
    normal: FloatArray  # from the shape into the object
    point: FloatArray
    depth: float


class ContactModel:
    """Pushes, tips and drops the loose objects that the moving gripper's shapes touch.

    Args:
        config: the contact parameters.
        shapes: the gripper's shapes (`gripper_shapes`).
        max_opening: the opening at which the shapes were described (the gripper's full opening, m).
    """

    def __init__(self, config: ContactConfig, shapes: Iterable[GripperShape], max_opening: float) -> None:
        self.cfg = config
        self.shapes = list(shapes)
        self.max_opening = max_opening
        self._geometry: dict[str, tuple[coal.CollisionGeometry, float]] = {}
        self._touching: set[str] = set()  # objects pushed at the previous test: one `pushed` event per episode
        self._request = coal.CollisionRequest(coal.CollisionRequestFlag.CONTACT, 1)

    def forget(self) -> None:
        """Nothing is touched now (the next touch of an object is a new `pushed` episode)."""
        self._touching = set()

    def near(self, world: World, tcp: FloatArray) -> list[ObjectState]:
        """The free objects (not held, not containers) whose centre lies within `radius_m` of the TCP."""
        r2 = self.cfg.radius_m**2
        return [
            st
            for st in world.objects.values()
            if not st.held and not st.spec.container and float(np.sum((st.pose[:3, 3] - tcp) ** 2)) <= r2
        ]

    def step(
        self,
        world: World,
        basket: RobotBasket,
        T_world_base: FloatArray,
        T_world_tcp: FloatArray,
        opening: float,
        motion: FloatArray,
    ) -> list[tuple[str, str]]:
        """Resolve the contacts of the gripper at one pose: move what it penetrates; returns the events.

        Args:
            world: the world (objects are moved in it).
            basket: the robot's rear basket (objects in it stay inside its walls).
            T_world_base: the base pose.
            T_world_tcp: the TCP pose.
            opening: the fingers' opening now (m); the pads are moved in from full opening.
            motion: the TCP's displacement since the previous test (the push direction of a contact straight
                from above an object's centre).

        Returns:
            (kind, detail) of each `pushed`, `tipped` and `fell` event, in order.
        """
        events: list[tuple[str, str]] = []
        touched: set[str] = set()
        candidates = self.near(world, T_world_tcp[:3, 3])
        if not candidates:
            self._touching = set()
            return events
        closed_by = max(0.0, self.max_opening - opening)
        placed = [(s, s.in_world(T_world_tcp, closed_by)) for s in self.shapes]
        for st in candidates:
            geometry, radius = self._object(st)
            for shape, T_shape in placed:
                if np.linalg.norm(T_shape[:3, 3] - st.pose[:3, 3]) > shape.radius + radius:
                    continue
                touch = self._touch(shape, T_shape, geometry, st.pose)
                if touch is None:
                    continue
                direction = _push_direction(touch, st.pose[:3, 3], motion, T_world_tcp)
                events += self._push(world, basket, T_world_base, st, geometry, touch, direction, touched)
                touched.add(st.name)
        self._touching = touched
        return events

    def _object(self, st: ObjectState) -> tuple[coal.CollisionGeometry, float]:
        if st.name not in self._geometry:
            self._geometry[st.name] = object_geometry(st)
        return self._geometry[st.name]

    def _touch(
        self, shape: GripperShape, T_shape: FloatArray, geometry: coal.CollisionGeometry, pose: FloatArray
    ) -> _Touch | None:
        result = coal.CollisionResult()
        if coal.collide(shape.geometry, _tf(T_shape), geometry, _tf(pose), self._request, result) == 0:
            return None
        c = result.getContact(0)
        return _Touch(shape, T_shape, np.asarray(c.normal), np.asarray(c.pos), abs(float(c.penetration_depth)))

    def _clearance(self, touch: _Touch, geometry: coal.CollisionGeometry, pose: FloatArray, u: FloatArray) -> float:
        """The shortest shift of the object along `u` that frees it from the shape (doubling, then bisection)."""
        shape_tf = _tf(touch.T_shape)
        request = coal.CollisionRequest()

        def hits(s: float) -> bool:
            moved = pose.copy()
            moved[:3, 3] += s * u
            result = coal.CollisionResult()
            return bool(coal.collide(touch.shape.geometry, shape_tf, geometry, _tf(moved), request, result))

        lo, hi = 0.0, max(touch.depth, 1e-3)
        while hits(hi) and hi < 0.5:
            lo, hi = hi, 2 * hi
        for _ in range(8):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if hits(mid) else (lo, mid)
        return hi

    def _push(
        self,
        world: World,
        basket: RobotBasket,
        T_world_base: FloatArray,
        st: ObjectState,
        geometry: coal.CollisionGeometry,
        touch: _Touch,
        u: FloatArray,
        touched: set[str],
    ) -> list[tuple[str, str]]:
        """Move one touched object: tip it, or slide (roll) it clear; then let it fall if it left its support."""
        cfg = self.cfg
        R = st.pose[:3, :3]
        bottom = bottom_z(st)
        height = 2 * half_height(st, R)
        lift = float(touch.point[2]) - bottom  # how high above its bottom the push comes
        footprint = extent_along(st.spec.shape, st.spec.extents, R, u)
        events: list[tuple[str, str]] = []
        centre = st.pose[:3, 3]
        if st.spec.shape != "sphere" and is_upright(R) and lift > height / 2 and cfg.friction * lift > footprint / 2:
            # It turns 90° about its far bottom edge: the centre moves by half its footprint and half its height.
            axis = np.cross([0.0, 0.0, 1.0], u)
            R = Rotation.from_rotvec(axis * (math.pi / 2)).as_matrix() @ R
            xy = centre[:2] + u[:2] * (footprint + height) / 2
            events.append(("tipped", f"{st.name}: by {touch.shape.name} at {lift:.2f} m of {height:.2f} m"))
        else:
            shift = self._clearance(touch, geometry, st.pose, u) + cfg.push_margin_m
            if st.spec.shape == "sphere":
                shift += cfg.roll_m
            xy = centre[:2] + u[:2] * shift
            if st.name not in self._touching and st.name not in touched:
                events.append(("pushed", f"{st.name}: {shift * 1000:.0f} mm by {touch.shape.name}"))
        x, y = float(xy[0]), float(xy[1])
        if st.support == ROBOT_BASKET:  # the basket's walls keep it in
            base_R = T_world_base[:3, :3]
            margin = tuple(extent_along(st.spec.shape, st.spec.extents, R, base_R[:, k]) / 2 for k in (0, 1))
            x, y = basket.clamp(T_world_base, x, y, (margin[0], margin[1]))
        # Only a surface at (or just under) its bottom still carries it: off the edge it falls to what is below.
        support_z, support = support_under(world, basket, T_world_base, x, y, bottom + 0.005, exclude=st.name)
        drop = bottom - support_z
        if drop > cfg.fall_event_m:
            events.append(("fell", f"{st.name}: {st.support} -> {support} ({drop:.2f} m)"))
        world.move_object(st.name, rest_pose(st, R, x, y, support_z), support)
        return events


def _push_direction(touch: _Touch, centre: FloatArray, motion: FloatArray, T_world_tcp: FloatArray) -> FloatArray:
    """The horizontal unit direction a contact pushes an object in.

    The contact normal's horizontal part; for a contact from straight above (a finger landing on a flat top), the
    direction from the shape to the object's centre; over the centre itself, the TCP's horizontal motion, else its
    x axis.
    """
    # (vector, the smallest horizontal part that decides): the normal must point at least 0.2 sideways.
    tries = (
        (touch.normal, 0.2 * float(np.linalg.norm(touch.normal))),
        (centre - touch.T_shape[:3, 3], 1e-3),
        (motion, 1e-4),
        (T_world_tcp[:3, 0], 1e-6),
    )
    for v, least in tries:
        h = np.array([v[0], v[1], 0.0])
        n = float(np.linalg.norm(h))
        if n > least:
            out: FloatArray = h / n
            return out
    return np.array([1.0, 0.0, 0.0])
