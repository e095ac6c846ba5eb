"""Sequence: tick the children in order until one fails; remember the running child.

.. code-block:: xml

    <Sequence name="fetch">
        <Navigate target="{pick_target}"/>
        <Pickup query="{pick}"/>
    </Sequence>

A child that fails resets the sequence: the next tick starts again from the first child (use
``SequenceWithMemory`` to resume instead). A RUNNING child is ticked again next time without re-ticking the
ones before it (use ``ReactiveSequence`` to re-check them).
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status


class Sequence(BTControl):
    """BehaviorTree.CPP's ``Sequence`` (``SequenceNode``, synchronous children run within one tick)."""

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self.index = 0
        self.skipped_count = 0

    def tick_node(self) -> Status:
        """Run children from the remembered one; FAILURE resets, all SUCCESS (or all skipped) completes."""
        children = self.bt_children
        if self.status not in (Status.RUNNING, Status.SUCCESS, Status.FAILURE):
            self.skipped_count = 0
        self.status = Status.RUNNING
        while self.index < len(children):
            child = children[self.index]
            self.current_child = child
            result = child.execute_tick()
            if result == Status.RUNNING:
                return Status.RUNNING
            if result == Status.FAILURE:
                self.reset_children()
                self.index = 0
                return Status.FAILURE
            if result == SKIPPED:
                self.skipped_count += 1
            self.index += 1
        all_skipped = self.skipped_count == len(children)
        self.reset_children()
        self.index = 0
        return SKIPPED if all_skipped else Status.SUCCESS

    def on_halt(self) -> None:
        """Start from the first child next time."""
        self.index = 0
