"""Inverter: SUCCESS becomes FAILURE and FAILURE becomes SUCCESS; RUNNING stays RUNNING.

.. code-block:: xml

    <Inverter><IsDoorClosed/></Inverter>
"""

from __future__ import annotations

from dream_bt.nodes.base import BTDecorator, Status, TickSteps


class Inverter(BTDecorator):
    """BehaviorTree.CPP's ``Inverter``."""

    def tick_node(self) -> TickSteps:
        """Tick the child and swap a completed result."""
        self.status = Status.RUNNING
        result = yield from self.child.tick()
        if result == Status.SUCCESS:
            self.reset_child()
            return Status.FAILURE
        if result == Status.FAILURE:
            self.reset_child()
            return Status.SUCCESS
        return result
