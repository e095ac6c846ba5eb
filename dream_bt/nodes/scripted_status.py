"""ScriptedStatus: a leaf that plays back a pattern of results, for testing trees without a robot.

.. code-block:: xml

    <ScriptedStatus name="Pickup" pattern="FFS"/>   <!-- fails twice, then succeeds -->

Each tick that actually runs it first counts ``ticks_<name>`` in the root blackboard (starting at 1), then
returns the status of ``pattern[cursor % len(pattern)]`` (S, F or R) and advances the cursor. The cursor
survives completion; a halt while RUNNING counts ``halted_<name>``, and any halt rewinds the cursor. A tick
decided by a precondition attribute, or not given by the parent, counts nothing. This is dream-bt's
counterpart of BehaviorTree.CPP's TestNode and py_trees' StatusQueue.
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTAction, Status

_LETTERS = {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING}


def check_pattern(pattern: str) -> str:
    """The pattern, upper-cased, or ValueError when it is empty or has letters other than S, F, R."""
    cleaned = pattern.strip().upper()
    if not cleaned or any(letter not in _LETTERS for letter in cleaned):
        raise ValueError(f"pattern '{pattern}' must be a non-empty string of the letters S, F and R")
    return cleaned


class ScriptedStatus(BTAction):
    """Returns the statuses of its ``pattern`` in turn."""

    INPUT_PORTS = {"pattern": PortInformation(data_type=str, description="letters S, F, R, played in turn")}

    def __init__(self, name: str) -> None:
        super().__init__(name=name)
        self.cursor = 0

    def _count(self, prefix: str) -> None:
        env_root = self.bt.scope.root
        key = env_root.own_key(f"{prefix}_{self.name}")
        from py_trees.blackboard import Blackboard

        Blackboard.storage[key] = int(Blackboard.storage.get(key, 0)) + 1

    def update(self) -> Status:
        """Count the tick, then return the next letter's status."""
        self._count("ticks")
        try:
            pattern = check_pattern(str(self.read("pattern")))
        except ValueError as exc:
            raise self.runtime_error(str(exc)) from None
        status = _LETTERS[pattern[self.cursor % len(pattern)]]
        self.cursor += 1
        self.feedback_message = f"pattern {pattern}, step {self.cursor}"
        return status

    def terminate(self, new_status: Status) -> None:
        """A halt (INVALID) while RUNNING is counted; any halt rewinds the cursor."""
        if new_status == Status.INVALID:
            if self.status == Status.RUNNING:
                self._count("halted")
            self.cursor = 0
