"""py_trees' own tools on dream-bt trees: every node's tick() yields the nodes it visits.

py_trees' visitors, ``py_trees.display`` and a ``BehaviourTree``'s tick handlers only see what the root's tick
generator yields. These tests use them unchanged on built dream-bt trees and check that they see the whole
traversal, with each node's status at the moment it finished its part of the tick.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from dream_bt.builder import BuiltTree, build_tree
from dream_bt.mocking import apply_mock_rules, parse_mock_rules
from dream_bt.nodes import BUILTIN_NODES
from dream_bt.nodes.base import TreeContext
from dream_bt.registry import default_registry
from dream_bt.testing import library_from_source

REPO = Path(__file__).resolve().parents[2]
SKILLS = ("Localize", "Explore", "Navigate", "Reacquire", "Pickup", "Place")


def _build(source: str | Path, mock: list[dict[str, str]] | None = None) -> BuiltTree:
    library = library_from_source(source)
    if mock:
        library = apply_mock_rules(library, parse_mock_rules(mock))
    return build_tree(library, default_registry(), context=TreeContext())


@pytest.fixture
def small_tree() -> Iterator[BuiltTree]:
    tree = _build(
        '<root BTCPP_format="4"><BehaviorTree ID="T">'
        '<Sequence name="S">'
        '  <ScriptedStatus name="A" pattern="S"/>'
        '  <Fallback name="F">'
        '    <ScriptedStatus name="B" pattern="F"/>'
        '    <Inverter name="I"><ScriptedStatus name="C" pattern="F"/></Inverter>'
        "  </Fallback>"
        '  <ScriptedStatus name="D" pattern="RS"/>'
        '  <ScriptedStatus name="E" pattern="S"/>'
        "</Sequence></BehaviorTree></root>"
    )
    yield tree
    tree.dispose()


def _names(tree: BuiltTree, ids: list[uuid.UUID] | set[uuid.UUID]) -> list[str]:
    by_id = {node.id: node.name for node in tree.nodes}  # type: ignore[attr-defined]
    return [by_id[i] for i in ids]


def test_root_tick_yields_every_visited_node_children_first(small_tree: BuiltTree) -> None:
    yielded = [node.name for node in small_tree.root.tick()]  # type: ignore[attr-defined]
    # py_trees' order: a child's subtree, then the child, ..., the parent last. E is not reached.
    assert yielded == ["A", "B", "C", "I", "F", "D", "S"]


def test_snapshot_visitor_sees_each_status_when_the_node_finished(small_tree: BuiltTree) -> None:
    snapshot = py_trees.visitors.SnapshotVisitor()
    small_tree.behaviour_tree.add_visitor(snapshot)
    assert small_tree.tick() == Status.RUNNING
    visited = {
        name: snapshot.visited[node_id]
        for node_id, name in zip(snapshot.visited, _names(small_tree, list(snapshot.visited)), strict=True)
    }
    assert visited == {
        "A": Status.SUCCESS,
        "B": Status.FAILURE,
        "C": Status.FAILURE,  # seen failing, although the Inverter resets it to IDLE in the same tick
        "I": Status.SUCCESS,
        "F": Status.SUCCESS,
        "D": Status.RUNNING,
        "S": Status.RUNNING,
    }
    assert small_tree.tick() == Status.SUCCESS
    second = dict(zip(_names(small_tree, list(snapshot.visited)), snapshot.visited.values(), strict=True))
    # The root is seen SUCCESS by the visitors; BuiltTree.tick resets it to IDLE only afterwards.
    assert second == {"D": Status.SUCCESS, "E": Status.SUCCESS, "S": Status.SUCCESS}
    assert small_tree.root.status == Status.INVALID


def test_debug_visitor_logs_every_visited_node(
    small_tree: BuiltTree, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(py_trees.logging, "level", py_trees.logging.Level.DEBUG)
    small_tree.behaviour_tree.add_visitor(py_trees.visitors.DebugVisitor())
    small_tree.tick()
    captured = capsys.readouterr()
    lines = [line for line in (captured.out + captured.err).splitlines() if "DebugVisitor.run()" in line]
    # Each line is "[DEBUG] <name padded> : DebugVisitor.run() [<status>]", logged with the node's own logger.
    logged = [line.split(" : ")[0].replace("[DEBUG]", "").strip() for line in lines]
    assert logged == ["A", "B", "C", "I", "F", "D", "S"]
    assert "[Status.FAILURE]" in lines[2]  # C as it was when visited, before the Inverter reset it


def test_tick_handlers_and_display_see_the_whole_traversal(small_tree: BuiltTree) -> None:
    snapshot = py_trees.visitors.SnapshotVisitor()
    small_tree.behaviour_tree.add_visitor(snapshot)
    calls: list[str] = []
    shown: list[tuple[str, str]] = []

    def pre(tree: py_trees.trees.BehaviourTree) -> None:
        calls.append(f"pre {tree.count}")

    def post(tree: py_trees.trees.BehaviourTree) -> None:
        calls.append(f"post {tree.count}")
        shown.append(
            (
                py_trees.display.unicode_tree(tree.root, visited=snapshot.visited),
                py_trees.display.unicode_tree(
                    tree.root, show_only_visited=True, show_status=True, visited=snapshot.visited
                ),
            )
        )

    small_tree.behaviour_tree.add_pre_tick_handler(pre)
    small_tree.behaviour_tree.add_post_tick_handler(post)
    small_tree.tick()
    assert calls == ["pre 0", "post 0"]
    statuses, expanded = shown[0]
    # Without show_status, py_trees marks exactly the visited nodes with a status; E was not reached.
    marked = {line.split("[")[0].split()[-1] for line in statuses.splitlines() if "[" in line}
    assert marked == {"S", "A", "F", "B", "I", "C", "D"}
    assert statuses.splitlines()[-1].split()[-1] == "E"
    # With show_status and show_only_visited, every visited composite is expanded down to the leaves.
    assert "..." not in expanded
    assert "--> C [-]" in expanded  # C shown under the Inverter, with its status after the tick (IDLE)


def test_visitors_see_every_node_that_ticks_in_pick_and_place() -> None:
    mock = [{"type": skill, "with": "AlwaysSuccess"} for skill in SKILLS if skill != "Pickup"]
    mock.append({"type": "Pickup", "with": "ScriptedStatus", "pattern": "R"})
    tree = _build(REPO / "trees" / "pick_and_place.xml", mock)
    try:
        changed: set[uuid.UUID] = set()
        tree.context.observers.append(lambda node, old, new: changed.add(node.id))  # type: ignore[attr-defined]
        snapshot = py_trees.visitors.SnapshotVisitor()
        tree.behaviour_tree.add_visitor(snapshot)
        assert tree.tick() == Status.RUNNING
        visited = set(snapshot.visited)
        # Every node whose status changed during the tick was visited by py_trees' visitor.
        assert changed and changed <= visited
        names = set(_names(tree, visited))
        assert {"pick_and_place", "fetch", "find_object", "localize", "navigate", "pickup"} <= names
        assert "deliver" not in names
        pickup = next(node for node in tree.nodes if node.name == "pickup")
        assert snapshot.visited[pickup.id] == Status.RUNNING  # type: ignore[attr-defined]
        text = py_trees.display.unicode_tree(
            tree.root, show_only_visited=True, show_status=True, visited=snapshot.visited
        )  # type: ignore[arg-type]
        # The running branch is expanded down to the running leaf; the part not reached yet stays folded.
        assert "--> pickup [*]" in text
        assert "-^- deliver [-]\n        ...\n" in text
    finally:
        tree.dispose()


# Attributes each control or decorator needs to tick its first child in its first tick.
PARENT_ATTRIBUTES = {
    "Repeat": 'num_cycles="2"',
    "RetryUntilSuccessful": 'num_attempts="2"',
    "Timeout": 'msec="1000"',
    "Delay": 'delay_msec="0"',
    "Precondition": 'if="true"',
}


def _parents() -> list[str]:
    registry = default_registry()
    return sorted(
        cls.BT_ID
        for cls in BUILTIN_NODES
        if registry.get(cls.BT_ID) is not None and cls.BT_CATEGORY in ("Control", "Decorator")
    )


@pytest.mark.parametrize("node_id", _parents())
def test_every_control_and_decorator_yields_its_children_then_itself(node_id: str) -> None:
    cls = next(c for c in BUILTIN_NODES if node_id == c.BT_ID)
    count = max(cls.MIN_CHILDREN, 1) if cls.MAX_CHILDREN == 1 else max(cls.MIN_CHILDREN, 2)
    children = "".join(f'<ScriptedStatus name="K{i}" pattern="R"/>' for i in range(count))
    tree = _build(
        f'<root BTCPP_format="4"><BehaviorTree ID="T">'
        f'<{node_id} name="P" {PARENT_ATTRIBUTES.get(node_id, "")}>{children}</{node_id}>'
        "</BehaviorTree></root>"
    )
    try:
        yielded = [node.name for node in tree.root.tick()]  # type: ignore[attr-defined]
        assert yielded[-1] == "P"
        assert yielded[0] == "K0", f"{node_id} did not yield the child it ticked: {yielded}"
        assert yielded == [name for name in yielded if name == "P" or name.startswith("K")]
    finally:
        tree.dispose()


def test_a_subtree_yields_the_nodes_of_the_tree_it_runs() -> None:
    tree = _build(
        '<root BTCPP_format="4" main_tree_to_execute="Main">'
        '<BehaviorTree ID="Main"><SubTree name="ST" ID="Sub"/></BehaviorTree>'
        '<BehaviorTree ID="Sub"><Sequence name="Q"><ScriptedStatus name="A" pattern="R"/></Sequence></BehaviorTree>'
        "</root>"
    )
    try:
        assert [node.name for node in tree.root.tick()] == ["A", "Q", "ST"]  # type: ignore[attr-defined]
    finally:
        tree.dispose()
