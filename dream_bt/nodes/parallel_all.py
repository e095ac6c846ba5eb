"""ParallelAll: tick all children until every one has completed; fail if ``max_failures`` of them failed.

.. code-block:: xml

    <ParallelAll max_failures="1">
        <LookAround/>
        <Localize query="{pick}" target="{pick_target}"/>
    </ParallelAll>

Unlike ``Parallel`` it never stops early: it waits for all children. ``max_failures`` may be negative
(-1: all children).
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps


class ParallelAll(BTControl):
    """BehaviorTree.CPP's ``ParallelAll`` (``ParallelAllNode``)."""

    INPUT_PORTS = {
        "max_failures": PortInformation(
            data_type=int, required=False, default_value=1, description="failures that make the node fail"
        ),
    }

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self._completed: set[int] = set()
        self._failures = 0

    def tick_node(self) -> TickSteps:
        """Tick every child not yet completed; decide once all have completed."""
        setting = int(self.read("max_failures"))
        children = self.bt_children
        threshold = max(len(children) + setting + 1, 0) if setting < 0 else setting
        if len(children) < threshold:
            raise self.runtime_error(f"max_failures {setting} exceeds the {len(children)} children")
        self.status = Status.RUNNING
        skipped = 0
        for index, child in enumerate(children):
            if index in self._completed:
                continue
            result = yield from child.tick()
            if result == Status.SUCCESS:
                self._completed.add(index)
            elif result == Status.FAILURE:
                self._completed.add(index)
                self._failures += 1
            elif result == SKIPPED:
                skipped += 1
        if skipped == len(children):
            return SKIPPED
        if skipped + len(self._completed) >= len(children):
            self.reset_children()
            self._completed.clear()
            failed = self._failures >= threshold
            self._failures = 0
            return Status.FAILURE if failed else Status.SUCCESS
        return Status.RUNNING

    def on_halt(self) -> None:
        """Forget which children completed."""
        self._completed.clear()
        self._failures = 0
