"""The YAML twin of the XML tree format: same trees, same model, a schema people can write by hand.

Schema (documented with examples in ``docs/tree-format.md``)::

    BTCPP_format: 4
    main_tree_to_execute: PickAndPlace        # optional
    include:                                  # optional; paths relative to this file
      - path: subtrees/acquire.yaml
    trees:
      PickAndPlace:                           # tree ID
        Sequence:                             # the root node: {NodeType: {attributes..., children: [...]}}
          name: main
          children:
            - Navigate: {target: "{pick_target}"}
            - AlwaysSuccess                   # a node with nothing to set may be a bare name
    nodes_model:                              # optional, the TreeNodesModel
      Navigate:
        category: Action
        description: ...
        ports:
          target: {direction: input, type: Target, default: ..., description: ...}

Every attribute value is a string in the model (YAML numbers and booleans are converted the way
BehaviorTree.CPP writes them). The text is read by :mod:`dream_bt.userfile`, as every file a user writes:
anchors and aliases are refused (they can expand without bound), and so is nesting deeper than 256 levels.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from dream_bt.errors import SourceLocation, TreeFileError
from dream_bt.treemodel import CATEGORIES, IncludeSpec, NodeModel, NodeSpec, PortModel, TreeDocument, TreeSpec
from dream_bt.userfile import UserFileError, compose_yaml

_TOP_KEYS = ("BTCPP_format", "main_tree_to_execute", "include", "trees", "nodes_model")


def read_yaml(text: str, path: Path | None = None) -> TreeDocument:
    """Read a YAML tree document.

    Raises:
        TreeFileError: malformed or hostile YAML, or a structure that is not the documented schema.
    """
    try:
        node = compose_yaml(text, path)
    except UserFileError as exc:  # hostile or malformed: the same message, as a tree file's error
        raise TreeFileError(exc.message, SourceLocation(path, exc.line)) from None
    reader = _Reader(path)
    if node is None:
        raise TreeFileError("the file is empty; expected a mapping with 'trees'", SourceLocation(path, 1))
    return reader.document(node)


class _Reader:
    def __init__(self, path: Path | None) -> None:
        self.path = path

    def loc(self, node: yaml.Node) -> SourceLocation:
        return SourceLocation(self.path, node.start_mark.line + 1)

    def fail(self, node: yaml.Node, message: str) -> TreeFileError:
        return TreeFileError(message, self.loc(node))

    def mapping(self, node: yaml.Node, what: str) -> list[tuple[yaml.Node, yaml.Node]]:
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, f"{what} must be a mapping")
        seen: set[str] = set()
        for key, _ in node.value:
            name = self.scalar(key, "a key")
            if name in seen:
                raise self.fail(key, f"key '{name}' appears twice in {what}")
            seen.add(name)
        return list(node.value)

    def scalar(self, node: yaml.Node, what: str) -> str:
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"{what} must be a single value, not a list or mapping")
        # Numbers keep the text as written ("1.50" stays "1.50"); booleans become BehaviorTree.CPP's spelling.
        if node.tag == "tag:yaml.org,2002:null":
            return ""
        if node.tag == "tag:yaml.org,2002:bool":
            return "true" if node.value.lower() in ("true", "yes", "on", "y") else "false"
        return str(node.value)

    def document(self, node: yaml.Node) -> TreeDocument:
        doc = TreeDocument(path=self.path)
        doc.format_version = None
        for key, value in self.mapping(node, "the document"):
            name = self.scalar(key, "a key")
            if name == "BTCPP_format":
                doc.format_version = self.scalar(value, "BTCPP_format")
                if doc.format_version != "4":
                    raise self.fail(value, f"BTCPP_format {doc.format_version} is not supported; expected 4")
            elif name == "main_tree_to_execute":
                doc.main_tree = self.scalar(value, "main_tree_to_execute")
            elif name == "include":
                if not isinstance(value, yaml.SequenceNode):
                    raise self.fail(value, "include must be a list of {path: ...}")
                for item in value.value:
                    doc.includes.append(self.include(item))
            elif name == "trees":
                for tree_key, tree_value in self.mapping(value, "trees"):
                    tree_id = self.scalar(tree_key, "a tree ID")
                    doc.trees[tree_id] = self.tree(tree_id, tree_key, tree_value)
            elif name == "nodes_model":
                for model_key, model_value in self.mapping(value, "nodes_model"):
                    model = self.model(self.scalar(model_key, "a node ID"), model_key, model_value)
                    doc.models[model.id] = model
            else:
                raise self.fail(key, f"unknown key '{name}'; expected one of {', '.join(_TOP_KEYS)}")
        return doc

    def include(self, node: yaml.Node) -> IncludeSpec:
        if isinstance(node, yaml.ScalarNode):
            return IncludeSpec(self.scalar(node, "an include"), None, self.loc(node))
        fields = {self.scalar(k, "a key"): v for k, v in self.mapping(node, "an include")}
        if "path" not in fields or set(fields) - {"path", "ros_pkg"}:
            raise self.fail(node, "an include is {path: FILE} (and optionally ros_pkg)")
        ros_pkg = self.scalar(fields["ros_pkg"], "ros_pkg") if "ros_pkg" in fields else None
        return IncludeSpec(self.scalar(fields["path"], "path"), ros_pkg, self.loc(node))

    def tree(self, tree_id: str, key: yaml.Node, node: yaml.Node) -> TreeSpec:
        items = self.mapping(node, f"tree '{tree_id}'")
        names = [self.scalar(k, "a key") for k, _ in items]
        if "root" in names:
            fields = dict(zip(names, (v for _, v in items), strict=True))
            if set(fields) - {"root", "attributes"}:
                raise self.fail(node, f"tree '{tree_id}' holds 'root' and optionally 'attributes', nothing else")
            attributes = {}
            if "attributes" in fields:
                attributes = {
                    self.scalar(k, "a key"): self.scalar(v, "an attribute")
                    for k, v in self.mapping(fields["attributes"], "attributes")
                }
            return TreeSpec(tree_id, self.node(fields["root"]), attributes, self.loc(key))
        if len(items) != 1:
            raise self.fail(node, f"tree '{tree_id}' must have exactly one root node, found {len(items)} keys")
        return TreeSpec(tree_id, self.node(node), {}, self.loc(key))

    def node(self, node: yaml.Node) -> NodeSpec:
        if isinstance(node, yaml.ScalarNode):
            return NodeSpec(self.scalar(node, "a node"), {}, [], self.loc(node))
        items = self.mapping(node, "a node")
        if len(items) != 1:
            raise self.fail(node, "a node is a mapping with one key, its type: {Sequence: {children: [...]}}")
        type_key, body = items[0]
        node_id = self.scalar(type_key, "a node type")
        attributes: dict[str, str] = {}
        children: list[NodeSpec] = []
        if not (isinstance(body, yaml.ScalarNode) and body.value in ("", "~", "null")):
            for key, value in self.mapping(body, f"node {node_id}"):
                name = self.scalar(key, "an attribute name")
                if name == "children":
                    if not isinstance(value, yaml.SequenceNode):
                        raise self.fail(value, f"children of {node_id} must be a list of nodes")
                    children = [self.node(child) for child in value.value]
                else:
                    attributes[name] = self.scalar(value, f"attribute '{name}' of {node_id}")
        return NodeSpec(node_id, attributes, children, self.loc(type_key))

    def model(self, model_id: str, key: yaml.Node, node: yaml.Node) -> NodeModel:
        fields = {self.scalar(k, "a key"): v for k, v in self.mapping(node, f"model {model_id}")}
        unknown = set(fields) - {"category", "description", "ports"}
        if unknown:
            raise self.fail(node, f"unknown key(s) {', '.join(sorted(unknown))} in model {model_id}")
        category = self.scalar(fields["category"], "category") if "category" in fields else "Action"
        if category not in CATEGORIES:
            raise self.fail(node, f"category '{category}' of {model_id}; expected one of {', '.join(CATEGORIES)}")
        ports: dict[str, PortModel] = {}
        if "ports" in fields:
            for port_key, port_value in self.mapping(fields["ports"], f"ports of {model_id}"):
                name = self.scalar(port_key, "a port name")
                spec = {self.scalar(k, "a key"): self.scalar(v, "a value") for k, v in self.mapping(port_value, name)}
                extra = set(spec) - {"direction", "type", "default", "description"}
                if extra:
                    raise self.fail(port_value, f"unknown key(s) {', '.join(sorted(extra))} in port {name}")
                direction = spec.get("direction", "input")
                if direction not in ("input", "output", "inout"):
                    raise self.fail(port_value, f"direction '{direction}' of port {name}; expected input/output/inout")
                ports[name] = PortModel(
                    name, direction, spec.get("type"), spec.get("default"), spec.get("description", "")
                )
        description = self.scalar(fields["description"], "description") if "description" in fields else ""
        return NodeModel(model_id, category, ports, description, self.loc(key))


def write_yaml(doc: TreeDocument) -> str:
    """Write a document in the YAML schema above."""
    out: dict[str, Any] = {"BTCPP_format": 4}
    if doc.main_tree:
        out["main_tree_to_execute"] = doc.main_tree
    if doc.includes:
        out["include"] = [
            {"path": inc.path, **({"ros_pkg": inc.ros_pkg} if inc.ros_pkg else {})} for inc in doc.includes
        ]
    trees: dict[str, Any] = {}
    for tree in doc.trees.values():
        root = _node_to_yaml(tree.root) if tree.root is not None else None
        trees[tree.id] = {"root": root, "attributes": dict(tree.attributes)} if tree.attributes else root
    out["trees"] = trees
    if doc.models:
        models: dict[str, Any] = {}
        for model in doc.models.values():
            entry: dict[str, Any] = {"category": model.category}
            if model.description:
                entry["description"] = model.description
            if model.ports:
                entry["ports"] = {}
                for port in model.ports.values():
                    spec: dict[str, str] = {"direction": port.direction}
                    if port.type_name:
                        spec["type"] = port.type_name
                    if port.default is not None:
                        spec["default"] = port.default
                    if port.description:
                        spec["description"] = port.description
                    entry["ports"][port.name] = spec
            models[model.id] = entry
        out["nodes_model"] = models
    return yaml.safe_dump(out, sort_keys=False, allow_unicode=True, width=120)


def _node_to_yaml(node: NodeSpec) -> Any:
    body: dict[str, Any] = dict(node.attributes)
    if node.children:
        body["children"] = [_node_to_yaml(child) for child in node.children]
    return {node.id: body}
