"""AlwaysSuccess and AlwaysFailure: leaves that complete at once.

.. code-block:: xml

    <AlwaysSuccess name="placeholder"/>
    <AlwaysFailure name="not_yet"/>
"""

from __future__ import annotations

from dream_bt.nodes.base import BTAction, Status


class AlwaysSuccess(BTAction):
    """BehaviorTree.CPP's ``AlwaysSuccess``."""

    def update(self) -> Status:
        """Succeed."""
        return Status.SUCCESS


class AlwaysFailure(BTAction):
    """BehaviorTree.CPP's ``AlwaysFailure``."""

    def update(self) -> Status:
        """Fail."""
        return Status.FAILURE
