"""ForceSuccess and ForceFailure: a completed child's result is replaced; RUNNING passes through.

.. code-block:: xml

    <ForceSuccess><LookAround/></ForceSuccess>
    <ForceFailure><Script code="result:='error'"/></ForceFailure>
"""

from __future__ import annotations

from typing import ClassVar

from dream_bt.nodes.base import BTDecorator, Status, TickSteps


class _Force(BTDecorator):
    FORCED: ClassVar[Status] = Status.SUCCESS

    def tick_node(self) -> TickSteps:
        """Tick the child; when it completes, return the forced status."""
        self.status = Status.RUNNING
        result = yield from self.child.tick()
        if result in (Status.SUCCESS, Status.FAILURE):
            self.reset_child()
            return self.FORCED
        return result


class ForceSuccess(_Force):
    """BehaviorTree.CPP's ``ForceSuccess``."""

    FORCED = Status.SUCCESS


class ForceFailure(_Force):
    """BehaviorTree.CPP's ``ForceFailure``."""

    FORCED = Status.FAILURE
