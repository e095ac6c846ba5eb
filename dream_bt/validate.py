"""Check a tree library against the node registry before anything runs.

Every problem is a :class:`~dream_bt.errors.TreeFileError` at the file and line it was written on:
unknown nodes (with the closest known names), unknown or missing ports, literals of the wrong type,
children counts, undefined or recursive subtrees, malformed blackboard references and scripts.
"""

from __future__ import annotations

from typing import Any

from dream_bt.errors import TreeFileError
from dream_bt.ports import blackboard_key, is_valid_key, parse_text
from dream_bt.registry import NodeRegistry, NodeType
from dream_bt.scripting import ScriptError, parse_script
from dream_bt.treemodel import (
    POSTCONDITION_ATTRIBUTES,
    PRECONDITION_ATTRIBUTES,
    SPECIAL_ATTRIBUTES,
    NodeSpec,
    TreeLibrary,
)

#: Palette type names (C++ spellings included) that dream-bt can check literals against.
PALETTE_TYPES: dict[str, Any] = {
    "int": int,
    "unsigned": int,
    "unsigned int": int,
    "long": int,
    "int64_t": int,
    "uint64_t": int,
    "int32_t": int,
    "uint32_t": int,
    "size_t": int,
    "double": float,
    "float": float,
    "bool": bool,
    "std::string": str,
    "string": str,
    "str": str,
}

#: Ports whose literal text is a script, checked for syntax.
SCRIPT_PORTS = {("Script", "code"), ("ScriptCondition", "code"), ("Precondition", "if")}


def validate_library(library: TreeLibrary, registry: NodeRegistry) -> list[TreeFileError]:
    """Every problem in every tree of the library, in file order."""
    errors: list[TreeFileError] = []
    for tree in library.trees.values():
        if tree.root is None:
            errors.append(TreeFileError(f"tree '{tree.id}' has no root node", tree.location))
            continue
        for node in tree.root.walk():
            errors.extend(_check_node(node, library, registry))
    errors.extend(_check_subtree_cycles(library))
    return errors


def _check_node(node: NodeSpec, library: TreeLibrary, registry: NodeRegistry) -> list[TreeFileError]:
    errors: list[TreeFileError] = []

    def err(message: str) -> None:
        errors.append(TreeFileError(message, node.location))

    for attribute in (*PRECONDITION_ATTRIBUTES, *POSTCONDITION_ATTRIBUTES):
        if attribute in node.attributes:
            _check_script(node.attributes[attribute], f"{attribute} of {node.id}", err)

    if node.id == "SubTree":
        _check_subtree_call(node, library, err)
        return errors
    node_type = registry.get(node.id)
    if node_type is None:
        hint = registry.closest(node.id)
        if node.id in library.trees:
            err(f"'{node.id}' is a tree, not a node type; call it with <SubTree ID=\"{node.id}\"/>")
        elif hint:
            err(f"unknown node type '{node.id}'; did you mean {' or '.join(repr(h) for h in hint)}?")
        else:
            err(
                f"unknown node type '{node.id}'; register it, or describe it in a <TreeNodesModel> "
                "or a palette given with --nodes"
            )
        return errors
    _check_children(node, node_type, err)
    _check_ports(node, node_type, err)
    return errors


def _check_children(node: NodeSpec, node_type: NodeType, err: Any) -> None:
    count = len(node.children)
    low, high = node_type.min_children, node_type.max_children
    kind = node_type.category.lower()
    if high == 0 and count:
        err(f"{node.id} is a{'n' if kind[0] in 'aeiou' else ''} {kind} and takes no children, but has {count}")
    elif low == high == 1 and count != 1:
        err(f"decorator {node.id} must have exactly one child, but has {count}")
    elif count < low:
        err(f"{node.id} needs at least {low} children, but has {count}")
    elif high is not None and count > high:
        err(f"{node.id} takes at most {high} children, but has {count}")


def _check_ports(node: NodeSpec, node_type: NodeType, err: Any) -> None:
    ports = node_type.model.ports
    for attribute, text in node.attributes.items():
        if attribute in SPECIAL_ATTRIBUTES:
            continue
        if attribute not in ports:
            if attribute.startswith("_"):
                err(f"unknown attribute '{attribute}' on {node.id}")
                continue
            known = ", ".join(sorted(ports)) or "none"
            err(f"'{attribute}' is not a port of {node.id} (its ports: {known})")
            continue
        port = ports[attribute]
        key = blackboard_key(text)
        if key is not None:
            if key == "=" or not is_valid_key(key):
                err(f"port '{attribute}' of {node.id}: '{text}' is not a valid blackboard reference")
            continue
        if "{" in text and "}" in text and node_type.cls is not None and attribute not in node_type.cls.RAW_PORTS:
            err(f"port '{attribute}' of {node.id}: '{text}' mixes text and a {{key}} reference; write one or the other")
            continue
        if port.direction == "output":
            err(f"output port '{attribute}' of {node.id} must name a blackboard entry as {{key}}, not '{text}'")
            continue
        if (node.id, attribute) in SCRIPT_PORTS:
            _check_script(text, f"port '{attribute}' of {node.id}", err)
            continue
        data_type = _port_type(node_type, attribute)
        if data_type is not None:
            try:
                parse_text(text, data_type)
            except (ValueError, TypeError) as exc:
                err(f"port '{attribute}' of {node.id}: {exc}")
    for name, port in ports.items():
        if port.required and name not in node.attributes:
            err(f"{node.id} needs its port '{name}' ({port.description or port.type_name or 'no description'})")


def _port_type(node_type: NodeType, port: str) -> Any:
    if node_type.cls is not None:
        declared = {**node_type.cls.INPUT_PORTS, **node_type.cls.OUTPUT_PORTS}
        if port in node_type.cls.RAW_PORTS:
            return None
        return declared[port].data_type if port in declared else None
    type_name = node_type.model.ports[port].type_name
    return PALETTE_TYPES.get(type_name.strip()) if type_name else None


def _check_script(source: str, what: str, err: Any) -> None:
    try:
        parse_script(source)
    except ScriptError as exc:
        where = f" at character {exc.position + 1}" if exc.position is not None else ""
        err(f"{what}: script '{source.strip()}' does not parse{where}: {exc.message}")


def _check_subtree_call(node: NodeSpec, library: TreeLibrary, err: Any) -> None:
    tree_id = node.attributes.get("ID", "")
    if tree_id not in library.trees:
        known = ", ".join(sorted(library.trees)) or "none"
        err(f'<SubTree ID="{tree_id}"> calls a tree that is not defined (defined trees: {known})')
    if node.children:
        err(f'<SubTree ID="{tree_id}"> takes no child nodes; its tree is defined by <BehaviorTree ID="{tree_id}">')
    autoremap = node.attributes.get("_autoremap")
    if autoremap is not None and autoremap.strip().lower() not in ("true", "false", "1", "0"):
        err(f"_autoremap of <SubTree ID=\"{tree_id}\"> must be true or false, not '{autoremap}'")
    for attribute, text in node.attributes.items():
        if attribute in ("ID", "_autoremap") or attribute in SPECIAL_ATTRIBUTES:
            continue
        if attribute.startswith("_"):
            err(f"unknown attribute '{attribute}' on <SubTree ID=\"{tree_id}\">")
            continue
        key = blackboard_key(text)
        if key is not None and not is_valid_key(key):
            err(f"remapping {attribute}='{text}' of <SubTree ID=\"{tree_id}\"> is not a valid blackboard reference")


def _check_subtree_cycles(library: TreeLibrary) -> list[TreeFileError]:
    calls: dict[str, list[NodeSpec]] = {}
    for tree in library.trees.values():
        if tree.root is not None:
            calls[tree.id] = [n for n in tree.root.walk() if n.id == "SubTree"]
    errors: list[TreeFileError] = []
    reported: set[str] = set()

    def visit(tree_id: str, stack: list[str]) -> None:
        for call in calls.get(tree_id, []):
            target = call.attributes.get("ID", "")
            if target in stack:
                cycle = " -> ".join([*stack[stack.index(target) :], target])
                if cycle not in reported:
                    reported.add(cycle)
                    errors.append(TreeFileError(f"recursive subtree: {cycle}", call.location))
                continue
            if target in calls:
                visit(target, [*stack, target])

    for tree_id in calls:
        visit(tree_id, [tree_id])
    return errors
