"""ReactiveSequence: re-tick every child from the first on each tick; a change earlier halts what runs later.

.. code-block:: xml

    <ReactiveSequence>
        <TargetVisible query="{pick}"/>     <!-- checked again every tick -->
        <Navigate target="{pick_target}"/>  <!-- halted as soon as the check fails -->
    </ReactiveSequence>
"""

from __future__ import annotations

from dream_bt.nodes.base import Status
from dream_bt.nodes.ordered import ReactiveComposite


class ReactiveSequence(ReactiveComposite):
    """BehaviorTree.CPP's ``ReactiveSequence``: FAILURE is decisive, all SUCCESS succeeds."""

    DECISIVE = Status.FAILURE
    EXHAUSTED = Status.SUCCESS
