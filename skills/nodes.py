"""The skill leaves of dream-bt's task trees, registered with their typed ports.

Their ports are declared here, in one place, so that trees validate, render and appear in the Groot2
palette (``dream-bt nodes --format xml``). Their behaviour arrives with the navigation and manipulation
skills (ROADMAP.md); until then they are declared but not runnable, and ``dream-bt run`` says so, while
``dream-bt tick --mock`` can play them back as scripted leaves.

Every leaf follows one contract: it starts its work in ``initialise()``, polls it in ``update()`` (never
blocking a tick) and cancels it in ``terminate(INVALID)``, stopping the robot.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from dream_bt.treemodel import NodeModel, PortModel

if TYPE_CHECKING:
    from dream_bt.registry import NodeRegistry

_NAVIGATION = "its behaviour comes with the navigation skills (README: Status)"
_MANIPULATION = "its behaviour comes with the manipulation skills (README: Status)"
_LOCALIZER = "its behaviour comes with the localization and navigation skills (README: Status)"


def _query(description: str = "what to find, as the user said it") -> PortModel:
    return PortModel("query", "input", "std::string", None, description, required=True)


def _target(direction: str, description: str) -> PortModel:
    return PortModel("target", direction, "Target", None, description, required=direction != "output")


SKILL_MODELS: tuple[tuple[NodeModel, str], ...] = (
    (
        NodeModel(
            "Localize",
            "Action",
            {
                "query": _query(),
                "target": _target("output", "the verified 3D target: position, image id, scores, caption"),
            },
            "Hybrid localization on the memory: retrieve the best voxel, detect in its latest image, verify "
            "with the multimodal LLM. FAILURE means 'object not found'.",
        ),
        _LOCALIZER,
    ),
    (
        NodeModel(
            "Explore",
            "Action",
            {
                "query": _query("what the exploration looks for (biases the semantic value map)"),
                "min_goal_distance": PortModel(
                    "min_goal_distance", "input", "double", "0.85", "frontier goals at least this far (d_e, m)"
                ),
            },
            "Drive to the best frontier of the recency and semantic value maps, then re-sense. SUCCESS when "
            "the goal is reached, FAILURE when no frontier is left.",
        ),
        _NAVIGATION,
    ),
    (
        NodeModel(
            "Navigate",
            "Action",
            {
                "query": _query("the target's name, for focused verification on the way"),
                "target": _target("inout", "the target to reach; updated when verification moves it"),
                "docking_distance": PortModel(
                    "docking_distance", "input", "double", "0.85", "manipulation range d_m of the docking point (m)"
                ),
                "horizon": PortModel(
                    "horizon", "input", "int", "16", "waypoints followed before re-sensing and replanning"
                ),
            },
            "A* to a docking point within reach of the target, in a receding horizon. FAILURE when the target "
            "is stale (not verified where it was cached) or unreachable.",
        ),
        _NAVIGATION,
    ),
    (
        NodeModel(
            "Reacquire",
            "Action",
            {
                "query": _query(),
                "target": _target("inout", "the cached target; replaced by the new detection"),
                "focus_radius": PortModel(
                    "focus_radius", "input", "double", "2.0", "focused verification within this distance (m)"
                ),
                "stale_distance": PortModel(
                    "stale_distance", "input", "double", "0.5", "a detection this far from the cache is new (m)"
                ),
            },
            "Look around near the cached target and re-localize it after a human moved it. FAILURE when it is "
            "not found nearby.",
        ),
        _LOCALIZER,
    ),
    (
        NodeModel(
            "LookAround",
            "Action",
            {"query": _query(), "target": _target("output", "the target if the sweep found it")},
            "Sweep the wrist camera around the base and integrate what it sees.",
        ),
        _NAVIGATION,
    ),
    (
        NodeModel(
            "Pickup",
            "Action",
            {
                "query": _query("the object to pick"),
                "target": _target("input", "the localized object"),
            },
            "Segment the object, choose a top-down grasp (PCA of the footprint), approach in two stages, close "
            "in 5 mm steps, lift and store it in the rear basket.",
        ),
        _MANIPULATION,
    ),
    (
        NodeModel(
            "Place",
            "Action",
            {
                "query": _query("the container to place into"),
                "target": _target("input", "the localized container"),
            },
            "Estimate the placement height over the container, re-grasp the object from the basket, and place "
            "it with a two-stage descent.",
        ),
        _MANIPULATION,
    ),
)


def register_nodes(registry: NodeRegistry) -> None:
    """Entry point of the ``dream_bt.nodes`` group: declare every skill leaf."""
    for model, unavailable in SKILL_MODELS:
        registry.declare(model, origin="skills", unavailable=unavailable)
