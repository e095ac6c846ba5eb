"""RetryUntilSuccessful: tick the child again after each failure, up to ``num_attempts`` times (-1: forever).

.. code-block:: xml

    <RetryUntilSuccessful num_attempts="3">
        <Pickup query="{pick}"/>
    </RetryUntilSuccessful>

As in BehaviorTree.CPP v4, a child that fails within the tick it started returns control to the tree
(RUNNING) before the next attempt, so one attempt of a synchronous child is made per tick and the tree stays
interruptible; a child that fails after running is retried within the same tick.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.ports import PortInformation

from dream_bt.nodes.base import SKIPPED, BTDecorator, Status, TickSteps


class RetryUntilSuccessful(BTDecorator):
    """BehaviorTree.CPP's ``RetryUntilSuccessful`` (``RetryNode``)."""

    INPUT_PORTS = {
        "num_attempts": PortInformation(data_type=int, description="attempts before failing; -1 retries forever"),
    }

    def __init__(self, name: str, child: Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.attempts = 0

    def tick_node(self) -> TickSteps:
        """Retry the child on failure while attempts remain."""
        limit = int(self.read("num_attempts"))
        keep_going = self.attempts < limit or limit == -1
        self.status = Status.RUNNING
        while keep_going:
            previous = self.child.status
            result = yield from self.child.tick()
            if result == Status.SUCCESS:
                self.attempts = 0
                self.reset_child()
                return Status.SUCCESS
            if result == Status.RUNNING:
                return Status.RUNNING
            if result == SKIPPED:
                self.reset_child()
                return SKIPPED
            self.attempts += 1
            keep_going = self.attempts < limit or limit == -1
            self.reset_child()
            if previous == Status.INVALID and keep_going:
                return Status.RUNNING
        self.attempts = 0
        return Status.FAILURE

    def on_halt(self) -> None:
        """Forget the attempts made."""
        self.attempts = 0
