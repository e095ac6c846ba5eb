"""KeepRunningUntilFailure: restart the child after each success, so the node runs until the child fails.

.. code-block:: xml

    <KeepRunningUntilFailure>
        <TrackTarget target="{pick_target}"/>
    </KeepRunningUntilFailure>
"""

from __future__ import annotations

from dream_bt.nodes.base import BTDecorator, Status, TickSteps


class KeepRunningUntilFailure(BTDecorator):
    """BehaviorTree.CPP's ``KeepRunningUntilFailure``."""

    def tick_node(self) -> TickSteps:
        """SUCCESS becomes RUNNING (the child starts over); FAILURE ends it."""
        self.status = Status.RUNNING
        result = yield from self.child.tick()
        if result == Status.FAILURE:
            self.reset_child()
            return Status.FAILURE
        if result == Status.SUCCESS:
            self.reset_child()
            return Status.RUNNING
        # RUNNING, and also SKIPPED: BehaviorTree.CPP returns the RUNNING it set above.
        return Status.RUNNING
