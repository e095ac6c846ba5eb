"""RoundRobin (Nav2): each tick continues with the child after the one that last completed.

.. code-block:: xml

    <RoundRobin name="recoveries">
        <LookAround/>
        <Reacquire query="{pick}" target="{pick_target}"/>
        <Explore query="{pick}"/>
    </RoundRobin>

The first child to succeed succeeds the node; when every child has failed in turn, the node fails.
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps


class RoundRobin(BTControl):
    """Nav2's ``RoundRobin`` (nav2_behavior_tree/plugins/control/round_robin_node.cpp)."""

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self.index = 0
        self.failed = 0

    def tick_node(self) -> TickSteps:
        """Tick from the current child, wrapping around, until one runs or succeeds or all fail."""
        children = self.bt_children
        self.status = Status.RUNNING
        skipped = 0
        while self.failed + skipped < len(children):
            child = children[self.index]
            self.current_child = child
            result = yield from child.tick()
            if result != Status.RUNNING:
                self.index = (self.index + 1) % len(children)
            if result == Status.SUCCESS:
                self.failed = 0
                self.reset_children()
                return Status.SUCCESS
            if result == Status.FAILURE:
                self.failed += 1
            elif result == SKIPPED:
                skipped += 1
            else:
                return Status.RUNNING
        self.halt_in_place()
        return SKIPPED if skipped == len(children) else Status.FAILURE

    def halt_in_place(self) -> None:
        """Nav2 calls ``halt()`` from inside ``tick()``: children, counters and the node's own status reset."""
        self.reset_children()
        self.on_halt()
        self.reset_status()

    def on_halt(self) -> None:
        """Start from the first child with no failures counted."""
        self.index = 0
        self.failed = 0
