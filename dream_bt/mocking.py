"""Substitution rules: replace nodes by scripted leaves before a tree is built (``--mock RULES``).

A rule file is JSON or YAML, a list of rules (or ``{rules: [...]}``); the first rule that matches a node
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
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from dream_bt.errors import SourceLocation, TreeFileError
from dream_bt.nodes.scripted_status import check_pattern
from dream_bt.treemodel import POSTCONDITION_ATTRIBUTES, PRECONDITION_ATTRIBUTES, NodeSpec, TreeLibrary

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
    """Read a rule file (JSON or YAML).

    Raises:
        TreeFileError: the file is missing or malformed, at its line where known.
    """
    if not path.is_file():
        raise TreeFileError("no such mock rule file", SourceLocation(path, None))
    text = path.read_text(encoding="utf-8")
    try:
        data = json.loads(text) if path.suffix.lower() == ".json" else yaml.safe_load(text)
    except json.JSONDecodeError as exc:
        raise TreeFileError(f"malformed JSON: {exc.msg}", SourceLocation(path, exc.lineno)) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise TreeFileError(
            f"malformed YAML: {getattr(exc, 'problem', exc)}", SourceLocation(path, mark.line + 1 if mark else None)
        ) from None
    return parse_mock_rules(data, path)


def parse_mock_rules(data: Any, path: Path | None = None) -> list[MockRule]:
    """Rules from already-parsed data (a list of mappings, or ``{rules: [...]}``)."""
    if isinstance(data, list) and all(isinstance(r, MockRule) for r in data):
        return list(data)
    location = SourceLocation(path, None)
    if isinstance(data, Mapping) and "rules" in data:
        data = data["rules"]
    if not isinstance(data, list):
        raise TreeFileError("mock rules must be a list of {name|type: GLOB, with: NODE, pattern: ...}", location)
    rules: list[MockRule] = []
    for index, item in enumerate(data, start=1):
        where = f"rule {index}"
        if not isinstance(item, Mapping):
            raise TreeFileError(f"{where} must be a mapping", location)
        unknown = set(item) - {"name", "type", "with", "pattern"}
        if unknown:
            raise TreeFileError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}", location)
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
        rules.append(
            MockRule(
                None if name is None else str(name),
                None if node_type is None else str(node_type),
                replacement,
                pattern,
            )
        )
    return rules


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
