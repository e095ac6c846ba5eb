"""Parallel: tick all children every tick; succeed or fail when enough of them have.

.. code-block:: xml

    <Parallel success_count="1" failure_count="1">
        <Navigate target="{goal}"/>
        <Timeout msec="60000"><AlwaysRunning/></Timeout>
    </Parallel>

``success_count`` / ``failure_count`` may be negative: ``-1`` means all children, ``-2`` all but one, ...
Completed children are not ticked again until the parallel completes; it fails as soon as success has
become impossible.
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps


class Parallel(BTControl):
    """BehaviorTree.CPP's ``Parallel`` (``ParallelNode``)."""

    INPUT_PORTS = {
        "success_count": PortInformation(
            data_type=int, required=False, default_value=-1, description="children that must succeed (-1: all)"
        ),
        "failure_count": PortInformation(
            data_type=int, required=False, default_value=1, description="children whose failure fails the node"
        ),
    }

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self._completed: set[int] = set()
        self._successes = 0
        self._failures = 0

    def _threshold(self, value: int) -> int:
        count = len(self.children)
        return max(count + value + 1, 0) if value < 0 else value

    def tick_node(self) -> TickSteps:
        """Tick the children not yet completed, checking both thresholds after each."""
        success_setting = int(self.read("success_count"))
        failure_setting = int(self.read("failure_count"))
        children = self.bt_children
        self.status = Status.RUNNING
        skipped = 0
        need_success = self._threshold(success_setting)
        need_failure = self._threshold(failure_setting)
        if len(children) < need_success:
            raise self.runtime_error(f"success_count {success_setting} exceeds the {len(children)} children")
        if len(children) < need_failure:
            raise self.runtime_error(f"failure_count {failure_setting} exceeds the {len(children)} children")
        for index, child in enumerate(children):
            if index not in self._completed:
                result = yield from child.tick()
                if result == SKIPPED:
                    skipped += 1
                elif result == Status.SUCCESS:
                    self._completed.add(index)
                    self._successes += 1
                elif result == Status.FAILURE:
                    self._completed.add(index)
                    self._failures += 1
            if self._successes >= need_success or (success_setting < 0 and self._successes + skipped >= need_success):
                self._clear()
                self.reset_children()
                return Status.SUCCESS
            if len(children) - self._failures < need_success or self._failures == need_failure:
                self._clear()
                self.reset_children()
                return Status.FAILURE
        return SKIPPED if skipped == len(children) else Status.RUNNING

    def _clear(self) -> None:
        self._completed.clear()
        self._successes = 0
        self._failures = 0

    def on_halt(self) -> None:
        """Forget which children completed."""
        self._clear()
