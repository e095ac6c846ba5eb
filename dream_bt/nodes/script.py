"""Script and ScriptCondition: run a script over the blackboard; the condition succeeds when it is true.

.. code-block:: xml

    <Script code="attempts := 0; found := false"/>
    <ScriptCondition code="attempts &lt; 3 &amp;&amp; !found"/>

The language is BehaviorTree.CPP's (see docs/scripting.md); it is parsed when the tree is built, never
handed to Python's ``eval``.
"""

from __future__ import annotations

from typing import Any

from py_trees.ports import PortInformation

from dream_bt.nodes.base import BTAction, BTCondition, Status
from dream_bt.scripting import ScriptError, is_truthy, parse_script


class Script(BTAction):
    """BehaviorTree.CPP's ``Script``: always SUCCESS (a failing script is an error of the tree)."""

    INPUT_PORTS = {"code": PortInformation(data_type=str, description="the script to run")}

    def evaluate(self) -> Any:
        """Run the script and return the value of its last statement."""
        source = str(self.read("code"))
        try:
            return parse_script(source).evaluate(self.script_environment())
        except ScriptError as exc:
            raise self.runtime_error(f"script '{source.strip()}' failed: {exc}") from None

    def update(self) -> Status:
        """Run the script."""
        self.evaluate()
        return Status.SUCCESS


class ScriptCondition(BTCondition):
    """BehaviorTree.CPP's ``ScriptCondition``: SUCCESS when the script's value is true."""

    INPUT_PORTS = {"code": PortInformation(data_type=str, description="the condition to evaluate")}

    def update(self) -> Status:
        """Evaluate the condition."""
        return Status.SUCCESS if is_truthy(Script.evaluate(self)) else Status.FAILURE  # type: ignore[arg-type]
