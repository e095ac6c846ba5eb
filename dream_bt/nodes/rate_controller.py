"""RateController (Nav2): tick the child at most ``hz`` times per second of tree time.

.. code-block:: xml

    <PipelineSequence>
        <RateController hz="1.0"><Localize query="{pick}" target="{pick_target}"/></RateController>
        <Navigate target="{pick_target}"/>
    </PipelineSequence>

While the child runs it is ticked every tick; between completions the node reports RUNNING.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTDecorator, Status, TickSteps


class RateController(BTDecorator):
    """Nav2's ``RateController`` (nav2_behavior_tree/plugins/decorator/rate_controller.cpp)."""

    INPUT_PORTS = {
        "hz": PortInformation(data_type=float, required=False, default_value=10.0, description="ticks per second"),
    }

    def __init__(self, name: str, child: Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.started_at = 0.0
        self.first_time = True

    def tick_node(self) -> TickSteps:
        """Tick the child on the first tick, while it runs, and once each period has passed."""
        hz = float(self.read("hz"))
        period = 1.0 / hz if hz > 0 else 0.0
        now = self.clock.now()
        if self.status == Status.INVALID:
            self.started_at = now
            self.first_time = True
        self.status = Status.RUNNING
        if self.first_time or self.child.status == Status.RUNNING or now - self.started_at >= period - 1e-9:
            self.first_time = False
            result = yield from self.child.tick()
            if result == Status.RUNNING:
                return Status.RUNNING
            self.reset_child()
            if result == Status.SUCCESS:
                self.started_at = self.clock.now()
                return Status.SUCCESS
            return Status.FAILURE
        return self.status
