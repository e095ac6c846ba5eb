"""Navigate: drive to a docking point next to a target, checking on the way that it is still there (DREAM
Sec. III-B).

.. code-block:: xml

    <Navigate query="{object}" target="{object_target}" docking_distance="0.85" horizon_waypoints="16"
              error_code="{why}"/>

One planning cycle: the planning grid of the memory now (`skills.navigation.planner.PlanningMap`: the obstacle map
inflated by the base's half width, with the clearance cost), the docking point (a navigable cell within d_m of the
target with a free line of sight to it, the lowest path cost first, room to turn preferred; `plan_docking`) and
A*'s path there, of which the base follows the first `horizon_waypoints` (`truncate_path`; no truncation once
within d_m) before it re-senses and replans. It also replans when the rest of the path crosses a newly seen
obstacle, and after a contact or a stall (``blocked`` after `MAX_BLOCKED` in a row). A goal the map cannot reach
fails ``unreachable`` with the planner's reason, after one look at the floor around the base (towards the target
and to either side: the local layer's fresh frames replace what drift smeared on the map) and a last plan. While no
docking cell exists yet (the floor near a far target not yet seen: unknown cells are not navigable) the horizon
drives towards the reachable cell nearest to the target and re-senses (`skills.navigation.approach.approach_path`);
``unreachable`` once no cell brings the base nearer, unless the base already stands within the arrival distance
with a free line of sight (on the map, or shown by the target's own image, taken from about where the base stands):
then it verifies from there (our addition: a counter's edge smeared by drift can hide every cell within d_m;
`skills.navigation.docking.within_reach`).

Within `focus_radius` of the target the wrist camera turns and tilts towards it (the arm's joint 1 turns it up to
`FOCUS_CAMERA_YAW_DEG` from the base's heading, wherever the path heads), and every new frame is checked
(focused verification): a verified detection within `stale_distance` refines the target (written back to
``target``); one farther away, or none although the frames should have shown it, fails ``stale`` (with the new
detection written as the target), so that the tree's RecoveryNode runs Reacquire.

SUCCESS is the paper's criterion: the base has stopped within `arrival_distance` (1 m) of the target, and the
target is fully visible in the wrist camera (a verified detection in a frame taken after the base stopped, its
box inside the image). At the docking pose the leaf tries a few looks (`skills.navigation.approach.ADJUSTMENTS`)
before it gives up. When the base's turn towards the target meets furniture, the arm turns the camera instead
(up to `MAX_CAMERA_YAW_DEG`), then the leaf docks elsewhere; a docking place whose turn met furniture is avoided
while the target stays put, also in later runs. Looks none of whose frames should have shown the target (every
turn blocked, or something in front of it) fail ``blocked`` or ``not_found``, never ``stale``: only such frames
can say the target went. A target without a query (a literal ``x;y;z``) cannot be verified: it succeeds on
arrival.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from py_trees.ports import PortInformation

from dream_bt.nodes.base import Status
from drivers.interfaces import Pose2D
from skills.base_motion import BaseMotion, FollowConfig, MotionResult
from skills.camera_view import look_configuration, move_arm, yaw_towards
from skills.leaf import SkillLeaf, config_port, target_port
from skills.navigation.approach import ADJUSTMENTS, approach_path, base_stopped, pitch_towards
from skills.navigation.astar import UnreachableError
from skills.navigation.costmap import Costmap
from skills.navigation.docking import DOCKING_MARGIN_M, docking_path, within_reach
from skills.navigation.horizon import path_length, truncate_path
from skills.navigation.planner import PlanningMap, trail_points_of
from skills.observe import (
    NewFrameLooks,
    Sighting,
    SightingVote,
    box_fully_visible,
    expected_in_view,
    recent_image_ids,
)
from skills.target import Target

MAP_WAIT_S = 2.0
"""With an empty memory the leaf waits this long (robot s) for perception's first frame before it plans."""

MAX_BLOCKED = 3
"""Contacts or stalls in a row before the leaf fails ``blocked`` (each one is replanned first)."""

PATH_CHECK_PERIOD_S = 0.5
"""How often (robot s) the rest of the path is checked against the obstacles seen since it was planned."""

REAIM_DEG = 4.0
"""The camera is re-aimed at the target when the wanted pitch differs by more than this (deg)."""

REAIM_YAW_DEG = 10.0
"""... or the wanted yaw by more than this (deg): a re-aim takes 0.4 s and its frames do not count, and the bearing
to the target changes all the time while the base drives past it."""

FOCUS_CAMERA_YAW_DEG = 60.0
"""Within the focus radius the arm turns the camera towards the target up to this far (deg) from the base's heading,
so that the frames of the last metres look at it wherever the path heads (a path round a table to the docking
point heads past the target; frames that look ahead along it said the white mug of S3 #3 was gone)."""

FRAMES_PER_LOOK = 4
"""Frames one look at the docking pose takes (votes, `skills.observe.SightingVote`) before the next look."""

EDGE_FRACTION = 0.15
"""A frame counts as one that should show the target when it projects this fraction of the width off the border."""

LOOK_PATIENCE_S = 2.0
"""How long one look at the docking pose waits for a frame taken after the base stopped (robot s)."""

MAX_BAD_DOCKS = 6
"""Docking places whose turn met furniture that the leaf keeps (the newest) for a target that stays put."""

LOOK_HALF_ANGLE = math.radians(20.0)
"""A look whose turn was blocked still looks when the base faces the target within this angle (well inside the
wrist camera's horizontal half field of view)."""

SEEN_HERE_M = 0.3
"""A target verified in a frame taken with the base this near (m) was in sight from where the base stands."""

DOCK_TOLERANCE_M = 0.03
"""The docking point counts as reached within this distance (m); the base's default 8 cm left S1 #2 of the
benchmark 0.97 m from a pepper it had docked for at 0.9 m (chairs round its table left no nearer cell)."""

MAX_CLOSER = 2
"""At the docking point, times a run the base docks again nearer when the target, refined, lies within the arrival
distance but beyond its `DOCKING_MARGIN_M` (the paper's 1 m is judged in truth, and the robot's estimates of the
target and of itself are centimetres off: S1 #2 of the benchmark stopped 0.97 m from the pepper by its estimate,
1.01 m in truth)."""

MAX_CAMERA_YAW_DEG = 90.0
"""At the docking point, the arm turns the camera up to this far (deg) from the base's heading when the base's own
turn towards the target met furniture."""

FLOOR_LOOK_SIDES_DEG = (0.0, -45.0, 45.0)
"""Before failing ``unreachable``, the base faces the target and the camera looks at the floor ahead and this far
(deg) to either side (`Navigate._start_floor_looks`)."""

FLOOR_LOOK_PITCH_DEG = 60.0
"""The camera's pitch for those looks (deg below the horizon): from about 0.85 m up it sees the floor from just
ahead of the base to about 1.5 m (LookAround's 40° misses the first 0.6 m, where an approach stops the base next to
what the map shows)."""

FLOOR_LOOK_FRAMES = 2
"""Frames the memory stores at each of those looks (5 Hz: 0.4 s) before the next."""


class Navigate(SkillLeaf):
    """A* to a docking point within reach of the target, in a receding horizon, verifying the target on the way.
    FAILURE when the target is stale (not verified where it was cached), unreachable, or the path stays blocked."""

    INPUT_PORTS: dict[str, PortInformation] = {
        "query": PortInformation(
            data_type=str, default_value="", description="the target's name, for focused verification on the way"
        ),
        "target": target_port("the target to reach; updated when verification moves it"),
        "docking_distance": config_port("navigation", "docking_distance", "manipulation range d_m (m)"),
        "horizon_waypoints": config_port(
            "navigation", "horizon_waypoints", "waypoints followed before re-sensing and replanning"
        ),
        "focus_radius": config_port("navigation", "focus_radius", "focused verification within this distance (m)"),
        "stale_distance": config_port("navigation", "stale_distance", "a detection this far from the cache (m)"),
    }
    INOUT_PORTS: ClassVar[frozenset[str]] = frozenset({"target"})

    def __init__(self, name: str) -> None:
        super().__init__(name)
        #: Where the base touched what the map did not show, kept across runs (`PlanningMap.contacts`).
        self.contacts: list[tuple[float, float]] = []
        #: Docking places whose turn to face the target met furniture, or whose looks never had it in full view,
        #: and the target they were for.
        self.bad_docks: list[tuple[float, float]] = []
        self.bad_docks_for: tuple[float, float] | None = None
        self.stats: dict[str, int] = {
            "plans": 0,
            "replans": 0,
            "stale": 0,
            "blocked": 0,
            "tight_turns": 0,
            "docked_in_place": 0,
            "floor_looks": 0,
        }

    # ------------------------------------------------------------------ start
    def on_start(self) -> Status:
        target = self.read("target")
        if not isinstance(target, Target):
            self.fail("not_found", f"no target to navigate to (got {target!r})")
        self.target: Target = target
        self.query = str(self.read("query")) or target.query
        self.cfg = self.navigation
        self.planning = PlanningMap(self.memory, self.cfg, contacts=self.contacts)
        follow = FollowConfig(cruise_speed=self.cfg.cruise_speed, goal_tolerance=DOCK_TOLERANCE_M)
        self.motion = BaseMotion(self.robot.base, self.robot.slam, self.robot.clock, follow)
        self.pitch: float | None = None
        self.yaw = 0.0
        self.settled_at = math.inf
        self.phase = "drive"
        self.cycle = 0
        self.blocked_in_row = 0
        # Docking places whose turn to face the target met furniture, or whose looks never showed it: not chosen
        # again while the target stays where it was (kept across runs, as the contacts are: a retry would dock
        # there again).
        if self.bad_docks_for is None or self.target.distance_xy(self.bad_docks_for) > self.cfg.stale_distance:
            self.bad_docks = []
        self.bad_docks_for = self.target.xy
        self.redocks = 0
        self.closer = 0
        self.floor_looked = False
        self.final = False
        self.rest_length = 0.0
        self.vote = SightingVote()
        self.looks = NewFrameLooks(self.memory, self.localizer)
        self.next_path_check = self.now() + PATH_CHECK_PERIOD_S
        self._aim(self.cfg.drive_pitch)
        self.map_wait_until = self.now() + MAP_WAIT_S
        if len(self.memory.observations):
            self._plan()
        else:
            self.phase = "wait_map"  # perception has not integrated a frame yet: nothing to plan on
        return Status.RUNNING

    # ------------------------------------------------------------------ one tick
    def on_poll(self) -> Status:
        if self.phase == "dock":
            return self._dock_poll()
        if self.phase == "floor_turn":
            return self._floor_turn_poll()
        if self.phase == "floor":
            return self._floor_poll()
        if self.phase == "wait_map":
            if not len(self.memory.observations) and self.now() < self.map_wait_until:
                self.feedback("waiting for the first frame in the memory")
                return Status.RUNNING
            self.phase = "drive"
            self._plan()
            if self.phase != "drive":
                return Status.RUNNING
        result = self.motion.step()
        self._verify_on_the_way()
        if result == MotionResult.BLOCKED:
            self.stats["blocked"] += 1
            self.blocked_in_row += 1
            self._mark_contact()
            if self.blocked_in_row >= MAX_BLOCKED:
                self.fail("blocked", f"blocked {self.blocked_in_row} times in a row: {self.motion.blocked_reason}")
            self._replan(f"blocked ({self.motion.blocked_reason})")
        elif result == MotionResult.ARRIVED:
            self.blocked_in_row = 0
            if self.final:
                self._start_docking()
                return Status.RUNNING
            self._replan("horizon done")
        elif self.now() >= self.next_path_check:
            self.next_path_check = self.now() + PATH_CHECK_PERIOD_S
            if not self.planning.is_obstacle_free(self.motion.waypoints[self.motion.index :]):
                self._replan("new obstacle on the path")
        to_go = self.motion.remaining() + self.rest_length
        self.feedback(f"to the docking point: {to_go:.1f} m to go, replan {self.stats['replans']}")
        return Status.RUNNING

    # ------------------------------------------------------------------ planning
    def _plan(self, docking: np.ndarray | None = None) -> None:
        """Plan to the docking point (or follow `docking`, a path to it planned this tick) and start following the
        horizon's waypoints."""
        pose = self.motion.pose()
        base_xy = (float(pose.x), float(pose.y))
        costmap = self.planning.costmap(pose)
        docked = True
        try:
            path = (
                docking
                if docking is not None
                else docking_path(costmap, base_xy, self.target, self.cfg, self.bad_docks)
            )
        except UnreachableError as error:
            # No docking cell on the map yet (the floor near the target unseen): drive nearer and re-sense.
            try:
                path = approach_path(costmap, base_xy, self.target.xy).waypoints
            except UnreachableError as no_approach:
                if self._in_reach_here(costmap, base_xy):
                    self._dock_here(str(error))
                    return
                if not self.floor_looked:
                    self._start_floor_looks(pose)
                    return
                self.fail("unreachable", f"{self.target} cannot be reached: {error}; {no_approach}")
            docked = False
        ahead = truncate_path(path, base_xy, self.target.xy, self.cfg)
        self.final = docked and len(ahead) == len(path)
        self.rest_length = 0.0 if len(ahead) == len(path) or not len(ahead) else path_length(path[len(ahead) - 1 :])
        # The base heads along the path where its rectangle fits that way, and turns only where the map leaves
        # room for the turn (`heading_profile`); at the docking cell, chosen with room to turn, it faces the target.
        # On the last leg it arrives facing the target (the omnidirectional base turns on the way, where it fits).
        facing = None
        if self.final and len(ahead):
            end = ahead[-1]
            facing = math.atan2(self.target.xy[1] - end[1], self.target.xy[0] - end[0])
        profile = self.planning.headings(pose, ahead, final_heading=facing)
        if profile.blocked_at is not None:
            self.stats["tight_turns"] += 1
        self.motion.follow(ahead, clearance=self.planning.clearance, headings=profile.headings)
        self.stats["plans"] += 1
        self.cycle += 1

    def _in_reach_here(self, costmap: Costmap, base_xy: tuple[float, float]) -> bool:
        """Whether the base may verify from where it stands (`within_reach`)."""
        return within_reach(costmap, base_xy, self.target, self.cfg, seen_here=self._seen_from(base_xy))

    def _seen_from(self, base_xy: tuple[float, float]) -> bool:
        """Whether the target's image was taken with the base within `SEEN_HERE_M` of `base_xy`."""
        if self.target.image_id < 0:
            return False
        obs = self.memory.observations.get(self.target.image_id)  # its pose only: no image to decode
        if obs is None:
            return False
        taken = trail_points_of([obs.optimised_pose])
        return bool(len(taken) and math.dist(tuple(taken[0]), base_xy) <= SEEN_HERE_M)

    def _dock_here(self, why: str) -> None:
        """Verify from where the base stands (see `_in_reach_here`)."""
        self.stats["docked_in_place"] += 1
        self.feedback(f"no docking cell on the map ({why}); verifying from here, within reach")
        self.final = True
        self.rest_length = 0.0
        self._start_docking()

    def _mark_contact(self) -> None:
        """After a contact, an obstacle where the base's edge met it (`BaseMotion.contact_point`)."""
        point = self.motion.contact_point()
        if point is not None:
            self.planning.mark_contact(*point)

    def _replan(self, why: str, docking: np.ndarray | None = None) -> None:
        self.stats["replans"] += 1
        self.feedback(f"replanning: {why}")
        self._plan(docking)

    # ------------------------------------------------------------------ looking at the floor, once a run
    def _start_floor_looks(self, pose: Pose2D) -> None:
        """Before giving up as unreachable: turn to face the target and look at the floor towards it and to either
        side, so that the local layer's fresh frames replace what drift smeared on the memory's map (a 0.65 m
        passage between S4's benches closed round the base), then plan again (Nav2 clears its costmaps before it
        gives up; looking is how this map clears)."""
        self.floor_looked = True
        self.stats["floor_looks"] += 1
        tx, ty = self.target.xy
        self.motion.turn(heading=math.atan2(ty - pose.y, tx - pose.x))
        self.floor_yaws = list(FLOOR_LOOK_SIDES_DEG)
        self.phase = "floor_turn"

    def _floor_turn_poll(self) -> Status:
        """The base's turn to the target, then the first look."""
        result = self.motion.step()
        if result == MotionResult.RUNNING:
            self.feedback("no way on the map: turning to the target to look at the floor")
            return Status.RUNNING
        if result == MotionResult.BLOCKED:
            self.stats["blocked"] += 1  # the looks go on from the heading the turn reached
        if not base_stopped(self.robot.base.velocity()):
            self.robot.base.stop()
            return Status.RUNNING
        self.phase = "floor"
        self._next_floor_look()
        return Status.RUNNING

    def _floor_poll(self) -> Status:
        """Each look until the memory holds its frames, then the next; after the last, plan again."""
        now = self.now()
        new = len(recent_image_ids(self.memory, since=self.floor_since, count=FLOOR_LOOK_FRAMES))
        if now < self.floor_since or (new < FLOOR_LOOK_FRAMES and now - self.floor_since < LOOK_PATIENCE_S):
            self.feedback("no way on the map: looking at the floor around the base to see it afresh")
            return Status.RUNNING
        if self.floor_yaws:
            self._next_floor_look()
            return Status.RUNNING
        self.phase = "drive"
        self._aim(self.cfg.drive_pitch)
        self._replan("looked at the floor around the base")
        return Status.RUNNING

    def _next_floor_look(self) -> None:
        self._aim(FLOOR_LOOK_PITCH_DEG, force=True, yaw=self.floor_yaws.pop(0))
        self.floor_since = self.settled_at

    # ------------------------------------------------------------------ the camera
    def _aim(self, pitch: float, force: bool = False, yaw: float = 0.0) -> None:
        """Tilt the wrist camera to `pitch` (deg below the horizon) with the arm turned `yaw` (deg, left of the
        base's heading), unless it is about there already."""
        near = self.pitch is not None and abs(pitch - self.pitch) <= REAIM_DEG and abs(yaw - self.yaw) <= REAIM_YAW_DEG
        if near and not force:
            return
        self.settled_at = self.now() + move_arm(self.robot.arm, look_configuration(pitch, yaw))
        self.pitch, self.yaw = pitch, yaw

    def _verify_on_the_way(self) -> None:
        """Focused verification within the focus radius: refine the target, or fail ``stale``."""
        pose = self.motion.pose()
        base_xy = (float(pose.x), float(pose.y))
        if self.target.distance_xy(base_xy) > self.cfg.focus_radius:
            self._aim(self.cfg.drive_pitch)
            return
        yaw = max(-FOCUS_CAMERA_YAW_DEG, min(FOCUS_CAMERA_YAW_DEG, yaw_towards(pose, self.target.xy)))
        self._aim(pitch_towards(base_xy, self.target), yaw=yaw)
        if not self.query:
            return
        sighting = self._new_sighting(count=1)
        if sighting is None:
            return
        # One frame is one vote: a single verification may take a look-alike for the target (SightingVote).
        self.vote.add(sighting.found, self._expected(sighting) > 0)
        confirmed = self.vote.confirmed()
        if confirmed is not None:
            self.vote.reset()
            moved = self._accept(confirmed)
            if moved > 0.1:  # the docking point was chosen for the old position
                self._replan(f"target refined by {moved:.2f} m")
        elif self.vote.is_gone() and not self._seen_elsewhere():
            self._gone(f"{self.target} is no longer there: not seen in frames that should show it")

    def _expected(self, sighting: Sighting) -> int:
        """How many of the sighting's frames should have shown the target well inside the image: an object cut
        by the border (or at its edge) is often not verified, which says nothing about whether it is there."""
        point = np.asarray(self.target.position, np.float64)
        count = 0
        for image_id in sighting.images:
            depth = self.memory.get_image(image_id).depth
            width = depth.shape[1] if depth is not None else 0
            count += expected_in_view(self.memory, image_id, point, margin_px=EDGE_FRACTION * width)
        return count

    def _new_sighting(self, count: int, since: float | None = None) -> Sighting | None:
        """What the frames taken since the camera settled say, once per new frame (None: no new frame)."""
        since = self.settled_at if since is None else since
        return self.looks.sighting(self.query, self.target, since=since, count=count)

    def _accept(self, found: Target) -> float:
        """Take a verified detection as the target; fail ``stale`` when it is far from the cache.

        Returns:
            how far (m, floor plan) the target moved.
        """
        moved = found.distance_xy(self.target.xy)
        if moved > 2 * self.cfg.stale_distance:
            # Not where it was cached: do not take what stands there for it. Within twice the radius the cache may
            # just have been off (a target localized from afar, with the drift of its frame's pose): rejecting it
            # would pass over the object itself.
            found = found.rejecting(self.target.xy)
        self.target = found
        self.write("target", found)
        if moved > self.cfg.stale_distance:
            self.stats["stale"] += 1
            self.fail("stale", f"{self.query} seen {moved:.2f} m from where it was cached, at {found}")
        return moved

    def _seen_elsewhere(self) -> bool:
        """When the cached place is empty but the frames since the vote began agree on another place, take that
        place (`_accept`: refined within the stale distance, else ``stale`` with the new place) and plan again.

        Returns:
            whether the target was moved and the leaf drives on.

        Raises:
            LeafFailure: ``stale``, the agreed place being beyond the stale distance from the cache.
        """
        seen = self.vote.seen_elsewhere()
        if seen is None:
            return False
        self.vote.reset()
        moved = self._accept(seen)
        self.phase = "drive"
        self.final = False
        self._replan(f"target seen {moved:.2f} m from where it was cached")
        return True

    def _gone(self, message: str) -> None:
        """Fail ``stale``: the target is not where it was cached; the place goes to the target's rejected places."""
        self.stats["stale"] += 1
        self.target = self.target.rejecting(self.target.xy)
        self.write("target", self.target)
        self.fail("stale", message)

    # ------------------------------------------------------------------ at the docking point
    def _start_docking(self) -> None:
        self.phase = "dock"
        self.look = 0
        self.dock_sightings = 0
        self.dock_expected = 0  # frames at the docking point that should have shown the target
        self.turn_blocked = False
        self.camera_turn = False  # the looks turn the arm, not the base (`_turn_camera_instead`)
        self._next_look()

    def _next_look(self) -> None:
        """Turn and tilt for the current look at the target."""
        adjustment = ADJUSTMENTS[self.look]
        pose = self.motion.pose()
        base_xy = (float(pose.x), float(pose.y))
        tx, ty = self.target.xy
        heading = math.atan2(ty - pose.y, tx - pose.x) + adjustment.yaw_offset
        pitch = pitch_towards(base_xy, self.target) + adjustment.pitch_offset
        if self.camera_turn:
            yaw = math.degrees(math.remainder(heading - pose.theta, 2 * math.pi))
            self._aim(pitch, force=True, yaw=max(-MAX_CAMERA_YAW_DEG, min(MAX_CAMERA_YAW_DEG, yaw)))
        else:
            self.motion.turn(heading=heading)
            self._aim(pitch, force=True)
        self.still_since: float | None = None
        self.look_frames = 0

    def _turn_camera_instead(self) -> bool:
        """After the base's turn towards the target met furniture: turn the arm (joint 1) so that the camera faces
        the target, when it can (within `MAX_CAMERA_YAW_DEG`), for this look and the next ones from here. The
        paper's criterion asks for the target in the wrist camera's view, not for the base's heading (S1's counter
        stopped every turn of the base 0.9 m from the blue mug on it)."""
        if self.camera_turn or abs(math.degrees(self._facing_error())) > MAX_CAMERA_YAW_DEG:
            return False
        self.camera_turn = True
        self._next_look()
        self.feedback("at the docking point: the turn met furniture; turning the camera to the target instead")
        return True

    def _dock_poll(self) -> Status:
        result = self.motion.step()
        to_target = self.target.distance_xy(self._base_xy())
        if result == MotionResult.BLOCKED:
            # The turn for this look met something (a corner swinging into furniture): look from the heading it
            # reached if the target is still in the camera's view, else try the next look.
            self.stats["blocked"] += 1
            self.turn_blocked = True
            if abs(self._facing_error()) > LOOK_HALF_ANGLE:
                if self._turn_camera_instead():
                    return Status.RUNNING
                if self.redocks < MAX_BLOCKED:
                    # Every look from here turns the same way into the same furniture: dock elsewhere.
                    self.redocks += 1
                    self._avoid_dock_here()
                    self.phase = "drive"
                    self.final = False
                    self.vote.reset()
                    self._replan(f"the turn to face the target was blocked ({self.motion.blocked_reason})")
                    return Status.RUNNING
                return self._look_again(f"turn blocked ({self.motion.blocked_reason})")
        if result == MotionResult.RUNNING:
            self.feedback(f"at the docking point, {to_target:.2f} m from the target: turning for look {self.look + 1}")
            return Status.RUNNING
        if not base_stopped(self.robot.base.velocity()):
            self.robot.base.stop()
            self.still_since = None
            return Status.RUNNING
        now = self.now()
        if self.still_since is None:
            self.still_since = now
        if not self.query:
            return self._arrived(to_target)
        since = max(self.settled_at, self.still_since)
        sighting = self._new_sighting(count=1, since=since)
        if sighting is None:
            if now - since > LOOK_PATIENCE_S:
                return self._look_again("no new frame")
            self.feedback(f"at the docking point: waiting for a still frame (look {self.look + 1})")
            return Status.RUNNING
        self.look_frames += 1
        self.dock_sightings += sighting.found is not None
        expected = self._expected(sighting) > 0
        self.dock_expected += expected
        self.vote.add(sighting.found, expected)
        confirmed = self.vote.confirmed()
        if confirmed is None:
            if self.vote.is_gone():
                if self._seen_elsewhere():
                    return Status.RUNNING
                self._gone(f"{self.target} is not in the docking point's view (frames that should show it)")
            if self.look_frames >= FRAMES_PER_LOOK:
                return self._look_again("not seen" if sighting.found is None else "not confirmed")
            self.feedback(f"at the docking point: verifying ({len(self.vote.entries)} frames, look {self.look + 1})")
            return Status.RUNNING
        self._accept(confirmed)
        to_target = self.target.distance_xy(self._base_xy())
        closer = None if to_target > self.cfg.arrival_distance else self._closer_dock(to_target)
        if to_target > self.cfg.arrival_distance or closer is not None:
            self.phase = "drive"
            self.vote.reset()
            self._replan(f"target refined to {to_target:.2f} m away", closer)
            return Status.RUNNING
        if sighting.found is None or not self._fully_visible(sighting.found):
            return self._look_again("cut by the image border" if sighting.found is not None else "not in this frame")
        return self._arrived(to_target)

    def _closer_dock(self, to_target: float) -> np.ndarray | None:
        """The path to dock again nearer (`MAX_CLOSER`), or None: the refined target lies beyond the arrival
        distance less `DOCKING_MARGIN_M`, and the map has a docking point for it away from the base (else the base
        verifies from where it is)."""
        if to_target <= self.cfg.arrival_distance - DOCKING_MARGIN_M or self.closer >= MAX_CLOSER:
            return None
        pose = self.motion.pose()
        try:
            path = docking_path(self.planning.costmap(pose), (pose.x, pose.y), self.target, self.cfg, self.bad_docks)
        except UnreachableError:
            return None
        if math.dist(path[-1], (pose.x, pose.y)) <= DOCK_TOLERANCE_M:
            return None  # the docking point is where the base stands
        self.closer += 1
        return path

    def _arrived(self, to_target: float) -> Status:
        if to_target > self.cfg.arrival_distance:
            self.fail("unreachable", f"stopped {to_target:.2f} m from {self.target}, beyond the arrival distance")
        self.feedback(f"arrived: {to_target:.2f} m from {self.target}, in full view")
        return Status.SUCCESS

    def _look_again(self, why: str) -> Status:
        self.look += 1
        if self.look >= len(ADJUSTMENTS):
            message = f"{self.target} never confirmed in full view from the docking point ({why})"
            if not self.dock_sightings and self.dock_expected:
                # Every look at it verified nothing, and frames should have shown it: it is not there (or hidden
                # from here): stale, so that the tree's recovery does not send the base back to the same place.
                self._gone(f"{message}: not seen in any look")
            if self.turn_blocked and not self.dock_expected:
                # The turns towards it met furniture and no frame had it in view: nothing says it went (judging it
                # gone rejected the very place where S1's blue mug stood, and the search never came back).
                self.fail("blocked", f"{message}: the camera never faced it")
            # Not judged gone, yet not in full view from here (hidden behind something else on the counter, or
            # the cache off by the drift): the tree's next try docks elsewhere, not here again (S2 #0 docked
            # three times at one place, whose view a bowl blocked, and the tree gave up).
            self._avoid_dock_here()
            self.fail("not_found", message)
        self._next_look()
        self.feedback(f"at the docking point: {why}, look {self.look + 1}/{len(ADJUSTMENTS)}")
        return Status.RUNNING

    def _facing_error(self) -> float:
        """Radians between the base's heading and the direction to the target."""
        pose = self.motion.pose()
        tx, ty = self.target.xy
        return math.remainder(math.atan2(ty - pose.y, tx - pose.x) - pose.theta, 2 * math.pi)

    def _fully_visible(self, found: Target) -> bool:
        if found.box is None:
            return False
        image = self.memory.get_image(found.image_id)
        frame = image.color if image.color is not None else image.depth
        height, width = np.asarray(frame).shape[:2]
        return box_fully_visible(found.box, width, height)

    def _avoid_dock_here(self) -> None:
        """Keep where the base stands as a bad docking place (the newest `MAX_BAD_DOCKS`), for the replans and the
        tree's next tries while the target stays put."""
        self.bad_docks.append(self._base_xy())
        del self.bad_docks[:-MAX_BAD_DOCKS]

    def _base_xy(self) -> tuple[float, float]:
        pose = self.motion.pose()
        return (float(pose.x), float(pose.y))

    # ------------------------------------------------------------------ end
    def stop_motion(self) -> None:
        motion = getattr(self, "motion", None)
        if motion is not None:
            motion.stop()
        else:
            self.robot.base.stop()


__all__ = ["Navigate"]
