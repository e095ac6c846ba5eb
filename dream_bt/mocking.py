"""Substitution rules: replace nodes by scripted leaves before a tree is built (``--mock RULES``).

A rule file is YAML (or JSON), read as every file a user writes (:mod:`dream_bt.userfile`: line numbers,
no anchors or aliases), a list of rules (or ``{rules: [...]}``); the first rule that matches a node
replaces it::

    - {name: "pickup", with: ScriptedStatus, pattern: "FFS"}   # fails twice, then succeeds
    - {type: "Navigate", with: AlwaysSuccess}
    - {type: "Explore*", with: AlwaysFailure}                  # glob patterns

``name`` matches the node's name attribute (or its type when it has none), ``type`` its node type (for a
``<SubTree>`` also the ID of the tree it calls). The replacement keeps the node's name and its precondition
and postcondition attributes; its ports and children go. This is BehaviorTree.CPP's substitution rules and
py_trees' StatusQueue for dream-bt.
"""

from __future__ import annotations

import copy
import fnmatch
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from dream_bt.errors import SourceLocation, TreeFileError
from dream_bt.nodes.scripted_status import check_pattern
from dream_bt.treemodel import POSTCONDITION_ATTRIBUTES, PRECONDITION_ATTRIBUTES, NodeSpec, TreeLibrary
from dream_bt.userfile import UserFileError, load_yaml_file, node_line, node_value

REPLACEMENTS = ("ScriptedStatus", "AlwaysSuccess", "AlwaysFailure")


@dataclass(frozen=True)
class MockRule:
    """Replace nodes whose name and type match the globs (``None`` matches anything)."""

    name: str | None
    type: str | None
    replacement: str
    pattern: str | None = None

    def matches(self, node: NodeSpec) -> bool:
        """Whether this rule applies to the node."""
        if self.name is not None and not fnmatch.fnmatchcase(node.name, self.name):
            return False
        if self.type is not None:
            types = [node.id] + ([node.attributes.get("ID", "")] if node.id == "SubTree" else [])
            if not any(fnmatch.fnmatchcase(t, self.type) for t in types):
                return False
        return True


def load_mock_rules(path: Path) -> list[MockRule]:
    """Read a rule file (YAML, or JSON, which is YAML's flow style) with :mod:`dream_bt.userfile`.

    Raises:
        TreeFileError: the file is missing, hostile or malformed, or a rule is wrong, at the rule's line.
    """
    try:
        root = load_yaml_file(path, "mock rule file")
        data = None if root is None else node_value(root, path)
    except UserFileError as exc:
        raise TreeFileError(exc.message, SourceLocation(path, exc.line)) from None
    return parse_mock_rules(data, path, _rule_lines(root))


def _rule_lines(root: yaml.Node | None) -> list[int]:
    """The line of each rule: the items of the top list, or of the list under ``rules:``."""
    if isinstance(root, yaml.MappingNode):
        for key, value in root.value:
            if isinstance(key, yaml.ScalarNode) and key.value == "rules":
                root = value
    if isinstance(root, yaml.SequenceNode):
        return [node_line(item) for item in root.value]
    return [node_line(root)] if root is not None else []


def parse_mock_rules(data: Any, path: Path | None = None, lines: Sequence[int] = ()) -> list[MockRule]:
    """Rules from already-parsed data (a list of mappings, or ``{rules: [...]}``).

    Args:
        data: the rules.
        path: the file they came from, for the messages.
        lines: the line of each rule in that file (the whole list's line for a list that is not one).

    Raises:
        TreeFileError: a rule that is not one, at its line where known.
    """
    if isinstance(data, list) and all(isinstance(r, MockRule) for r in data):
        return list(data)

    def at(index: int) -> SourceLocation:
        return SourceLocation(path, lines[index] if index < len(lines) else (lines[0] if lines else None))

    if isinstance(data, Mapping) and "rules" in data:
        data = data["rules"]
    if not isinstance(data, list):
        raise TreeFileError("mock rules must be a list of {name|type: GLOB, with: NODE, pattern: ...}", at(0))
    rules: list[MockRule] = []
    for index, item in enumerate(data):
        rules.append(_parse_rule(item, f"rule {index + 1}", at(index)))
    return rules


def _parse_rule(item: Any, where: str, location: SourceLocation) -> MockRule:
    if not isinstance(item, Mapping):
        raise TreeFileError(f"{where} must be a mapping", location)
    unknown = set(item) - {"name", "type", "with", "pattern"}
    if unknown:
        raise TreeFileError(f"{where}: unknown key(s) {', '.join(sorted(map(str, unknown)))}", location)
    if "name" not in item and "type" not in item:
        raise TreeFileError(f"{where} needs a name or a type glob to match", location)
    replacement = str(item.get("with", "ScriptedStatus"))
    if replacement not in REPLACEMENTS:
        raise TreeFileError(f"{where}: 'with' must be one of {', '.join(REPLACEMENTS)}", location)
    pattern = item.get("pattern")
    if replacement == "ScriptedStatus":
        if pattern is None:
            raise TreeFileError(f"{where}: ScriptedStatus needs a pattern of S, F and R", location)
        try:
            pattern = check_pattern(str(pattern))
        except ValueError as exc:
            raise TreeFileError(f"{where}: {exc}", location) from None
    elif pattern is not None:
        raise TreeFileError(f"{where}: only ScriptedStatus takes a pattern", location)
    name = item.get("name")
    node_type = item.get("type")
    return MockRule(
        None if name is None else str(name),
        None if node_type is None else str(node_type),
        replacement,
        pattern,
    )


def apply_mock_rules(library: TreeLibrary, rules: list[MockRule]) -> TreeLibrary:
    """A copy of the library with every matching node replaced."""
    out = copy.deepcopy(library)
    for tree in out.trees.values():
        if tree.root is not None:
            tree.root = _replace(tree.root, rules)
    return out


def _replace(node: NodeSpec, rules: list[MockRule]) -> NodeSpec:
    for rule in rules:
        if rule.matches(node):
            keep = ("name", *PRECONDITION_ATTRIBUTES, *POSTCONDITION_ATTRIBUTES)
            attributes = {k: v for k, v in node.attributes.items() if k in keep}
            attributes.setdefault("name", node.name if node.id != "SubTree" else node.attributes.get("ID", node.id))
            if rule.replacement == "ScriptedStatus":
                attributes["pattern"] = rule.pattern or "S"
            return NodeSpec(rule.replacement, attributes, [], node.location)
    node.children = [_replace(child, rules) for child in node.children]
    return node
