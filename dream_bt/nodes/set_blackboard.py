"""SetBlackboard and UnsetBlackboard: write or remove one blackboard entry.

.. code-block:: xml

    <SetBlackboard output_key="attempts" value="3"/>
    <SetBlackboard output_key="goal" value="{pick_target}"/>   <!-- copy another entry -->
    <UnsetBlackboard key="pick_target"/>

``value`` is text (or a ``{key}`` copy). Writing text over an entry that holds a number or boolean converts
the text to that type when it can; BehaviorTree.CPP 4 has a bug here that can leave the entry empty (see
docs/btcpp-semantics.md), which dream-bt deliberately does not copy.
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTAction, Status
from dream_bt.ports import blackboard_key, parse_text


class SetBlackboard(BTAction):
    """BehaviorTree.CPP's ``SetBlackboard``."""

    INPUT_PORTS = {
        "value": PortInformation(data_type=str, description="the text to write, or {key} to copy an entry"),
        "output_key": PortInformation(data_type=str, description="the name of the entry to write"),
    }

    # Both ports are read as written: "{key}" in value means "copy that entry", and output_key names the
    # entry itself (braces optional), so neither is resolved through the blackboard when the tree is built.
    RAW_PORTS = frozenset({"value", "output_key"})

    def update(self) -> Status:
        """Write the value (copying an entry when it is a {key} reference)."""
        env = self.script_environment()
        target = str(self.read("output_key"))
        target = blackboard_key(target) or target
        raw_value = str(self.read("value"))
        source = blackboard_key(raw_value)
        if source is not None:
            if not env.has(source):
                raise self.runtime_error(f"value='{raw_value}' names an entry that does not exist")
            env.set(target, env.get(source))
            return Status.SUCCESS
        value: object = raw_value
        if env.has(target):
            current = env.get(target)
            if not isinstance(current, str) and current is not None:
                try:
                    value = parse_text(raw_value, type(current))
                except (ValueError, TypeError):
                    value = raw_value
        env.set(target, value)
        return Status.SUCCESS


class UnsetBlackboard(BTAction):
    """BehaviorTree.CPP's ``UnsetBlackboard``: remove an entry (no error when it is absent)."""

    INPUT_PORTS = {"key": PortInformation(data_type=str, description="the entry to remove")}
    RAW_PORTS = frozenset({"key"})

    def update(self) -> Status:
        """Remove the entry."""
        from py_trees.blackboard import Blackboard

        key = str(self.read("key"))
        key = blackboard_key(key) or key
        Blackboard.storage.pop(self.bt.scope.resolve(key), None)
        return Status.SUCCESS
