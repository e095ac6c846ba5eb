"""Localize: the hybrid localizer on the memory for a query (DREAM Sec. III-B.1).

.. code-block:: xml

    <Localize query="{object}" target="{object_target}" error_code="{why}"/>

SUCCESS writes the verified `Target` (position, image, scores, caption, when its image was taken). When retrieval
brings no image that shows the query, the newest `recent_images` stored frames are searched too (detection and
verification without retrieval, `HybridLocalizer.localize_in_images`): a small object seen from afar covers too few
pixels of an image patch to give any voxel its feature, yet the detector finds it in the frame (our addition; the
paper retrieves only). FAILURE is ``not_found`` with the stage that gave up (empty memory, no matching voxel,
nothing detected or verified), so the tree explores. When the blackboard already holds a target of the same query
with rejected places (where Navigate found it gone), candidates within `stale_distance` of them are passed over: a
look-alike standing where the object was is not it. A target in the port seen within the last `FRESH_S` (a search
that saw it in a frame, `skills.observe.FrameWatch`) is verified in its own frame first. The localizer runs within
the tick: retrieval and detection take milliseconds; a remote verifier's round trip blocks that one tick (README:
simplifications).
"""

from __future__ import annotations

from typing import Any, ClassVar

from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from skills.leaf import SkillLeaf, config_port, query_port, target_port
from skills.observe import recent_image_ids
from skills.target import Target

FRESH_S = 2.0
"""A target in the port seen this recently (robot s) is checked first in its own frame: a search that saw it in a
frame and ended there (`skills.observe.FrameWatch`) hands it over, and retrieval would bring older, farther views."""


class Localize(SkillLeaf):
    """Hybrid localization on the memory: retrieve the best voxel, detect in its latest image, verify with the
    multimodal LLM. FAILURE means 'object not found'."""

    INPUT_PORTS: dict[str, PortInformation] = {
        "query": query_port(),
        "target": target_port(
            "out: the verified 3D target (position, image id, scores, caption); in: a previous target of the same "
            "query, whose rejected places (where it was judged gone) are passed over",
            required=False,
        ),
        "stale_distance": config_port("navigation", "stale_distance", "radius of a rejected place (m)"),
        "recent_images": PortInformation(
            data_type=int,
            default_value=48,
            # 48: a look around's frames, at the ~2.4 frames per second the memory stores
            description="when retrieval finds nothing, detect in this many newest stored frames (0: retrieval only)",
        ),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}
    INOUT_PORTS: ClassVar[frozenset[str]] = frozenset({"target"})

    def on_start(self) -> Status:
        query = str(self.read("query"))
        prior = self.prior_target(query)
        rejected = prior.rejected if prior is not None else ()
        self.feedback(f"localizing '{query}' in {len(self.memory)} voxels")
        radius = self.navigation.stale_distance
        if prior is not None and prior.image_id >= 0 and self.now() - prior.seen_at <= FRESH_S:
            # Just seen (a search's frame showed it): that frame first, before retrieval brings older ones.
            fresh = self.localizer.localize_in_images(query, [prior.image_id], exclude=rejected, exclude_radius=radius)
            if fresh.found:
                self.stats["fresh"] += 1
                self.target = prior  # it stands as handed over (a watch's target is the mean of its sightings)
                self.feedback(f"{prior} verified again in image {prior.image_id}, where it was just seen")
                return Status.SUCCESS
        outcome = self.localizer.localize(query, exclude=rejected, exclude_radius=radius)
        recent = int(self.read("recent_images"))
        if not outcome.found and recent > 0:
            ids = recent_image_ids(self.memory, count=recent)
            newest = self.localizer.localize_in_images(query, ids, exclude=rejected, exclude_radius=radius)
            if not newest.found:
                self.fail("not_found", f"'{query}' not found: {outcome.reason}; {newest.reason}")
            self.stats["in_recent"] += 1
            outcome = newest
        elif not outcome.found:
            self.fail("not_found", f"'{query}' not found: {outcome.reason}")
        else:
            self.stats["retrieved"] += 1
        return self._found(outcome, rejected)

    def _found(self, outcome: Any, rejected: tuple[tuple[float, float], ...]) -> Status:
        seen_at = self._image_time(outcome.image_id)
        self.target = Target.from_localization(outcome, seen_at).rejecting(*rejected)
        self.feedback(f"found {self.target} in image {outcome.image_id} ({len(outcome.images_tried)} tried)")
        return Status.SUCCESS

    def __init__(self, name: str) -> None:
        super().__init__(name)
        #: Targets found through retrieval, and in the newest frames when retrieval did not find it.
        self.stats: dict[str, int] = {"retrieved": 0, "in_recent": 0, "fresh": 0}

    def on_success(self) -> None:
        self.write("target", self.target)

    def _image_time(self, image_id: int) -> float:
        try:
            return float(self.memory.get_image(image_id).timestamp)
        except KeyError:
            return self.now()


__all__ = ["Localize"]
