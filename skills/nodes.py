"""The skill leaves of dream-bt's task trees, registered with their typed ports.

Each leaf declares its ports on its class (`skills.leaves`, one node per file), so that trees validate, render
and appear in the Groot2 palette (``dream-bt nodes --format xml``), and ``dream-bt tick --mock`` can play them
back as scripted leaves.

Every leaf follows one contract (`dream_bt.nodes.action_node.ActionNode`): it starts its work in its first tick,
polls it in later ticks (never blocking a tick) and stops it whenever it stops, halted or not.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from dream_bt.nodes.base import BTNode
from skills.leaves.explore import Explore
from skills.leaves.localize import Localize
from skills.leaves.look_around import LookAround
from skills.leaves.navigate import Navigate
from skills.leaves.pickup import Pickup
from skills.leaves.place import Place
from skills.leaves.reacquire import Reacquire
from skills.leaves.revisit import Revisit

if TYPE_CHECKING:
    from dream_bt.registry import NodeRegistry

#: The skill leaves.
LEAF_CLASSES: tuple[type[BTNode], ...] = (Explore, Localize, LookAround, Navigate, Pickup, Place, Reacquire, Revisit)


def register_nodes(registry: NodeRegistry) -> None:
    """Entry point of the ``dream_bt.nodes`` group: register every skill leaf."""
    for cls in LEAF_CLASSES:
        registry.register(cls, origin="skills")
