"""SequenceWithMemory: a sequence that, after a failure, resumes at the child that failed.

.. code-block:: xml

    <SequenceWithMemory>
        <Navigate target="{goal}"/>
        <Place query="{place}"/>
    </SequenceWithMemory>

Children that already succeeded are not ticked again until the whole sequence succeeds, and a halt keeps
the position too. As in BehaviorTree.CPP v4, a child that succeeds within the tick it started hands control
back to the tree (RUNNING) before the next child starts, so the tree stays interruptible between children.
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps, halt_child


class SequenceWithMemory(BTControl):
    """BehaviorTree.CPP's ``SequenceWithMemory``."""

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self.index = 0
        self.skipped_count = 0

    def tick_node(self) -> TickSteps:
        """Resume at the remembered child; on FAILURE halt from there on but keep the position."""
        children = self.bt_children
        if self.status not in (Status.RUNNING, Status.SUCCESS, Status.FAILURE):
            self.skipped_count = 0
        self.status = Status.RUNNING
        while self.index < len(children):
            child = children[self.index]
            self.current_child = child
            previous = child.status
            result = yield from child.tick()
            if result == Status.RUNNING:
                return Status.RUNNING
            if result == Status.FAILURE:
                for later in children[self.index :]:
                    halt_child(later)
                return Status.FAILURE
            if result == SKIPPED:
                self.skipped_count += 1
                self.index += 1
                continue
            self.index += 1
            if previous == Status.INVALID and self.index < len(children):
                return Status.RUNNING
        all_skipped = self.skipped_count == len(children)
        self.reset_children()
        self.index = 0
        return SKIPPED if all_skipped else Status.SUCCESS
