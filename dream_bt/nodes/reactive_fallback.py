"""ReactiveFallback: re-tick every child from the first on each tick; an earlier success halts what runs later.

.. code-block:: xml

    <ReactiveFallback>
        <AtGoal/>                 <!-- checked every tick -->
        <Navigate target="{g}"/>  <!-- halted as soon as AtGoal succeeds -->
    </ReactiveFallback>
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status, halt_child


class ReactiveFallback(BTControl):
    """BehaviorTree.CPP's ``ReactiveFallback``."""

    def tick_node(self) -> Status:
        """All children from the first; RUNNING halts the others, SUCCESS resets all."""
        children = self.bt_children
        all_skipped = True
        self.status = Status.RUNNING
        for index, child in enumerate(children):
            self.current_child = child
            result = child.execute_tick()
            all_skipped = all_skipped and result == SKIPPED
            if result == Status.RUNNING:
                for other_index, other in enumerate(children):
                    if other_index != index:
                        halt_child(other)
                return Status.RUNNING
            if result == Status.SUCCESS:
                self.reset_children()
                return Status.SUCCESS
            if result == SKIPPED:
                halt_child(child)
        self.reset_children()
        return SKIPPED if all_skipped else Status.FAILURE
