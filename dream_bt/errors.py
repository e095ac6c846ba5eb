"""Errors that reach the user: one paragraph naming the file, the line and what was expected."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dream_bt.userfile import UserFileError


@dataclass(frozen=True)
class SourceLocation:
    """Where something was written: a file (or ``None`` for a string) and a 1-based line."""

    path: Path | None = None
    line: int | None = None

    def __str__(self) -> str:
        where = str(self.path) if self.path is not None else "<string>"
        return f"{where}:{self.line}" if self.line is not None else where


class TreeFileError(UserFileError):
    """A tree file (XML or YAML), palette or rule file that cannot be used as written.

    ``str()`` is ``path:line: message``, the form every dream-bt command prints before exiting with status 2
    (it is the tree formats' :class:`~dream_bt.userfile.UserFileError`, with the location as one value).

    Args:
        message: what is wrong and what was expected, as one sentence or two.
        location: the file and line the problem is on.
    """

    def __init__(self, message: str, location: SourceLocation | None = None) -> None:
        self.location = location or SourceLocation()
        super().__init__(message, self.location.path, self.location.line)


class TreeValidationError(ValueError):
    """Several problems found by validation, each a :class:`TreeFileError`, reported together."""

    def __init__(self, errors: list[TreeFileError]) -> None:
        self.errors = errors
        super().__init__("\n".join(str(e) for e in errors))


class TreeRuntimeError(RuntimeError):
    """A fault while the tree runs (a script that fails, a port that has no value), naming the node.

    Args:
        message: what happened.
        node_path: the path of the node that raised it (``Tree/Sequence/Node``).
        location: where that node was written.
    """

    def __init__(self, message: str, node_path: str = "", location: SourceLocation | None = None) -> None:
        self.message = message
        self.node_path = node_path
        self.location = location or SourceLocation()
        prefix = f"{self.location}: " if self.location.path is not None or self.location.line else ""
        at = f"node {node_path}: " if node_path else ""
        super().__init__(f"{prefix}{at}{message}")


class MissingImplementationError(RuntimeError):
    """The tree uses nodes that are declared (ports known) but have no behaviour to run yet."""

    def __init__(self, node_ids: list[str], message: str) -> None:
        self.node_ids = node_ids
        super().__init__(message)
