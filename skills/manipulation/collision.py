"""The arm's collision check against itself and the scene's boxes, in one Pinocchio call.

`drivers.robot.RobotModel` answers the same question with `self_collision` and `collides_with_boxes`, but the
second builds its coal boxes and runs one Python-level coal test per candidate shape on every call (0.4 ms with
a table and the floor); a planner asks thousands of times. :class:`ArmCollision` puts the boxes into a
Pinocchio geometry model once, beside the robot's own shapes, with the robot model's self-collision pairs and
a pair for every moving shape (arm, gripper, camera) and every box, so that one `pinocchio.computeCollisions`
answers in C++, through a broad phase (coal's dynamic AABB tree, Pinocchio's ``TreeBroadPhaseManager``) that
runs the exact test only where bounding boxes overlap: about 20 µs with a table and the floor, 85 µs with 200
boxes (the exact test of every pair: 70 µs and 0.7 ms). The base's fixed shapes are not paired with the boxes
(the robot model's ``include_base=False``): the floor box touches the chassis by construction.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from drivers.robot import RobotModel
from drivers.robot.model import Box

OBSTACLE_PREFIX = "obstacle_"
"""Geometry names of the boxes: ``obstacle_<index in the given sequence>``."""


def box_text(box: Box) -> str:
    """A box as a short phrase for messages: ``the box at (x, y, z) m``."""
    centre = np.asarray(box[0], dtype=float)
    return f"the box at ({centre[0]:.2f}, {centre[1]:.2f}, {centre[2]:.2f}) m"


class ArmCollision:
    """Self collision and collision with obstacle boxes (robot base frame) for arm configurations.

    Not thread-safe (it holds Pinocchio data); each thread should hold its own.
    """

    def __init__(self, model: RobotModel, boxes: Sequence[Box] = ()) -> None:
        """Load the robot's collision shapes from the model's description and add ``boxes``.

        Args:
            model: the robot model (its URDF gives the shapes).
            boxes: obstacles as (centre xyz, half extents xyz, yaw) in the robot base frame (m).

        Raises:
            ValueError: a box is malformed.
        """
        self.robot = model
        self._pin = pin.buildModelFromUrdf(str(model.urdf_path))
        self._data = self._pin.createData()
        self._robot_geom = pin.buildGeomFromUrdf(self._pin, str(model.urdf_path), pin.COLLISION)
        self._boxes: tuple[Box, ...] = ()
        self.set_boxes(boxes)

    @property
    def boxes(self) -> tuple[Box, ...]:
        """The obstacle boxes checked now."""
        return self._boxes

    def set_boxes(self, boxes: Sequence[Box]) -> None:
        """Replace the obstacle boxes.

        Raises:
            ValueError: a box is not (centre xyz, positive half extents xyz, yaw).
        """
        geom = pin.GeometryModel()
        robot = list(self._robot_geom.geometryObjects)
        for obj in robot:
            geom.addGeometryObject(obj)
        # The robot model's rule: skip pairs on one body or on bodies joined by one joint, and fixed-fixed pairs.
        for i, j in itertools.combinations(range(len(robot)), 2):
            ji, jj = robot[i].parentJoint, robot[j].parentJoint
            if max(ji, jj) > 0 and abs(ji - jj) > 1:
                geom.addCollisionPair(pin.CollisionPair(i, j))
        moving = [i for i, obj in enumerate(robot) if obj.parentJoint > 0]
        for k, box in enumerate(boxes):
            index = geom.addGeometryObject(_box_object(k, box))
            for i in moving:
                geom.addCollisionPair(pin.CollisionPair(i, index))
        self._geom = geom
        self._geom_data = pin.GeometryData(geom)
        self._broad_phase = pin.TreeBroadPhaseManager_DynamicAABBTreeCollisionManager(
            self._pin, self._geom, self._geom_data
        )
        self._boxes = tuple(boxes)

    def collides(self, q: ArrayLike) -> bool:
        """Whether the robot at ``q`` is in self collision or its arm, gripper or camera overlaps a box."""
        qq = np.asarray(q, dtype=float).reshape(6)
        return bool(pin.computeCollisions(self._pin, self._data, self._broad_phase, qq, True))

    def colliding_pairs(self, q: ArrayLike) -> list[tuple[str, str]]:
        """Every colliding pair at ``q`` as shape names, a box named as :func:`box_text` says."""
        qq = np.asarray(q, dtype=float).reshape(6)
        pin.computeCollisions(self._pin, self._data, self._geom, self._geom_data, qq, False)
        objs = self._geom.geometryObjects
        out = []
        for k, pair in enumerate(self._geom.collisionPairs):
            if self._geom_data.collisionResults[k].isCollision():
                out.append((self._name(str(objs[pair.first].name)), self._name(str(objs[pair.second].name))))
        return out

    def boxes_touching(self, q: ArrayLike) -> list[int]:
        """The indices of the boxes that the arm, gripper or camera overlaps at ``q``."""
        qq = np.asarray(q, dtype=float).reshape(6)
        pin.computeCollisions(self._pin, self._data, self._geom, self._geom_data, qq, False)
        objs = self._geom.geometryObjects
        found = set()
        for k, pair in enumerate(self._geom.collisionPairs):
            if self._geom_data.collisionResults[k].isCollision():
                for index in (pair.first, pair.second):
                    name = str(objs[index].name)
                    if name.startswith(OBSTACLE_PREFIX):
                        found.add(int(name.removeprefix(OBSTACLE_PREFIX)))
        return sorted(found)

    def explain(self, q: ArrayLike) -> str | None:
        """What ``q`` collides with, as a phrase (``link3_0 with the box at (0.70, 0.00, 0.38) m``), or None."""
        pairs = self.colliding_pairs(q)
        if not pairs:
            return None
        first, second = pairs[0]
        more = f" (and {len(pairs) - 1} more pairs)" if len(pairs) > 1 else ""
        return f"{first} with {second}{more}"

    def _name(self, name: str) -> str:
        if name.startswith(OBSTACLE_PREFIX):
            return box_text(self._boxes[int(name.removeprefix(OBSTACLE_PREFIX))])
        return name


def _box_object(index: int, box: Box) -> pin.GeometryObject:
    centre, half, yaw = box
    c = np.asarray(centre, dtype=float).reshape(-1)
    h = np.asarray(half, dtype=float).reshape(-1)
    if c.shape != (3,) or h.shape != (3,) or np.any(h <= 0):
        raise ValueError(f"a box is (centre xyz, positive half extents xyz, yaw); got {box!r}")
    placement = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, float(yaw)), c)
    # Fixed in the robot base frame: parent joint 0 (the universe), parent frame 0.
    return pin.GeometryObject(f"{OBSTACLE_PREFIX}{index}", 0, 0, placement, coal.Box(*(2.0 * h)))
