"""IfThenElse: the first child is the condition; SUCCESS runs the second, FAILURE the third (if any).

.. code-block:: xml

    <IfThenElse>
        <IsHolding object="{pick}"/>
        <Place query="{place}"/>
        <Pickup query="{pick}"/>
    </IfThenElse>

With two children, a failing condition fails the node. The condition is not re-checked while the chosen
branch runs. A condition that returns SKIPPED (a precondition attribute skipped it) is an error of the tree:
BehaviorTree.CPP throws "Something unexpected happened in IfThenElseNode" there, and dream-bt stops the tree
with an error naming the node and where it was written.
"""

from __future__ import annotations

from dream_bt.errors import TreeRuntimeError
from dream_bt.nodes.base import SKIPPED, BTControl, BTNode, Status, TickSteps


def skipped_condition_error(node: BTControl, condition: BTNode) -> TreeRuntimeError:
    """The error of an IfThenElse or WhileDoElse whose condition child was skipped.

    BehaviorTree.CPP has no branch to take for a SKIPPED condition: IfThenElse throws a logic error and
    WhileDoElse returns IDLE, which its parent rejects. Either way the tree stops.
    """
    return node.runtime_error(
        f"{node.BT_ID}'s condition '{condition.name}' (its first child) was skipped; "
        "the condition must return SUCCESS or FAILURE (do not give it _skipIf or _while)"
    )


class IfThenElse(BTControl):
    """BehaviorTree.CPP's ``IfThenElse``."""

    MIN_CHILDREN = 2
    MAX_CHILDREN = 3

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self.branch = 0

    def tick_node(self) -> TickSteps:
        """Check the condition once, then run the chosen branch to completion."""
        children = self.bt_children
        self.status = Status.RUNNING
        if self.branch == 0:
            condition = yield from children[0].tick()
            if condition == Status.RUNNING:
                return Status.RUNNING
            if condition == SKIPPED:
                raise skipped_condition_error(self, children[0])
            if condition == Status.SUCCESS:
                self.branch = 1
            elif len(children) == 3:
                self.branch = 2
            else:
                return Status.FAILURE
        result = yield from children[self.branch].tick()
        if result == Status.RUNNING:
            return Status.RUNNING
        self.reset_children()
        self.branch = 0
        return result

    def on_halt(self) -> None:
        """Check the condition again next time."""
        self.branch = 0
