"""Sequence: tick the children in order until one fails; remember the running child.

.. code-block:: xml

    <Sequence name="fetch">
        <Navigate target="{pick_target}"/>
        <Pickup query="{pick}"/>
    </Sequence>

A child that fails resets the sequence: the next tick starts again from the first child (use
``SequenceWithMemory`` to resume instead). A RUNNING child is ticked again next time without re-ticking the
ones before it (use ``ReactiveSequence`` to re-check them). Synchronous children all run within one tick.
"""

from __future__ import annotations

from dream_bt.nodes.base import Status
from dream_bt.nodes.ordered import OrderedComposite


class Sequence(OrderedComposite):
    """BehaviorTree.CPP's ``Sequence`` (``SequenceNode``): FAILURE is decisive, all SUCCESS succeeds."""

    DECISIVE = Status.FAILURE
    EXHAUSTED = Status.SUCCESS
