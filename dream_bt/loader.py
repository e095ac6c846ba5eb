"""Load tree files (XML or YAML) with their includes into one :class:`~dream_bt.treemodel.TreeLibrary`.

Includes are resolved relative to the including file, as BehaviorTree.CPP does; ``ros_pkg`` includes are
resolved through the ament index when ROS 2 packages are installed. A file that includes itself, directly or
through others, is an error naming the cycle.
"""

from __future__ import annotations

from pathlib import Path

from dream_bt.errors import SourceLocation, TreeFileError
from dream_bt.treemodel import NodeModel, TreeDocument, TreeLibrary
from dream_bt.xml_format import read_xml, write_xml
from dream_bt.yaml_format import read_yaml, write_yaml

XML_SUFFIXES = (".xml",)
YAML_SUFFIXES = (".yaml", ".yml")


def read_document(path: Path) -> TreeDocument:
    """Read one tree file, choosing the format by its suffix.

    Raises:
        TreeFileError: the file is missing, unreadable, of an unknown format, or malformed.
    """
    location = SourceLocation(path, None)
    if not path.is_file():
        raise TreeFileError("no such file", location)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise TreeFileError(f"cannot read the file: {exc.strerror}", location) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise TreeFileError("the file is not UTF-8 text", SourceLocation(path, line)) from None
    return parse_document(text, path)


def parse_document(text: str, path: Path | None = None, fmt: str | None = None) -> TreeDocument:
    """Parse tree text; the format is ``fmt`` ("xml"/"yaml"), else the path's suffix, else guessed."""
    if fmt is None:
        suffix = path.suffix.lower() if path is not None else ""
        if suffix in XML_SUFFIXES:
            fmt = "xml"
        elif suffix in YAML_SUFFIXES:
            fmt = "yaml"
        elif path is not None and suffix:
            raise TreeFileError(
                f"unknown tree file type '{suffix}'; expected .xml, .yaml or .yml", SourceLocation(path, None)
            )
        else:
            fmt = "xml" if text.lstrip().startswith("<") else "yaml"
    return read_xml(text, path) if fmt == "xml" else read_yaml(text, path)


def format_document(doc: TreeDocument, fmt: str) -> str:
    """Write a document as ``"xml"`` or ``"yaml"``."""
    return write_xml(doc) if fmt == "xml" else write_yaml(doc)


def load_library(path: Path, palettes: list[Path] | None = None, extra: list[Path] | None = None) -> TreeLibrary:
    """Load a tree file, everything it includes, and extra node models.

    Args:
        path: the tree file.
        palettes: files whose ``TreeNodesModel`` / ``nodes_model`` declare nodes that are not registered here
            (``--nodes palette.xml``); such nodes become placeholders that validate and display.
        extra: more tree files whose trees the first one may call (BehaviorTree.CPP's
            ``registerBehaviorTreeFromFile`` before ``createTree``), ``--with FILE``.

    Raises:
        TreeFileError: for any file in the set, at its own path and line.
    """
    library = TreeLibrary(path=path)
    root_doc = read_document(path)
    library.main_tree = root_doc.main_tree
    if root_doc.format_version is None and path.suffix.lower() in XML_SUFFIXES:
        library.warnings.append(
            f'{path}:1: <root> has no BTCPP_format attribute; read as version 4 (write BTCPP_format="4")'
        )
    done: set[Path] = set()
    _merge(library, root_doc, [path.resolve()], done)
    for other in extra or []:
        if other.resolve() not in done:
            _merge(library, read_document(other), [other.resolve()], done)
    for palette in palettes or []:
        doc = read_document(palette)
        if doc.trees and not doc.models:
            raise TreeFileError(
                "this palette declares no node models; expected a <TreeNodesModel> (XML) or nodes_model (YAML)",
                SourceLocation(palette, None),
            )
        _merge_models(library, doc.models)
    return library


def _merge(library: TreeLibrary, doc: TreeDocument, chain: list[Path], done: set[Path]) -> None:
    current = chain[-1]
    done.add(current)
    library.files.append(current)
    for tree_id, tree in doc.trees.items():
        if tree_id in library.trees:
            first = library.trees[tree_id].location
            raise TreeFileError(f"tree '{tree_id}' is defined twice (first at {first})", tree.location)
        library.trees[tree_id] = tree
    _merge_models(library, doc.models)
    for include in doc.includes:
        target = _resolve_include(current, include.path, include.ros_pkg, include.location)
        if target in chain:
            cycle = " -> ".join(p.name for p in [*chain[chain.index(target) :], target])
            raise TreeFileError(f"include cycle: {cycle}", include.location)
        if target in done:
            continue
        _merge(library, read_document(target), [*chain, target], done)


def _merge_models(library: TreeLibrary, models: dict[str, NodeModel]) -> None:
    for model_id, model in models.items():
        library.models.setdefault(model_id, model)


def _resolve_include(current: Path, include: str, ros_pkg: str | None, location: SourceLocation) -> Path:
    base = current.parent
    if ros_pkg:
        try:
            from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        except ImportError:
            raise TreeFileError(
                f'<include ros_pkg="{ros_pkg}"> needs ROS 2\'s ament index (install ros-jazzy-rclpy)', location
            ) from None
        try:
            base = Path(get_package_share_directory(ros_pkg))
        except (PackageNotFoundError, ValueError, LookupError):
            raise TreeFileError(f"ROS package '{ros_pkg}' of this include is not installed", location) from None
    target = (base / include).resolve()
    if not target.is_file():
        raise TreeFileError(f"included file '{include}' does not exist (looked for {target})", location)
    return target
