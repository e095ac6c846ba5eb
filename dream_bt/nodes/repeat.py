"""Repeat: tick the child ``num_cycles`` times (-1: forever) while it succeeds; a failure stops the loop.

.. code-block:: xml

    <Repeat num_cycles="3">
        <LookAround/>
    </Repeat>

As in BehaviorTree.CPP v4, a synchronous child completes one cycle per tick.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.ports import PortInformation

from dream_bt.nodes.base import SKIPPED, BTDecorator, Status, TickSteps


class Repeat(BTDecorator):
    """BehaviorTree.CPP's ``Repeat`` (``RepeatNode``)."""

    INPUT_PORTS = {
        "num_cycles": PortInformation(data_type=int, description="successful cycles to run; -1 repeats forever"),
    }

    def __init__(self, name: str, child: Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.cycles = 0

    def tick_node(self) -> TickSteps:
        """Tick the child again after each success until the count is reached."""
        limit = int(self.read("num_cycles"))
        keep_going = self.cycles < limit or limit == -1
        self.status = Status.RUNNING
        while keep_going:
            previous = self.child.status
            result = yield from self.child.tick()
            if result == Status.SUCCESS:
                self.cycles += 1
                keep_going = self.cycles < limit or limit == -1
                self.reset_child()
                if previous == Status.INVALID and keep_going:
                    return Status.RUNNING
            elif result == Status.FAILURE:
                self.cycles = 0
                self.reset_child()
                return Status.FAILURE
            elif result == Status.RUNNING:
                return Status.RUNNING
            elif result == SKIPPED:
                self.reset_child()
                return SKIPPED
        self.cycles = 0
        return Status.SUCCESS

    def on_halt(self) -> None:
        """Forget the cycles done."""
        self.cycles = 0
