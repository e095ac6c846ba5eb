"""Validation before anything runs: each problem at its file and line, with what was expected."""

from __future__ import annotations

from pathlib import Path

import pytest

from dream_bt.loader import parse_document
from dream_bt.registry import default_registry
from dream_bt.treemodel import TreeLibrary
from dream_bt.validate import validate_library


def problems(body: str, extra: str = "") -> list[str]:
    text = f'<root BTCPP_format="4">\n<BehaviorTree ID="T">\n{body}\n</BehaviorTree>\n{extra}</root>\n'
    doc = parse_document(text, Path("t.xml"))
    library = TreeLibrary(trees=doc.trees, models=doc.models, main_tree="T", path=Path("t.xml"))
    registry = default_registry().with_placeholders(doc.models.values(), origin="the file")
    return [str(e) for e in validate_library(library, registry)]


def test_a_valid_tree_has_no_problems() -> None:
    assert problems('<Sequence><Sleep msec="10"/><AlwaysSuccess/></Sequence>') == []


def test_unknown_node_suggests_the_closest_names() -> None:
    assert problems("<Sequense/>") == ["t.xml:3: unknown node type 'Sequense'; did you mean 'Sequence'?"]


def test_unknown_port_lists_the_ports() -> None:
    assert problems('<Sleep msecs="10"/>') == [
        "t.xml:3: 'msecs' is not a port of Sleep (its ports: msec)",
        "t.xml:3: Sleep needs its port 'msec' (milliseconds to wait)",
    ]


def test_missing_required_port() -> None:
    (message,) = problems("<Sleep/>")
    assert message.startswith("t.xml:3: Sleep needs its port 'msec'")


def test_wrong_port_type() -> None:
    assert problems('<Sleep msec="soon"/>') == ["t.xml:3: port 'msec' of Sleep: 'soon' is not an integer"]
    assert problems('<RunOnce then_skip="maybe"><AlwaysSuccess/></RunOnce>') == [
        "t.xml:3: port 'then_skip' of RunOnce: 'maybe' is not a boolean (expected true or false)"
    ]


def test_blackboard_references_are_not_type_checked_but_must_be_well_formed() -> None:
    assert problems('<Sleep msec="{delay}"/>') == []
    assert problems('<Sleep msec="{not a key}"/>') == [
        "t.xml:3: port 'msec' of Sleep: '{not a key}' is not a valid blackboard reference"
    ]


def test_children_counts() -> None:
    assert problems("<Inverter/>") == ["t.xml:3: decorator Inverter must have exactly one child, but has 0"]
    assert problems("<Inverter><AlwaysSuccess/><AlwaysFailure/></Inverter>") == [
        "t.xml:3: decorator Inverter must have exactly one child, but has 2"
    ]
    assert problems("<AlwaysSuccess><AlwaysFailure/></AlwaysSuccess>") == [
        "t.xml:3: AlwaysSuccess is an action and takes no children, but has 1"
    ]
    assert problems("<IfThenElse><AlwaysSuccess/></IfThenElse>") == [
        "t.xml:3: IfThenElse needs at least 2 children, but has 1"
    ]


def test_undefined_and_recursive_subtrees() -> None:
    assert problems('<SubTree ID="Nope"/>') == [
        't.xml:3: <SubTree ID="Nope"> calls a tree that is not defined (defined trees: T)'
    ]
    (message,) = problems('<SubTree ID="T"/>')
    assert message == "t.xml:3: recursive subtree: T -> T"


def test_scripts_are_parsed_with_their_position() -> None:
    (message,) = problems('<Script code="x := := 1"/>')
    assert message.startswith("t.xml:3: port 'code' of Script: script 'x := := 1' does not parse at character")
    (message,) = problems('<AlwaysSuccess _skipIf="a &amp;&amp;"/>')
    assert message.startswith("t.xml:3: _skipIf of AlwaysSuccess: script 'a &&' does not parse")


def test_output_ports_must_be_references() -> None:
    model = '<TreeNodesModel><Action ID="Detect"><output_port name="box"/></Action></TreeNodesModel>\n'
    assert problems('<Detect box="3"/>', model) == [
        "t.xml:3: output port 'box' of Detect must name a blackboard entry as {key}, not '3'"
    ]


def test_palette_nodes_become_placeholders_with_typed_ports() -> None:
    model = '<TreeNodesModel><Action ID="Move"><input_port name="speed" type="double"/></Action></TreeNodesModel>\n'
    assert problems('<Move speed="1.5"/>', model) == []
    assert problems('<Move speed="fast"/>', model) == ["t.xml:3: port 'speed' of Move: 'fast' is not a number"]
    assert problems('<Move sped="1"/>', model) == ["t.xml:3: 'sped' is not a port of Move (its ports: speed)"]


def test_several_problems_are_all_reported() -> None:
    assert len(problems("<Sequence><Sleep/><Sequense/><Inverter/></Sequence>")) == 3


@pytest.mark.parametrize("tree", ["trees/pick_and_place.xml", "trees/pick_and_place.yaml"])
def test_the_pick_and_place_tree_validates(repo_root: Path, tree: str) -> None:
    from dream_bt.loader import load_library

    library = load_library(repo_root / tree)
    assert validate_library(library, default_registry()) == []
    ids = {node.id for t in library.trees.values() for node in t.root.walk()}  # type: ignore[union-attr]
    assert {"Navigate", "Pickup", "Place", "Localize", "Explore", "Reacquire"} <= ids
