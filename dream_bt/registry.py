"""The node registry: every node type a tree may use, with its category and typed ports, in one place.

Built-in nodes come from :mod:`dream_bt.nodes`; other packages add theirs through the entry-point group
``dream_bt.nodes`` (dream-bt's own skill leaves register from ``skills.nodes``). A node type is either
*implemented* (a class to instantiate) or only *declared* (its ports are known, so trees validate and render,
but it cannot run: skill leaves whose behaviour is not built yet, and placeholders for other projects' nodes
described by a palette or a file's ``TreeNodesModel``).
"""

from __future__ import annotations

import difflib
import functools
import importlib.metadata
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace

from dream_bt.nodes import BUILTIN_NODES
from dream_bt.nodes.base import BTNode
from dream_bt.ports import type_name
from dream_bt.treemodel import NodeModel, PortModel
from dream_bt.xml_format import model_to_xml_lines

ENTRY_POINT_GROUP = "dream_bt.nodes"
_CHILDREN = {"Action": (0, 0), "Condition": (0, 0), "Control": (1, None), "Decorator": (1, 1), "SubTree": (1, 1)}


@dataclass(frozen=True)
class NodeType:
    """A registered node type.

    Args:
        model: the id, category, ports and description.
        cls: the class that implements it, or ``None`` when it is only declared.
        origin: where it came from (``builtin``, ``skills``, ``palette FILE``...).
        unavailable: for a declared type, why it cannot run.
    """

    model: NodeModel
    cls: type[BTNode] | None = None
    origin: str = "builtin"
    unavailable: str = ""
    min_children: int = 0
    max_children: int | None = 0

    @property
    def id(self) -> str:
        """The node type's id."""
        return self.model.id

    @property
    def category(self) -> str:
        """Action, Condition, Control, Decorator or SubTree."""
        return self.model.category

    @property
    def implemented(self) -> bool:
        """Whether the type can be instantiated and ticked."""
        return self.cls is not None


def model_from_class(cls: type[BTNode], description: str | None = None) -> NodeModel:
    """The palette model of a node class, from its py_trees port declarations and docstring.

    An input port named in ``INOUT_PORTS`` is an ``inout`` port (BT.CPP's ``BidirectionalPort``): the node reads
    it and writes it back.
    """
    ports: dict[str, PortModel] = {}
    for direction, declared in (("input", cls.INPUT_PORTS), ("output", cls.OUTPUT_PORTS)):
        for name, info in declared.items():
            default = None
            if info.has_default:
                value = info.default_value
                default = ("true" if value else "false") if isinstance(value, bool) else str(value)
            ports[name] = PortModel(
                name=name,
                direction="inout" if name in cls.INOUT_PORTS else direction,
                type_name=type_name(info.data_type),
                default=default,
                description=info.description,
                required=info.required and not info.has_default,
            )
    doc = description if description is not None else (cls.__doc__ or "").strip().split("\n\n")[0]
    return NodeModel(cls.BT_ID, cls.BT_CATEGORY, ports, " ".join(doc.split()))


class NodeRegistry:
    """Node types by id."""

    def __init__(self) -> None:
        self._types: dict[str, NodeType] = {}

    def register(self, cls: type[BTNode], *, origin: str = "builtin", node_id: str | None = None) -> None:
        """Register an implemented node class under its ``BT_ID`` (or ``node_id``).

        A type that was only declared (its ports known, no behaviour yet) is replaced by the implementation.

        Raises:
            ValueError: when another class already implements that id.
        """
        model = model_from_class(cls)
        if node_id is not None:
            model = replace(model, id=node_id)
        existing = self._types.get(model.id)
        if existing is not None and existing.cls is not None and existing.cls is not cls:
            raise ValueError(f"node type '{model.id}' is registered twice ({existing.origin} and {origin})")
        self._types[model.id] = NodeType(model, cls, origin, "", cls.MIN_CHILDREN, cls.MAX_CHILDREN)

    def declare(self, model: NodeModel, *, origin: str, unavailable: str) -> None:
        """Declare a node type by its model only: it validates and renders, but cannot run."""
        low, high = _CHILDREN.get(model.category, (0, None))
        self._types[model.id] = NodeType(model, None, origin, unavailable, low, high)

    def with_placeholders(self, models: Iterable[NodeModel], origin: str) -> NodeRegistry:
        """A copy of this registry where models not registered here become placeholders."""
        out = self.copy()
        for model in models:
            if model.category == "SubTree" or model.id in out._types:
                continue
            out.declare(model, origin=origin, unavailable=f"it is only described by {origin}")
        return out

    def copy(self) -> NodeRegistry:
        """An independent copy."""
        out = NodeRegistry()
        out._types = dict(self._types)
        return out

    def get(self, node_id: str) -> NodeType | None:
        """The type with this id, or ``None``."""
        return self._types.get(node_id)

    def __contains__(self, node_id: object) -> bool:
        return node_id in self._types

    def __iter__(self) -> Iterator[NodeType]:
        return iter(self._types.values())

    def ids(self) -> list[str]:
        """Every registered id, sorted."""
        return sorted(self._types)

    def closest(self, node_id: str, count: int = 3) -> list[str]:
        """The registered ids nearest to a misspelt one."""
        by_lower = {i.lower(): i for i in self._types}
        matches = difflib.get_close_matches(node_id.lower(), list(by_lower), n=count, cutoff=0.6)
        return [by_lower[m] for m in matches]

    def palette_xml(self, include_builtin: bool = True) -> str:
        """A Groot2-compatible ``<TreeNodesModel>`` document of the registered types."""
        lines = ['<?xml version="1.0" encoding="UTF-8"?>', '<root BTCPP_format="4">', "  <TreeNodesModel>"]
        for node_type in sorted(self._types.values(), key=lambda t: (t.category, t.id)):
            if node_type.origin == "builtin" and not include_builtin:
                continue
            if node_type.id == "SubTree":
                continue
            lines.extend(model_to_xml_lines(node_type.model, indent=2))
        lines += ["  </TreeNodesModel>", "</root>"]
        return "\n".join(lines) + "\n"


@functools.lru_cache(maxsize=1)
def _base_registry() -> NodeRegistry:
    registry = NodeRegistry()
    for cls in BUILTIN_NODES:
        registry.register(cls)
    for entry_point in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:
            register = entry_point.load()
            register(registry)
        except Exception as exc:  # a broken plugin must not take the whole executive down
            print(f"dream-bt: node plugin '{entry_point.name}' failed to load: {exc}", file=sys.stderr)
    return registry


def default_registry() -> NodeRegistry:
    """The built-in nodes plus every installed plugin's nodes (a fresh copy each call)."""
    return _base_registry().copy()
