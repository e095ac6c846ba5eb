"""RunOnce: tick the child until it completes once; afterwards skip (or repeat its result).

.. code-block:: xml

    <RunOnce then_skip="true">
        <LookAround/>
    </RunOnce>
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
from py_trees.ports import PortInformation

from dream_bt.nodes.base import SKIPPED, BTDecorator, Status, TickSteps


class RunOnce(BTDecorator):
    """BehaviorTree.CPP's ``RunOnce``."""

    INPUT_PORTS = {
        "then_skip": PortInformation(
            data_type=bool,
            required=False,
            default_value=True,
            description="after the first completion: skip (true) or return that result again (false)",
        ),
    }

    def __init__(self, name: str, child: Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.done: Status | None = None

    def tick_node(self) -> TickSteps:
        """Pass through until the first completion, then skip or replay it."""
        skip = bool(self.read("then_skip"))
        if self.done is not None:
            return SKIPPED if skip else self.done
        self.status = Status.RUNNING
        result = yield from self.child.tick()
        if result in (Status.SUCCESS, Status.FAILURE):
            self.done = result
            self.reset_child()
        return result
