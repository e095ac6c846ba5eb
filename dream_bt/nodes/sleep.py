"""Sleep: RUNNING for ``msec`` milliseconds of tree time, then SUCCESS.

.. code-block:: xml

    <Sleep msec="500"/>
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTAction, Status


class Sleep(BTAction):
    """BehaviorTree.CPP's ``Sleep`` (``SleepNode``)."""

    INPUT_PORTS = {"msec": PortInformation(data_type=int, description="milliseconds to wait")}

    def __init__(self, name: str) -> None:
        super().__init__(name=name)
        self.wake_at: float | None = None

    def initialise(self) -> None:
        """Start the wait (a zero wait succeeds in the same tick)."""
        msec = int(self.read("msec"))
        self.wake_at = self.clock.now() + msec / 1000.0 if msec > 0 else None

    def update(self) -> Status:
        """SUCCESS once the wake-up time has come."""
        if self.wake_at is None or self.clock.now() >= self.wake_at - 1e-9:
            return Status.SUCCESS
        self.feedback_message = f"sleeping until t={self.wake_at:.3f} s"
        return Status.RUNNING
