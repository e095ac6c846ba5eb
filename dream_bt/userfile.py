"""Files a user writes (tree YAML, the configuration, mock rules, scenes): one YAML reader for all of them.

Every such file is read the same way, so that every one refuses hostile input and names the line at fault:

* :func:`prescan_yaml` refuses, from the event stream alone and before any node is built, anchors and
  aliases (an alias bomb expands without bound), nesting deeper than :data:`MAX_DEPTH`, values longer than
  :data:`MAX_SCALAR_CHARS` and files larger than :data:`MAX_FILE_BYTES`;
* :func:`compose_yaml` then composes the text into ``yaml.Node`` objects that keep their line
  (``yaml.compose``), for the reader of each format to check with :func:`node_line`;
* every problem is a :class:`UserFileError`, a ``ValueError`` whose ``str()`` is one paragraph,
  ``path:line: what is wrong; what was expected``, which the command line prints before exiting with 2.

This is a leaf module: the standard library and PyYAML only. It is the one module of ``dream_bt`` that the
rooms below the engine (``memory/``, ``drivers/``) may import (docs/DEVELOPING.md; tests/test_architecture.py).

The scan uses libyaml's parser when PyYAML has it: PyYAML's pure-Python scanner looks ahead over every nested
flow bracket before it yields the first event, which takes seconds (quadratic) on ``[[[[...`` thousands deep.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_DEPTH = 256
MAX_SCALAR_CHARS = 65536

#: libyaml's parser (C) when PyYAML was built with it, else PyYAML's own.
_LOADER: type[Any] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class UserFileError(ValueError):
    """A file a user wrote that cannot be used as written.

    ``str()`` is ``path:line: message`` (``path: message`` when the line is not known).

    Args:
        message: what is wrong and what was expected, as one sentence or two.
        path: the file (``None`` for text that came from elsewhere: ``<string>``).
        line: the 1-based line the problem is on.
    """

    def __init__(self, message: str, path: Path | str | None = None, line: int | None = None) -> None:
        self.message = message
        self.path = path
        self.line = line
        where = str(path) if path is not None else "<string>"
        super().__init__(f"{where}:{line}: {message}" if line is not None else f"{where}: {message}")


def read_user_file(path: Path, what: str = "file") -> str:
    """The text of a file a user wrote.

    Args:
        path: the file.
        what: what it is, for the message ("configuration file", "mock rule file").

    Raises:
        UserFileError: the file is missing, unreadable, larger than :data:`MAX_FILE_BYTES`, or not UTF-8.
    """
    if not path.is_file():
        raise UserFileError(f"no such {what}", path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise UserFileError(f"cannot read the {what}: {exc.strerror}", path) from None
    if len(raw) > MAX_FILE_BYTES:
        raise UserFileError(f"the {what} is larger than {MAX_FILE_BYTES} bytes", path)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise UserFileError(f"the {what} is not UTF-8 text", path, line) from None


def _mark_line(mark: Any) -> int | None:
    return mark.line + 1 if mark is not None else None


def _malformed(exc: yaml.YAMLError, path: Path | str | None) -> UserFileError:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    if "maximum nesting depth" in problem:  # libyaml's own limit (1000 levels), met before ours in flow style
        return UserFileError(
            f"nested more than {MAX_DEPTH} levels deep; no file of dream-bt is this deep", path, _mark_line(mark)
        )
    return UserFileError(f"malformed YAML: {problem}", path, _mark_line(mark))


def prescan_yaml(text: str, path: Path | str | None = None) -> None:
    """Refuse hostile YAML from the event stream alone, before anything is built from it.

    Raises:
        UserFileError: anchors or aliases, nesting deeper than :data:`MAX_DEPTH`, a value longer than
            :data:`MAX_SCALAR_CHARS`, text larger than :data:`MAX_FILE_BYTES`, or malformed YAML.
    """
    if len(text) > MAX_FILE_BYTES:
        raise UserFileError(f"the file is larger than {MAX_FILE_BYTES} bytes", path)
    depth = 0
    try:
        for event in yaml.parse(text, Loader=_LOADER):
            line = _mark_line(event.start_mark)
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
                raise UserFileError(
                    "YAML anchors and aliases are not allowed (they can expand without bound); write the value out",
                    path,
                    line,
                )
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth > MAX_DEPTH:
                    raise UserFileError(
                        f"nested more than {MAX_DEPTH} levels deep; no file of dream-bt is this deep", path, line
                    )
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
            elif isinstance(event, yaml.ScalarEvent) and len(event.value) > MAX_SCALAR_CHARS:
                raise UserFileError(
                    f"a value of {len(event.value)} characters; the limit is {MAX_SCALAR_CHARS}", path, line
                )
    except yaml.YAMLError as exc:
        raise _malformed(exc, path) from None


def compose_yaml(text: str, path: Path | str | None = None) -> yaml.Node | None:
    """Scan the text (:func:`prescan_yaml`), then compose it into nodes that keep their lines.

    Returns:
        The document's root node, or ``None`` for an empty document.

    Raises:
        UserFileError: hostile or malformed YAML, or more than one document.
    """
    prescan_yaml(text, path)
    try:
        node: yaml.Node | None = yaml.compose(text, Loader=_LOADER)
    except yaml.YAMLError as exc:
        raise _malformed(exc, path) from None
    return node


def load_yaml_file(path: Path, what: str = "file") -> yaml.Node | None:
    """Read and compose a YAML file a user wrote (:func:`read_user_file`, then :func:`compose_yaml`).

    Raises:
        UserFileError: as those two do.
    """
    return compose_yaml(read_user_file(path, what), path)


def node_line(node: yaml.Node) -> int:
    """The 1-based line a node starts on."""
    return int(node.start_mark.line) + 1


def node_value(node: yaml.Node, path: Path | str | None = None) -> Any:
    """A node as plain Python values (mappings, lists, numbers, text), as ``yaml.safe_load`` gives them.

    Args:
        node: a node from :func:`compose_yaml`.
        path: the file it came from, for the message.

    Raises:
        UserFileError: a value that has no plain form (an unknown tag).
    """
    try:
        return yaml.SafeLoader("").construct_document(node)
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or exc
        raise UserFileError(f"cannot read this value: {problem}", path, node_line(node)) from None
