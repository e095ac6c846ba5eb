"""The human who relocates the target object while the robot works (the paper's dynamic scenes)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from drivers.sim.geometry import pose_xyz_yaw
from drivers.sim.landing import ROBOT_BASKET
from drivers.sim.scene import HumanSpec, Scene
from drivers.sim.world import World

SEEN_RANGE_M = 3.5
SURFACE_MARGIN_M = 0.08
CLEARANCE_M = 0.03
GRID_STEP_M = 0.05


@dataclass(frozen=True)
class Relocation:
    """One move by the human: when, what, from where to where (true world positions)."""

    time: float
    name: str
    from_support: str
    to_support: str
    from_xyz: tuple[float, float, float]
    to_xyz: tuple[float, float, float]


@dataclass
class Human:
    """Relocates `spec.target` according to `spec.mode`, always out of the robot's view.

    Args:
        spec: when and what (from the scene, possibly overridden by `SimConfig.human`).
        world: the world it changes.
        rng: its own generator (seeded from the scene and the run's seed).
    """

    spec: HumanSpec
    world: World
    rng: np.random.Generator
    relocations: list[Relocation] = field(default_factory=list)
    first_seen: float | None = None
    _seen_since_move: bool = False
    _trigger: float | None = None
    _times_left: list[float] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._times_left = sorted(self.spec.times) if self.spec.mode == "at_times" else []

    @property
    def done(self) -> bool:
        """Whether the human will move nothing more."""
        if self.spec.mode == "never" or self.spec.target not in self.world.objects:
            return True
        if self.spec.mode == "at_times":
            return not self._times_left
        return len(self.relocations) >= self.spec.count

    def request(self, now: float) -> None:
        """Ask for a relocation `spec.delay_s` from `now` (mode "on_request"; ignored in the other modes, when the
        human is done, or while a request is pending).

        Args:
            now: the robot time of the request.
        """
        if self.spec.mode == "on_request" and not self.done and self._trigger is None:
            self._trigger = now + self.spec.delay_s

    def update(self, now: float, visible: Callable[[NDArray[np.float64], int], bool]) -> Relocation | None:
        """Called at every camera frame with a test of whether a world point (of an instance) is in view.

        Returns the relocation made at this call, if any.
        """
        if self.done:
            return None
        st = self.world.objects[self.spec.target]
        in_view = (not st.held) and visible(st.position, st.instance_id)
        if self.spec.mode == "after_seen":
            if in_view and not self._seen_since_move:
                self._seen_since_move = True
                if self.first_seen is None:
                    self.first_seen = now
                self._trigger = now + self.spec.delay_s
            if self._trigger is None or now < self._trigger:
                return None
        elif self.spec.mode == "on_request":
            if self._trigger is None or now < self._trigger:
                return None
        elif now < self._times_left[0]:
            return None
        if st.held or st.support == ROBOT_BASKET or in_view:
            return None  # the human waits until the robot looks away (and never takes it from the robot)
        move = self._relocate(now, visible)
        if move is not None:
            self._seen_since_move = False
            self._trigger = None
            if self._times_left:
                self._times_left.pop(0)
        return move

    def _relocate(self, now: float, visible: Callable[[NDArray[np.float64], int], bool]) -> Relocation | None:
        w = self.world
        st = w.objects[self.spec.target]
        candidates = free_places(w, st.name, self.spec.surfaces)
        order = self.rng.permutation(len(candidates))
        for k in order[:200]:
            x, y, top, fname = candidates[int(k)]
            z = top + st.spec.extents[2] / 2
            if visible(np.array([x, y, z]), -1):
                continue
            yaw = float(self.rng.uniform(-math.pi, math.pi))
            before = tuple(float(v) for v in st.position)
            support = st.support
            w.move_object(st.name, pose_xyz_yaw(x, y, z, yaw), fname)
            move = Relocation(now, st.name, support, fname, (before[0], before[1], before[2]), (x, y, z))
            self.relocations.append(move)
            return move
        return None


def free_places(world: World, name: str, surfaces: tuple[str, ...] = ()) -> list[tuple[float, float, float, str]]:
    """Where object `name` could stand: grid points on the tops of `surfaces` (default: every table and counter)
    clear of the other objects, other than its own support (when there is another).

    Returns:
        (x, y, top height, furniture name) for each place.
    """
    st = world.objects[name]
    names = surfaces or tuple(f.name for f in world.scene.furniture if f.type in ("table", "counter"))
    tops = [world.scene.furniture_by_name[n] for n in names]
    others = [o for o in world.objects.values() if o.name != st.name and not o.held]
    r_self = max(st.spec.extents[0], st.spec.extents[1]) / 2
    places: list[tuple[float, float, float, str]] = []
    for f in tops:
        if f.name == st.support and len(tops) > 1:
            continue
        hx, hy = f.size[0] / 2 - SURFACE_MARGIN_M, f.size[1] / 2 - SURFACE_MARGIN_M
        if hx <= 0 or hy <= 0:
            continue
        c, s = math.cos(f.pose.theta), math.sin(f.pose.theta)
        for lx in np.arange(-hx, hx + 1e-9, GRID_STEP_M):
            for ly in np.arange(-hy, hy + 1e-9, GRID_STEP_M):
                x = f.pose.x + c * lx - s * ly
                y = f.pose.y + s * lx + c * ly
                clear = all(
                    math.hypot(o.pose[0, 3] - x, o.pose[1, 3] - y)
                    >= r_self + max(o.spec.extents[0], o.spec.extents[1]) / 2 + CLEARANCE_M
                    for o in others
                )
                if clear:
                    places.append((x, y, f.levels[-1], f.name))
    return places


def place_at_random(scene: Scene, name: str, rng: np.random.Generator) -> tuple[Scene, str]:
    """The scene with object `name` at a random free place on a table or counter, at a random yaw: a benchmark
    trial's random placement, made before the simulator starts (its first frame already shows it there).

    Returns:
        The new scene and the furniture the object stands on (the scene unchanged when no place is free).
    """
    world = World.from_scene(scene)
    places = free_places(world, name)
    if not places:
        return scene, world.objects[name].support
    x, y, _, fname = places[int(rng.integers(len(places)))]
    yaw = float(rng.uniform(-math.pi, math.pi))
    objects = tuple(
        replace(o, on=fname, at=(float(x), float(y)), yaw=yaw, level=-1) if o.name == name else o for o in scene.objects
    )
    return replace(scene, objects=objects), fname


def relocating(scene: Scene, target: str, count: int) -> tuple[HumanSpec, str]:
    """The scene's human, set to move `target` `count` times after the robot first sees it (0: never).

    The scene's delay and surfaces stay; only the object and the count change, so that ``dream-bt run "put the
    apple ..."`` on S1 sees the apple moved, not the scene file's orange.

    Args:
        scene: the scene whose human block is the starting point.
        target: the object the task is about (an object's name in the scene).
        count: how many relocations.

    Returns:
        The human, and a note for the user when the target is not an object of the scene (then nothing moves).
    """
    if count <= 0:
        return replace(scene.human, mode="never"), ""
    names = [o.name for o in scene.objects]
    if target not in names:
        note = (
            f"{scene.name} has no object called {target!r} for the human to move (objects: {', '.join(names)}); "
            "no relocation in this run"
        )
        return replace(scene.human, mode="never"), note
    return replace(scene.human, target=target, mode="after_seen", count=count), ""
