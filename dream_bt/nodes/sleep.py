"""Sleep: RUNNING for ``msec`` milliseconds of tree time, then SUCCESS.

.. code-block:: xml

    <Sleep msec="500"/>
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTAction, Status
from dream_bt.nodes.deadline import Deadline


class Sleep(BTAction):
    """BehaviorTree.CPP's ``Sleep`` (``SleepNode``)."""

    INPUT_PORTS = {"msec": PortInformation(data_type=int, description="milliseconds to wait")}

    def __init__(self, name: str) -> None:
        super().__init__(name=name)
        self.deadline = Deadline()  # the same tree-time comparison as Delay and Timeout

    def initialise(self) -> None:
        """Start the wait (a zero wait succeeds in the same tick)."""
        msec = int(self.read("msec"))
        if msec > 0:
            self.deadline.arm(self.clock.now(), msec)
        else:
            self.deadline.cancel()

    def update(self) -> Status:
        """SUCCESS once the wake-up time has come."""
        wake_at = self.deadline.ends_at
        if wake_at is None or self.deadline.passed(self.clock.now()):
            return Status.SUCCESS
        self.feedback_message = f"sleeping until t={wake_at:.3f} s"
        return Status.RUNNING
