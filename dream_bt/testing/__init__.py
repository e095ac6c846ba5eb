"""Test a tree without a robot: tick it on a simulated clock and record every tick.

.. code-block:: python

    from dream_bt.testing import tick_trace
    records = tick_trace('<root BTCPP_format="4"><BehaviorTree ID="T">'
                         '<Sequence name="seq"><ScriptedStatus name="A" pattern="RS"/></Sequence>'
                         '</BehaviorTree></root>', ticks=5)
    assert [r.root for r in records] == ["RUNNING", "SUCCESS"]

Each tick is one pass from the root, like BehaviorTree.CPP's ``tickExactlyOnce()``; tick *i* (1-based) runs
at robot time ``(i - 1) * period_ms``. The loop goes on until the root completes (SUCCESS or FAILURE,
:func:`~dream_bt.nodes.base.is_status_completed`) or the ticks run out: a root that returns SKIPPED (all its
children were skipped) has not completed, and is ticked again, as in the BT.CPP loop
``while (!isStatusCompleted(status)) status = tree.tickExactlyOnce();``. ``mock`` rules (see
:mod:`dream_bt.mocking`) replace nodes by scripted leaves before the tree is built.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dream_bt.builder import BuiltTree, build_tree
from dream_bt.clock import SimulatedClock
from dream_bt.loader import load_library, parse_document
from dream_bt.nodes.base import SKIPPED, TreeContext, is_status_completed, status_name
from dream_bt.registry import NodeRegistry, default_registry
from dream_bt.treemodel import TreeLibrary


@dataclass
class TickRecord:
    """What one tick did: the root's result, every node's status after it, the root blackboard."""

    tick: int
    root: str
    statuses: dict[str, str] = field(default_factory=dict)
    blackboard: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> str:
        """One JSON object on one line."""
        return json.dumps(
            {"tick": self.tick, "root": self.root, "statuses": self.statuses, "blackboard": self.blackboard}
        )


def json_value(value: Any) -> Any:
    """A blackboard value as a JSON number, string, boolean or null (anything else as its text)."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    return str(value)


def library_from_source(source: str | Path, palettes: list[Path] | None = None) -> TreeLibrary:
    """A tree library from a file path, or from XML/YAML text."""
    if isinstance(source, Path) or ("\n" not in source and not source.lstrip().startswith("<")):
        return load_library(Path(source), palettes)
    doc = parse_document(source)
    return TreeLibrary(trees=doc.trees, models=dict(doc.models), main_tree=doc.main_tree)


def record_tick(tree: BuiltTree, index: int, result: Any) -> TickRecord:
    """The record of a tick that returned ``result``."""
    root = "SKIPPED" if result == SKIPPED else status_name(result)
    # Nodes are reported by name; a name used by several nodes (a subtree called twice) is reported by path.
    counts: dict[str, int] = {}
    for node in tree.nodes:
        counts[node.name] = counts.get(node.name, 0) + 1
    statuses = {
        (node.name if counts[node.name] == 1 else node.bt.path): status_name(node.status) for node in tree.nodes
    }
    blackboard = {key: json_value(value) for key, value in sorted(tree.blackboard().items())}
    return TickRecord(index, root, statuses, blackboard)


def tick_trace(
    source: str | Path,
    *,
    ticks: int = 12,
    tree_id: str | None = None,
    mock: Mapping[str, Any] | list[Any] | None = None,
    period_ms: float = 100.0,
    registry: NodeRegistry | None = None,
    palettes: list[Path] | None = None,
) -> list[TickRecord]:
    """Build a tree with no robot and tick it up to ``ticks`` times, stopping when the root completes.

    A SKIPPED root has not completed: the run goes on (see the module documentation).

    Args:
        source: a tree file, or XML/YAML text.
        ticks: the most ticks to run.
        tree_id: the tree to run (the file's main tree by default).
        mock: substitution rules applied before building (see :mod:`dream_bt.mocking`).
        period_ms: simulated time between ticks.
        registry: the node registry (the default one otherwise).
        palettes: extra node models.

    Raises:
        TreeFileError, TreeValidationError: the tree cannot be built.
        TreeRuntimeError: a node failed while ticking (a script error, a port without a value).
    """
    library = library_from_source(source, palettes)
    registry = registry or default_registry()
    if mock:
        from dream_bt.mocking import apply_mock_rules, parse_mock_rules

        rules = parse_mock_rules(mock)
        library = apply_mock_rules(library, rules)
    clock = SimulatedClock()
    tree = build_tree(library, registry, tree_id, context=TreeContext(clock=clock))
    records: list[TickRecord] = []
    try:
        for index in range(1, ticks + 1):
            clock.set((index - 1) * period_ms / 1000.0)
            result = tree.tick()
            record = record_tick(tree, index, result)
            records.append(record)
            if is_status_completed(result):
                break
    finally:
        tree.dispose()
    return records
