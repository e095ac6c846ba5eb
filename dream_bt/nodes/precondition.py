"""Precondition: tick the child only while the script ``if`` is true; otherwise return ``else``.

.. code-block:: xml

    <Precondition if="battery > 0.2 &amp;&amp; !emergency" else="FAILURE">
        <Navigate target="{goal}"/>
    </Precondition>

As in BehaviorTree.CPP 4.x (``decorators/script_precondition.h``), ``if`` is checked only when the child is
not already running: once the child has started, the node keeps ticking it until it completes, whatever the
script now says. The "child is running" flag is cleared when the child completes, but not when the node is
halted (``PreconditionNode`` does not override ``halt()``), so a Precondition halted while its child ran
ticks the child again next time without checking ``if``. dream-bt copies that quirk.
"""

from __future__ import annotations

from py_trees.behaviour import Behaviour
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

    def __init__(self, name: str, child: Behaviour) -> None:
        super().__init__(name=name, child=child)
        # BT.CPP's _children_running: set when the script lets the child run, cleared when it completes.
        self.children_running = False

    def tick_node(self) -> TickSteps:
        """Evaluate the script unless the child already runs; tick the child or return the ``else`` status."""
        if not self.children_running:
            self.children_running = is_truthy(self._evaluate_if())
        if self.children_running:
            result = yield from self.child.tick()
            if result in (Status.SUCCESS, Status.FAILURE):
                self.reset_child()
                self.children_running = False
            return result
        return self._else_status()

    def _evaluate_if(self) -> object:
        source = str(self.read("if"))
        try:
            return parse_script(source).evaluate(self.script_environment())
        except ScriptError as exc:
            raise self.runtime_error(f"script '{source.strip()}' failed: {exc}") from None

    def _else_status(self) -> Status:
        otherwise = str(self.read("else")).strip().upper()
        statuses = {"SUCCESS": Status.SUCCESS, "FAILURE": Status.FAILURE, "RUNNING": Status.RUNNING}
        if otherwise == "SKIPPED":
            return SKIPPED
        if otherwise not in statuses:
            raise self.runtime_error(f"else='{otherwise}' is not SUCCESS, FAILURE, RUNNING or SKIPPED")
        return statuses[otherwise]
