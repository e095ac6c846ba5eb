"""Fallback: try the children in order until one succeeds; remember the running child.

.. code-block:: xml

    <Fallback name="acquire">
        <Localize query="{pick}" target="{pick_target}"/>
        <Explore query="{pick}"/>
    </Fallback>
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status


class Fallback(BTControl):
    """BehaviorTree.CPP's ``Fallback`` (``FallbackNode``)."""

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self.index = 0
        self.skipped_count = 0

    def tick_node(self) -> Status:
        """From the remembered child: SUCCESS completes and resets, all FAILURE (or all skipped) fails."""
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
            if result == Status.SUCCESS:
                self.reset_children()
                self.index = 0
                return Status.SUCCESS
            if result == SKIPPED:
                self.skipped_count += 1
            self.index += 1
        all_skipped = self.skipped_count == len(children)
        self.reset_children()
        self.index = 0
        return SKIPPED if all_skipped else Status.FAILURE

    def on_halt(self) -> None:
        """Start from the first child next time."""
        self.index = 0
