"""Reacquire: a focused look around the cached target, to find it again after a human moved it (DREAM Sec. III-B).

.. code-block:: xml

    <Fallback>
      <Navigate query="{object}" target="{object_target}" error_code="{why}"/>
      <Sequence>
        <Reacquire query="{object}" target="{object_target}"/>
        <Navigate query="{object}" target="{object_target}"/>
      </Sequence>
    </Fallback>

When Navigate finds the cached target stale (not where it was cached), the object was most likely put down nearby.
Within `focus_radius` of the cached target the leaf turns the base to face it and tilts the wrist camera onto it,
looks (a verified detection in the new images: `skills.observe.look_for`), and then sweeps a sector of
`focus_sweep` degrees around it at the turn rate `look_speed`, looking at every new frame (a detection counts once
2 of the last 5 frames verified it at one place). The frames reach the memory beside the tree, so at the end it
also re-localizes the query on the whole memory. A result counts when it lies within `focus_radius` of the cached
target: the object was moved nearby. A memory result at the cached place itself, from an image older than the
sweep, is refused when the new images showed that place without the object (the stale cache the tree is here to
replace).

Farther than `focus_radius` from the cached target the base does not drive (that is Navigate's job): the leaf only
re-localizes in the memory, with the same acceptance.

SUCCESS writes the new Target to `target`; FAILURE is ``not_found`` (the tree then explores again).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from drivers.interfaces import CollisionStop
from skills.camera_view import look_configuration, robot_model
from skills.leaf import SkillLeaf, config_port, query_port, target_port
from skills.observe import NewFrameLooks, SightingVote
from skills.sweep import Sweep, sector_phases
from skills.target import Target

VOTE_WINDOW = 5
VOTE_CONFIRM = 2
"""A detection near the cache counts once `VOTE_CONFIRM` of the last `VOTE_WINDOW` new frames verified it at one
place (each new frame of the sweep is looked at)."""

SETTLE_S = 0.6
"""After facing the target, wait this long so that SLAM's next frames (5 Hz) show it before looking."""

PITCH_RANGE = (5.0, 55.0)
"""The camera pitches (deg below the horizon) the focused look uses: table tops to the floor a metre ahead."""


def pitch_towards(distance: float, height: float) -> float:
    """The camera pitch (deg below the horizon) that centres a point `distance` m ahead of the base's centre and
    `height` m above the floor, for the wrist camera of the LOOK_AHEAD family of poses.

    Args:
        distance: horizontal distance from the base's centre to the point (m).
        height: the point's height above the floor (m).
    """
    pitch = 20.0
    for _ in range(3):  # the camera moves a little with the wrist; two or three rounds settle it
        cam = robot_model().camera_pose_in_base(look_configuration(pitch))[:3, 3]
        pitch = math.degrees(math.atan2(float(cam[2]) - height, max(distance - float(cam[0]), 0.05)))
        pitch = float(np.clip(pitch, *PITCH_RANGE))
    return pitch


class Reacquire(SkillLeaf):
    """Focused look around the cached target and re-localization; FAILURE (not_found) when it is not nearby."""

    INPUT_PORTS: dict[str, PortInformation] = {
        "query": query_port(),
        "target": target_port("the cached target; replaced by the new detection"),
        "focus_radius": config_port("navigation", "focus_radius", "accept a detection this close to the cache (m)"),
        "stale_distance": config_port("navigation", "stale_distance", "a detection this far from the cache is new (m)"),
        "focus_sweep": config_port("navigation", "focus_sweep", "width of the sweep around the cached target (deg)"),
        "look_speed": config_port("navigation", "look_speed", "turn rate of the sweep (rad/s)"),
    }
    INOUT_PORTS: ClassVar[frozenset[str]] = frozenset({"target"})
    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.stats: dict[str, int] = {"attempts": 0, "found": 0, "in_view": 0, "in_memory": 0, "far": 0}

    # ------------------------------------------------------------------ the hooks
    def on_start(self) -> Status:
        self.stats["attempts"] += 1
        self.query = str(self.read("query"))
        self.cached: Target = self.read("target")
        self.found: Target | None = None
        self.saw_it_gone = False  # a new image should have shown the cached place and did not show the object
        self.started_at = self.now()
        nav = self.navigation
        pose = self.robot.slam.base_pose()
        distance = self.cached.distance_xy((pose.x, pose.y))
        if distance > nav.focus_radius:
            self.stats["far"] += 1
            self.feedback(f"{distance:.1f} m from the cached {self.cached}: re-localizing in the memory")
            return self._relocalize()
        centre = math.atan2(self.cached.position[1] - pose.y, self.cached.position[0] - pose.x)
        pitch = pitch_towards(distance, self.cached.position[2])
        phases = sector_phases(centre, math.radians(nav.focus_sweep), pitch, nav.look_speed)
        self.sweep = Sweep(self.robot, phases)
        self.sweep.start()
        self.faced_at: float | None = None
        self.next_look = math.inf
        self.vote = SightingVote(window=VOTE_WINDOW, confirm=VOTE_CONFIRM, gone=VOTE_WINDOW + 1)
        self.looks = NewFrameLooks(self.memory, self.localizer)
        self.feedback(f"facing the cached {self.cached} ({distance:.1f} m), camera at {pitch:.0f}°")
        return Status.RUNNING

    def on_poll(self) -> Status:
        try:
            done = self.sweep.step()
        except CollisionStop as stop:
            # A turn that meets furniture (the base docked close to it, as Pickup and Place dock) ends the sweep,
            # not the search: what the frames showed so far, and the memory, still answer (as Explore's look).
            self.stats["sweep_blocked"] = self.stats.get("sweep_blocked", 0) + 1
            self.robot.base.stop()
            self.feedback(f"the sweep met something ({stop.reason}); looking with what it saw")
            done = True
        now = self.now()
        if self.faced_at is None and self.sweep.index >= 1:
            # The first phase (face the target, tilt the camera) is over: look once the frames show it.
            self.faced_at = now
            self.next_look = now + SETTLE_S
        if now >= self.next_look and self._look(since=self.faced_at):
            return Status.SUCCESS
        if done:
            if self._look(since=self.faced_at):
                return Status.SUCCESS
            return self._relocalize()
        self.feedback(
            f"looking for '{self.query}' near {self.cached.xy[0]:.2f}, {self.cached.xy[1]:.2f}: {self.sweep.describe()}"
        )
        return Status.RUNNING

    def on_success(self) -> None:
        assert self.found is not None
        self.stats["found"] += 1
        self.write("target", self.found)

    def stop_motion(self) -> None:
        self.robot.base.stop()  # what Sweep.stop does, also when on_start ended before a sweep existed

    # ------------------------------------------------------------------ looking
    def _nearby(self, candidate: Target) -> bool:
        return candidate.distance_xy(self.cached.xy) <= self.param("focus_radius")

    def _look(self, since: float | None) -> bool:
        """Detect the query in the newest image since the base faced the cache; True (and `found`) once `confirm`
        of the last frames verified it at one place near the cached target (`SightingVote`: one verification is
        one draw, and the other pepper beside the red one is accepted for it one time in six)."""
        sighting = self.looks.sighting(self.query, self.cached, since=since)
        if sighting is None:
            return False
        if sighting.found is None:
            self.saw_it_gone |= sighting.expected > 0
        self.vote.add(sighting.found if sighting.found is not None and self._nearby(sighting.found) else None, False)
        confirmed = self.vote.confirmed()
        if confirmed is None:
            return False
        self.stats["in_view"] += 1
        self._accept(confirmed, "in view")
        return True

    def _relocalize(self) -> Status:
        """The hybrid localizer on the whole memory, accepting a result near the cached target."""
        outcome = self.localizer.localize(
            self.query, exclude=self.cached.rejected, exclude_radius=self.param("stale_distance")
        )
        if not outcome.found:
            self.fail("not_found", f"'{self.query}' not found near {self.cached}: {outcome.reason}")
        seen_at = self._image_time(int(outcome.image_id))
        candidate = Target.from_localization(outcome, seen_at).rejecting(*self.cached.rejected)
        moved = candidate.distance_xy(self.cached.xy)
        if not self._nearby(candidate):
            self.fail("not_found", f"'{self.query}' found {moved:.1f} m from the cached target, beyond the focus")
        stale = moved < self.param("stale_distance") and seen_at < self.started_at and self.saw_it_gone
        if stale:
            self.fail("not_found", f"only the stale cache of '{self.query}' is left: the new images show it gone")
        self.stats["in_memory"] += 1
        self._accept(candidate, "in the memory")
        return Status.SUCCESS

    def _accept(self, candidate: Target, where: str) -> None:
        self.found = candidate if candidate.query else candidate.moved_to(candidate.position, query=self.query)
        moved = self.found.distance_xy(self.cached.xy)
        self.feedback(f"found {self.found} {where}, {moved:.2f} m from the cache")

    def _image_time(self, image_id: int) -> float:
        try:
            return float(self.memory.get_image(image_id).timestamp)
        except KeyError:
            return self.now()


__all__ = ["Reacquire", "pitch_towards"]
