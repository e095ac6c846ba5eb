"""Test a skill leaf on a robot backend: one leaf in a one-node tree, ticked until it completes or a robot-time
budget runs out.

.. code-block:: python

    from dream_bt.testing.leaf import tick_leaf
    from dream_bt.testing.sim import sim_session

    session = sim_session("S1", seed=3)
    run = tick_leaf('<LookAround query="orange" target="{t}"/>', session, budget_s=30)
    assert run.status == "SUCCESS", run.message
    print(run.feedback[-1], run.outputs["t"])

The leaf runs under the same :class:`~dream_bt.runner.Runner` as ``dream-bt run`` (10 Hz of robot time, the
session stepped before each tick, the robot stopped when the leaf does not succeed), so what passes here behaves
the same in a task tree. The session is any backend with ``resources()``, ``step(dt)`` and ``stop(reason)``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from dream_bt.blackboard import ScopeEnvironment
from dream_bt.builder import BuiltTree, build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.loader import parse_document
from dream_bt.nodes.base import BTNode, Status, TreeContext
from dream_bt.registry import NodeRegistry, default_registry
from dream_bt.result import RunResult
from dream_bt.runner import Runner
from dream_bt.treemodel import TreeLibrary


class Session(Protocol):
    """What a backend gives a test: the leaves' resources, a step of robot time, and a stop."""

    def resources(self) -> dict[str, Any]:
        """What the leaves receive in ``setup(**resources)``."""
        ...

    def step(self, dt: float) -> None:
        """Advance the backend by `dt` seconds of robot time."""
        ...

    def stop(self, reason: str) -> None:
        """Stop every device that can move."""
        ...


@dataclass
class LeafRun:
    """What one leaf did.

    Attributes:
        status: SUCCESS, FAILURE, TIMEOUT (the budget ran out: the leaf was halted), or ERROR / INTERRUPTED.
        error_code: the leaf's failure reason (``dream_bt.nodes.action_node.FAILURE_REASONS``), "" otherwise.
        message: the leaf's last feedback, or the runner's reason.
        ticks: ticks run.
        robot_time_s: robot time the leaf took.
        feedback: the leaf's feedback after every tick it ran.
        outputs: the root blackboard at the end (the leaf's outputs are there).
        result: the runner's whole result.
        leaf: the leaf itself (its state after the run).
    """

    status: str
    error_code: str
    message: str
    ticks: int
    robot_time_s: float
    feedback: list[str] = field(default_factory=list)
    outputs: dict[str, Any] = field(default_factory=dict)
    result: RunResult | None = None
    leaf: BTNode | None = None


class _FeedbackRecorder:
    """A runner view that keeps the leaf's feedback after every tick."""

    def __init__(self, on_status: Callable[[BTNode, Status, Status], None] | None = None) -> None:
        self.feedback: list[str] = []
        self.leaf: BTNode | None = None
        self._on_status = on_status

    def start(self, tree: BuiltTree) -> None:
        self.leaf = tree.nodes[-1]

    def on_status(self, node: BTNode, old: Status, new: Status) -> None:
        if self._on_status is not None:
            self._on_status(node, old, new)

    def update(self, tree: BuiltTree, robot_time: float, tick: int) -> None:
        if self.leaf is not None:
            self.feedback.append(str(self.leaf.feedback_message or ""))

    def close(self, tree: BuiltTree, result: RunResult) -> None:
        pass


def leaf_library(node_xml: str) -> TreeLibrary:
    """A library whose main tree ``Leaf`` is the one node written in `node_xml` (or a whole tree file's text)."""
    text = node_xml.strip()
    if not text.startswith("<root") and not text.startswith("<?xml"):
        text = (
            f'<root BTCPP_format="4" main_tree_to_execute="Leaf"><BehaviorTree ID="Leaf">{text}</BehaviorTree></root>'
        )
    doc = parse_document(text)
    return TreeLibrary(trees=doc.trees, models=dict(doc.models), main_tree=doc.main_tree)


def tick_leaf(
    node_xml: str,
    session: Session,
    *,
    inputs: Mapping[str, Any] | None = None,
    budget_s: float = 60.0,
    rate_hz: float = 10.0,
    registry: NodeRegistry | None = None,
    on_status: Callable[[BTNode, Status, Status], None] | None = None,
) -> LeafRun:
    """Tick one leaf (or a small tree) on a session until it completes or `budget_s` of robot time runs out.

    Args:
        node_xml: the leaf as written in a tree (``<Navigate query="{q}" target="{t}"/>``), or a tree file's text.
        session: the backend (`dream_bt.testing.sim.sim_session` for the simulator).
        inputs: root blackboard entries to set first (``{"q": "orange", "t": target}``).
        budget_s: robot seconds before the leaf is halted (status TIMEOUT).
        rate_hz: ticks per second of robot time.
        registry: the node registry (the default one, with the skill leaves).
        on_status: called with (node, old, new) at every status change, as it happens (a benchmark scores a
            stage on the world's state at the moment its leaf succeeds).

    Raises:
        TreeFileError, TreeValidationError: the XML is not a valid tree.
        MissingImplementationError: a node cannot run here.
    """
    library = leaf_library(node_xml)
    tree = build_tree(library, registry or default_registry(), context=TreeContext(clock=SimulatedClock()))
    environment = ScopeEnvironment(tree.scope)
    for key, value in (inputs or {}).items():
        environment.set(key, value)
    recorder = _FeedbackRecorder(on_status)
    try:
        tree.setup(**session.resources())
        runner = Runner(
            tree, rate_hz=rate_hz, max_time_s=budget_s, step=session.step, on_stop=session.stop, live=recorder
        )
        result = runner.run()
        outputs = tree.blackboard()
    finally:
        tree.dispose()
    leaf = recorder.leaf
    failure = getattr(leaf, "failure", None)
    return LeafRun(
        status=result.status,
        error_code=getattr(failure, "reason", "") if result.status == "FAILURE" else "",
        message=(recorder.feedback[-1] if recorder.feedback and recorder.feedback[-1] else result.reason),
        ticks=result.ticks,
        robot_time_s=result.robot_time_s,
        feedback=recorder.feedback,
        outputs=outputs,
        result=result,
        leaf=leaf,
    )


__all__ = ["LeafRun", "Session", "leaf_library", "tick_leaf"]
