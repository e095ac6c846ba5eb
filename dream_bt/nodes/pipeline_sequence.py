"""PipelineSequence (Nav2): re-tick the children that already succeeded while a later one runs.

.. code-block:: xml

    <PipelineSequence>
        <RateController hz="1.0"><Localize query="{pick}" target="{pick_target}"/></RateController>
        <Navigate target="{pick_target}"/>
    </PipelineSequence>

Every tick walks the children from the first; earlier RUNNING children keep running alongside the latest
one. A failure anywhere halts all children.
"""

from __future__ import annotations

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps


class PipelineSequence(BTControl):
    """Nav2's ``PipelineSequence`` (nav2_behavior_tree/plugins/control/pipeline_sequence.cpp)."""

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self.last_ticked = 0

    def tick_node(self) -> TickSteps:
        """Tick from the first child; stop at the furthest RUNNING child."""
        self.status = Status.RUNNING
        skipped = 0
        for index, child in enumerate(self.bt_children):
            self.current_child = child
            result = yield from child.tick()
            if result == Status.FAILURE:
                self.reset_children()
                self.last_ticked = 0
                return Status.FAILURE
            if result == Status.RUNNING and index >= self.last_ticked:
                self.last_ticked = index
                return Status.RUNNING
            if result == SKIPPED:
                skipped += 1
        self.reset_children()
        self.last_ticked = 0
        if skipped == len(self.children):
            self.reset_status()  # Nav2 halts the whole node before reporting SKIPPED
            return SKIPPED
        return Status.SUCCESS

    def on_halt(self) -> None:
        """Start over next time."""
        self.last_ticked = 0
