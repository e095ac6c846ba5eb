"""The format-neutral model of tree files: what both the XML and the YAML readers produce.

A :class:`TreeDocument` is one file as written (its trees, includes and node models). The loader merges a
document with its includes into a :class:`TreeLibrary`, which validation and building read. Equality of two
documents is what "converts losslessly" means: ``XML -> YAML -> XML`` gives an equal document.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from dream_bt.errors import SourceLocation

#: Node categories, as BehaviorTree.CPP and Groot2 name them.
CATEGORIES = ("Action", "Condition", "Control", "Decorator", "SubTree")

#: Attributes that every node accepts besides its ports (BehaviorTree.CPP v4).
PRECONDITION_ATTRIBUTES = ("_failureIf", "_successIf", "_skipIf", "_while")
POSTCONDITION_ATTRIBUTES = ("_onSuccess", "_onFailure", "_post", "_onHalted")
SPECIAL_ATTRIBUTES = ("name", "_description", "_uid", "_fullpath", *PRECONDITION_ATTRIBUTES, *POSTCONDITION_ATTRIBUTES)


@dataclass(eq=True)
class NodeSpec:
    """One node as written: its type, its attributes in file order, its children.

    Args:
        id: the node type (``Sequence``, ``Navigate``, ``SubTree``...).
        attributes: every attribute except the explicit form's ``ID`` (for ``SubTree`` the ``ID`` attribute,
            naming the tree to call, is kept).
        children: child nodes, in order.
        location: the file and line of the node's start tag (not part of equality).
    """

    id: str
    attributes: dict[str, str] = field(default_factory=dict)
    children: list[NodeSpec] = field(default_factory=list)
    location: SourceLocation = field(default_factory=SourceLocation, compare=False)

    @property
    def name(self) -> str:
        """The ``name`` attribute, or the node type when there is none (as BehaviorTree.CPP does)."""
        return self.attributes.get("name") or self.id

    def walk(self) -> list[NodeSpec]:
        """This node and all its descendants, depth first."""
        out = [self]
        for child in self.children:
            out.extend(child.walk())
        return out


@dataclass(eq=True)
class TreeSpec:
    """A ``<BehaviorTree ID=...>``: its id and its single root node."""

    id: str
    root: NodeSpec | None
    attributes: dict[str, str] = field(default_factory=dict)
    location: SourceLocation = field(default_factory=SourceLocation, compare=False)


@dataclass(frozen=True)
class PortModel:
    """A port as a palette declares it (``<input_port name type default>description</input_port>``)."""

    name: str
    direction: str = "input"  # "input" | "output" | "inout"
    type_name: str | None = None
    default: str | None = None
    description: str = ""
    required: bool = False


@dataclass(eq=True)
class NodeModel:
    """What a node type is: its category and ports. Read from a ``TreeNodesModel`` or from a registered class."""

    id: str
    category: str
    ports: dict[str, PortModel] = field(default_factory=dict)
    description: str = ""
    location: SourceLocation = field(default_factory=SourceLocation, compare=False)


@dataclass(eq=True)
class IncludeSpec:
    """An ``<include path=... ros_pkg=...>`` directive; ``path`` is relative to the including file."""

    path: str
    ros_pkg: str | None = None
    location: SourceLocation = field(default_factory=SourceLocation, compare=False)


@dataclass(eq=True)
class TreeDocument:
    """One tree file as written."""

    trees: dict[str, TreeSpec] = field(default_factory=dict)
    models: dict[str, NodeModel] = field(default_factory=dict)
    includes: list[IncludeSpec] = field(default_factory=list)
    main_tree: str | None = None
    format_version: str | None = field(default="4", compare=False)
    path: Path | None = field(default=None, compare=False)


@dataclass
class TreeLibrary:
    """A document merged with everything it includes: all trees and models known when building."""

    trees: dict[str, TreeSpec] = field(default_factory=dict)
    models: dict[str, NodeModel] = field(default_factory=dict)
    main_tree: str | None = None
    path: Path | None = None
    files: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def main_tree_id(self, tree_id: str | None = None) -> str:
        """The tree to run: ``tree_id`` if given, else ``main_tree_to_execute``, else the only tree.

        Raises:
            TreeFileError: when the tree is not defined or no tree is designated among several.
        """
        from dream_bt.errors import TreeFileError

        loc = SourceLocation(self.path, None)
        wanted = tree_id or self.main_tree
        if wanted is not None:
            if wanted not in self.trees:
                known = ", ".join(self.trees) or "none"
                raise TreeFileError(f"tree '{wanted}' is not defined (defined trees: {known})", loc)
            return wanted
        if len(self.trees) == 1:
            return next(iter(self.trees))
        if not self.trees:
            raise TreeFileError("the file defines no <BehaviorTree>", loc)
        raise TreeFileError(
            "the file defines several trees ("
            + ", ".join(self.trees)
            + ") and no main_tree_to_execute; name one with --tree-id",
            loc,
        )
