"""One scene trial of `dream-bt bench manipulation`: the pick-and-place tree from the start pose, scored on the truth.

A trial is a fresh simulator (the trial's seed), an empty memory, the human never moving anything, and the
project's task tree (`trees/pick_and_place.xml`, inputs ``pick`` and ``place``) run by the engine's runner until
it ends or a robot-time limit. The object and the bowl are seeded choices among the scene's graspable items and
its bowls: every item, the ones our arm cannot reach (a high shelf board) included, since those are failures the
benchmark should show.

Scoring follows the paper's stage-conditioned denominators (DREAM Sec. IV, Table I):

* a pickup attempt is a trial whose Pickup leaf ever started; it succeeded when the object reached the robot's
  rear basket (the simulator's ``release`` event "<object> -> robot_basket", or the basket as its support now);
* a place attempt is a trial whose Place leaf ever started; it succeeded when the object rests in the chosen bowl
  at the end.

The skills never see the truth; the benchmark reads it after the tree. The engine's tree runner is handed in
(`skills.bench.nav_trial.RunTree`): the skills room may not import the engine's testing package.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from drivers.sim.scene import HumanSpec, Scene, load_scene
from skills.bench.nav_trial import RunTree, TreeRun, skill_stats
from skills.bench.processes import trial_sim_seed
from skills.session import SimSession

BASKET = "robot_basket"
"""The simulator's name for the robot's rear basket as an object's support."""
HARM_KINDS = ("pushed", "tipped", "fell", "slipped")
"""The simulator's events that say the arm disturbed or dropped an object."""


@dataclass(frozen=True)
class SceneTrialSpec:
    """Which scene trial to run.

    Attributes:
        scene: S1..S4 (or a scene file).
        index: the trial's number within its scene (0, 1, ...).
        seed: the benchmark's seed; the trial's simulator seed is `seed * 1000 + index`.
        tree_xml: the pick-and-place tree's text.
        time_limit_s: robot seconds before the trial is given up (TIMEOUT).
        width, height: the wrist camera's resolution.
    """

    scene: str
    index: int
    seed: int
    tree_xml: str
    time_limit_s: float = 600.0
    width: int = 320
    height: int = 240

    @property
    def sim_seed(self) -> int:
        """The simulator's seed of this trial (fixed by the benchmark's seed and the trial's number)."""
        return trial_sim_seed(self.seed, self.index)


@dataclass
class ManipResult:
    """What one trial did, scored on the ground truth (a scene trial, or a tabletop trial of the ablation).

    Attributes:
        kind: "scene" or "tabletop"; scene, index, seed: which trial; configuration: the ablation's row ("" for a
            scene trial).
        object, bowl: what it picked and where it placed it (bowl "" on the tabletop).
        status: how the tree ended (SUCCESS, FAILURE, TIMEOUT, ERROR).
        pickup_attempted, pickup_success, place_attempted, place_success: the stage-conditioned outcomes.
        success: the trial's task succeeded on the truth (placed in the bowl; on the tabletop: in the basket).
        stage: for a failed trial, where: "navigation", "pickup", "place" or "timeout"; "" on success.
        reason: for a failed trial, why (the failed node and its message, or what the truth shows).
        support: what the object rests on at the end.
        robot_time_s: robot time the trial took; wall_s: wall-clock time (not compared between runs).
        events: the simulator's pushed / tipped / fell / slipped events of the object, "kind: detail".
        stats: every skill leaf's counters, summed by node type.
    """

    kind: str
    scene: str
    index: int
    seed: int
    object: str
    bowl: str = ""
    configuration: str = ""
    status: str = ""
    pickup_attempted: bool = False
    pickup_success: bool = False
    place_attempted: bool = False
    place_success: bool = False
    success: bool = False
    stage: str = ""
    reason: str = ""
    support: str = ""
    robot_time_s: float = 0.0
    wall_s: float = 0.0
    events: list[str] = field(default_factory=list)
    stats: dict[str, dict[str, int]] = field(default_factory=dict)

    def count(self, kind: str) -> int:
        """How many of the object's events are of this kind (pushed, tipped, fell, slipped)."""
        return sum(e.startswith(kind + ":") for e in self.events)

    def to_json(self, timing: bool = True) -> dict[str, Any]:
        """Plain values; `timing=False` leaves out the wall time, which differs between runs."""
        out = asdict(self)
        out["robot_time_s"] = round(self.robot_time_s, 3)
        out["wall_s"] = round(self.wall_s, 2)
        if not timing:
            del out["wall_s"]
        return out


def trial_rng(seed: int, scene: str, index: int, what: str) -> np.random.Generator:
    """A generator for one seeded choice of one trial: the same whichever other trials run beside it."""
    return np.random.default_rng([seed, zlib.crc32(scene.encode()), index, zlib.crc32(what.encode())])


def choose_pick_and_place(scene: Scene, seed: int, index: int) -> tuple[str, str]:
    """The trial's object (among the scene's graspable items, in scene order) and bowl (among its bowls).

    Raises:
        ValueError: the scene has no graspable item or no bowl.
    """
    items = [o.name for o in scene.objects if o.graspable and not o.container]
    bowls = [o.name for o in scene.objects if o.container == "bowl"]
    if not items or not bowls:
        raise ValueError(f"scene {scene.name} needs a graspable object and a bowl; it has {items} and {bowls}")
    pick = items[int(trial_rng(seed, scene.name, index, "object").integers(len(items)))]
    place = bowls[int(trial_rng(seed, scene.name, index, "bowl").integers(len(bowls)))]
    return pick, place


def object_events(session: SimSession, name: str, kinds: Sequence[str] = HARM_KINDS) -> list[str]:
    """The simulator's events of these kinds about this object, as "kind: detail"."""
    # An event's detail starts with the object's name and ":" (contact) or " ->" (a release or a slip).
    mine = (f"{name}:", f"{name} ->")
    return [f"{e.kind}: {e.detail}" for e in session.sim.events if e.kind in kinds and e.detail.startswith(mine)]


def reached_basket(session: SimSession, name: str) -> bool:
    """The object went into the robot's basket at some point (a release there), or lies there now."""
    released = object_events(session, name, ("release",))
    return f"release: {name} -> {BASKET}" in released or session.sim.ground_truth.object_support(name) == BASKET


def picked_into_basket(stats: dict[str, dict[str, int]], session: SimSession, name: str) -> bool:
    """A Pickup leaf succeeded and the object reached the basket: an object put there by a failed leaf's clean-up
    was not picked."""
    return stats.get("Pickup", {}).get("succeeded", 0) > 0 and reached_basket(session, name)


def failure_message(run: TreeRun) -> str:
    """The tree's end as a reason: its status, the node that failed and its message."""
    result = run.result
    node = getattr(result, "failed_node", None) or ""
    reason = getattr(result, "reason", "") or run.message
    return f"{run.status}: {node + ': ' if node else ''}{reason}"


def attempts(stats: dict[str, dict[str, int]], node_type: str) -> int:
    """How often leaves of this type started, summed over the tree."""
    return int(stats.get(node_type, {}).get("attempts", 0))


def scene_stage(out: ManipResult) -> str:
    """Where a failed scene trial stopped: a timeout, else the last stage it reached."""
    if out.success:
        return ""
    if out.status == "TIMEOUT":
        return "timeout"
    if out.place_attempted:
        return "place"
    if out.pickup_attempted and not out.pickup_success:
        return "pickup"
    return "navigation"


def run_scene_trial(spec: SceneTrialSpec, run_tree: RunTree) -> ManipResult:
    """Run one pick-and-place trial and score it.

    Args:
        spec: the trial.
        run_tree: the engine's tree runner (``dream_bt.testing.leaf.tick_leaf``).

    Raises:
        SceneError, ValueError: a scene that cannot be loaded, or one without an object or a bowl.
    """
    wall = time.perf_counter()
    scene = load_scene(spec.scene)
    pick, place = choose_pick_and_place(scene, spec.seed, spec.index)
    human = HumanSpec(target=pick, mode="never")
    session = SimSession.start(spec.scene, spec.sim_seed, width=spec.width, height=spec.height, human=human)
    run = run_tree(spec.tree_xml, session, inputs={"pick": pick, "place": place}, budget_s=spec.time_limit_s)
    out = ManipResult("scene", spec.scene, spec.index, spec.seed, pick, bowl=place, status=run.status)
    out.robot_time_s = float(run.robot_time_s)
    if run.leaf is not None:
        out.stats = skill_stats(run.leaf)
    out.support = session.sim.ground_truth.object_support(pick)
    out.pickup_attempted = attempts(out.stats, "Pickup") > 0
    out.pickup_success = picked_into_basket(out.stats, session, pick)
    out.place_attempted = attempts(out.stats, "Place") > 0
    out.place_success = out.place_attempted and out.support == place
    out.success = out.place_success
    out.events = object_events(session, pick)
    out.stage = scene_stage(out)
    if run.status != "SUCCESS":
        out.reason = failure_message(run)
    elif not out.success:
        out.reason = f"the tree succeeded but {pick} rests on {out.support}"
    out.wall_s = time.perf_counter() - wall
    return out


def format_trial(r: ManipResult) -> str:
    """A trial in one line (two for a failure: the stage and the reason)."""
    verdict = "ok  " if r.success else "FAIL"
    what = f"{r.object!r} -> {r.bowl!r}" if r.kind == "scene" else f"{r.object!r} ({r.configuration})"
    harm = ", ".join(f"{k} {r.count(k)}" for k in HARM_KINDS if r.count(k))
    line = (
        f"{r.scene} #{r.index} {what}: {verdict} {r.status}, pickup "
        f"{_outcome(r.pickup_attempted, r.pickup_success)}"
        + (f", place {_outcome(r.place_attempted, r.place_success)}" if r.kind == "scene" else "")
        + f", on {r.support}, {r.robot_time_s:.0f} s robot / {r.wall_s:.0f} s wall"
        + (f", {harm}" if harm else "")
    )
    if r.reason:
        line += f"\n      {'stage ' + r.stage if r.stage else 'note'}: {r.reason}"
    return line


def _outcome(attempted: bool, success: bool) -> str:
    return "ok" if success else ("failed" if attempted else "not tried")


__all__ = [
    "BASKET",
    "HARM_KINDS",
    "ManipResult",
    "SceneTrialSpec",
    "attempts",
    "choose_pick_and_place",
    "failure_message",
    "format_trial",
    "object_events",
    "picked_into_basket",
    "reached_basket",
    "run_scene_trial",
    "scene_stage",
    "trial_rng",
]
