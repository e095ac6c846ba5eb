"""BehaviorTree.CPP v4 XML: read it into a :class:`~dream_bt.treemodel.TreeDocument` and write it back.

The reader is built on the standard library's expat parser, which reports the line of every tag, and it is
hardened against hostile files before expat sees them: DTDs (and so entity expansion) are refused, nesting,
attribute size, element count and file size are bounded. BehaviorTree.CPP accepts a raw ``&&`` inside
attribute values (tinyxml2 is lenient); a strict XML parser does not, so bare ampersands are escaped first.
"""

from __future__ import annotations

import re
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from dream_bt.errors import SourceLocation, TreeFileError
from dream_bt.treemodel import (
    CATEGORIES,
    IncludeSpec,
    NodeModel,
    NodeSpec,
    PortModel,
    TreeDocument,
    TreeSpec,
)

MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_DEPTH = 256
MAX_ATTRIBUTE_CHARS = 65536
MAX_ELEMENTS = 200_000

#: A bare ``&`` (one that does not start a character or entity reference) is escaped before parsing.
_BARE_AMPERSAND = re.compile(r"&(?!(?:amp|lt|gt|quot|apos|#[0-9]+|#x[0-9a-fA-F]+);)")
_EXPLICIT_TAGS = ("Action", "Condition", "Control", "Decorator")
_PORT_TAGS = {"input_port": "input", "output_port": "output", "inout_port": "inout"}


@dataclass
class _Element:
    tag: str
    attrib: dict[str, str]
    line: int
    children: list[_Element] = field(default_factory=list)
    text: str = ""


def _parse_elements(text: str, path: Path | None) -> _Element:
    """Parse XML text into a light element tree that remembers each tag's line."""

    def fail(message: str, line: int | None) -> TreeFileError:
        return TreeFileError(message, SourceLocation(path, line))

    if len(text) > MAX_FILE_BYTES:
        raise fail(f"the file is {len(text)} bytes; tree files are limited to {MAX_FILE_BYTES} bytes", None)
    doctype = re.search(r"<!(DOCTYPE|ENTITY)", text)
    if doctype:
        line = text.count("\n", 0, doctype.start()) + 1
        raise fail("DTDs and entity declarations are not allowed in tree files (they can expand without bound)", line)
    text = _BARE_AMPERSAND.sub("&amp;", text)

    parser = xml.parsers.expat.ParserCreate()
    stack: list[_Element] = []
    roots: list[_Element] = []
    count = 0

    def start(tag: str, attrib: dict[str, str]) -> None:
        nonlocal count
        line = parser.CurrentLineNumber
        count += 1
        if count > MAX_ELEMENTS:
            raise fail(f"more than {MAX_ELEMENTS} elements; this is not a behavior tree file", line)
        if len(stack) >= MAX_DEPTH:
            raise fail(f"elements nested more than {MAX_DEPTH} deep; a behavior tree is never this deep", line)
        for key, value in attrib.items():
            if len(value) > MAX_ATTRIBUTE_CHARS:
                raise fail(
                    f"attribute '{key}' of <{tag}> is {len(value)} characters long; the limit is {MAX_ATTRIBUTE_CHARS}",
                    line,
                )
        element = _Element(tag, dict(attrib), line)
        if stack:
            stack[-1].children.append(element)
        else:
            roots.append(element)
        stack.append(element)

    def end(tag: str) -> None:
        stack.pop()

    def chars(data: str) -> None:
        if stack:
            stack[-1].text += data

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        message = xml.parsers.expat.ErrorString(exc.code)
        raise fail(f"malformed XML: {message} (column {exc.offset + 1})", exc.lineno) from None
    if not roots:
        raise fail('the file holds no XML element; expected <root BTCPP_format="4">', 1)
    return roots[0]


def read_xml(text: str, path: Path | None = None) -> TreeDocument:
    """Read a BehaviorTree.CPP v4 XML document.

    Args:
        text: the file's contents.
        path: the file, for error messages and for resolving includes later.

    Raises:
        TreeFileError: malformed or hostile XML, or elements that are not a v4 tree file.
    """
    root = _parse_elements(text, path)

    def loc(element: _Element) -> SourceLocation:
        return SourceLocation(path, element.line)

    if root.tag != "root":
        raise TreeFileError(f'the first element is <{root.tag}>; expected <root BTCPP_format="4">', loc(root))
    doc = TreeDocument(path=path)
    doc.format_version = root.attrib.get("BTCPP_format")
    if doc.format_version not in (None, "4"):
        raise TreeFileError(
            f'BTCPP_format="{doc.format_version}" is not supported; this loader reads version 4 '
            "(convert older files with BehaviorTree.CPP's convert_v3_to_v4.py)",
            loc(root),
        )
    doc.main_tree = root.attrib.get("main_tree_to_execute")
    unknown = set(root.attrib) - {"BTCPP_format", "main_tree_to_execute"}
    if unknown:
        raise TreeFileError(
            f"unknown attribute(s) {', '.join(sorted(unknown))} on <root>; "
            "expected BTCPP_format and main_tree_to_execute",
            loc(root),
        )
    anonymous = 0
    for element in root.children:
        if element.tag == "BehaviorTree":
            tree_id = element.attrib.get("ID")
            if not tree_id:
                tree_id = f"BehaviorTree_{anonymous}" if anonymous else "MainTree"
                anonymous += 1
            if tree_id in doc.trees:
                raise TreeFileError(f"tree '{tree_id}' is defined twice in this file", loc(element))
            if len(element.children) != 1:
                raise TreeFileError(
                    f'<BehaviorTree ID="{tree_id}"> has {len(element.children)} child nodes; '
                    "it must have exactly one root node",
                    loc(element),
                )
            attributes = {k: v for k, v in element.attrib.items() if k != "ID"}
            doc.trees[tree_id] = TreeSpec(tree_id, _read_node(element.children[0], path), attributes, loc(element))
        elif element.tag == "include":
            if "path" not in element.attrib:
                raise TreeFileError("<include> needs a path attribute", loc(element))
            doc.includes.append(IncludeSpec(element.attrib["path"], element.attrib.get("ros_pkg"), loc(element)))
        elif element.tag == "TreeNodesModel":
            for model_element in element.children:
                model = _read_model(model_element, path)
                if model is not None:
                    doc.models[model.id] = model
        else:
            raise TreeFileError(
                f"unexpected <{element.tag}> under <root>; expected <BehaviorTree>, <include> or <TreeNodesModel>",
                loc(element),
            )
    return doc


def _read_node(element: _Element, path: Path | None) -> NodeSpec:
    location = SourceLocation(path, element.line)
    attributes = dict(element.attrib)
    if element.tag in _EXPLICIT_TAGS:
        node_id = attributes.pop("ID", None)
        if not node_id:
            raise TreeFileError(f"<{element.tag}> needs an ID attribute naming the node type", location)
    elif element.tag == "SubTree":
        node_id = "SubTree"
        if not attributes.get("ID"):
            raise TreeFileError("<SubTree> needs an ID attribute naming the tree it runs", location)
    else:
        node_id = element.tag
        if "ID" in attributes:
            raise TreeFileError(
                f'attribute ID is not allowed in <{node_id}>; use <Action ID="..."> or the node type as the tag',
                location,
            )
    children = [_read_node(child, path) for child in element.children]
    return NodeSpec(node_id, attributes, children, location)


def _read_model(element: _Element, path: Path | None) -> NodeModel | None:
    location = SourceLocation(path, element.line)
    if element.tag not in CATEGORIES:
        # Groot2 writes other sections (e.g. metadata) here; they carry nothing dream-bt uses.
        return None
    model_id = element.attrib.get("ID")
    if not model_id:
        raise TreeFileError(f"<{element.tag}> in <TreeNodesModel> needs an ID", location)
    ports: dict[str, PortModel] = {}
    description = ""
    for child in element.children:
        if child.tag in _PORT_TAGS:
            name = child.attrib.get("name")
            if not name:
                raise TreeFileError(f"<{child.tag}> of {model_id} needs a name", SourceLocation(path, child.line))
            ports[name] = PortModel(
                name=name,
                direction=_PORT_TAGS[child.tag],
                type_name=child.attrib.get("type"),
                default=child.attrib.get("default"),
                description=child.text.strip(),
            )
        elif child.tag == "description":
            description = child.text.strip()
    return NodeModel(model_id, element.tag, ports, description, location)


def write_xml(doc: TreeDocument) -> str:
    """Write a document as canonical BehaviorTree.CPP v4 XML (compact node form, models last)."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    root_attrs = ' BTCPP_format="4"'
    if doc.main_tree:
        root_attrs += f" main_tree_to_execute={quoteattr(doc.main_tree)}"
    lines.append(f"<root{root_attrs}>")
    for include in doc.includes:
        extra = f" ros_pkg={quoteattr(include.ros_pkg)}" if include.ros_pkg else ""
        lines.append(f"  <include path={quoteattr(include.path)}{extra}/>")
    for tree in doc.trees.values():
        attrs = "".join(f" {k}={quoteattr(v)}" for k, v in tree.attributes.items())
        lines.append(f"  <BehaviorTree ID={quoteattr(tree.id)}{attrs}>")
        if tree.root is not None:
            _write_node(tree.root, lines, 2)
        lines.append("  </BehaviorTree>")
    if doc.models:
        lines.append("  <TreeNodesModel>")
        for model in doc.models.values():
            lines.extend(model_to_xml_lines(model, indent=2))
        lines.append("  </TreeNodesModel>")
    lines.append("</root>")
    return "\n".join(lines) + "\n"


def model_to_xml_lines(model: NodeModel, indent: int = 0) -> list[str]:
    """The ``<Action ID=...>`` element of one node model, as Groot2 palettes write it."""
    pad = "  " * indent
    out = [f"{pad}<{model.category} ID={quoteattr(model.id)}>"]
    for port in model.ports.values():
        tag = {"input": "input_port", "output": "output_port", "inout": "inout_port"}[port.direction]
        attrs = f" name={quoteattr(port.name)}"
        if port.type_name:
            attrs += f" type={quoteattr(port.type_name)}"
        if port.default is not None:
            attrs += f" default={quoteattr(port.default)}"
        if port.description:
            out.append(f"{pad}  <{tag}{attrs}>{escape(port.description)}</{tag}>")
        else:
            out.append(f"{pad}  <{tag}{attrs}/>")
    if model.description:
        out.append(f"{pad}  <description>{escape(model.description)}</description>")
    out.append(f"{pad}</{model.category}>")
    return out


def _write_node(node: NodeSpec, lines: list[str], depth: int) -> None:
    pad = "  " * depth
    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in node.attributes.items())
    if node.children:
        lines.append(f"{pad}<{node.id}{attrs}>")
        for child in node.children:
            _write_node(child, lines, depth + 1)
        lines.append(f"{pad}</{node.id}>")
    else:
        lines.append(f"{pad}<{node.id}{attrs}/>")
