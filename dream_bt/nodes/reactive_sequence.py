"""ReactiveSequence: re-tick every child from the first on each tick; a change earlier halts what runs later.

.. code-block:: xml

    <ReactiveSequence>
        <TargetVisible query="{pick}"/>     <!-- checked again every tick -->
        <Navigate target="{pick_target}"/>  <!-- halted as soon as the check fails -->
    </ReactiveSequence>
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status, halt_child


class ReactiveSequence(BTControl):
    """BehaviorTree.CPP's ``ReactiveSequence``."""

    def tick_node(self) -> Status:
        """All children from the first; RUNNING halts the others, FAILURE resets all."""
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
            if result == Status.FAILURE:
                self.reset_children()
                return Status.FAILURE
            if result == SKIPPED:
                halt_child(child)
        self.reset_children()
        return SKIPPED if all_skipped else Status.SUCCESS
