"""SequenceWithMemory: a sequence that, after a failure, resumes at the child that failed.

.. code-block:: xml

    <SequenceWithMemory>
        <Navigate target="{goal}"/>
        <Place query="{place}"/>
    </SequenceWithMemory>

Children that already succeeded are not ticked again until the whole sequence succeeds, and a halt keeps
the position too. As in BehaviorTree.CPP v4, a child that succeeds within the tick it started hands control
back to the tree (RUNNING) before the next child starts, so the tree stays interruptible between children.
"""

from __future__ import annotations

from dream_bt.nodes.base import Status
from dream_bt.nodes.ordered import OrderedComposite


class SequenceWithMemory(OrderedComposite):
    """BehaviorTree.CPP's ``SequenceWithMemory``: a Sequence that keeps its position and runs one child per tick."""

    DECISIVE = Status.FAILURE
    EXHAUSTED = Status.SUCCESS
    ONE_CHILD_PER_TICK = True
    KEEP_POSITION = True
