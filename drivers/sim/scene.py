"""Scene files: their loader with ``path:line:`` errors, and (re-exported) the data a simulated world is built from.

A scene is a YAML mapping; `docs/simulator.md` documents every key. The loader reads it with the one reader of
files a user writes (`dream_bt.userfile`, which refuses hostile YAML before composing) and checks the node tree
with `drivers.sim.scene_reader`, so that every error names the file and line of the value at fault, and raises
`SceneError` (a `ValueError` whose ``str()`` is one paragraph). The dataclasses it builds live in
`drivers.sim.scene_model`; they are importable from here too, as they always were.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import yaml

from dream_bt.userfile import UserFileError, compose_yaml
from drivers.interfaces import Pose2D
from drivers.sim.scene_model import (
    CHAIR_SEAT_HEIGHT,
    CHAIR_SEAT_THICKNESS,
    COLOURS,
    CONTAINER_TYPES,
    FURNITURE_TYPES,
    HUMAN_MODES,
    SHAPES,
    SHELF_BOARD_THICKNESS,
    TABLE_TOP_THICKNESS,
    Furniture,
    HumanSpec,
    ObjectSpec,
    Scene,
    Wall,
    local_xy,
    surface_height,
)
from drivers.sim.scene_reader import NodeReader, SceneError

SCENES_DIR = Path(__file__).resolve().parent / "scenes"

__all__ = [
    "CHAIR_SEAT_HEIGHT",
    "CHAIR_SEAT_THICKNESS",
    "COLOURS",
    "CONTAINER_TYPES",
    "FURNITURE_TYPES",
    "HUMAN_MODES",
    "SCENES_DIR",
    "SHAPES",
    "SHELF_BOARD_THICKNESS",
    "TABLE_TOP_THICKNESS",
    "Furniture",
    "HumanSpec",
    "ObjectSpec",
    "Scene",
    "SceneError",
    "Wall",
    "list_scenes",
    "load_scene",
    "local_xy",
    "parse_scene",
    "scene_path",
    "surface_height",
]


# --------------------------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------------------------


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

    The sections are read in dependency order (walls, furniture, containers, objects, start, human), each by its
    own step of `_SceneParser`, so that a reference (`on:`, `human.target`) can only name what is defined above.

    Raises:
        SceneError: with ``path:line:`` of the fault.
    """
    root = _compose(text, path)
    return _SceneParser(path).parse(root)


def _compose(text: str, path: str) -> yaml.Node:
    """The YAML node tree of the text.

    Raises:
        SceneError: the text is not YAML or is empty.
    """
    # The one reader of files a user writes: it refuses alias bombs, deep nesting and huge values first.
    try:
        root = compose_yaml(text, path)
    except UserFileError as e:
        raise SceneError(path, e.line or 1, e.message) from None
    if root is None:
        raise SceneError(path, 1, "the scene file is empty; expected a mapping with size, furniture, objects, start")
    return root


class _SceneParser:
    """The steps of reading one scene file: one method per section, sharing the names defined so far.

    Args:
        path: the file, as errors name it.
    """

    def __init__(self, path: str) -> None:
        self.path = path
        self.r = NodeReader(path)
        self.size = (0.0, 0.0)
        self.names: dict[str, int] = {}  # every furniture, container and object name → its line
        self.furniture: dict[str, Furniture] = {}
        self.containers: dict[str, ObjectSpec] = {}

    def parse(self, root: yaml.Node) -> Scene:
        """The whole scene from the root node.

        Raises:
            SceneError: with ``path:line:`` of the fault.
        """
        r = self.r
        top = r.mapping(root, "the scene", _TOP_KEYS)
        for key in ("size", "start"):
            if key not in top:
                raise r.fail(root, f"the scene has no {key!r}; it is required")
        name = r.string(top["name"], "name") if "name" in top else Path(self.path).stem
        description = r.string(top["description"], "description") if "description" in top else ""
        sx, sy = r.numbers(top["size"], "size", (2,), lo=1.0)
        self.size = (sx, sy)
        walls = [self.wall(i, n) for i, n in enumerate(self.section(top, "walls"))]
        furniture = [self.furniture_piece(i, n) for i, n in enumerate(self.section(top, "furniture"))]
        containers = [self.container(i, n) for i, n in enumerate(self.section(top, "containers"))]
        objects = [self.item(i, n) for i, n in enumerate(self.section(top, "objects"))]
        start = self.start(top["start"])
        return Scene(
            name=name,
            size=(sx, sy),
            walls=tuple(walls),
            furniture=tuple(furniture),
            objects=tuple(containers + objects),
            start=start,
            human=self.human(top),
            description=description,
            path=self.path,
        )

    def section(self, top: dict[str, yaml.Node], key: str) -> list[yaml.Node]:
        """The entries of a list section (none if the section is absent)."""
        return self.r.sequence(top[key], key) if key in top else []

    def inside(self, node: yaml.Node, what: str, x: float, y: float) -> None:
        """Check that (x, y) lies in the room.

        Raises:
            SceneError: at `node` if it does not.
        """
        sx, sy = self.size
        if not (0 <= x <= sx and 0 <= y <= sy):
            raise self.r.fail(node, f"{what} ({x}, {y}) lies outside the room [0, {sx}] x [0, {sy}]")

    def new_name(self, node: yaml.Node, what: str) -> str:
        """A furniture, container or object name, checked to be new.

        Raises:
            SceneError: if the name is empty, "floor", or already used.
        """
        n = self.r.string(node, what)
        if n in self.names or n == "floor":
            raise self.r.fail(node, f"{what} {n!r} is already used (line {self.names.get(n, 0)}); names must be unique")
        self.names[n] = node.start_mark.line + 1
        return n

    def colour(self, node: yaml.Node, what: str) -> tuple[int, int, int]:
        """A colour: a name of `COLOURS` or [r, g, b] in 0..255.

        Raises:
            SceneError: for an unknown name or values out of range.
        """
        r = self.r
        if isinstance(node, yaml.ScalarNode):
            name = r.string(node, what)
            if name not in COLOURS:
                known = ", ".join(COLOURS)
                raise r.fail(node, f"{what}: unknown colour {name!r}; expected [r, g, b] or one of {known}")
            return COLOURS[name]
        vals = r.numbers(node, what, (3,), lo=0)
        if any(v > 255 for v in vals):
            raise r.fail(node, f"{what} must hold values in 0..255; got {list(vals)}")
        return (int(vals[0]), int(vals[1]), int(vals[2]))

    # ---------------------------------------------------------------------------------------------- sections
    def wall(self, i: int, node: yaml.Node) -> Wall:
        """`walls[i]`: from, to, and optional thickness and height."""
        r = self.r
        w = r.mapping(node, f"walls[{i}]", _WALL_KEYS)
        for key in ("from", "to"):
            if key not in w:
                raise r.fail(node, f"walls[{i}] has no {key!r}; expected from: [x, y] and to: [x, y]")
        a = r.numbers(w["from"], f"walls[{i}].from", (2,))
        b = r.numbers(w["to"], f"walls[{i}].to", (2,))
        self.inside(w["from"], f"walls[{i}].from", *a)
        self.inside(w["to"], f"walls[{i}].to", *b)
        th = r.number(w["thickness"], f"walls[{i}].thickness", lo=0.02) if "thickness" in w else 0.1
        hh = r.number(w["height"], f"walls[{i}].height", lo=0.1) if "height" in w else 2.5
        return Wall(a[0], a[1], b[0], b[1], th, hh)

    def furniture_piece(self, i: int, node: yaml.Node) -> Furniture:
        """`furniture[i]`: name, type, size, pose, optional colour, and a shelf's levels."""
        r = self.r
        f = r.mapping(node, f"furniture[{i}]", _FURN_KEYS)
        for key in ("name", "type", "size", "pose"):
            if key not in f:
                raise r.fail(node, f"furniture[{i}] has no {key!r}; it is required")
        fname = self.new_name(f["name"], f"furniture[{i}].name")
        ftype = r.string(f["type"], f"{fname}: type", FURNITURE_TYPES)
        size = r.numbers(f["size"], f"{fname}: size", (3,), lo=0.05)
        px, py, pyaw = r.numbers(f["pose"], f"{fname}: pose [x, y, yaw_deg]", (3,))
        self.inside(f["pose"], f"{fname}: pose", px, py)
        default_colour = {"table": "wood", "counter": "beige", "shelf": "brown", "chair": "dark_grey"}[ftype]
        colour = self.colour(f["colour"], f"{fname}: colour") if "colour" in f else COLOURS[default_colour]
        levels = self.levels(f, node, fname, ftype, size[2])
        piece = Furniture(
            fname,
            ftype,
            (size[0], size[1], size[2]),
            Pose2D(px, py, math.radians(pyaw)),
            colour,
            levels,
            node.start_mark.line + 1,
        )
        self.furniture[fname] = piece
        return piece

    def levels(
        self, f: dict[str, yaml.Node], node: yaml.Node, fname: str, ftype: str, height: float
    ) -> tuple[float, ...]:
        """The surfaces of a piece: a shelf's board heights, a table's or counter's top, none for a chair."""
        r = self.r
        if ftype == "shelf":
            if "levels" not in f:
                raise r.fail(node, f"{fname}: a shelf needs 'levels' (board heights in metres)")
            levels = r.numbers(f["levels"], f"{fname}: levels", tuple(range(1, 9)), lo=0.0)
            if any(b <= a for a, b in itertools.pairwise(levels)) or levels[-1] > height:
                raise r.fail(f["levels"], f"{fname}: levels must increase and not exceed the height {height}")
            return levels
        if "levels" in f:
            raise r.fail(f["levels"], f"{fname}: only a shelf has 'levels'")
        return (height,) if ftype in ("table", "counter") else ()

    def placement(self, o: dict[str, yaml.Node], node: yaml.Node, oname: str) -> tuple[str, tuple[float, float], int]:
        """Where a container or object starts: (support, (x, y), level), checked against what is defined above."""
        r = self.r
        for key in ("on", "at"):
            if key not in o:
                raise r.fail(node, f"{oname} has no {key!r}; expected on: <furniture, container or floor>, at: [x, y]")
        on = r.string(o["on"], f"{oname}: on")
        ax, ay = r.numbers(o["at"], f"{oname}: at", (2,))
        self.inside(o["at"], f"{oname}: at", ax, ay)
        level = r.integer(o["level"], f"{oname}: level", lo=0) if "level" in o else -1
        if on == "floor":
            return on, (ax, ay), level
        if on in self.containers:
            c = self.containers[on]
            if math.hypot(ax - c.at[0], ay - c.at[1]) > max(c.extents[0], c.extents[1]) / 2:
                raise r.fail(o["at"], f"{oname}: at ({ax}, {ay}) is not inside the container {on!r}")
            return on, (ax, ay), level
        if on not in self.furniture:
            known = ", ".join(["floor", *self.furniture, *self.containers])
            raise r.fail(o["on"], f"{oname}: on {on!r} names no furniture or container defined above; known: {known}")
        fu = self.furniture[on]
        if not fu.levels:
            raise r.fail(o["on"], f"{oname}: a {fu.type} has no surface to stand on")
        if level >= len(fu.levels):
            raise r.fail(o["level"], f"{oname}: level {level} does not exist; {on!r} has {len(fu.levels)} levels")
        if not fu.contains_xy(ax, ay, margin=0.02):
            raise r.fail(o["at"], f"{oname}: at ({ax}, {ay}) is not on the surface of {on!r}")
        return on, (ax, ay), level

    def container(self, i: int, node: yaml.Node) -> ObjectSpec:
        """`containers[i]`: a bowl ([diameter, height]) or a basket ([x, y, z]) and its placement."""
        r = self.r
        c = r.mapping(node, f"containers[{i}]", _CONT_KEYS)
        for key in ("name", "type", "size"):
            if key not in c:
                raise r.fail(node, f"containers[{i}] has no {key!r}; it is required")
        cname = self.new_name(c["name"], f"containers[{i}].name")
        ctype = r.string(c["type"], f"{cname}: type", CONTAINER_TYPES)
        if ctype == "bowl":
            d, h = r.numbers(c["size"], f"{cname}: size [diameter, height]", (2,), lo=0.03)
            ext = (d, d, h)
            shape = "cylinder"
        else:
            bx, by, bz = r.numbers(c["size"], f"{cname}: size [x, y, z]", (3,), lo=0.03)
            ext = (bx, by, bz)
            shape = "box"
        colour = self.colour(c["colour"], f"{cname}: colour") if "colour" in c else COLOURS["brown"]
        on, at, level = self.placement(c, node, cname)
        yaw = math.radians(r.number(c["yaw"], f"{cname}: yaw")) if "yaw" in c else 0.0
        wall = r.number(c["wall"], f"{cname}: wall", lo=0.003, hi=0.05) if "wall" in c else 0.01
        spec = ObjectSpec(
            cname, shape, ext, colour, on, at, yaw, level, False, False, ctype, wall, node.start_mark.line + 1
        )
        self.containers[cname] = spec
        return spec

    def item(self, i: int, node: yaml.Node) -> ObjectSpec:
        """`objects[i]`: name, shape and size, placement, and optional colour, yaw, graspable, specular."""
        r = self.r
        o = r.mapping(node, f"objects[{i}]", _OBJ_KEYS)
        for key in ("name", "shape", "size"):
            if key not in o:
                raise r.fail(node, f"objects[{i}] has no {key!r}; it is required")
        oname = self.new_name(o["name"], f"objects[{i}].name")
        shape = r.string(o["shape"], f"{oname}: shape", SHAPES)
        lengths = {"box": (3,), "ellipsoid": (3,), "cylinder": (2,), "sphere": (1,)}[shape]
        what = {"box": "[x, y, z]", "ellipsoid": "[x, y, z]", "cylinder": "[diameter, height]", "sphere": "[diameter]"}
        vals = r.numbers(o["size"], f"{oname}: size {what[shape]}", lengths, lo=0.005)
        # a cylinder's and a sphere's size is given by diameter: the x and y extents are the same
        ext3 = (vals[0], vals[0], vals[-1]) if len(vals) < 3 else (vals[0], vals[1], vals[2])
        colour = self.colour(o["colour"], f"{oname}: colour") if "colour" in o else COLOURS["grey"]
        on, at, level = self.placement(o, node, oname)
        yaw = math.radians(r.number(o["yaw"], f"{oname}: yaw")) if "yaw" in o else 0.0
        graspable = r.boolean(o["graspable"], f"{oname}: graspable") if "graspable" in o else True
        specular = r.boolean(o["specular"], f"{oname}: specular") if "specular" in o else False
        return ObjectSpec(
            oname, shape, ext3, colour, on, at, yaw, level, graspable, specular, None, 0.01, node.start_mark.line + 1
        )

    def start(self, node: yaml.Node) -> Pose2D:
        """`start: [x, y, yaw_deg]`, in the room."""
        stx, sty, styaw = self.r.numbers(node, "start [x, y, yaw_deg]", (3,))
        self.inside(node, "start", stx, sty)
        return Pose2D(stx, sty, math.radians(styaw))

    def human(self, top: dict[str, yaml.Node]) -> HumanSpec:
        """The `human` block (default: relocate the orange once if there is one, else nobody moves anything)."""
        r = self.r
        if "human" not in top:
            return HumanSpec() if "orange" in self.names else HumanSpec(mode="never")
        hum = r.mapping(top["human"], "human", _HUMAN_KEYS)
        target = r.string(hum["target"], "human.target") if "target" in hum else "orange"
        if target not in self.names or target in self.furniture:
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
                if s not in self.furniture or not self.furniture[s].levels:
                    raise r.fail(sn, f"human.surfaces: {s!r} is no table, counter or shelf of this scene")
        if mode == "at_times" and not times:
            raise r.fail(top["human"], "human.mode is at_times but human.times is empty")
        return HumanSpec(target, mode, count, delay, times, surfaces)
