"""Scene files: the data a simulated world is built from, and their loader with ``path:line:`` errors.

A scene is a YAML mapping; `docs/simulator.md` documents every key. The loader works on the node tree of
`yaml.compose`, so that every error names the file and line of the value at fault, and raises `SceneError` (a
`ValueError` whose ``str()`` is one paragraph).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from drivers.interfaces import Pose2D

SCENES_DIR = Path(__file__).resolve().parent / "scenes"

FURNITURE_TYPES = ("table", "counter", "shelf", "chair")
SHAPES = ("box", "cylinder", "sphere", "ellipsoid")
CONTAINER_TYPES = ("bowl", "basket")
HUMAN_MODES = ("after_seen", "at_times", "never")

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


class SceneError(ValueError):
    """A malformed scene file. ``str()`` is one paragraph: ``path:line: what is wrong; what was expected``."""

    def __init__(self, path: str, line: int, message: str) -> None:
        super().__init__(f"{path}:{line}: {message}")
        self.path = path
        self.line = line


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
            after it was seen again), "at_times" (at the robot times in `times`), or "never".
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


# --------------------------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------------------------


class _Reader:
    """Reads typed values from yaml nodes, raising `SceneError` with the node's line."""

    def __init__(self, path: str) -> None:
        self.path = path
        self._ctor = yaml.SafeLoader("")

    def fail(self, node: yaml.Node | None, message: str) -> SceneError:
        line = node.start_mark.line + 1 if node is not None else 1
        return SceneError(self.path, line, message)

    def mapping(self, node: yaml.Node, what: str, allowed: tuple[str, ...]) -> dict[str, yaml.Node]:
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, f"{what} must be a mapping; got {self._kind(node)}")
        out: dict[str, yaml.Node] = {}
        for k, v in node.value:
            # Keys are read as raw text: YAML 1.1 would turn a key `on` into True.
            key = k.value if isinstance(k, yaml.ScalarNode) else None
            if not isinstance(key, str):
                raise self.fail(k, f"{what}: keys must be strings; got {key!r}")
            if key not in allowed:
                raise self.fail(k, f"{what}: unknown key {key!r}; expected one of {', '.join(allowed)}")
            if key in out:
                raise self.fail(k, f"{what}: duplicate key {key!r}")
            out[key] = v
        return out

    def sequence(self, node: yaml.Node, what: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            raise self.fail(node, f"{what} must be a list; got {self._kind(node)}")
        return list(node.value)

    def scalar(self, node: yaml.Node, what: str) -> Any:
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"{what} must be a single value; got {self._kind(node)}")
        return self._ctor.construct_object(node)

    def string(self, node: yaml.Node, what: str, choices: tuple[str, ...] = ()) -> str:
        v = self.scalar(node, what)
        if not isinstance(v, str) or not v.strip():
            raise self.fail(node, f"{what} must be a non-empty string; got {v!r}")
        if choices and v not in choices:
            raise self.fail(node, f"{what} is {v!r}; expected one of {', '.join(choices)}")
        return v

    def number(self, node: yaml.Node, what: str, lo: float | None = None, hi: float | None = None) -> float:
        v = self.scalar(node, what)
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise self.fail(node, f"{what} must be a number; got {v!r}")
        if lo is not None and v < lo:
            raise self.fail(node, f"{what} is {v}; expected at least {lo}")
        if hi is not None and v > hi:
            raise self.fail(node, f"{what} is {v}; expected at most {hi}")
        return float(v)

    def integer(self, node: yaml.Node, what: str, lo: int | None = None) -> int:
        v = self.scalar(node, what)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(node, f"{what} must be an integer; got {v!r}")
        if lo is not None and v < lo:
            raise self.fail(node, f"{what} is {v}; expected at least {lo}")
        return v

    def boolean(self, node: yaml.Node, what: str) -> bool:
        v = self.scalar(node, what)
        if not isinstance(v, bool):
            raise self.fail(node, f"{what} must be true or false; got {v!r}")
        return v

    def numbers(
        self, node: yaml.Node, what: str, lengths: tuple[int, ...], lo: float | None = None
    ) -> tuple[float, ...]:
        items = self.sequence(node, what)
        if len(items) not in lengths:
            want = " or ".join(str(n) for n in lengths)
            raise self.fail(node, f"{what} must have {want} numbers; got {len(items)}")
        return tuple(self.number(i, f"{what}[{k}]", lo=lo) for k, i in enumerate(items))

    def colour(self, node: yaml.Node, what: str) -> tuple[int, int, int]:
        if isinstance(node, yaml.ScalarNode):
            name = self.string(node, what)
            if name not in COLOURS:
                raise self.fail(
                    node, f"{what}: unknown colour {name!r}; expected [r, g, b] or one of {', '.join(COLOURS)}"
                )
            return COLOURS[name]
        vals = self.numbers(node, what, (3,), lo=0)
        if any(v > 255 for v in vals):
            raise self.fail(node, f"{what} must hold values in 0..255; got {list(vals)}")
        return (int(vals[0]), int(vals[1]), int(vals[2]))

    @staticmethod
    def _kind(node: yaml.Node) -> str:
        if isinstance(node, yaml.MappingNode):
            return "a mapping"
        if isinstance(node, yaml.SequenceNode):
            return "a list"
        return f"{node.value!r}"


_TOP_KEYS = ("name", "description", "size", "walls", "furniture", "objects", "containers", "start", "human")
_FURN_KEYS = ("name", "type", "size", "pose", "colour", "levels")
_OBJ_KEYS = ("name", "shape", "size", "colour", "on", "at", "yaw", "level", "graspable", "specular")
_CONT_KEYS = ("name", "type", "size", "colour", "on", "at", "yaw", "level", "wall")
_HUMAN_KEYS = ("target", "mode", "count", "delay_s", "times", "surfaces")
_WALL_KEYS = ("from", "to", "thickness", "height")


def scene_path(name_or_path: str | Path) -> Path:
    """Resolve a built-in scene name (``S1``..``S4``) or a file path to a path."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    return SCENES_DIR / f"{name_or_path}.yaml"


def list_scenes() -> list[str]:
    """The names of the built-in scenes."""
    return sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))


def load_scene(name_or_path: str | Path) -> Scene:
    """Load a scene by built-in name (``S1``..``S4``) or path.

    Raises:
        SceneError: the file is missing, is not YAML, or breaks the format (with ``path:line:``).
    """
    path = scene_path(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        known = ", ".join(list_scenes())
        raise SceneError(str(path), 1, f"cannot read the scene file ({e.strerror}); built-in scenes: {known}") from e
    return parse_scene(text, str(path))


def parse_scene(text: str, path: str = "<memory>") -> Scene:
    """Parse scene YAML text; `path` names it in errors.

    Raises:
        SceneError: with ``path:line:`` of the fault.
    """
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark is not None else 1
        raise SceneError(path, line, f"not valid YAML: {e.problem or e}") from e
    r = _Reader(path)
    if root is None:
        raise SceneError(path, 1, "the scene file is empty; expected a mapping with size, furniture, objects, start")
    top = r.mapping(root, "the scene", _TOP_KEYS)
    for key in ("size", "start"):
        if key not in top:
            raise r.fail(root, f"the scene has no {key!r}; it is required")
    name = r.string(top["name"], "name") if "name" in top else Path(path).stem
    description = r.string(top["description"], "description") if "description" in top else ""
    sx, sy = r.numbers(top["size"], "size", (2,), lo=1.0)

    def inside(node: yaml.Node, what: str, x: float, y: float) -> None:
        if not (0 <= x <= sx and 0 <= y <= sy):
            raise r.fail(node, f"{what} ({x}, {y}) lies outside the room [0, {sx}] x [0, {sy}]")

    walls: list[Wall] = []
    for i, wn in enumerate(r.sequence(top["walls"], "walls") if "walls" in top else []):
        w = r.mapping(wn, f"walls[{i}]", _WALL_KEYS)
        for key in ("from", "to"):
            if key not in w:
                raise r.fail(wn, f"walls[{i}] has no {key!r}; expected from: [x, y] and to: [x, y]")
        a = r.numbers(w["from"], f"walls[{i}].from", (2,))
        b = r.numbers(w["to"], f"walls[{i}].to", (2,))
        inside(w["from"], f"walls[{i}].from", *a)
        inside(w["to"], f"walls[{i}].to", *b)
        th = r.number(w["thickness"], f"walls[{i}].thickness", lo=0.02) if "thickness" in w else 0.1
        hh = r.number(w["height"], f"walls[{i}].height", lo=0.1) if "height" in w else 2.5
        walls.append(Wall(a[0], a[1], b[0], b[1], th, hh))

    names: dict[str, int] = {}

    def new_name(node: yaml.Node, what: str) -> str:
        n = r.string(node, what)
        if n in names or n == "floor":
            raise r.fail(node, f"{what} {n!r} is already used (line {names.get(n, 0)}); names must be unique")
        names[n] = node.start_mark.line + 1
        return n

    furniture: list[Furniture] = []
    for i, fn in enumerate(r.sequence(top["furniture"], "furniture") if "furniture" in top else []):
        f = r.mapping(fn, f"furniture[{i}]", _FURN_KEYS)
        for key in ("name", "type", "size", "pose"):
            if key not in f:
                raise r.fail(fn, f"furniture[{i}] has no {key!r}; it is required")
        fname = new_name(f["name"], f"furniture[{i}].name")
        ftype = r.string(f["type"], f"{fname}: type", FURNITURE_TYPES)
        size = r.numbers(f["size"], f"{fname}: size", (3,), lo=0.05)
        px, py, pyaw = r.numbers(f["pose"], f"{fname}: pose [x, y, yaw_deg]", (3,))
        inside(f["pose"], f"{fname}: pose", px, py)
        default_colour = {"table": "wood", "counter": "beige", "shelf": "brown", "chair": "dark_grey"}[ftype]
        colour = r.colour(f["colour"], f"{fname}: colour") if "colour" in f else COLOURS[default_colour]
        if ftype == "shelf":
            if "levels" not in f:
                raise r.fail(fn, f"{fname}: a shelf needs 'levels' (board heights in metres)")
            levels = r.numbers(f["levels"], f"{fname}: levels", tuple(range(1, 9)), lo=0.0)
            if any(b <= a for a, b in itertools.pairwise(levels)) or levels[-1] > size[2]:
                raise r.fail(f["levels"], f"{fname}: levels must increase and not exceed the height {size[2]}")
        elif "levels" in f:
            raise r.fail(f["levels"], f"{fname}: only a shelf has 'levels'")
        elif ftype in ("table", "counter"):
            levels = (size[2],)
        else:
            levels = ()
        furniture.append(
            Furniture(
                fname,
                ftype,
                (size[0], size[1], size[2]),
                Pose2D(px, py, math.radians(pyaw)),
                colour,
                levels,
                fn.start_mark.line + 1,
            )
        )
    furn_by_name = {f.name: f for f in furniture}

    objects: list[ObjectSpec] = []
    containers_seen: dict[str, ObjectSpec] = {}

    def placement(o: dict[str, yaml.Node], node: yaml.Node, oname: str) -> tuple[str, tuple[float, float], int]:
        for key in ("on", "at"):
            if key not in o:
                raise r.fail(node, f"{oname} has no {key!r}; expected on: <furniture, container or floor>, at: [x, y]")
        on = r.string(o["on"], f"{oname}: on")
        ax, ay = r.numbers(o["at"], f"{oname}: at", (2,))
        inside(o["at"], f"{oname}: at", ax, ay)
        level = r.integer(o["level"], f"{oname}: level", lo=0) if "level" in o else -1
        if on == "floor":
            return on, (ax, ay), level
        if on in containers_seen:
            c = containers_seen[on]
            if math.hypot(ax - c.at[0], ay - c.at[1]) > max(c.extents[0], c.extents[1]) / 2:
                raise r.fail(o["at"], f"{oname}: at ({ax}, {ay}) is not inside the container {on!r}")
            return on, (ax, ay), level
        if on not in furn_by_name:
            known = ", ".join(["floor", *furn_by_name, *containers_seen])
            raise r.fail(o["on"], f"{oname}: on {on!r} names no furniture or container defined above; known: {known}")
        fu = furn_by_name[on]
        if not fu.levels:
            raise r.fail(o["on"], f"{oname}: a {fu.type} has no surface to stand on")
        if level >= len(fu.levels):
            raise r.fail(o["level"], f"{oname}: level {level} does not exist; {on!r} has {len(fu.levels)} levels")
        if not fu.contains_xy(ax, ay, margin=0.02):
            raise r.fail(o["at"], f"{oname}: at ({ax}, {ay}) is not on the surface of {on!r}")
        return on, (ax, ay), level

    for i, cn in enumerate(r.sequence(top["containers"], "containers") if "containers" in top else []):
        c = r.mapping(cn, f"containers[{i}]", _CONT_KEYS)
        for key in ("name", "type", "size"):
            if key not in c:
                raise r.fail(cn, f"containers[{i}] has no {key!r}; it is required")
        cname = new_name(c["name"], f"containers[{i}].name")
        ctype = r.string(c["type"], f"{cname}: type", CONTAINER_TYPES)
        if ctype == "bowl":
            d, h = r.numbers(c["size"], f"{cname}: size [diameter, height]", (2,), lo=0.03)
            ext = (d, d, h)
            shape = "cylinder"
        else:
            bx, by, bz = r.numbers(c["size"], f"{cname}: size [x, y, z]", (3,), lo=0.03)
            ext = (bx, by, bz)
            shape = "box"
        colour = r.colour(c["colour"], f"{cname}: colour") if "colour" in c else COLOURS["brown"]
        on, at, level = placement(c, cn, cname)
        yaw = math.radians(r.number(c["yaw"], f"{cname}: yaw")) if "yaw" in c else 0.0
        wall = r.number(c["wall"], f"{cname}: wall", lo=0.003, hi=0.05) if "wall" in c else 0.01
        spec = ObjectSpec(
            cname, shape, ext, colour, on, at, yaw, level, False, False, ctype, wall, cn.start_mark.line + 1
        )
        containers_seen[cname] = spec
        objects.append(spec)

    for i, on_ in enumerate(r.sequence(top["objects"], "objects") if "objects" in top else []):
        o = r.mapping(on_, f"objects[{i}]", _OBJ_KEYS)
        for key in ("name", "shape", "size"):
            if key not in o:
                raise r.fail(on_, f"objects[{i}] has no {key!r}; it is required")
        oname = new_name(o["name"], f"objects[{i}].name")
        shape = r.string(o["shape"], f"{oname}: shape", SHAPES)
        lengths = {"box": (3,), "ellipsoid": (3,), "cylinder": (2,), "sphere": (1,)}[shape]
        what = {"box": "[x, y, z]", "ellipsoid": "[x, y, z]", "cylinder": "[diameter, height]", "sphere": "[diameter]"}
        vals = r.numbers(o["size"], f"{oname}: size {what[shape]}", lengths, lo=0.005)
        ext3 = (
            (vals[0], vals[1], vals[2])
            if len(vals) == 3
            else (vals[0], vals[0], vals[1])
            if len(vals) == 2
            else (vals[0], vals[0], vals[0])
        )
        colour = r.colour(o["colour"], f"{oname}: colour") if "colour" in o else COLOURS["grey"]
        on, at, level = placement(o, on_, oname)
        yaw = math.radians(r.number(o["yaw"], f"{oname}: yaw")) if "yaw" in o else 0.0
        graspable = r.boolean(o["graspable"], f"{oname}: graspable") if "graspable" in o else True
        specular = r.boolean(o["specular"], f"{oname}: specular") if "specular" in o else False
        objects.append(
            ObjectSpec(
                oname, shape, ext3, colour, on, at, yaw, level, graspable, specular, None, 0.01, on_.start_mark.line + 1
            )
        )

    stx, sty, styaw = r.numbers(top["start"], "start [x, y, yaw_deg]", (3,))
    inside(top["start"], "start", stx, sty)
    start = Pose2D(stx, sty, math.radians(styaw))

    human = HumanSpec()
    if "human" in top:
        hum = r.mapping(top["human"], "human", _HUMAN_KEYS)
        target = r.string(hum["target"], "human.target") if "target" in hum else "orange"
        if target not in names or target in furn_by_name:
            raise r.fail(hum.get("target", top["human"]), f"human.target {target!r} names no object of this scene")
        mode = r.string(hum["mode"], "human.mode", HUMAN_MODES) if "mode" in hum else "after_seen"
        count = r.integer(hum["count"], "human.count", lo=0) if "count" in hum else 1
        delay = r.number(hum["delay_s"], "human.delay_s", lo=0.0) if "delay_s" in hum else 3.0
        times: tuple[float, ...] = ()
        if "times" in hum:
            times = tuple(r.number(t, "human.times[]", lo=0.0) for t in r.sequence(hum["times"], "human.times"))
        surfaces: tuple[str, ...] = ()
        if "surfaces" in hum:
            surfaces = tuple(r.string(s, "human.surfaces[]") for s in r.sequence(hum["surfaces"], "human.surfaces"))
            for s, sn in zip(surfaces, hum["surfaces"].value, strict=True):
                if s not in furn_by_name or not furn_by_name[s].levels:
                    raise r.fail(sn, f"human.surfaces: {s!r} is no table, counter or shelf of this scene")
        if mode == "at_times" and not times:
            raise r.fail(top["human"], "human.mode is at_times but human.times is empty")
        human = HumanSpec(target, mode, count, delay, times, surfaces)
    elif "orange" not in names:
        human = HumanSpec(mode="never")

    return Scene(
        name=name,
        size=(sx, sy),
        walls=tuple(walls),
        furniture=tuple(furniture),
        objects=tuple(objects),
        start=start,
        human=human,
        description=description,
        path=path,
    )


def surface_height(scene: Scene, spec: ObjectSpec) -> float:
    """The height of the surface an object starts on (its bottom), in metres from the floor."""
    if spec.on == "floor":
        return 0.0
    if spec.on in scene.furniture_by_name:
        f = scene.furniture_by_name[spec.on]
        return f.levels[spec.level] if spec.level >= 0 else f.levels[-1]
    c = scene.object(spec.on)
    return surface_height(scene, c) + c.wall
