"""WhileDoElse: like IfThenElse, but the condition is re-checked every tick, switching branches when it changes.

.. code-block:: xml

    <WhileDoElse>
        <BatteryOK/>
        <Explore query="{pick}"/>   <!-- while the battery is fine -->
        <Dock/>                     <!-- halted Explore; runs when it is not -->
    </WhileDoElse>
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps, halt_child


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
            return SKIPPED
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
