"""Localize: the hybrid localizer on the memory for a query (DREAM Sec. III-B.1).

.. code-block:: xml

    <Localize query="{object}" target="{object_target}" error_code="{why}"/>

SUCCESS writes the verified `Target` (position, image, scores, caption, when its image was taken). FAILURE is
``not_found`` with the stage that gave up (empty memory, no matching voxel, nothing detected or verified), so
the tree explores. The localizer runs within the tick: retrieval and detection take milliseconds; a remote
verifier's round trip blocks that one tick (README: simplifications).
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.action_node import ERROR_CODE_PORT, error_code_port
from dream_bt.nodes.base import Status
from skills.leaf import SkillLeaf, query_port, target_port
from skills.target import Target


class Localize(SkillLeaf):
    """Hybrid localization on the memory: retrieve the best voxel, detect in its latest image, verify with the
    multimodal LLM. FAILURE means 'object not found'."""

    INPUT_PORTS: dict[str, PortInformation] = {"query": query_port()}
    OUTPUT_PORTS: dict[str, PortInformation] = {
        "target": target_port("the verified 3D target: position, image id, scores, caption"),
        ERROR_CODE_PORT: error_code_port(),
    }

    def on_start(self) -> Status:
        query = str(self.read("query"))
        self.feedback(f"localizing '{query}' in {len(self.memory)} voxels")
        outcome = self.localizer.localize(query)
        if not outcome.found:
            self.fail("not_found", f"'{query}' not found: {outcome.reason}")
        seen_at = self._image_time(outcome.image_id)
        self.target = Target.from_localization(outcome, seen_at)
        self.feedback(f"found {self.target} in image {outcome.image_id} ({len(outcome.images_tried)} tried)")
        return Status.SUCCESS

    def on_success(self) -> None:
        self.write("target", self.target)

    def _image_time(self, image_id: int) -> float:
        try:
            return float(self.memory.get_image(image_id).timestamp)
        except KeyError:
            return self.now()


__all__ = ["Localize"]
