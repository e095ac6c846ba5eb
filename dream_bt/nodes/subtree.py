"""SubTree: run another ``<BehaviorTree>`` here, in a blackboard scope of its own.

.. code-block:: xml

    <SubTree ID="AcquireTarget" query="{pick}" target="{pick_target}"/>   <!-- remap two keys -->
    <SubTree ID="AcquireTarget" query="{=}" target="{=}"/>               <!-- same names as the parent -->
    <SubTree ID="AcquireTarget" _autoremap="true"/>                      <!-- share every non-_ key -->

A literal attribute (``attempts="3"``) sets that entry in the subtree's own blackboard.
"""

from __future__ import annotations

from dream_bt.nodes.base import BTDecorator, Status, TickSteps


class SubTree(BTDecorator):
    """BehaviorTree.CPP's ``SubTreeNode``: a pass-through to the subtree's root."""

    BT_CATEGORY = "SubTree"

    def tick_node(self) -> TickSteps:
        """Tick the subtree's root; reset it when it completes."""
        if self.status == Status.INVALID:
            self.status = Status.RUNNING
        result = yield from self.child.tick()
        if result in (Status.SUCCESS, Status.FAILURE):
            self.reset_child()
        return result
