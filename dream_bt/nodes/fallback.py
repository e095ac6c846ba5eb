"""Fallback: try the children in order until one succeeds; remember the running child.

.. code-block:: xml

    <Fallback name="acquire">
        <Localize query="{pick}" target="{pick_target}"/>
        <Explore query="{pick}"/>
    </Fallback>
"""

from __future__ import annotations

from dream_bt.nodes.base import Status
from dream_bt.nodes.ordered import OrderedComposite


class Fallback(OrderedComposite):
    """BehaviorTree.CPP's ``Fallback`` (``FallbackNode``): SUCCESS is decisive, all FAILURE fails."""

    DECISIVE = Status.SUCCESS
    EXHAUSTED = Status.FAILURE
