"""Explore: drive to the best frontier of the value map, look around there, and end (DREAM Sec. III-B, Eq. 5-9).

.. code-block:: xml

    <RetryUntilSuccessful num_attempts="8">
      <Sequence>
        <Explore query="{object}" target="{object_target}" error_code="{why}"/>
        <Localize query="{object}" target="{object_target}"/>
      </Sequence>
    </RetryUntilSuccessful>

When the localizer answers "object not found", the tree explores. The goal is a frontier cell of the memory's 2D
maps (an unknown cell next to a navigable one), ranked by the exploration score w V_T + (1 - w) V_S: the recency
map V_T (regions not seen for long) and the semantic map V_S of the query's text feature (regions whose features
resemble the query), `skills.navigation.frontier.explore_goals`. Goals at least d_e (`min_goal_distance`) from the
base come first, all frontiers otherwise, so the base does not dither next to itself.

The leaf drives there in a receding horizon: it follows the first `horizon_waypoints` of the A* path with the
camera at `drive_pitch` (floor ahead and table tops), then re-senses and replans, to the same goal while it is
still unexplored. A goal that the camera saw on the way is replaced by the next best one, up to `explore_goals`
goals per run; the last is driven to even if seen. At the goal it looks around (`skills.sweep`, as LookAround) and
succeeds if the memory's known cells grew.

Two additions to the paper's exploration. A frontier is never seen, so its V_T is 1 and the ranking among
frontiers is semantic and by distance (`skills.navigation.frontier`). When frontier cells exist but none is
reachable on the map (a doorway that drift smeared shut: walls merged from drifted poses stand 0.2 m thick), the
leaf drives to the reachable cell nearest to the nearest of them and looks around there, where the local layer's
fresh frames can open the doorway; a frontier still unknown after its look is not chosen again soon.

For a target known to have moved (the `target` port holds one with rejected places: Navigate found it gone), the
candidates are the frontier goals and also the known places from which tops of things not looked at from close
since the target was last seen lie within view (`revisit_goals` on `close_views.search_staleness`, over the support
cells of its 2D maps, `memory.maps2d.GridMaps.support`: a human put it down out of view, on a table the robot has
not looked at from within 2 m since; with `search_tops`, a target never seen is searched for the same way). Both
kinds are ranked by what a look would show per second of getting there and looking
(`skills.navigation.search`: a greedy coverage order; a frontier's unknown cells count at the known map's density
of support cells), and a run to a known place succeeds after its look, at the table-top pitch only, whatever it
added to the map (our addition).

While it drives and looks, the leaf looks for the query in every frame the memory stores
(`skills.observe.FrameWatch`, our addition): the first verified sighting ends the run with SUCCESS and writes it to
`target` when the port is given, so the base does not finish a drive and a look around past the object. A
previous target in that port lends its rejected places (where the object was judged gone): a look-alike there
does not count.

FAILURE reasons: ``no_frontier`` (no reachable frontier is left: the reachable world is explored, or every
frontier failed before), ``nothing_new`` (the run ended without the known area growing), ``blocked`` (contacts
three times in one run), ``unreachable`` (the base itself is off the map). Goals that failed (unreachable or
blocked) are remembered across runs of the node (`skills.navigation.goal_record`), so a retrying tree does not
pick them again at once.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from drivers.interfaces import CollisionStop
from memory.maps2d import GridMaps
from skills.base_motion import BaseMotion, FollowConfig, MotionResult
from skills.camera_view import look_configuration, move_arm
from skills.config import NavigationConfig
from skills.leaf import SkillLeaf, config_port, query_port, watched_target_ports
from skills.navigation.approach import approach_path
from skills.navigation.astar import PlannedPath, SearchTree, UnreachableError, plan_path, search_from
from skills.navigation.close_views import CloseViews, search_staleness
from skills.navigation.costmap import Costmap
from skills.navigation.frontier import (
    FrontierGoal,
    explore_goals,
    known_share,
    look_points,
    unreached_frontiers,
)
from skills.navigation.goal_record import GoalRecord
from skills.navigation.horizon import truncate_path
from skills.navigation.planner import PLAN_CELL_SIZE, PlanningMap, on_grid
from skills.navigation.search import search_goals, support_of
from skills.observe import FrameWatch
from skills.sweep import Sweep, SweepPhase, covering_sector, look_around_phases, sector_look_phases, table_top_look
from skills.target import Target

REPLAN_AHEAD = 0.3
"""Replan when this little (m) is left of a truncated path, so the base does not stop at each horizon."""

CHECK_EVERY = 5
"""Ticks between checks that the path ahead is still free (the memory grows while the base drives)."""

MIN_NEW_CELLS = 20
"""Known cells (5 cm) the memory must gain in a run for it to have seen something new (0.05 m²)."""

AROUND_RADIUS = 2.0
"""The ring around the base, from `blind_radius` out to this (m), must be partly known before the leaf heads for
a frontier."""

KNOWN_AROUND = 0.4
"""The part of that ring that must be known; less means a fresh start, and the leaf looks around first (a forward
view alone knows a sixth of it, a look-around most of it)."""

MAX_APPROACH_TRIES = 5
"""Unreached frontiers (at least 1 m apart, nearest first) tried for an approach goal before giving up."""

LOOK_RANGE_M = 3.0
"""At a goal, the unknown cells (and, for a target known to have moved, those unseen since it went) from
`blind_radius` out to this range decide which way to look: a look around sees the floor to about 2.6 m."""

SECTOR_COVERAGE = 0.9
"""The look turns only through the narrowest sector that holds this share of those cells (a full turn when that
is 270° or more): behind a base that just drove in there is usually nothing left to see."""

MAX_BLOCKS = 3
"""Contacts or stalls in one run before the leaf gives up as ``blocked``."""


class Explore(SkillLeaf):
    """Frontier exploration on the recency and semantic value maps: drive to the best frontier, look around."""

    GOAL = "frontier"
    """What a goal is called in the feedback."""
    HEADING = "exploring frontier"
    VERB = "explore"
    NONE_LEFT = "no_frontier"
    """The failure reason when no goal is left."""

    INPUT_PORTS: dict[str, PortInformation] = {
        "query": query_port("what the exploration looks for (biases the semantic value map)"),
        "min_goal_distance": config_port(
            "navigation", "min_goal_distance", "frontier goals at least this far (d_e, m)"
        ),
        "recency_weight": config_port("navigation", "recency_weight", "weight w of V_T in the score (V_S: 1 - w)"),
        "horizon_waypoints": config_port("navigation", "horizon_waypoints", "waypoints followed before replanning"),
        "explore_goals": config_port("navigation", "explore_goals", "goals one run heads for before looking"),
        "cruise_speed": config_port("navigation", "cruise_speed", "base speed on open floor (m/s)"),
        **watched_target_ports("the target when the frames showed it during the search (the run ends then)"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}
    INOUT_PORTS: ClassVar[frozenset[str]] = frozenset({"target"})

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.stats: dict[str, int] = {"goals": 0, "unreachable": 0, "blocked": 0, "replans": 0, "nothing_new": 0}
        self.stats[self.NONE_LEFT] = 0
        self.stats["approaches"] = 0  # runs that headed for a frontier the map did not connect
        self.stats["tight_turns"] = 0  # horizons whose headings could not be joined up (`heading_profile`)
        self.stats["sightings"] = 0  # runs that ended because a frame showed the query
        self.stats["sector_looks"] = 0  # looks at a goal that turned through a sector only
        #: Goals that failed, places looked around from, looks that met furniture (kept across runs of the node).
        self.record = GoalRecord()
        self.sweep: Sweep | None = None
        #: Where the base touched what the map did not show, kept across runs (`PlanningMap.contacts`).
        self.contacts: list[tuple[float, float]] = []
        #: Where the camera looked from close, kept across runs (`skills.navigation.close_views`).
        self.close_views: CloseViews | None = None

    # ------------------------------------------------------------------ the hooks
    def on_start(self) -> Status:
        nav = self.navigation
        self.nav: NavigationConfig = nav
        self.planner = PlanningMap(self.memory, nav, contacts=self.contacts)
        self.motion = BaseMotion(
            self.robot.base, self.robot.slam, self.robot.clock, FollowConfig(cruise_speed=nav.cruise_speed)
        )
        self.sweep = None
        self.goals_this_run = 0
        self.blocks = 0
        self.ticks = 0
        self.known_before = self._known_cells()
        query = str(self.read("query"))
        self.query_feature = np.asarray(self.localizer.text_encoder.encode([query]), np.float32)[0]
        self.seen: Target | None = None
        prior = self.prior_target(query)
        rejected = prior.rejected if prior is not None else ()
        # A target judged gone (rejected places) was last seen at `seen_at`: a place unseen since may hold it now.
        self.lost_since = prior.seen_at if prior is not None and prior.rejected else None
        self.watch = FrameWatch(self.memory, self.localizer, query, rejected, nav.stale_distance) if query else None
        if self._look_first():
            # Nothing mapped under the base yet (a fresh start): looking around here is the first exploration.
            return self._look_around()
        move_arm(self.robot.arm, look_configuration(nav.drive_pitch))
        self._choose_goal()
        return Status.RUNNING

    def on_poll(self) -> Status:
        self.ticks += 1
        if self.watch is not None and (seen := self.watch.check()) is not None:
            return self._saw(seen)
        if self.sweep is not None:
            if self._sweep_step():
                pose = self.motion.pose()
                self.record.remember_look(pose.x, pose.y, self.now())
                return self._finish()
            where = f"at {self.GOAL} {self.goals_this_run}" if self.goals_this_run else "where the base stands"
            self.feedback(f"{where}: {self.sweep.describe()}")
            return Status.RUNNING
        result = self.motion.step()
        if result == MotionResult.BLOCKED:
            return self._blocked()
        if result == MotionResult.ARRIVED and not self.truncated:
            return self._look_around()
        horizon_done = result == MotionResult.ARRIVED or (self.truncated and self.motion.remaining() < REPLAN_AHEAD)
        if horizon_done or (self.ticks % CHECK_EVERY == 0 and not self.planner.is_obstacle_free(self._ahead())):
            self._replan()
        if self.goal.beyond is not None:
            fx, fy = self.goal.beyond
            self.feedback(
                f"heading for the frontier at ({fx:.1f}, {fy:.1f}) the map does not connect yet, "
                f"{self._to_go():.1f} m to go"
            )
        else:
            heading = "revisiting a place unseen since the target went" if self._lost_place() else self.HEADING
            self.feedback(
                f"{heading} {self.rank + 1}/{self.candidates} (score {self.goal.score:.2f}), "
                f"{self._to_go():.1f} m to go"
            )
        return Status.RUNNING

    def on_success(self) -> None:
        if self.seen is not None and self.port_given("target"):
            self.write("target", self.seen)

    def stop_motion(self) -> None:
        self.robot.base.stop()  # the motion and the sweep both command only the base

    # ------------------------------------------------------------------ goals
    def _known_cells(self) -> int:
        grids = self.memory.grid_maps(PLAN_CELL_SIZE)
        return int((~np.asarray(grids.unknown, bool)).sum()) if len(self.memory) else 0

    def _look_first(self) -> bool:
        """Whether to look around where the base stands before choosing a goal: not where a look was cut short by
        furniture (turning there meets it again at once, and a retrying tree spent its 30 tries in 5 s on S2 #0)."""
        if self._map_around_base():
            return False
        pose = self.motion.pose()
        return not self.record.cut_short_near((pose.x, pose.y))

    def _map_around_base(self) -> bool:
        """Whether the memory knows a good part (`KNOWN_AROUND`) of the ring from `blind_radius` to
        `AROUND_RADIUS` around the base (the floor the camera sees from here); if not (a fresh start, or a base
        that only looked one way), the leaf looks around where it stands before choosing a frontier. The memory's
        own grid is used: the planning grid opens the blind disc around the base, which would count as known."""
        if not len(self.memory):
            return False
        pose = self.motion.pose()
        grids = self.memory.grid_maps(PLAN_CELL_SIZE)
        return known_share(grids, (pose.x, pose.y), (self.nav.blind_radius, AROUND_RADIUS)) >= KNOWN_AROUND

    def _candidates(self) -> list[FrontierGoal]:
        """The frontier goals, best first, away from the goals that failed.

        Raises:
            LeafFailure: no_frontier (none left), unreachable (the base is off the map or in an obstacle).
        """
        pose = self.motion.pose()
        costmap = self.planner.costmap(pose)
        try:
            # One search from the base serves the goals, the revisit places and the approach goals.
            search = search_from(costmap, (pose.x, pose.y))
            goals = self._goals(costmap, search)
        except UnreachableError as error:
            approach = self._approach_goal(costmap, search) if error.reason == self.NONE_LEFT else None
            if approach is not None:
                return [approach]
            if error.reason == self.NONE_LEFT:
                self.stats[self.NONE_LEFT] += 1
                self.fail(self.NONE_LEFT, f"nothing left to {self.VERB}: {error}")
            self.fail("unreachable", f"cannot plan from the base: {error}")
        fresh = [goal for goal in goals if not self.record.excluded(goal.xy)]
        open_goals = [goal for goal, near in zip(fresh, self._looked_at(fresh), strict=True) if not near]
        if not open_goals:
            approach = self._approach_goal(costmap, search)
            if approach is not None:
                return [approach]
            if not fresh:
                # Every reachable goal lies near a goal that failed: forget them, so a later run tries again.
                self.record.forget_failures()
            self.stats[self.NONE_LEFT] += 1
            self.fail(
                self.NONE_LEFT,
                f"the {len(goals)} reachable {self.GOAL} cells all lie near goals that failed or near places "
                f"looked around from ({len(fresh)} of them)",
            )
        return open_goals

    def _looked_at(self, goals: list[FrontierGoal]) -> np.ndarray:
        """(n,) bool: the goals near a place this node looked around from (`GoalRecord.looked_near`)."""
        return self.record.looked_near(goals, self.lost_since)

    def _approach_goal(self, costmap: Costmap, search: SearchTree) -> FrontierGoal | None:
        """With no frontier reachable but some on the map, the reachable cell nearest to one of the nearest of them
        (`skills.navigation.approach.approach_path`), or None. A doorway that drift smeared shut on the map opens
        when the base comes near it (the local layer's fresh frames): our addition to the paper's exploration."""
        pose = self.motion.pose()
        base = np.array([pose.x, pose.y])
        unreached = unreached_frontiers(costmap, (pose.x, pose.y), search=search)
        tried: list[np.ndarray] = []
        for k in np.argsort(np.linalg.norm(unreached - base, axis=1)):
            xy = unreached[k]
            if self.record.excluded((float(xy[0]), float(xy[1]))) or any(np.hypot(*(xy - t)) < 1.0 for t in tried):
                continue
            if len(tried) >= MAX_APPROACH_TRIES:
                break
            tried.append(xy)
            try:
                end = approach_path(costmap, (pose.x, pose.y), (float(xy[0]), float(xy[1]))).waypoints[-1]
            except UnreachableError:
                continue
            self.stats["approaches"] += 1
            beyond = (float(xy[0]), float(xy[1]))
            return FrontierGoal(costmap.cell_of(end), (float(end[0]), float(end[1])), 0.0, 0, True, beyond=beyond)
        return None

    def _value_maps(self, costmap: Costmap, newest: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(V_T, V_S) on the planning grid (`newest`: see `memory.maps2d.Maps2D.recency`)."""
        grids = self.memory.grid_maps(PLAN_CELL_SIZE)
        recency = self.memory.recency_map(self.now(), PLAN_CELL_SIZE, newest=newest)
        semantic = self.memory.semantic_map(self.query_feature, PLAN_CELL_SIZE)
        return on_grid(recency, grids.origin, costmap), on_grid(semantic, grids.origin, costmap)

    def _goals(self, costmap: Costmap, search: SearchTree) -> list[FrontierGoal]:
        """The goal candidates, best first: frontier goals (Eq. explore_goals) and, for a target known to have
        moved (and, with `search_tops`, one never seen), the search's goals
        (`skills.navigation.search.search_goals`, our addition).

        Raises:
            UnreachableError: none, or the base's own reasons.
        """
        pose = self.motion.pose()
        base = (pose.x, pose.y)
        recency, semantic = self._value_maps(costmap)
        if self.lost_since is None and not self.nav.search_tops:
            return explore_goals(costmap, base, recency, semantic, self.nav, self.nav.score_radius, search=search)
        grids = self.memory.grid_maps(PLAN_CELL_SIZE)
        staleness = self._staleness(grids)
        return search_goals(costmap, base, grids, staleness, recency, semantic, self.nav, search=search)

    def _choose_goal(self) -> None:
        """Head for the best frontier goal that A* reaches (a new goal of this run)."""
        pose = self.motion.pose()
        goals = self._candidates()
        costmap = self.planner.costmap(pose)
        for rank, goal in enumerate(goals[:10]):
            try:
                path = plan_path(costmap, (pose.x, pose.y), goal.xy)
            except UnreachableError:
                self.stats["unreachable"] += 1
                self.record.remember_failure(goal.xy)
                continue
            self.goal, self.rank, self.candidates = goal, rank, len(goals)
            self.goals_this_run += 1
            self.stats["goals"] += 1
            self._follow(path)
            return
        self.fail(self.NONE_LEFT, f"none of the {min(len(goals), 10)} best {self.GOAL} goals has a path")

    def _still_unknown(self, xy: tuple[float, float]) -> bool:
        """Whether the memory has not seen the floor at `xy` (or anything there). The memory's own grid, not the
        planning grid: that one opens the blind disc around the base, so a frontier goal would turn "known" as the
        base came within `blind_radius` of it, and the run would drop it unlooked at (S2 #0 gave up so a metre
        short of the door to the lab's other half, and searched the first half again for two minutes)."""
        if not len(self.memory):
            return True
        grids = self.memory.grid_maps(PLAN_CELL_SIZE)
        i, j = grids.to_cell(np.array([[xy[0], xy[1], grids.floor_height]]))[0]
        inside = 0 <= i < grids.shape[0] and 0 <= j < grids.shape[1]
        return bool(not inside or grids.unknown[i, j])

    def _lost_place(self) -> bool:
        """Whether this run's goal is a known place looked at again for a target known to have moved."""
        return self.goals_this_run > 0 and self.goal.revisit and self.lost_since is not None

    def _goal_cell_free(self) -> bool:
        """Whether the goal's cell is on the planning grid and not lethal."""
        costmap = self.planner.costmap(self.motion.pose())
        cell = costmap.cell_of(self.goal.xy)
        return bool(costmap.in_bounds(cell) and not costmap.lethal[cell])

    def _goal_still_open(self) -> bool:
        """Whether the goal is still worth heading for: unexplored (or the last goal of the run) and not lethal."""
        if not self._goal_cell_free():
            return False
        if self.goal.approach or self.goal.revisit:
            return True  # a known cell (on the way to a frontier, or to look again from): driven to, then a look
        return self._still_unknown(self.goal.xy) or self.goals_this_run >= max(1, self.nav.explore_goals)

    def _replan(self) -> None:
        """Re-sense and replan: the same goal while it is open, else the next best."""
        self.stats["replans"] += 1
        if not self._goal_still_open():
            self._choose_goal()
            return
        pose = self.motion.pose()
        try:
            path = plan_path(self.planner.costmap(pose), (pose.x, pose.y), self.goal.xy)
        except UnreachableError:
            self.stats["unreachable"] += 1
            self.record.remember_failure(self.goal.xy)
            self._choose_goal()
            return
        self._follow(path)

    def _follow(self, path: PlannedPath) -> None:
        pose = self.motion.pose()
        self.path = path.waypoints
        ahead = truncate_path(path.waypoints, (pose.x, pose.y), None, self.nav)
        self.truncated = len(ahead) < len(path.waypoints)
        profile = self.planner.headings(pose, ahead)
        if profile.blocked_at is not None:
            self.stats["tight_turns"] += 1
        self.motion.follow(ahead, clearance=self.planner.clearance, headings=profile.headings)

    def _ahead(self) -> np.ndarray:
        return np.asarray(self.motion.waypoints[self.motion.index :], np.float64)

    def _to_go(self) -> float:
        pose = self.motion.pose()
        return math.dist((pose.x, pose.y), self.goal.xy)

    def _blocked(self) -> Status:
        self.blocks += 1
        self.stats["blocked"] += 1
        point = self.motion.contact_point()
        if point is not None:  # the replan goes around it, in this run and the next
            self.planner.mark_contact(*point)
        self.record.remember_failure(self.goal.xy)
        if self.blocks >= MAX_BLOCKS:
            why = self.motion.blocked_reason
            self.fail("blocked", f"stopped {self.blocks} times on the way to {self.GOAL} goals ({why})")
        self._choose_goal()
        return Status.RUNNING

    # ------------------------------------------------------------------ at the goal
    def _saw(self, seen: Target) -> Status:
        """A frame showed the query: the search is over (the tree localizes it next)."""
        self.robot.base.stop()
        self.seen = seen
        self.stats["sightings"] += 1
        self.feedback(f"saw {seen} on the way ({self.watch.frames_checked if self.watch else 0} frames looked at)")
        return Status.SUCCESS

    def _look_around(self) -> Status:
        self.motion.stop()
        self.sweep = Sweep(self.robot, self._look_phases())
        self.sweep.start()
        where = f"reached {self.GOAL} {self.goals_this_run}" if self.goals_this_run else "no map here yet"
        self.feedback(f"{where}; {self.sweep.describe()}")
        return Status.RUNNING

    def _sweep_step(self) -> bool:
        """One tick of the look; True once it is over. A turn that meets furniture ends the look where it is
        (what it saw so far counts): failing the run leaves the base touching it, and the tree's next tries fail
        against it in turn (S2 #2 of the benchmark ended so at 121 s, the last failure Explore's contact)."""
        assert self.sweep is not None
        try:
            return self.sweep.step()
        except CollisionStop as stop:
            self.stats["blocked"] += 1
            self.robot.base.stop()
            self.feedback(f"the look was cut short: {stop.reason}")
            pose = self.motion.pose()
            self.record.remember_cut_short((pose.x, pose.y))
            return True

    def _look_phases(self) -> list[SweepPhase]:
        """The look at a goal: over the sector that holds most of what is left to see around it (our addition to
        the paper's look around, which turns full circles), a full turn on a fresh start."""
        if not self.goals_this_run:
            return look_around_phases(self.nav)
        pose = self.motion.pose()
        nav = table_top_look(self.nav) if self._lost_place() else self.nav
        sector = covering_sector(self._worth_seeing((pose.x, pose.y)), (pose.x, pose.y), SECTOR_COVERAGE)
        if sector is None:
            return look_around_phases(nav)
        self.stats["sector_looks"] += 1
        return sector_look_phases(nav, *sector)

    def _worth_seeing(self, base_xy: tuple[float, float]) -> np.ndarray:
        """(k, 2) floor points within the look's range that a look should see (`look_points`)."""
        grids = self.memory.grid_maps(PLAN_CELL_SIZE)
        ring = (self.nav.blind_radius, LOOK_RANGE_M)
        if self.lost_since is None and not self.nav.search_tops:
            return look_points(grids, base_xy, ring)
        return look_points(grids, base_xy, ring, staleness=self._staleness(grids))

    def _staleness(self, grids: GridMaps) -> np.ndarray:
        """The search's staleness map on `grids` (`search_staleness`): the support cells not looked at from close
        since the target was last seen where it was (any time for a target never seen)."""
        if self.close_views is None:
            self.close_views = CloseViews(grids.axes, PLAN_CELL_SIZE, up=grids.up, floor_height=grids.floor_height)
        self.close_views.update(self.memory.observations, grids)
        since = -np.inf if self.lost_since is None else self.lost_since
        last_seen = self.memory.last_seen_map(PLAN_CELL_SIZE)
        return search_staleness(last_seen, self.close_views.on(grids), since, support_of(grids))

    def _finish(self) -> Status:
        looked_for = (self.goal.beyond or self.goal.xy) if self.goals_this_run else None
        if looked_for is not None and self._still_unknown(looked_for):
            # Looked at from next to it and still unknown (the floor behind a table's legs, under a shelf): the
            # camera cannot see it from where the base can stand, so it is not chosen again soon.
            self.record.remember_failure(looked_for)
        if self._lost_place():
            self.feedback(f"looked again where the target may be now (score {self.goal.score:.2f})")
            return Status.SUCCESS  # a known place: what it refreshed counts, not what it added
        gained = self._known_cells() - self.known_before
        if gained < MIN_NEW_CELLS:
            self.stats["nothing_new"] += 1
            self.fail("nothing_new", f"explored {self.goals_this_run} frontier(s) but the known area grew by {gained}")
        area = gained * PLAN_CELL_SIZE**2
        self.feedback(f"explored {self.goals_this_run} frontier(s): {area:.1f} m² more known")
        return Status.SUCCESS


__all__ = ["Explore"]
