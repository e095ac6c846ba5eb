"""Precondition: tick the child only while the script ``if`` is true; otherwise return ``else``.

.. code-block:: xml

    <Precondition if="battery > 0.2 &amp;&amp; !emergency" else="FAILURE">
        <Navigate target="{goal}"/>
    </Precondition>
"""

from __future__ import annotations

from py_trees.ports import PortInformation

from dream_bt.nodes.base import SKIPPED, BTDecorator, Status, TickSteps
from dream_bt.scripting import ScriptError, is_truthy, parse_script


class Precondition(BTDecorator):
    """BehaviorTree.CPP's ``Precondition`` decorator."""

    INPUT_PORTS = {
        "if": PortInformation(data_type=str, description="a script; the child is ticked when it is true"),
        "else": PortInformation(
            data_type=str,
            required=False,
            default_value="FAILURE",
            description="the status returned when the script is false: SUCCESS, FAILURE, RUNNING or SKIPPED",
        ),
    }

    def tick_node(self) -> TickSteps:
        """Evaluate the script; tick the child or return the ``else`` status."""
        source = str(self.read("if"))
        try:
            value = parse_script(source).evaluate(self.script_environment())
        except ScriptError as exc:
            raise self.runtime_error(f"script '{source.strip()}' failed: {exc}") from None
        if is_truthy(value):
            result = yield from self.child.tick()
            if result in (Status.SUCCESS, Status.FAILURE):
                self.reset_child()
            return result
        otherwise = str(self.read("else")).strip().upper()
        statuses = {"SUCCESS": Status.SUCCESS, "FAILURE": Status.FAILURE, "RUNNING": Status.RUNNING}
        if otherwise == "SKIPPED":
            return SKIPPED
        if otherwise not in statuses:
            raise self.runtime_error(f"else='{otherwise}' is not SUCCESS, FAILURE, RUNNING or SKIPPED")
        return statuses[otherwise]
