"""Build a validated tree library into py_trees behaviours, ready to tick.

The builder instantiates each node's registered class, resolves every ``{key}`` port to an absolute
py_trees blackboard key through its scope (see :mod:`dream_bt.blackboard`), converts literal ports to their
types once, parses precondition and postcondition scripts, and gives each ``<SubTree>`` its own scope.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.blackboard import Blackboard

from dream_bt.blackboard import Scope
from dream_bt.errors import MissingImplementationError, TreeFileError, TreeValidationError
from dream_bt.nodes.base import BTNode, NodeBinding, Status, TreeContext, is_status_completed, status_name
from dream_bt.nodes.subtree import SubTree
from dream_bt.ports import blackboard_key, literal_value, parse_text
from dream_bt.registry import NodeRegistry
from dream_bt.scripting import parse_script
from dream_bt.treemodel import POSTCONDITION_ATTRIBUTES, PRECONDITION_ATTRIBUTES, NodeSpec, TreeLibrary
from dream_bt.validate import validate_library


@dataclass
class BuiltTree:
    """A tree ready to tick: its root, all its nodes, its blackboard and its shared context."""

    tree_id: str
    root: BTNode
    scope: Scope
    context: TreeContext
    library: TreeLibrary
    nodes: list[BTNode] = field(default_factory=list)

    @property
    def behaviour_tree(self) -> py_trees.trees.BehaviourTree:
        """The py_trees tree around the root (for py_trees' setup, visitors and display)."""
        if not hasattr(self, "_behaviour_tree"):
            self._behaviour_tree = py_trees.trees.BehaviourTree(root=self.root)
        return self._behaviour_tree

    def setup(self, timeout: float = 15.0, **resources: Any) -> None:
        """Call every node's ``setup(**resources)`` (robot, memory, localizer, config...)."""
        self.behaviour_tree.setup(timeout=timeout, **resources)

    def tick(self) -> Status:
        """One pass from the root (BehaviorTree.CPP's ``tickExactlyOnce()``); INVALID means the root skipped.

        The pass is py_trees' :meth:`~py_trees.trees.BehaviourTree.tick`, so the tree's pre/post tick handlers
        and visitors (:attr:`behaviour_tree`) run and see every node the tick visits. As in BehaviorTree.CPP's
        ``Tree::tickRoot``, a root that completes is reset to IDLE afterwards (after the post tick handlers,
        which therefore still see the result), so the next tick starts the tree over.
        """
        self.behaviour_tree.tick()
        status = self.root.last_result
        if is_status_completed(status):
            self.root.reset_status()
        return status

    def halt(self) -> None:
        """Halt everything that runs: every running leaf's ``terminate(INVALID)`` is called."""
        self.root.halt_node()

    def node_statuses(self) -> dict[str, str]:
        """Each node's BehaviorTree.CPP status by path."""
        return {node.bt.path: status_name(node.status) for node in self.nodes}

    def blackboard(self) -> dict[str, Any]:
        """The root blackboard's entries."""
        return self.scope.entries()

    def dispose(self) -> None:
        """Remove this tree's entries from the process-wide py_trees blackboard."""
        self.scope.clear()


class _Builder:
    def __init__(self, library: TreeLibrary, registry: NodeRegistry, context: TreeContext) -> None:
        self.library = library
        self.registry = registry
        self.context = context
        self.nodes: list[BTNode] = []
        self.missing: dict[str, str] = {}

    def build(self, spec: NodeSpec, scope: Scope, parent_path: str, sibling_names: dict[str, int]) -> BTNode:
        name = spec.name
        seen = sibling_names.get(name, 0)
        sibling_names[name] = seen + 1
        path = f"{parent_path}/{name}" if not seen else f"{parent_path}/{name}[{seen}]"
        if spec.id == "SubTree":
            return self._build_subtree(spec, scope, path)
        node_type = self.registry.get(spec.id)
        if node_type is None or node_type.cls is None:
            reason = node_type.unavailable if node_type is not None else "it is not registered"
            self.missing.setdefault(spec.id, reason)
            return self._placeholder(spec, scope, path)
        names: dict[str, int] = {}
        children = [self.build(child, scope, path, names) for child in spec.children]
        cls = node_type.cls
        node: BTNode
        if node_type.category == "Control":
            node = cls(name=name, children=children)
        elif node_type.category == "Decorator":
            node = cls(name=name, child=children[0])
        else:
            node = cls(name=name)
        self._bind(node, spec, scope, path)
        self._setup_ports(node, spec, scope)
        return node

    def _build_subtree(self, spec: NodeSpec, scope: Scope, path: str) -> BTNode:
        tree_id = spec.attributes["ID"]
        tree = self.library.trees[tree_id]
        model = self.library.models.get(tree_id)
        remap: dict[str, str] = {}
        literals: dict[str, str] = {}
        autoremap = spec.attributes.get("_autoremap", "false").strip().lower() in ("true", "1")
        declared = dict(model.ports) if model is not None and model.category == "SubTree" else {}
        for key, text in spec.attributes.items():
            if key == "ID" or key.startswith("_") or key == "name":
                continue
            parent_key = blackboard_key(text)
            if parent_key is None:
                literals[key] = text
            else:
                remap[key] = key if parent_key == "=" else parent_key
        for port_name, port in declared.items():
            if port_name in remap or port_name in literals or port.default is None:
                continue
            default_key = blackboard_key(port.default)
            if default_key is not None:
                remap[port_name] = port_name if default_key == "=" else default_key
            else:
                literals[port_name] = port.default
        child_scope = scope.child(spec.attributes.get("name") or tree_id, remap, autoremap)
        for key, text in literals.items():
            # BehaviorTree.CPP types a literal SubTree port by its text ("3" an int, "2.5" a double).
            Blackboard.storage[child_scope.own_key(key)] = literal_value(text)
        assert tree.root is not None  # validated
        root = self.build(tree.root, child_scope, path, {})
        node = SubTree(name=spec.name if spec.attributes.get("name") else tree_id, child=root)
        self._bind(node, spec, scope, path)
        node.setup_ports({}, subtree_namespace=scope.namespace)
        return node

    def _placeholder(self, spec: NodeSpec, scope: Scope, path: str) -> BTNode:
        from dream_bt.nodes.actions import AlwaysFailure

        node = AlwaysFailure(name=spec.name)
        self._bind(node, spec, scope, path)
        node.setup_ports({}, subtree_namespace=scope.namespace)
        return node

    def _bind(self, node: BTNode, spec: NodeSpec, scope: Scope, path: str) -> None:
        pre = [(a, parse_script(spec.attributes[a])) for a in PRECONDITION_ATTRIBUTES if a in spec.attributes]
        post = {a: parse_script(spec.attributes[a]) for a in POSTCONDITION_ATTRIBUTES if a in spec.attributes}
        node.bt = NodeBinding(path, scope, self.context, spec, pre, post)
        self.nodes.append(node)

    def _setup_ports(self, node: BTNode, spec: NodeSpec, scope: Scope) -> None:
        remappings: dict[str, str] = {}
        declared = {**node.INPUT_PORTS, **node.OUTPUT_PORTS}
        for port, info in declared.items():
            if port in node.RAW_PORTS:
                continue
            text = spec.attributes.get(port)
            if text is None:
                default = info.default_value if info.has_default else None
                if isinstance(default, str) and blackboard_key(default) is not None:
                    text = default
                else:
                    continue
            key = blackboard_key(text)
            if key is not None:
                remappings[port] = scope.resolve(port if key == "=" else key)
                continue
            try:
                value = parse_text(text, info.data_type)
            except (ValueError, TypeError) as exc:
                raise TreeFileError(f"port '{port}' of {spec.id}: {exc}", spec.location) from None
            const_key = f"{scope.namespace.rstrip('/')}/_literals/{node.id.hex}/{port}"
            Blackboard.storage[const_key] = value
            remappings[port] = const_key
        node.setup_ports(remappings, subtree_namespace=scope.namespace)


def build_tree(
    library: TreeLibrary,
    registry: NodeRegistry,
    tree_id: str | None = None,
    *,
    context: TreeContext | None = None,
    validate: bool = True,
) -> BuiltTree:
    """Build one tree of the library (its main tree by default).

    Raises:
        TreeValidationError: when validation finds problems.
        TreeFileError: when the tree to build is not defined.
        MissingImplementationError: when the tree uses node types that are declared but cannot run.
    """
    if validate:
        errors = validate_library(library, registry)
        if errors:
            raise TreeValidationError(errors)
    chosen = library.main_tree_id(tree_id)
    context = context or TreeContext()
    builder = _Builder(library, registry, context)
    scope = Scope.new_root(chosen)
    spec = library.trees[chosen].root
    assert spec is not None
    root = builder.build(spec, scope, chosen, {})
    if builder.missing:
        scope.clear()
        ids = sorted(builder.missing)
        details = "; ".join(f"{i}: {builder.missing[i]}" for i in ids)
        raise MissingImplementationError(ids, f"the tree uses node types that cannot run here ({details})")
    return BuiltTree(chosen, root, scope, context, library, _preorder(root))


def _preorder(node: BTNode) -> list[BTNode]:
    out = [node]
    for child in node.children:
        out.extend(_preorder(child))  # type: ignore[arg-type]
    return out
