"""RecoveryNode (Nav2): run the first child; when it fails, run the second (the recovery) and retry.

.. code-block:: xml

    <RecoveryNode number_of_retries="3" name="approach">
        <Navigate target="{pick_target}"/>
        <Reacquire query="{pick}" target="{pick_target}"/>
    </RecoveryNode>

The node succeeds when the first child does; it fails when the recovery fails, or when the first child has
failed ``number_of_retries + 1`` times. Recovery as tree structure, not as code.
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import SKIPPED, BTControl, Status, TickSteps, halt_child


class RecoveryNode(BTControl):
    """Nav2's ``RecoveryNode`` (nav2_behavior_tree/plugins/control/recovery_node.cpp)."""

    MIN_CHILDREN = 2
    MAX_CHILDREN = 2
    INPUT_PORTS = {
        "number_of_retries": PortInformation(
            data_type=int, required=False, default_value=1, description="recoveries to try before failing"
        ),
    }

    def __init__(self, name: str, children: list | None = None) -> None:
        super().__init__(name=name, children=children)
        self.index = 0
        self.retries = 0

    def tick_node(self) -> TickSteps:
        """Alternate between the action and its recovery until success, a failed recovery, or no retries left."""
        retries_allowed = int(self.read("number_of_retries"))
        action, recovery = self.bt_children
        self.status = Status.RUNNING
        while self.retries <= retries_allowed:
            if self.index == 0:
                result = yield from action.tick()
                if result == SKIPPED:
                    self._halt_in_place()
                    return SKIPPED
                if result == Status.SUCCESS:
                    self._halt_in_place()
                    return Status.SUCCESS
                if result == Status.RUNNING:
                    return Status.RUNNING
                if self.retries < retries_allowed:
                    halt_child(action)
                    self.index = 1
                else:
                    self._halt_in_place()
                    return Status.FAILURE
            else:
                result = yield from recovery.tick()
                if result == SKIPPED:
                    self.index = 0
                    halt_child(recovery)
                    return Status.FAILURE
                if result == Status.RUNNING:
                    return Status.RUNNING
                if result == Status.SUCCESS:
                    halt_child(recovery)
                    self.retries += 1
                    self.index = 0
                else:
                    self._halt_in_place()
                    return Status.FAILURE
        self._halt_in_place()
        return Status.FAILURE

    def _halt_in_place(self) -> None:
        # Nav2 calls halt() inside tick(): ControlNode::halt() resets the children and the node's own status.
        self.reset_children()
        self.on_halt()
        self.reset_status()

    def on_halt(self) -> None:
        """Forget the retries and start with the action."""
        self.index = 0
        self.retries = 0
