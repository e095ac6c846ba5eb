"""WhileDoElse: like IfThenElse, but the condition is re-checked every tick, switching branches when it changes.

.. code-block:: xml

    <WhileDoElse>
        <BatteryOK/>
        <Explore query="{pick}"/>   <!-- while the battery is fine -->
        <Dock/>                     <!-- halted Explore; runs when it is not -->
    </WhileDoElse>

A condition that returns SKIPPED is an error of the tree, as in IfThenElse (BehaviorTree.CPP returns IDLE
there, which every parent rejects).
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps, halt_child
from dream_bt.nodes.if_then_else import skipped_condition_error


class WhileDoElse(BTControl):
    """BehaviorTree.CPP's ``WhileDoElse``."""

    MIN_CHILDREN = 2
    MAX_CHILDREN = 3

    def tick_node(self) -> TickSteps:
        """Re-check the condition, halt the other branch, run this one."""
        children = self.bt_children
        self.status = Status.RUNNING
        condition = yield from children[0].tick()
        if condition == Status.RUNNING:
            return Status.RUNNING
        if condition == SKIPPED:
            raise skipped_condition_error(self, children[0])
        if condition == Status.SUCCESS:
            if len(children) == 3:
                halt_child(children[2])
            result = yield from children[1].tick()
        elif len(children) == 3:
            halt_child(children[1])
            result = yield from children[2].tick()
        else:
            result = Status.FAILURE
        if result == Status.RUNNING:
            return Status.RUNNING
        self.reset_children()
        return result
