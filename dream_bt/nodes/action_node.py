"""The base of every skill leaf: start a motion, poll it every tick, stop it on halt (Nav2's ``BtActionNode``).

A leaf that moves the robot or waits on a model fills in a few hooks and leaves the life cycle to this class:

* :meth:`ActionNode.on_start` runs in the first tick: read the ports, start the motion; return RUNNING (or
  SUCCESS / FAILURE when there is nothing to do);
* :meth:`ActionNode.on_poll` runs in every later tick: advance the motion by one tick's worth, never block;
* :meth:`ActionNode.on_success` and :meth:`ActionNode.on_failure` run once when the leaf completes (write the
  output ports, note what went wrong);
* :meth:`ActionNode.stop_motion` runs whenever the leaf stops, by success, failure or halt, so that what the leaf
  started is always stopped (BT.CPP's ``halt()`` of a ``StatefulActionNode``, Nav2's ``on_cancelled``);
* :meth:`ActionNode.on_halt` runs in addition when the tree halts the leaf while it runs.

A hook fails the leaf with a reason the tree can act on by raising :class:`LeafFailure` (``self.fail(reason,
message)``): the leaf returns FAILURE, keeps the reason in :attr:`ActionNode.failure`, writes its code to the
output port ``error_code`` when the tree connects it (Nav2's ``error_code_id``), and shows the message as its
feedback. The reasons are the vocabulary in :data:`FAILURE_REASONS`.

Every tick a leaf says what it is doing in :attr:`feedback_message` (py_trees' field; the event log and the live
view show it): ``self.feedback("exploring frontier 3/7, 2.4 m to go")``.

Resources (robot, memory, localizer, configuration) arrive through py_trees' ``setup(**resources)``; a leaf lists
the ones it needs in :attr:`ActionNode.RESOURCES` and gets a clear error at setup when one is missing.

.. code-block:: python

    class Wait(ActionNode):
        \"\"\"Succeed after `seconds` of robot time.\"\"\"

        INPUT_PORTS = {"seconds": PortInformation(data_type=float, default_value=1.0)}
        RESOURCES = ("robot",)

        def on_start(self) -> Status:
            self.until = self.resource("robot").clock.now() + self.read("seconds")
            return Status.RUNNING

        def on_poll(self) -> Status:
            left = self.until - self.resource("robot").clock.now()
            self.feedback(f"{left:.1f} s to go")
            return Status.SUCCESS if left <= 0 else Status.RUNNING

Used in a tree as ``<Wait seconds="2.5" error_code="{why}"/>``.
"""

from __future__ import annotations

from typing import Any, ClassVar, Final, NoReturn

from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTAction, Status

FAILURE_REASONS: Final = {
    "not_found": "the object is not where the memory or the camera could find it",
    "unreachable": "no collision-free path or docking point exists on the current map",
    "stale": "the cached target was not found where it was cached (a human may have moved it)",
    "blocked": "the robot was stopped by an obstacle and could not go on",
    "no_frontier": "nothing is left to explore",
    "nothing_new": "the motion finished without seeing anything new",
    "nothing_stale": "no place in reach has gone unseen long enough to be worth looking at again",
    "grasp_failed": "the gripper closed on nothing: the object was not between the fingers",
    "dropped": "the object slipped out of the gripper after it was grasped",
    "timeout": "the leaf ran out of its time budget",
    "device": "a device reported a fault",
}
"""The failure reasons a skill leaf reports, with what each means (the tree may branch on the code)."""

ERROR_CODE_PORT: Final = "error_code"


class LeafFailure(Exception):  # noqa: N818 - a failure the tree handles, not an error
    """Raised by a hook to fail the leaf with a reason.

    Attributes:
        reason: one of :data:`FAILURE_REASONS`.
        message: one sentence for the event log and the feedback.
    """

    def __init__(self, reason: str, message: str) -> None:
        if reason not in FAILURE_REASONS:
            raise ValueError(f"unknown failure reason '{reason}'; expected one of {', '.join(FAILURE_REASONS)}")
        super().__init__(f"{reason}: {message}")
        self.reason = reason
        self.message = message


def error_code_port() -> PortInformation:
    """The output port every action node declares for its failure reason."""
    return PortInformation(
        data_type=str,
        description=f"why the leaf failed ({', '.join(FAILURE_REASONS)}); empty on success",
        required=False,
    )


class ActionNode(BTAction):
    """A leaf that starts work in its first tick, polls it in later ticks, and always stops it.

    Subclasses override :meth:`on_start` and :meth:`on_poll`, and where needed :meth:`on_success`,
    :meth:`on_failure`, :meth:`stop_motion` and :meth:`on_halt`. ``OUTPUT_PORTS`` should include
    ``ERROR_CODE_PORT: error_code_port()`` (``ActionNode.OUTPUT_PORTS`` has it).
    """

    OUTPUT_PORTS: dict[str, PortInformation] = {ERROR_CODE_PORT: error_code_port()}
    #: The ``setup(**resources)`` keys the leaf needs.
    RESOURCES: ClassVar[tuple[str, ...]] = ()

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.resources: dict[str, Any] = {}
        self.failure: LeafFailure | None = None
        self._started = False

    # ------------------------------------------------------------------ the hooks
    def on_setup(self) -> None:
        """Once, after the resources arrived (build planners, read the configuration)."""

    def on_start(self) -> Status:
        """First tick: read the ports and start the work."""
        raise NotImplementedError

    def on_poll(self) -> Status:
        """Every later tick: advance the work by one tick, without blocking."""
        return Status.RUNNING

    def on_success(self) -> None:
        """Once, when the leaf succeeds (write the output ports)."""

    def on_failure(self, failure: LeafFailure) -> None:
        """Once, when the leaf fails with `failure`."""

    def stop_motion(self) -> None:
        """Stop what the leaf started; called on success, on failure and on halt. Must not raise."""

    def on_halt(self) -> None:
        """When the tree halts the leaf while it runs (after :meth:`stop_motion`)."""

    def failure_from(self, error: Exception) -> LeafFailure | None:
        """The failure an exception raised by a hook stands for, or None to let it propagate (a bug, a fault the
        runner must see). The skills turn device errors into reasons here."""
        return None

    # ------------------------------------------------------------------ helpers for the hooks
    def fail(self, reason: str, message: str) -> NoReturn:
        """Fail the leaf with a reason (from any hook that returns a status)."""
        raise LeafFailure(reason, message)

    def feedback(self, message: str) -> None:
        """Say what the leaf is doing this tick (shown by the event log and the live view)."""
        self.feedback_message = message

    def resource(self, key: str) -> Any:
        """A resource given at setup.

        Raises:
            TreeRuntimeError: the resource was not given (names the node and where it was written).
        """
        if key not in self.resources:
            raise self.runtime_error(
                f"needs the resource '{key}', which setup() did not receive; run it with a robot backend "
                "(dream-bt run --backend sim), or replace it with a scripted leaf (dream-bt tick --mock RULES)"
            )
        return self.resources[key]

    def port_given(self, port: str) -> bool:
        """Whether the tree file sets `port` on this node (a literal or a {key}), as opposed to its default."""
        spec = self.bt.spec if "bt" in self.__dict__ else None
        return spec is not None and port in spec.attributes

    # ------------------------------------------------------------------ the py_trees life cycle
    def setup(self, **kwargs: Any) -> None:
        """Keep the resources this leaf needs, then :meth:`on_setup`.

        Raises:
            TreeRuntimeError: a resource in :attr:`RESOURCES` is missing.
        """
        missing = [key for key in self.RESOURCES if kwargs.get(key) is None]
        if missing:
            given = ", ".join(sorted(k for k, v in kwargs.items() if v is not None)) or "none"
            raise self.runtime_error(
                f"{type(self).__name__} needs the resources {', '.join(missing)} at setup (given: {given}); "
                "run it with a robot backend (dream-bt run --backend sim), or mock it (dream-bt tick --mock)"
            )
        self.resources = {key: value for key, value in kwargs.items() if value is not None}
        self.on_setup()

    def initialise(self) -> None:
        """A fresh start: no failure yet, the work not started."""
        self.failure = None
        self._started = False
        self.feedback_message = ""

    def update(self) -> Status:
        """Start the work in the first tick, poll it afterwards; a :class:`LeafFailure` is a FAILURE."""
        try:
            if not self._started:
                self._started = True
                status = self.on_start()
            else:
                status = self.on_poll()
        except Exception as error:
            failure = error if isinstance(error, LeafFailure) else self.failure_from(error)
            if failure is None:
                raise
            self.failure = failure
            self.feedback_message = failure.message
            status = Status.FAILURE
        if status == Status.SUCCESS:
            self._write_error_code("")
            self.on_success()
        elif status == Status.FAILURE:
            if self.failure is None:
                self.failure = LeafFailure("not_found", self.feedback_message or "the leaf failed")
            self._write_error_code(self.failure.reason)
            self.on_failure(self.failure)
        return status

    def terminate(self, new_status: Status) -> None:
        """Stop the work whenever the leaf stops; a halt of a running leaf also runs :meth:`on_halt`."""
        if not self._started:
            return
        was_running = self.status == Status.RUNNING
        self._started = False
        self.stop_motion()
        if new_status == Status.INVALID and was_running:
            self.on_halt()

    def _write_error_code(self, code: str) -> None:
        if self.port_given(ERROR_CODE_PORT):
            self.write(ERROR_CODE_PORT, code)


__all__ = ["ERROR_CODE_PORT", "FAILURE_REASONS", "ActionNode", "LeafFailure", "error_code_port"]
