"""The skill leaves of dream-bt's task trees, registered with their typed ports.

The implemented leaves declare their ports on their classes (`skills.leaves`, one node per file); the leaves
whose behaviour is still to come are declared here by their models only, so that trees validate, render and
appear in the Groot2 palette (``dream-bt nodes --format xml``), ``dream-bt run`` says why they cannot run, and
``dream-bt tick --mock`` can play them back as scripted leaves.

Every leaf follows one contract (`dream_bt.nodes.action_node.ActionNode`): it starts its work in its first tick,
polls it in later ticks (never blocking a tick) and stops it whenever it stops, halted or not.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from dream_bt.nodes.base import BTNode
from dream_bt.treemodel import NodeModel, PortModel
from skills.leaves.explore import Explore
from skills.leaves.localize import Localize
from skills.leaves.look_around import LookAround
from skills.leaves.navigate import Navigate
from skills.leaves.reacquire import Reacquire
from skills.leaves.revisit import Revisit

if TYPE_CHECKING:
    from dream_bt.registry import NodeRegistry

_NAVIGATION = "its behaviour comes with the navigation skills (README: Status)"
_MANIPULATION = "its behaviour comes with the manipulation skills (README: Status)"
_LOCALIZER = "its behaviour comes with the localization and navigation skills (README: Status)"


def _query(description: str = "what to find, as the user said it") -> PortModel:
    return PortModel("query", "input", "std::string", None, description, required=True)


def _target(direction: str, description: str) -> PortModel:
    return PortModel("target", direction, "Target", None, description, required=direction != "output")


#: The implemented skill leaves.
LEAF_CLASSES: tuple[type[BTNode], ...] = (Explore, Localize, LookAround, Navigate, Reacquire, Revisit)

#: The skill leaves still to come: their models, and why they cannot run yet.
SKILL_MODELS: tuple[tuple[NodeModel, str], ...] = (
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
    """Entry point of the ``dream_bt.nodes`` group: register every skill leaf (or declare it, until it is built)."""
    for cls in LEAF_CLASSES:
        registry.register(cls, origin="skills")
    for model, unavailable in SKILL_MODELS:
        registry.declare(model, origin="skills", unavailable=unavailable)
