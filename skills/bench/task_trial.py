"""One trial of `dream-bt bench tasks`: the paper's whole task (Table I), Navigation, Pickup, Navigation, Place.

A trial is a fresh simulator (the trial's seed), an empty memory with the preset's policy (``dream`` or
``dynamem``), the trial's object put at a seeded random free place on a table or counter before the robot starts,
and the project's task tree (`trees/pick_and_place.xml`) run by the engine's runner until it ends or a robot-time
limit. When the localizer first verifies the object, the benchmark asks the human, who moves it `delay_s` later to
another table or counter, out of the robot's view (as `skills.bench.nav_trial`). The object, the bowl, the
placement and the seeds depend on (seed, scene, trial) only, so both presets run the same trials.

Scoring, on the ground truth, after the paper's stage-conditioned protocol (DREAM Sec. IV):

* navigation: at some moment a Navigate leaf succeeded before the object was picked, with the base stopped within
  1 m of the object's true position and the object fully visible in the wrist camera (the paper's criterion, read
  at that moment);
* pickup, over the trials whose navigation succeeded: the object reached the rear basket with a Pickup leaf's
  success;
* place, over the trials whose pickup succeeded: the object rests in the bowl at the end (the second navigation is
  part of this stage: a trial that never reached the bowl failed at place, the reason says where);
* long-term: the object in the bowl, over all trials.

The skills never see any of this; the engine's tree runner is handed in (`skills.bench.nav_trial.RunTree`).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from drivers.sim.human import place_at_random
from drivers.sim.scene import HumanSpec, load_scene
from memory.config import MemoryConfig
from skills.bench.manip_trial import (
    choose_pick_and_place,
    failure_message,
    picked_into_basket,
    reached_basket,
    trial_rng,
)
from skills.bench.nav_trial import RelocatingSession, RunTree, arrival, skill_stats
from skills.bench.processes import trial_sim_seed
from skills.session import SimSession


@dataclass(frozen=True)
class TaskTrialSpec:
    """Which trial to run.

    Attributes:
        scene: S1..S4 (or a scene file).
        index: the trial's number within its scene.
        seed: the benchmark's seed; the simulator's is `seed * 1000 + index`.
        preset: the memory's policy, "dream" or "dynamem".
        tree_xml: the pick-and-place tree's text, includes resolved.
        time_limit_s: robot seconds before the trial is given up (TIMEOUT).
        delay_s: seconds from the first localisation to the human's move.
        width, height: the wrist camera's resolution.
        record_dir: write the trial's RGB-D log here, in the replay layout ("" for none; Table II replays it).
    """

    scene: str
    index: int
    seed: int
    preset: str
    tree_xml: str
    time_limit_s: float = 900.0
    delay_s: float = 3.0
    width: int = 320
    height: int = 240
    record_dir: str = ""

    @property
    def sim_seed(self) -> int:
        """The simulator's seed (the same for both presets)."""
        return trial_sim_seed(self.seed, self.index)


@dataclass
class TaskResult:
    """What one trial did, scored on the ground truth.

    Attributes:
        scene, index, seed, preset: which trial.
        object, bowl: what it picked and where it placed it; placed_on: the object's random starting support.
        status: how the tree ended.
        navigation, pickup, place: each stage's success (a stage after a failed one is False and not attempted).
        success: long-term success (the object in the bowl).
        stage: for a failed trial, the first failed stage ("navigation", "pickup", "place"); reason: why.
        relocated: whether the human moved the object.
        support: what the object rests on at the end (the truth).
        robot_time_s, wall_s: the trial's robot and wall-clock time.
        stats: every skill leaf's counters, summed by node type.
    """

    scene: str
    index: int
    seed: int
    preset: str
    object: str
    bowl: str
    placed_on: str = ""
    status: str = ""
    navigation: bool = False
    pickup: bool = False
    place: bool = False
    success: bool = False
    stage: str = ""
    reason: str = ""
    relocated: bool = False
    support: str = ""
    robot_time_s: float = 0.0
    wall_s: float = 0.0
    stats: dict[str, dict[str, int]] = field(default_factory=dict)

    def to_json(self, timing: bool = True) -> dict[str, Any]:
        """Plain values; `timing=False` leaves out the wall time, which differs between runs."""
        out = asdict(self)
        out["robot_time_s"] = round(self.robot_time_s, 3)
        out["wall_s"] = round(self.wall_s, 2)
        if not timing:
            del out["wall_s"]
        return out


class _StageWatch:
    """Scores the navigation stage at the moment a Navigate leaf succeeds, before the object is picked."""

    def __init__(self, session: SimSession, target: str) -> None:
        self.session = session
        self.target = target
        self.navigated = False
        self.arrivals: list[str] = []

    def on_status(self, node: Any, old: Any, new: Any) -> None:
        if self.navigated or type(node).__name__ != "Navigate" or getattr(new, "name", str(new)) != "SUCCESS":
            return
        if reached_basket(self.session, self.target):
            return  # the second navigation, to the bowl
        end = arrival(self.session, self.target)
        self.navigated = end.met
        self.arrivals.append(f"{end.distance_m:.2f} m, {'visible' if end.visible else 'not fully visible'}")


def run_task_trial(spec: TaskTrialSpec, run_tree: RunTree) -> TaskResult:
    """Run one trial and score it.

    Args:
        spec: the trial.
        run_tree: the engine's tree runner (``dream_bt.testing.leaf.tick_leaf``).

    Raises:
        SceneError, ValueError: a scene that cannot be loaded, or one without an object or a bowl.
    """
    wall = time.perf_counter()
    scene = load_scene(spec.scene)
    pick, bowl = choose_pick_and_place(scene, spec.seed, spec.index)
    human = HumanSpec(target=pick, mode="on_request", count=1, delay_s=spec.delay_s)
    scene, placed_on = place_at_random(scene, pick, trial_rng(spec.seed, scene.name, spec.index, "placement"))
    memory = MemoryConfig().with_preset(spec.preset)
    record = Path(spec.record_dir) if spec.record_dir else None
    session = SimSession.start(
        scene, spec.sim_seed, memory, width=spec.width, height=spec.height, human=human, record_dir=record
    )
    watched = RelocatingSession(session, pick)
    watch = _StageWatch(session, pick)
    run = run_tree(
        spec.tree_xml,
        watched,
        inputs={"pick": pick, "place": bowl},
        budget_s=spec.time_limit_s,
        on_status=watch.on_status,
    )
    session.close()
    out = TaskResult(spec.scene, spec.index, spec.seed, spec.preset, pick, bowl, placed_on, status=run.status)
    out.robot_time_s = float(run.robot_time_s)
    out.relocated = bool(session.sim.ground_truth.relocations())
    if run.leaf is not None:
        out.stats = skill_stats(run.leaf)
    out.navigation = watch.navigated
    out.pickup = out.navigation and picked_into_basket(out.stats, session, pick)
    out.support = session.sim.ground_truth.object_support(pick)
    out.place = out.pickup and out.support == bowl
    out.success = out.place
    out.stage, out.reason = _stage_and_reason(out, run, watch)
    out.wall_s = time.perf_counter() - wall
    return out


def _stage_and_reason(out: TaskResult, run: Any, watch: _StageWatch) -> tuple[str, str]:
    if out.success:
        return "", ""
    stage = "navigation" if not out.navigation else ("pickup" if not out.pickup else "place")
    if run.status != "SUCCESS":
        reason = failure_message(run)
    else:
        reason = f"the tree succeeded but {out.object} rests on {out.support}, not in {out.bowl}"
    if stage == "navigation" and watch.arrivals:
        reason += f" (Navigate ended {'; '.join(watch.arrivals)} from the object)"
    return stage, reason


def format_task_trial(r: TaskResult) -> str:
    """A trial in one line (two for a failure: the stage and the reason)."""
    verdict = "ok  " if r.success else "FAIL"
    stages = ", ".join(f"{name} {'ok' if ok else '-'}" for name, ok in (("nav", r.navigation), ("pick", r.pickup)))
    line = (
        f"{r.preset:<7} {r.scene} #{r.index} {r.object!r} (on {r.placed_on}) -> {r.bowl!r}: {verdict} {r.status}, "
        f"{stages}, place {'ok' if r.place else '-'}, relocated {'yes' if r.relocated else 'no'}, "
        f"{r.robot_time_s:.0f} s robot / {r.wall_s:.0f} s wall"
    )
    if r.reason:
        line += f"\n      stage {r.stage}: {r.reason}"
    return line


__all__ = ["TaskResult", "TaskTrialSpec", "format_task_trial", "run_task_trial"]
