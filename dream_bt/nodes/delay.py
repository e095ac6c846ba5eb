"""Delay: wait ``delay_msec`` milliseconds of tree time, then tick the child.

.. code-block:: xml

    <Delay delay_msec="2000">
        <Localize query="{pick}" target="{pick_target}"/>
    </Delay>
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTDecorator, Status, TickSteps
from dream_bt.nodes.deadline import Deadline


class Delay(BTDecorator):
    """BehaviorTree.CPP's ``Delay`` (``DelayNode``)."""

    INPUT_PORTS = {
        "delay_msec": PortInformation(data_type=int, description="milliseconds to wait before ticking the child"),
    }

    def __init__(self, name: str, child: Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.deadline = Deadline()

    def tick_node(self) -> TickSteps:
        """RUNNING until the delay has passed; then the child's result."""
        now = self.clock.now()
        if not self.deadline.armed:
            self.deadline.arm(now, int(self.read("delay_msec")))
            self.status = Status.RUNNING
        if not self.deadline.passed(now):
            return Status.RUNNING
        result = yield from self.child.tick()
        if result in (Status.SUCCESS, Status.FAILURE):
            self.deadline.cancel()
            self.reset_child()
        return result

    def on_halt(self) -> None:
        """Cancel the wait."""
        self.deadline.cancel()
