"""What the commands share: the error that ends a command with a message, and loading a tree file.

The loader and the registry are imported when a command loads a tree, so that ``dream-bt config`` and
``dream-bt --help`` do not pay for py_trees.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

from dream_bt.exit_status import ExitStatus

if TYPE_CHECKING:
    from dream_bt.registry import NodeRegistry
    from dream_bt.treemodel import TreeLibrary


class CommandError(Exception):
    """A command cannot go on: print ``message`` (one paragraph) and exit with ``status``.

    Args:
        message: what is wrong and what to do, e.g. ``dream-bt run: the tick rate must be positive, not 0 Hz``.
        status: the exit status (bad input unless said otherwise).
    """

    def __init__(self, message: str, status: ExitStatus = ExitStatus.BAD_INPUT) -> None:
        super().__init__(message)
        self.status = status


def load_tree(path: Path, palettes: list[Path] | None, extra: list[Path] | None = None) -> TreeLibrary:
    """Load a tree file with its includes, palettes and companion files; print the loader's warnings.

    Raises:
        TreeFileError: any file of the set, at its line.
    """
    from dream_bt.loader import load_library

    library = load_library(path, palettes, extra)
    for warning in library.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return library


def registry_for(library: TreeLibrary) -> NodeRegistry:
    """The registered nodes, plus placeholders for the nodes the file's own model declares."""
    from dream_bt.registry import default_registry

    return default_registry().with_placeholders(library.models.values(), origin="the file's TreeNodesModel")
