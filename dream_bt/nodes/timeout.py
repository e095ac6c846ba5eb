"""Timeout: halt the child and fail if it is still running ``msec`` milliseconds (tree time) after it started.

.. code-block:: xml

    <Timeout msec="120000">
        <Navigate target="{pick_target}"/>
    </Timeout>

Time is the tree's clock, so a simulated run times out in simulated time. BehaviorTree.CPP fires a timer
thread between ticks; here the deadline is checked at the start of each tick, which gives the same trace
when ticks are periodic.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTDecorator, Status, TickSteps
from dream_bt.nodes.deadline import Deadline


class Timeout(BTDecorator):
    """BehaviorTree.CPP's ``Timeout`` (``TimeoutNode``)."""

    INPUT_PORTS = {
        "msec": PortInformation(data_type=int, description="milliseconds the child may run"),
    }

    def __init__(self, name: str, child: Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.deadline = Deadline()

    def tick_node(self) -> TickSteps:
        """Start the deadline on the first tick; fail once it has passed with the child running."""
        now = self.clock.now()
        if not self.deadline.armed:
            self.deadline.arm(now, int(self.read("msec")))
            self.status = Status.RUNNING
        elif (
            self.deadline.duration_ms > 0  # BT.CPP arms no timer for msec <= 0: the child may run forever
            and self.deadline.passed(now)
            and self.child.status == Status.RUNNING
        ):
            self.child.halt_node()
            self.feedback_message = f"timed out after {self.deadline.duration_ms} ms"
            self.deadline.cancel()
            return Status.FAILURE
        result = yield from self.child.tick()
        if result in (Status.SUCCESS, Status.FAILURE):
            self.deadline.cancel()
            self.reset_child()
        return result

    def on_halt(self) -> None:
        """Cancel the deadline."""
        self.deadline.cancel()
