"""One trial of `dream-bt bench navigation`: the go-to tree from the start pose to an object that a human moves once.

A trial is a fresh simulator (the trial's seed), an empty memory, and the go-to task tree (`trees/go_to.xml`) run
by the engine's runner until it ends or a robot-time limit. The human's mode is "on_request": when the robot's
localizer first verifies the target (whichever leaf asked: Localize, LookAround, Reacquire), the benchmark asks the
human, who moves the target `delay_s` later to another table or counter, out of the robot's view.

The trial is scored on the simulator's ground truth, by the paper's criterion (DREAM Sec. IV): the robot stopped,
its true distance to the target is under 1 m, and the target is fully visible in the wrist camera's last frame
(its instance pixels present and none on the image border). The skills never see any of this: the truth is read
by the benchmark only, after or beside the tree.

The engine's tree runner is handed in (`RunTree`, e.g. ``dream_bt.testing.leaf.tick_leaf``) rather than imported:
the skills room uses only the engine's leaf-author API (tests/test_architecture.py), and the composition root
(the CLI) is the one place that joins the two.
"""

from __future__ import annotations

import math
import time
import xml.etree.ElementTree as ET
import zlib
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from drivers.sim.scene import HumanSpec, load_scene
from skills.bench.floorplan import FloorPlan
from skills.bench.processes import trial_sim_seed
from skills.session import SimSession

SUCCESS_DISTANCE_M = 1.0
"""The paper's navigation criterion: the robot stopped within this true distance of the target."""
STOPPED_SPEED = 0.02
"""The base counts as stopped below this speed (m/s, rad/s)."""
MIN_VISIBLE_PIXELS = 12
"""A target shows at least this many instance pixels in the last frame to count as visible (at 320 x 240)."""
DOCKING_RADIUS_M = 0.85
"""The shortest path on the true map ends at the nearest free point this close to the target (d_m)."""
SHORTEST_PATH_CLEARANCE_M = 0.25
"""The base's half width: the true map's free space for the shortest path (a lower bound on any real path)."""


class TreeRun(Protocol):
    """What the runner hands back (``dream_bt.testing.leaf.LeafRun``): how the tree ended, and a node of it."""

    status: str
    message: str
    robot_time_s: float
    result: Any
    leaf: Any


RunTree = Callable[..., TreeRun]
"""``run_tree(tree_xml, session, inputs=..., budget_s=...)``: build a tree from its text and run it on a session."""


@dataclass(frozen=True)
class TrialSpec:
    """Which trial to run.

    Attributes:
        scene: S1..S4 (or a scene file).
        index: the trial's number within its scene (0, 1, ...).
        seed: the benchmark's seed; the trial's simulator seed is `seed * 1000 + index`.
        tree_xml: the go-to tree's text, includes resolved (`inline_includes`).
        time_limit_s: robot seconds before the trial is given up (TIMEOUT).
        width, height: the wrist camera's resolution.
        delay_s: how long after the first localisation the human moves the target.
    """

    scene: str
    index: int
    seed: int
    tree_xml: str
    time_limit_s: float = 300.0
    width: int = 320
    height: int = 240
    delay_s: float = 3.0

    @property
    def sim_seed(self) -> int:
        """The simulator's seed of this trial (fixed by the benchmark's seed and the trial's number)."""
        return trial_sim_seed(self.seed, self.index)


@dataclass
class TrialResult:
    """What one trial did, scored on the ground truth (see the module's criterion).

    Attributes:
        scene, index, seed, target: which trial, and the object it went to.
        success: the paper's criterion held (and the tree succeeded).
        status: how the tree ended (SUCCESS, FAILURE, TIMEOUT, ERROR).
        stage: for a failed trial, where it failed: "acquire" (never localized the target), "approach" (localized
            it, did not arrive), "arrival" (the tree succeeded but the criterion failed); "" on success.
        reason: for a failed trial, why (the failed node and its message, or the criterion that failed).
        robot_time_s: robot time the trial took; wall_s: wall-clock time (not compared between runs).
        path_m: the base's true path length; shortest_m: the shortest path on the true map from the start to
            within `DOCKING_RADIUS_M` of the target's final position (NaN if none).
        distance_m: the base's true distance to the target at the end; visible: the target fully in the last frame.
        stopped: the base was stopped at the end.
        localized_at: robot time of the first verified localisation (NaN: never); relocated: the human moved it.
        replans, reacquisitions: Navigate's replans and Reacquire's attempts; stats: every skill leaf's counters,
            summed by node type.
    """

    scene: str
    index: int
    seed: int
    target: str
    success: bool = False
    status: str = ""
    stage: str = ""
    reason: str = ""
    robot_time_s: float = 0.0
    wall_s: float = 0.0
    path_m: float = 0.0
    shortest_m: float = math.nan
    distance_m: float = math.nan
    visible: bool = False
    stopped: bool = False
    localized_at: float = math.nan
    relocated: bool = False
    replans: int = 0
    reacquisitions: int = 0
    stats: dict[str, dict[str, int]] = field(default_factory=dict)

    def to_json(self, timing: bool = True) -> dict[str, Any]:
        """Plain values (NaN as None); `timing=False` leaves out the wall time, which differs between runs."""
        out: dict[str, Any] = {}
        for k, v in asdict(self).items():
            # Numbers are rounded to a millimetre or a millisecond: what they mean, not float noise.
            out[k] = (None if math.isnan(v) else round(v, 3)) if isinstance(v, float) else v
        out["wall_s"] = round(self.wall_s, 2)
        if not timing:
            del out["wall_s"]
        return out


def inline_includes(path: Path) -> str:
    """The text of a tree file with its ``<include path=...>`` files' trees copied in (one level deep is enough for
    the project's trees), so that it can be built from text; the including file's main tree stays the main one.

    Raises:
        OSError, ET.ParseError: a file that cannot be read or parsed.
    """
    root = ET.parse(path).getroot()
    for inc in list(root.findall("include")):
        other = ET.parse(path.parent / str(inc.get("path"))).getroot()
        root.remove(inc)
        have = {t.get("ID") for t in root.findall("BehaviorTree")}
        for tree in other.findall("BehaviorTree"):
            if tree.get("ID") not in have:
                root.append(tree)
    return ET.tostring(root, encoding="unicode")


def choose_target(spec: TrialSpec) -> str:
    """The trial's target: a seeded choice among the scene's objects that are not containers (in scene order).

    Raises:
        SceneError: the scene cannot be loaded; ValueError: it has no such object.
    """
    names = [o.name for o in load_scene(spec.scene).objects if not o.container]
    if not names:
        raise ValueError(f"scene {spec.scene} has no object to go to")
    rng = np.random.default_rng([spec.seed, zlib.crc32(spec.scene.encode()), spec.index])
    return names[int(rng.integers(len(names)))]


class _WatchedLocalizer:
    """The session's localizer, unchanged, that asks the human to move the target after its first verified answer
    for the target's query (from retrieval or from given images: Localize's newest frames, Navigate's focused
    verification); answers for other queries (the bowl of a pick-and-place task) do not count."""

    def __init__(self, inner: Any, on_found: Callable[[str], None]) -> None:
        self._inner = inner
        self._on_found = on_found

    def localize(self, query: str, *args: Any, **kwargs: Any) -> Any:
        return self._watch(query, self._inner.localize(query, *args, **kwargs))

    def localize_in_images(self, query: str, *args: Any, **kwargs: Any) -> Any:
        return self._watch(query, self._inner.localize_in_images(query, *args, **kwargs))

    def _watch(self, query: str, outcome: Any) -> Any:
        if getattr(outcome, "found", False):
            self._on_found(query)
        return outcome

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


class RelocatingSession:
    """The simulator session as the runner sees it, plus what the benchmark watches: the true path of the base and
    the first localisation of the target (which asks the human to move it, mode "on_request")."""

    def __init__(self, session: SimSession, target: str) -> None:
        self.session = session
        self.target = target
        self.path_m = 0.0
        self.localized_at = math.nan
        pose = session.sim.ground_truth.base_pose()
        self._last = (pose.x, pose.y)
        self._localizer = _WatchedLocalizer(session.localizer, self._found)

    def _found(self, query: str) -> None:
        if query == self.target and math.isnan(self.localized_at):
            self.localized_at = self.session.sim.time
            self.session.sim.human.request(self.session.sim.time)

    def resources(self) -> dict[str, Any]:
        return {**self.session.resources(), "localizer": self._localizer}

    def step(self, dt: float) -> None:
        self.session.step(dt)
        pose = self.session.sim.ground_truth.base_pose()
        self.path_m += math.hypot(pose.x - self._last[0], pose.y - self._last[1])
        self._last = (pose.x, pose.y)

    def stop(self, reason: str) -> None:
        self.session.stop(reason)


def skill_stats(any_node: Any) -> dict[str, dict[str, int]]:
    """Every skill leaf's `stats` in the tree that `any_node` belongs to, summed by node type."""
    root = any_node
    while getattr(root, "parent", None) is not None:
        root = root.parent
    totals: dict[str, dict[str, int]] = {}
    for node in root.iterate():
        stats = getattr(node, "stats", None)
        if isinstance(stats, Mapping):
            into = totals.setdefault(type(node).__name__, {})
            for key, value in stats.items():
                into[key] = into.get(key, 0) + int(value)
    return totals


def target_in_view(session: SimSession, name: str) -> tuple[bool, int]:
    """Whether the target is fully visible in the camera's newest frame: (instance pixels present and none on the
    border, the pixel count). Ground truth: for scoring only."""
    sim = session.sim
    try:
        frame = sim.robot.camera.latest_frame()
    except Exception:  # a dropped or stale stream: nothing is seen
        return False, 0
    ids = np.asarray(sim.ground_truth.instance_ids(frame.frame_id))
    mask = ids == sim.world.objects[name].instance_id
    count = int(mask.sum())
    border = bool(mask[0, :].any() or mask[-1, :].any() or mask[:, 0].any() or mask[:, -1].any())
    return count >= MIN_VISIBLE_PIXELS and not border, count


@dataclass(frozen=True)
class Arrival:
    """Where the base is against the paper's navigation criterion (ground truth: for scoring only).

    Attributes:
        distance_m: the base's true distance to the target on the floor plan.
        visible: the target fully visible in the camera's newest frame (`target_in_view`).
        stopped: the base slower than `STOPPED_SPEED`.
    """

    distance_m: float
    visible: bool
    stopped: bool

    @property
    def met(self) -> bool:
        """Stopped within `SUCCESS_DISTANCE_M` with the target in full view."""
        return self.stopped and self.distance_m < SUCCESS_DISTANCE_M and self.visible


def arrival(session: SimSession, name: str) -> Arrival:
    """The base against the paper's criterion now, for object `name`."""
    sim = session.sim
    pose = sim.ground_truth.base_pose()
    txy = sim.ground_truth.object_pose(name)[:2, 3]
    v = sim.robot.base.velocity()
    return Arrival(
        float(math.hypot(pose.x - txy[0], pose.y - txy[1])),
        target_in_view(session, name)[0],
        max(abs(v.vx), abs(v.vy), abs(v.wz)) < STOPPED_SPEED,
    )


def shortest_path_m(plan: FloorPlan, xy: tuple[float, float]) -> float:
    """The shortest path on the true map from the start to the nearest free cell within the docking radius of `xy`."""
    near = np.hypot(plan.gx - xy[0], plan.gy - xy[1]) <= DOCKING_RADIUS_M
    reach = np.where(near & np.isfinite(plan.dist), plan.dist, np.inf)
    best = float(reach.min()) if reach.size else math.inf
    return best * plan.cell if math.isfinite(best) else math.nan


def _stage_and_reason(out: TrialResult, run: TreeRun) -> tuple[str, str]:
    if out.status == "SUCCESS":
        if out.success:
            return "", ""
        why = []
        if not out.stopped:
            why.append("the base was still moving")
        if not out.distance_m < SUCCESS_DISTANCE_M:
            why.append(f"{out.distance_m:.2f} m from the target")
        if not out.visible:
            why.append("the target not fully in the camera image")
        return "arrival", "; ".join(why)
    stage = "acquire" if math.isnan(out.localized_at) else "approach"
    result = run.result
    node = getattr(result, "failed_node", None) or ""
    reason = getattr(result, "reason", "") or run.message
    return stage, f"{out.status}: {node + ': ' if node else ''}{reason}"


def run_trial(spec: TrialSpec, run_tree: RunTree) -> TrialResult:
    """Run one trial and score it.

    Args:
        spec: the trial.
        run_tree: the engine's tree runner (``dream_bt.testing.leaf.tick_leaf``).

    Raises:
        SceneError, ValueError: a scene that cannot be loaded, or one without objects.
    """
    wall = time.perf_counter()
    target = choose_target(spec)
    human = HumanSpec(target=target, mode="on_request", count=1, delay_s=spec.delay_s)
    session = SimSession.start(spec.scene, spec.sim_seed, width=spec.width, height=spec.height, human=human)
    # The true map's shortest path from the start; the furniture never moves, the human moves only the target.
    plan = FloorPlan(session.sim, 0.05, SHORTEST_PATH_CLEARANCE_M)
    watched = RelocatingSession(session, target)
    run = run_tree(spec.tree_xml, watched, inputs={"object": target}, budget_s=spec.time_limit_s)
    sim = session.sim
    out = TrialResult(spec.scene, spec.index, spec.seed, target, status=run.status)
    out.robot_time_s = float(run.robot_time_s)
    out.path_m = watched.path_m
    out.localized_at = watched.localized_at
    out.relocated = bool(sim.ground_truth.relocations())
    txy = sim.ground_truth.object_pose(target)[:2, 3]
    end = arrival(session, target)
    out.distance_m, out.visible, out.stopped = end.distance_m, end.visible, end.stopped
    out.success = out.status == "SUCCESS" and end.met
    out.stage, out.reason = _stage_and_reason(out, run)
    if run.leaf is not None:
        out.stats = skill_stats(run.leaf)
    out.replans = out.stats.get("Navigate", {}).get("replans", 0)
    out.reacquisitions = out.stats.get("Reacquire", {}).get("attempts", 0)
    out.shortest_m = shortest_path_m(plan, (float(txy[0]), float(txy[1])))
    out.wall_s = time.perf_counter() - wall
    return out


__all__ = [
    "Arrival",
    "RelocatingSession",
    "RunTree",
    "TrialResult",
    "TrialSpec",
    "arrival",
    "choose_target",
    "inline_includes",
    "run_trial",
    "skill_stats",
    "target_in_view",
]
