"""The grasping ablation of `dream-bt bench manipulation` (DREAM Table III, top rows): Pickup at a table.

The paper evaluates its grasping configurations "in a tabletop setting with a fixed-base manipulator": ten
household objects, each in several poses. Here the table is S1's ``table_1`` with every movable object on it
removed; trial j puts object ``j % 10`` of `ABLATION_OBJECTS` (S1's items that fit the 86 mm gripper) at a seeded
pose on it (along the whole edge, 0.08 to 0.25 m in from it, any yaw), and the robot starts facing that edge
with its front `START_GAP_M` from it. The tree looks (a second's sleep, so that the memory integrates the view,
then Localize) and picks (Pickup with the configuration's ports); success is Pickup's success with the object in
the robot's basket.

Every configuration sees the same placements and the same simulator seed (`seed * 1000 + j`), so the rows
differ only in how the arm grasps.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

from drivers.interfaces import Pose2D
from drivers.robot.model import FOOTPRINT_M
from drivers.sim.scene import HumanSpec, Scene, load_scene
from skills.bench.manip_trial import (
    ManipResult,
    attempts,
    failure_message,
    object_events,
    picked_into_basket,
    trial_rng,
)
from skills.bench.nav_trial import RunTree, skill_stats
from skills.bench.processes import trial_sim_seed
from skills.config import ManipulationConfig
from skills.session import SimSession

TABLE_SCENE = "S1"
TABLE = "table_1"
ABLATION_OBJECTS = (
    "orange",
    "apple",
    "lemon",
    "tangerine",
    "hamburger",
    "soda can",
    "cup",
    "white mug",
    "toy car",
    "sponge",
)
"""Ten of S1's items, each at most 80 mm across one way (the gripper opens 86 mm, grasps keep 6 mm spare)."""
START_GAP_M = 0.10
"""The robot's front bumper starts this far from the table's edge."""
DEPTH_RANGE_M = (0.08, 0.25)
"""An object's centre lies this far in from the table's edge."""
EDGE_MARGIN_M = 0.01
"""An object's footprint stays this far inside the table's side edges."""

TABLETOP_TREE = """<root BTCPP_format="4" main_tree_to_execute="Tabletop">
  <BehaviorTree ID="Tabletop">
    <Sequence name="tabletop">
      <Sleep name="settle" msec="1000"/>
      <Fallback name="find_the_object">
        <Localize name="localize" query="{object}" target="{target}"/>
        <Sequence name="look_first">
          <LookAround name="look_around" query="{object}" target="{target}"/>
          <Localize name="localize_after_look" query="{object}" target="{target}"/>
        </Sequence>
      </Fallback>
      <Pickup name="pickup" query="{object}" target="{target}" two_stage="TWO_STAGE" error_code="{why}"/>
    </Sequence>
  </BehaviorTree>
</root>"""
"""The ablation's tree: a second for the first frames to reach the memory, the object found in it or by a look
around on the spot (the start pose's camera looks at the floor in front of the table's edge; the look around
turns the base in place and raises the camera to the table top), then Pickup with the row's ports."""


@dataclass(frozen=True)
class AblationConfig:
    """One row of the grasping ablation.

    Attributes:
        name: the row's name.
        two_stage: through the pre-grasp and a straight final approach (False: straight to the grasp in joints).
        proposals: ask the grasp server for proposals first.
        heuristic: add the heuristic grasp of Eq. (10)-(11) to the candidates.
    """

    name: str
    two_stage: bool
    proposals: bool = False
    heuristic: bool = True


HEURISTIC_SINGLE = AblationConfig("heuristic, single stage", two_stage=False)
HEURISTIC_TWO_STAGE = AblationConfig("heuristic, two stage", two_stage=True)
PROPOSALS_TWO_STAGE = AblationConfig("proposals + heuristic, two stage", two_stage=True, proposals=True)
PROPOSALS_ONLY = AblationConfig("proposals only, single stage", two_stage=False, proposals=True, heuristic=False)


def ablation_configs(grasp_server: str) -> tuple[AblationConfig, ...]:
    """The rows: the heuristic ones always, the grasp server's only when one is given."""
    rows = (HEURISTIC_SINGLE, HEURISTIC_TWO_STAGE)
    return rows + ((PROPOSALS_TWO_STAGE, PROPOSALS_ONLY) if grasp_server else ())


@dataclass(frozen=True)
class RunConfig:
    """The run's configuration as the leaves read it (`SkillLeaf.section`): the manipulation section; every
    other section is the defaults.

    Attributes:
        manipulation: the leaves' manipulation parameters.
    """

    manipulation: ManipulationConfig


def manipulation_config(config: AblationConfig, grasp_server: str) -> ManipulationConfig:
    """The manipulation section of a row (the project's defaults but for the row's choices)."""
    return dataclasses.replace(
        ManipulationConfig(),
        two_stage=config.two_stage,
        grasp_server=grasp_server if config.proposals else "",
        heuristic_grasp=config.heuristic,
    )


@dataclass(frozen=True)
class TabletopTrialSpec:
    """Which tabletop trial to run.

    Attributes:
        index: the trial's number j (object ``j % 10``; its pose from the seed and j).
        seed: the benchmark's seed; the simulator's seed is `seed * 1000 + index`.
        configuration: the ablation's row.
        grasp_server: the grasp server's URL (used by the rows with proposals).
        time_limit_s: robot seconds before the trial is given up.
        width, height: the wrist camera's resolution.
    """

    index: int
    seed: int
    configuration: AblationConfig
    grasp_server: str = ""
    time_limit_s: float = 180.0
    width: int = 320
    height: int = 240

    @property
    def sim_seed(self) -> int:
        """The simulator's seed of this trial (the same for every configuration)."""
        return trial_sim_seed(self.seed, self.index)


def _to_world(table: Any, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(table.pose.theta), math.sin(table.pose.theta)
    return table.pose.x + c * x - s * y, table.pose.y + s * x + c * y


def tabletop_scene(seed: int, index: int) -> tuple[Scene, str]:
    """The trial's scene and object: S1 with `TABLE` cleared, the object at its seeded pose, the robot at the edge.

    The edge is the table's local +x side (for S1's table_1 the one towards the room's open middle, clear of the
    chairs). The object's footprint stays on the top; the pose depends only on `seed` and `index`.

    Raises:
        SceneError: S1 cannot be loaded.
    """
    base = load_scene(TABLE_SCENE)
    table = base.furniture_by_name[TABLE]
    name = ABLATION_OBJECTS[index % len(ABLATION_OBJECTS)]
    spec = base.object(name)
    rng = trial_rng(seed, "tabletop", index, "pose")
    half_x, half_y = table.size[0] / 2, table.size[1] / 2
    radius = math.hypot(spec.extents[0], spec.extents[1]) / 2
    depth = float(rng.uniform(*DEPTH_RANGE_M))
    side = half_y - radius - EDGE_MARGIN_M
    along = float(rng.uniform(-side, side))
    yaw = float(rng.uniform(-math.pi, math.pi))
    placed = dataclasses.replace(spec, on=TABLE, level=-1, at=_to_world(table, half_x - depth, along), yaw=yaw)
    removed = {o.name for o in base.objects if o.on == TABLE} | {name}
    # An object standing in a removed container goes with it.
    kept = tuple(o for o in base.objects if o.name not in removed and o.on not in removed)
    sx, sy = _to_world(table, half_x + START_GAP_M + FOOTPRINT_M[0] / 2, 0.0)
    start = Pose2D(sx, sy, table.pose.theta + math.pi)
    scene = dataclasses.replace(
        base,
        objects=(*kept, placed),
        start=start,
        human=HumanSpec(target=name, mode="never"),
        description=f"tabletop: {name} on {TABLE} of {TABLE_SCENE}, the robot at its edge",
        path=f"<tabletop {seed}/{index}>",
        furniture_by_name={},
    )
    return scene, name


def tabletop_tree(config: AblationConfig) -> str:
    """The ablation's tree with the row's Pickup ports."""
    return TABLETOP_TREE.replace("TWO_STAGE", "true" if config.two_stage else "false")


def run_tabletop_trial(spec: TabletopTrialSpec, run_tree: RunTree) -> ManipResult:
    """Run one tabletop trial and score it: success is the Pickup leaf's success with the object in the robot's
    basket (the truth).

    Args:
        spec: the trial.
        run_tree: the engine's tree runner (``dream_bt.testing.leaf.tick_leaf``).

    Raises:
        SceneError: S1 cannot be loaded; ValueError: the start pose collides, or the row cannot run here.
    """
    wall = time.perf_counter()
    scene, name = tabletop_scene(spec.seed, spec.index)
    config = RunConfig(manipulation_config(spec.configuration, spec.grasp_server))
    # start() takes a loaded Scene as well as a name (it hands it to make_sim); its annotation names only str.
    session = SimSession.start(
        scene,
        spec.sim_seed,
        config=config,
        width=spec.width,
        height=spec.height,
        human=scene.human,
    )
    run = run_tree(tabletop_tree(spec.configuration), session, inputs={"object": name}, budget_s=spec.time_limit_s)
    out = ManipResult("tabletop", TABLE_SCENE, spec.index, spec.seed, name, configuration=spec.configuration.name)
    out.status = run.status
    out.robot_time_s = float(run.robot_time_s)
    if run.leaf is not None:
        out.stats = skill_stats(run.leaf)
    out.support = session.sim.ground_truth.object_support(name)
    out.pickup_attempted = attempts(out.stats, "Pickup") > 0
    # The Pickup leaf must have said so too: an object that went into the basket through a failure's clean-up
    # (the leaf puts back what it holds) was not picked by the grasp being measured.
    out.pickup_success = picked_into_basket(out.stats, session, name)
    out.success = out.pickup_success
    out.events = object_events(session, name)
    if not out.success:
        out.stage = "timeout" if run.status == "TIMEOUT" else ("pickup" if out.pickup_attempted else "localize")
    # A tree that failed after the object reached the basket (stowing the arm, say) is a success on the truth;
    # its message is kept all the same.
    if run.status != "SUCCESS":
        out.reason = failure_message(run)
    elif not out.success:
        out.reason = f"the tree succeeded but {name} rests on {out.support}"
    out.wall_s = time.perf_counter() - wall
    return out


__all__ = [
    "ABLATION_OBJECTS",
    "AblationConfig",
    "RunConfig",
    "TabletopTrialSpec",
    "ablation_configs",
    "manipulation_config",
    "run_tabletop_trial",
    "tabletop_scene",
    "tabletop_tree",
]
