"""What a simulated world is made of, as read from a scene file: walls, furniture, objects, the human, the start.

The loader (`drivers.sim.scene`) builds these from YAML; the simulator, the renderer and the geometry read them.
They are frozen dataclasses, in metres and radians (scene files give degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from drivers.interfaces import Pose2D

FURNITURE_TYPES = ("table", "counter", "shelf", "chair")
SHAPES = ("box", "cylinder", "sphere", "ellipsoid")
CONTAINER_TYPES = ("bowl", "basket")
HUMAN_MODES = ("after_seen", "at_times", "on_request", "never")

#: Named colours (RGB, 0..255) a scene may use instead of a triple.
COLOURS: dict[str, tuple[int, int, int]] = {
    "red": (200, 30, 30),
    "green": (40, 160, 50),
    "blue": (40, 70, 200),
    "yellow": (235, 200, 30),
    "orange": (245, 130, 20),
    "tangerine": (250, 110, 10),
    "white": (235, 235, 230),
    "black": (30, 30, 30),
    "grey": (128, 128, 128),
    "gray": (128, 128, 128),
    "brown": (120, 80, 45),
    "wood": (170, 125, 80),
    "beige": (215, 200, 170),
    "pink": (235, 140, 170),
    "purple": (120, 50, 150),
    "cream": (240, 225, 190),
    "silver": (190, 190, 195),
    "dark_grey": (70, 70, 75),
    "light_grey": (200, 200, 200),
}

CHAIR_SEAT_HEIGHT = 0.45
CHAIR_SEAT_THICKNESS = 0.05
TABLE_TOP_THICKNESS = 0.04
SHELF_BOARD_THICKNESS = 0.03


@dataclass(frozen=True)
class Wall:
    """A straight wall segment from (x1, y1) to (x2, y2)."""

    x1: float
    y1: float
    x2: float
    y2: float
    thickness: float = 0.1
    height: float = 2.5


@dataclass(frozen=True)
class Furniture:
    """A piece of furniture: a box footprint `size[0]` x `size[1]` (local x, y), height `size[2]`.

    Attributes:
        levels: heights (m, from the floor) of the surfaces objects can stand on: the top for a table or counter,
            the board tops for a shelf, none for a chair.
    """

    name: str
    type: str
    size: tuple[float, float, float]
    pose: Pose2D
    colour: tuple[int, int, int]
    levels: tuple[float, ...]
    line: int = 0

    def contains_xy(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether (x, y) lies over the footprint, shrunk by `margin` on every side."""
        lx, ly = local_xy(self.pose, x, y)
        return abs(lx) <= self.size[0] / 2 - margin and abs(ly) <= self.size[1] / 2 - margin


@dataclass(frozen=True)
class ObjectSpec:
    """A movable object: graspable items and containers.

    Attributes:
        extents: full extents (x, y, z) in the object's frame (a cylinder's and a sphere's axis is z).
        on: the furniture (or container, or "floor") it starts on; `level` picks a shelf board.
        at: start position (x, y) in the world; `yaw` its heading in radians.
        container: None for an item; "bowl" or "basket" for a container.
        wall: wall thickness of a container.
    """

    name: str
    shape: str
    extents: tuple[float, float, float]
    colour: tuple[int, int, int]
    on: str
    at: tuple[float, float]
    yaw: float = 0.0
    level: int = -1
    graspable: bool = True
    specular: bool = False
    container: str | None = None
    wall: float = 0.01
    line: int = 0


@dataclass(frozen=True)
class HumanSpec:
    """The human who relocates a target object.

    Attributes:
        target: the object the human moves.
        mode: "after_seen" (relocate `delay_s` after the robot first sees the target, `count` times, each time
            after it was seen again), "at_times" (at the robot times in `times`), "on_request" (`delay_s` after each
            `Human.request`, at most `count` times: a benchmark asks after the robot first localized it), or
            "never".
        surfaces: the furniture the human may put it on (empty: every table and counter).
    """

    target: str = "orange"
    mode: str = "after_seen"
    count: int = 1
    delay_s: float = 3.0
    times: tuple[float, ...] = ()
    surfaces: tuple[str, ...] = ()


@dataclass(frozen=True)
class Scene:
    """A whole simulated world, as read from a scene file."""

    name: str
    size: tuple[float, float]
    walls: tuple[Wall, ...]
    furniture: tuple[Furniture, ...]
    objects: tuple[ObjectSpec, ...]
    start: Pose2D
    human: HumanSpec
    description: str = ""
    path: str = "<memory>"
    furniture_by_name: dict[str, Furniture] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        self.furniture_by_name.update({f.name: f for f in self.furniture})

    def object(self, name: str) -> ObjectSpec:
        """The object named `name`. Raises KeyError."""
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    @property
    def all_walls(self) -> tuple[Wall, ...]:
        """The room's four outer walls followed by the interior walls."""
        w, h = self.size
        outer = (Wall(0, 0, w, 0), Wall(w, 0, w, h), Wall(w, h, 0, h), Wall(0, h, 0, 0))
        return outer + self.walls


def local_xy(pose: Pose2D, x: float, y: float) -> tuple[float, float]:
    """(x, y) expressed in the frame of `pose`."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    dx, dy = x - pose.x, y - pose.y
    return c * dx + s * dy, -s * dx + c * dy


def surface_height(scene: Scene, spec: ObjectSpec) -> float:
    """The height of the surface an object starts on (its bottom), in metres from the floor."""
    if spec.on == "floor":
        return 0.0
    if spec.on in scene.furniture_by_name:
        f = scene.furniture_by_name[spec.on]
        return f.levels[spec.level] if spec.level >= 0 else f.levels[-1]
    c = scene.object(spec.on)
    return surface_height(scene, c) + c.wall
