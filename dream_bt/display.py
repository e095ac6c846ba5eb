"""Show trees: as text for a terminal, or as graphviz drawings (DOT, SVG, PNG), ports included.

Drawing works from the tree files alone (no node needs to run), so trees whose leaves are only described
by a palette draw as well as dream-bt's own. Subtrees are expanded in place, or collapsed to one node with
each called tree drawn on its own. The same text renderer draws the live view with statuses.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import pydot

from dream_bt.registry import NodeRegistry
from dream_bt.treemodel import SPECIAL_ATTRIBUTES, NodeSpec, TreeLibrary

STATUS_MARKS = {"RUNNING": "*", "SUCCESS": "✓", "FAILURE": "✕", "IDLE": "-"}
_COLOURS = {"RUNNING": "#f5c542", "SUCCESS": "#7bc96f", "FAILURE": "#e4605e", "IDLE": "#ffffff"}
_SHAPES = {
    "Control": ("box", "rounded,filled"),
    "Decorator": ("hexagon", "filled"),
    "Action": ("box", "filled"),
    "Condition": ("ellipse", "filled"),
    "SubTree": ("folder", "filled"),
}


class DisplayError(RuntimeError):
    """A drawing could not be made (graphviz missing, an unwritable file)."""


def child_path(parent: str, name: str, seen: dict[str, int]) -> str:
    """The path of a child named ``name`` (siblings of the same name get ``[1]``, ``[2]``...)."""
    count = seen.get(name, 0)
    seen[name] = count + 1
    return f"{parent}/{name}" if not count else f"{parent}/{name}[{count}]"


@dataclass
class _Item:
    spec: NodeSpec
    path: str
    category: str
    children: list[_Item]
    collapsed_tree: str | None = None


def _label(spec: NodeSpec) -> tuple[str, list[str]]:
    """The node's title and its 'port=value' lines."""
    title = f"SubTree {spec.attributes.get('ID', '?')}" if spec.id == "SubTree" else spec.id
    name = spec.attributes.get("name")
    if name and name != spec.id:
        title += f' "{name}"'
    ports = [
        f"{k}={v}"
        for k, v in spec.attributes.items()
        if (k not in SPECIAL_ATTRIBUTES or (k.startswith("_") and k not in ("_uid", "_fullpath")))
        and k != "ID"
        and k != "name"
    ]
    return title, ports


class TreeView:
    """The drawable structure of one tree of a library.

    Args:
        library: the trees.
        registry: node categories (unknown nodes draw as actions).
        tree_id: the tree to draw (the main tree by default).
        expand_subtrees: draw called trees in place (True) or as one node each (False).
    """

    def __init__(
        self,
        library: TreeLibrary,
        registry: NodeRegistry,
        tree_id: str | None = None,
        expand_subtrees: bool = True,
    ) -> None:
        self.library = library
        self.registry = registry
        self.tree_id = library.main_tree_id(tree_id)
        self.expand = expand_subtrees
        self.called: list[str] = []
        self.root = self._item(self._root_spec(self.tree_id), self.tree_id, [self.tree_id], {})

    def _root_spec(self, tree_id: str) -> NodeSpec:
        root = self.library.trees[tree_id].root
        assert root is not None
        return root

    def _category(self, spec: NodeSpec) -> str:
        if spec.id == "SubTree":
            return "SubTree"
        node_type = self.registry.get(spec.id)
        return node_type.category if node_type is not None else "Action"

    def _item(self, spec: NodeSpec, parent: str, stack: list[str], seen: dict[str, int]) -> _Item:
        path = child_path(parent, spec.name if spec.id != "SubTree" else _subtree_name(spec), seen)
        item = _Item(spec, path, self._category(spec), [])
        if spec.id == "SubTree":
            target = spec.attributes.get("ID", "")
            if target in self.library.trees and target not in stack:
                if self.expand:
                    item.children = [self._item(self._root_spec(target), path, [*stack, target], {})]
                else:
                    item.collapsed_tree = target
                    if target not in self.called:
                        self.called.append(target)
            return item
        names: dict[str, int] = {}
        item.children = [self._item(child, path, stack, names) for child in spec.children]
        return item

    def collapsed_views(self) -> list[TreeView]:
        """With subtrees collapsed: one view per called tree, each drawn on its own."""
        views: list[TreeView] = []
        pending = list(self.called)
        done = {self.tree_id}
        while pending:
            tree_id = pending.pop(0)
            if tree_id in done:
                continue
            done.add(tree_id)
            view = TreeView(self.library, self.registry, tree_id, expand_subtrees=False)
            views.append(view)
            pending.extend(t for t in view.called if t not in done)
        return views

    # ----------------------------------------------------------------- text
    def text(
        self,
        statuses: Mapping[str, str] | None = None,
        feedback: Mapping[str, str] | None = None,
        show_ports: bool = True,
    ) -> str:
        """The tree as indented text; with ``statuses`` (by path) each node gets a mark."""
        out = self._tree_text(statuses, feedback, show_ports)
        if not self.expand and statuses is None:
            for view in self.collapsed_views():
                out += "\n\n" + view._tree_text(None, None, show_ports)
        return out

    def _tree_text(
        self, statuses: Mapping[str, str] | None, feedback: Mapping[str, str] | None, show_ports: bool
    ) -> str:
        lines = [self.tree_id]
        self._text(self.root, "", True, lines, statuses, feedback, show_ports)
        return "\n".join(lines)

    def _text(
        self,
        item: _Item,
        prefix: str,
        last: bool,
        lines: list[str],
        statuses: Mapping[str, str] | None,
        feedback: Mapping[str, str] | None,
        show_ports: bool,
    ) -> None:
        title, ports = _label(item.spec)
        mark = ""
        if statuses is not None:
            status = statuses.get(item.path, "IDLE")
            mark = f"[{STATUS_MARKS.get(status, '?')}] "
        line = f"{prefix}{'└── ' if last else '├── '}{mark}{title}"
        if show_ports and ports:
            line += "  " + " ".join(ports)
        if feedback and feedback.get(item.path):
            line += f"  -- {feedback[item.path]}"
        lines.append(line)
        child_prefix = prefix + ("    " if last else "│   ")
        for index, child in enumerate(item.children):
            self._text(child, child_prefix, index == len(item.children) - 1, lines, statuses, feedback, show_ports)

    # ----------------------------------------------------------------- graphviz
    def dot(self, statuses: Mapping[str, str] | None = None) -> pydot.Dot:
        """The tree as a pydot graph (top to bottom)."""
        graph = pydot.Dot(graph_type="digraph", rankdir="TB", fontname="Helvetica")
        graph.set_node_defaults(fontname="Helvetica", fontsize="11")
        graph.set_edge_defaults(arrowhead="none")
        self._add_view(graph, self, statuses, cluster=not self.expand)
        if not self.expand:
            for view in self.collapsed_views():
                self._add_view(graph, view, None, cluster=True)
        return graph

    def _add_view(self, graph: pydot.Dot, view: TreeView, statuses: Mapping[str, str] | None, cluster: bool) -> None:
        target: pydot.Dot | pydot.Cluster = graph
        if cluster:
            target = pydot.Cluster(re.sub(r"\W", "_", view.tree_id), label=view.tree_id, style="dashed")
            graph.add_subgraph(target)  # type: ignore[arg-type]
        else:
            graph.set_graph_defaults(label=view.tree_id, labelloc="t")

        def add(item: _Item) -> None:
            title, ports = _label(item.spec)
            shape, style = _SHAPES.get(item.category, ("box", "filled"))
            colour = _COLOURS.get(statuses.get(item.path, "IDLE"), "#ffffff") if statuses else "#ffffff"
            if item.category == "Control":
                colour = colour if statuses else "#dde8f7"
            label = '"' + "\\n".join([_escape(title), *(_escape(p) for p in ports)]) + '"'
            target.add_node(pydot.Node(_dot_id(item.path), label=label, shape=shape, style=style, fillcolor=colour))
            for child in item.children:
                add(child)
                target.add_edge(pydot.Edge(_dot_id(item.path), _dot_id(child.path)))

        add(view.root)


def top_level_views(library: TreeLibrary, registry: NodeRegistry, expand_subtrees: bool = True) -> list[TreeView]:
    """Views of a library with no designated main tree: every tree that no other tree calls."""
    called = {
        node.attributes.get("ID")
        for tree in library.trees.values()
        if tree.root is not None
        for node in tree.root.walk()
        if node.id == "SubTree"
    }
    roots = [tree_id for tree_id in library.trees if tree_id not in called] or list(library.trees)
    return [TreeView(library, registry, tree_id, expand_subtrees) for tree_id in roots]


def combined_dot(views: list[TreeView]) -> pydot.Dot:
    """Several trees in one drawing, each in a frame of its own."""
    graph = pydot.Dot(graph_type="digraph", rankdir="TB", fontname="Helvetica")
    graph.set_node_defaults(fontname="Helvetica", fontsize="11")
    graph.set_edge_defaults(arrowhead="none")
    drawn: set[str] = set()
    for view in views:
        for part in [view, *([] if view.expand else view.collapsed_views())]:
            if part.tree_id not in drawn:
                drawn.add(part.tree_id)
                part._add_view(graph, part, None, cluster=True)
    return graph


def _subtree_name(spec: NodeSpec) -> str:
    return spec.attributes.get("name") or spec.attributes.get("ID", "SubTree")


def _dot_id(path: str) -> str:
    return '"' + path.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


def render(graph: pydot.Dot, output: Path, fmt: str) -> None:
    """Write the graph as ``dot``, ``svg`` or ``png`` (the latter two need graphviz's ``dot``).

    Raises:
        DisplayError: graphviz is missing, or the file cannot be written.
    """
    source = graph.to_string()
    if fmt == "dot":
        data = source.encode("utf-8")
    else:
        dot = shutil.which("dot")
        if dot is None:
            raise DisplayError(
                f"drawing {fmt.upper()} needs graphviz's 'dot' program; install graphviz "
                "(apt-get install graphviz), or write --format dot"
            )
        result = subprocess.run([dot, f"-T{fmt}"], input=source.encode("utf-8"), capture_output=True, check=False)
        if result.returncode != 0:
            raise DisplayError(f"graphviz failed: {result.stderr.decode(errors='replace').strip()}")
        data = result.stdout
    try:
        tmp = output.with_name(output.name + ".tmp")
        tmp.write_bytes(data)
        tmp.replace(output)
    except OSError as exc:
        raise DisplayError(f"cannot write {output}: {exc.strerror}") from None
