"""ReactiveFallback: re-tick every child from the first on each tick; an earlier success halts what runs later.

.. code-block:: xml

    <ReactiveFallback>
        <AtGoal/>                 <!-- checked every tick -->
        <Navigate target="{g}"/>  <!-- halted as soon as AtGoal succeeds -->
    </ReactiveFallback>
"""

from __future__ import annotations

from dream_bt.nodes.base import Status
from dream_bt.nodes.ordered import ReactiveComposite


class ReactiveFallback(ReactiveComposite):
    """BehaviorTree.CPP's ``ReactiveFallback``: SUCCESS is decisive, all FAILURE fails."""

    DECISIVE = Status.SUCCESS
    EXHAUSTED = Status.FAILURE
