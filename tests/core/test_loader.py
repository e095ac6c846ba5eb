"""The tree loader: BT.CPP's own files, includes, both node forms, hostile and malformed input."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from tests_core_helpers import COMPANIONS, PALETTE  # type: ignore[import-not-found]

from dream_bt.errors import TreeFileError
from dream_bt.loader import format_document, load_library, parse_document, read_document
from dream_bt.registry import default_registry
from dream_bt.validate import validate_library


def btcpp_files(shared: Path) -> list[Path]:
    return sorted((shared / "data" / "bt_xml").rglob("*.xml"))


def test_every_btcpp_file_loads_and_validates_with_its_palette(shared_dir: Path) -> None:
    files = btcpp_files(shared_dir)
    assert len(files) >= 30
    for path in files:
        extra = [path.parent / name for name in COMPANIONS.get(path.name, [])]
        library = load_library(path, [PALETTE], extra)
        registry = default_registry().with_placeholders(library.models.values(), origin="palette")
        errors = validate_library(library, registry)
        assert errors == [], f"{path}: {[str(e) for e in errors]}"


def test_raw_ampersands_in_attributes_are_accepted(shared_dir: Path) -> None:
    doc = read_document(shared_dir / "data/bt_xml/btcpp_examples_embedded/t09_scripting.xml")
    precondition = doc.trees["MainTree"].root.children[2]  # type: ignore[union-attr]
    assert precondition.id == "Precondition"
    assert precondition.attributes["if"] == "A>-B && color != BLUE"


def test_explicit_and_compact_forms_give_the_same_node() -> None:
    compact = parse_document('<root BTCPP_format="4"><BehaviorTree ID="T"><Navigate query="x"/></BehaviorTree></root>')
    explicit = parse_document(
        '<root BTCPP_format="4"><BehaviorTree ID="T"><Action ID="Navigate" query="x"/></BehaviorTree></root>'
    )
    assert compact == explicit


def test_includes_resolve_relative_to_the_including_file(shared_dir: Path) -> None:
    trees = shared_dir / "data/bt_xml/btcpp/tests/trees"
    library = load_library(trees / "parent_include_child_include_parent.xml")
    assert set(library.trees) == {"ParentIncludeChildIncludeParent", "ChildIncludeParent", "ParentNoInclude"}
    library = load_library(trees / "parent_include_child_include_child.xml")
    assert "ChildChildNoInclude" in library.trees


def test_an_include_cycle_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "a.xml").write_text('<root BTCPP_format="4">\n<include path="b.xml"/>\n</root>\n')
    (tmp_path / "b.xml").write_text('<root BTCPP_format="4">\n\n<include path="a.xml"/>\n</root>\n')
    with pytest.raises(TreeFileError) as info:
        load_library(tmp_path / "a.xml")
    assert str(info.value) == f"{tmp_path / 'b.xml'}:3: include cycle: a.xml -> b.xml -> a.xml"


def test_a_missing_include_names_the_file_and_line(tmp_path: Path) -> None:
    (tmp_path / "a.xml").write_text('<root BTCPP_format="4">\n  <include path="nope.xml"/>\n</root>\n')
    with pytest.raises(TreeFileError) as info:
        load_library(tmp_path / "a.xml")
    assert str(info.value).startswith(f"{tmp_path / 'a.xml'}:2: included file 'nope.xml' does not exist")


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ('<root BTCPP_format="4">\n<BehaviorTree ID="T">\n<Sequence>\n</BehaviorTree>\n</root>', 4, "malformed XML"),
        ('<root BTCPP_format="3"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>', 1, "not supported"),
        ("<tree/>", 1, "expected <root"),
        ('<root BTCPP_format="4">\n<BehaviorTree ID="T"/>\n</root>', 2, "exactly one root node"),
        ('<root BTCPP_format="4">\n<Thing/>\n</root>', 2, "unexpected <Thing>"),
        ('<root BTCPP_format="4"><BehaviorTree ID="T">\n<Action name="x"/></BehaviorTree></root>', 2, "needs an ID"),
        ('<root BTCPP_format="4"><BehaviorTree ID="T">\n<Sleep ID="x"/></BehaviorTree></root>', 2, "not allowed"),
        ('<root BTCPP_format="4"><BehaviorTree ID="T">\n<SubTree/></BehaviorTree></root>', 2, "needs an ID"),
    ],
)
def test_malformed_xml_is_reported_at_its_line(text: str, line: int, words: str) -> None:
    with pytest.raises(TreeFileError) as info:
        parse_document(text, Path("bad.xml"))
    assert str(info.value).startswith(f"bad.xml:{line}: ")
    assert words in str(info.value)


def test_hostile_xml_is_refused_quickly() -> None:
    laughs = '<?xml version="1.0"?>\n<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;">]>\n<root/>'
    deep = '<root BTCPP_format="4"><BehaviorTree ID="T">' + "<Inverter>" * 5000 + "</Inverter>" * 5000
    deep += "</BehaviorTree></root>"
    huge = '<root BTCPP_format="4"><BehaviorTree ID="T"><Script code="' + "x" * 200_000 + '"/></BehaviorTree></root>'
    for text, words in ((laughs, "DTDs"), (deep, "nested"), (huge, "characters long")):
        start = time.monotonic()
        with pytest.raises(TreeFileError) as info:
            parse_document(text, Path("evil.xml"))
        assert time.monotonic() - start < 1.0
        assert words in str(info.value)


def test_hostile_yaml_is_refused_quickly() -> None:
    bomb = "a: &a [x, x]\nb: &b [*a, *a]\nc: [*b, *b]\n"
    deep = "trees:\n  T: " + "[" * 3000 + "]" * 3000 + "\n"
    for text, words in ((bomb, "anchors"), (deep, "nested")):
        start = time.monotonic()
        with pytest.raises(TreeFileError) as info:
            parse_document(text, Path("evil.yaml"))
        assert time.monotonic() - start < 1.0
        assert words in str(info.value)


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("trees:\n  T:\n    Sequence:\n      children: [\n", 5, "malformed YAML"),
        ("trees:\n  T:\n    Sequence: {}\n    Fallback: {}\n", 3, "exactly one root node"),
        ("tres: {}\n", 1, "unknown key 'tres'"),
        ("trees:\n  T:\n    Sequence:\n      children: AlwaysSuccess\n", 4, "must be a list"),
        ("trees:\n  T:\n    Sequence:\n      name: [a, b]\n", 4, "single value"),
    ],
)
def test_malformed_yaml_is_reported_at_its_line(text: str, line: int, words: str) -> None:
    with pytest.raises(TreeFileError) as info:
        parse_document(text, Path("bad.yaml"))
    assert str(info.value).startswith(f"bad.yaml:{line}: ")
    assert words in str(info.value)


def test_xml_and_yaml_convert_losslessly_both_ways(repo_root: Path, shared_dir: Path) -> None:
    sources = [repo_root / "trees/pick_and_place.xml", *btcpp_files(shared_dir)]
    for path in sources:
        original = read_document(path)
        as_yaml = parse_document(format_document(original, "yaml"), fmt="yaml")
        back = parse_document(format_document(as_yaml, "xml"), fmt="xml")
        assert as_yaml == original, path
        assert back == original, path


def test_the_yaml_twin_is_the_same_tree_as_the_xml(repo_root: Path) -> None:
    assert read_document(repo_root / "trees/pick_and_place.yaml") == read_document(
        repo_root / "trees/pick_and_place.xml"
    )


def test_yaml_values_keep_their_text() -> None:
    doc = parse_document("trees:\n  T:\n    Sleep: {msec: 0100, name: yes}\n", fmt="yaml")
    assert doc.trees["T"].root.attributes == {"msec": "0100", "name": "true"}  # type: ignore[union-attr]


def test_main_tree_selection() -> None:
    from dream_bt.testing import library_from_source

    two = '<root BTCPP_format="4"><BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>'
    two += '<BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree></root>'
    library = library_from_source(two)
    with pytest.raises(TreeFileError, match="several trees"):
        library.main_tree_id()
    assert library.main_tree_id("B") == "B"
    with pytest.raises(TreeFileError, match="tree 'C' is not defined"):
        library.main_tree_id("C")
