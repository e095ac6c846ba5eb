"""Typed values from the node tree of `yaml.compose`, with ``path:line:`` errors: the scene loader's reader.

Working on nodes (not on `yaml.safe_load`'s plain values) keeps every value's line, so that an error can name
the file and line of the value at fault. Every check raises `SceneError`, a `ValueError` whose ``str()`` is one
paragraph.
"""

from __future__ import annotations

import math
from typing import Any

import yaml

from dream_bt.userfile import UserFileError


class SceneError(UserFileError):
    """A malformed scene file. ``str()`` is one paragraph: ``path:line: what is wrong; what was expected``."""

    def __init__(self, path: str, line: int, message: str) -> None:
        super().__init__(message, path, line)


class NodeReader:
    """Reads typed values from yaml nodes, raising `SceneError` with the node's line.

    Every method takes `what`, the value's name as the error message gives it ("table_1: size"), and raises
    `SceneError` at the node when the value is not what it should be.

    Args:
        path: the file, as errors name it.
    """

    def __init__(self, path: str) -> None:
        self.path = path
        self._ctor = yaml.SafeLoader("")

    def fail(self, node: yaml.Node | None, message: str) -> SceneError:
        """The error to raise for `node` (its line; line 1 without a node)."""
        line = node.start_mark.line + 1 if node is not None else 1
        return SceneError(self.path, line, message)

    def mapping(self, node: yaml.Node, what: str, allowed: tuple[str, ...]) -> dict[str, yaml.Node]:
        """A mapping with string keys out of `allowed`, each at most once (key → value node)."""
        if not isinstance(node, yaml.MappingNode):
            raise self.fail(node, f"{what} must be a mapping; got {self._kind(node)}")
        out: dict[str, yaml.Node] = {}
        for k, v in node.value:
            # Keys are read as raw text: YAML 1.1 would turn a key `on` into True.
            key = k.value if isinstance(k, yaml.ScalarNode) else None
            if not isinstance(key, str):
                raise self.fail(k, f"{what}: keys must be strings; got {key!r}")
            if key not in allowed:
                raise self.fail(k, f"{what}: unknown key {key!r}; expected one of {', '.join(allowed)}")
            if key in out:
                raise self.fail(k, f"{what}: duplicate key {key!r}")
            out[key] = v
        return out

    def sequence(self, node: yaml.Node, what: str) -> list[yaml.Node]:
        """The items of a list."""
        if not isinstance(node, yaml.SequenceNode):
            raise self.fail(node, f"{what} must be a list; got {self._kind(node)}")
        return list(node.value)

    def scalar(self, node: yaml.Node, what: str) -> Any:
        """A single value, constructed as `yaml.safe_load` would."""
        if not isinstance(node, yaml.ScalarNode):
            raise self.fail(node, f"{what} must be a single value; got {self._kind(node)}")
        return self._ctor.construct_object(node)

    def string(self, node: yaml.Node, what: str, choices: tuple[str, ...] = ()) -> str:
        """A non-empty string, one of `choices` if given."""
        v = self.scalar(node, what)
        if not isinstance(v, str) or not v.strip():
            raise self.fail(node, f"{what} must be a non-empty string; got {v!r}")
        if choices and v not in choices:
            raise self.fail(node, f"{what} is {v!r}; expected one of {', '.join(choices)}")
        return v

    def number(self, node: yaml.Node, what: str, lo: float | None = None, hi: float | None = None) -> float:
        """A finite number (not a boolean) in [lo, hi]."""
        v = self.scalar(node, what)
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise self.fail(node, f"{what} must be a number; got {v!r}")
        if lo is not None and v < lo:
            raise self.fail(node, f"{what} is {v}; expected at least {lo}")
        if hi is not None and v > hi:
            raise self.fail(node, f"{what} is {v}; expected at most {hi}")
        return float(v)

    def integer(self, node: yaml.Node, what: str, lo: int | None = None) -> int:
        """An integer (not a boolean) of at least `lo`."""
        v = self.scalar(node, what)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(node, f"{what} must be an integer; got {v!r}")
        if lo is not None and v < lo:
            raise self.fail(node, f"{what} is {v}; expected at least {lo}")
        return v

    def boolean(self, node: yaml.Node, what: str) -> bool:
        """true or false."""
        v = self.scalar(node, what)
        if not isinstance(v, bool):
            raise self.fail(node, f"{what} must be true or false; got {v!r}")
        return v

    def numbers(
        self, node: yaml.Node, what: str, lengths: tuple[int, ...], lo: float | None = None
    ) -> tuple[float, ...]:
        """A list of numbers (each at least `lo`) whose length is one of `lengths`."""
        items = self.sequence(node, what)
        if len(items) not in lengths:
            want = " or ".join(str(n) for n in lengths)
            raise self.fail(node, f"{what} must have {want} numbers; got {len(items)}")
        return tuple(self.number(i, f"{what}[{k}]", lo=lo) for k, i in enumerate(items))

    @staticmethod
    def _kind(node: yaml.Node) -> str:
        if isinstance(node, yaml.MappingNode):
            return "a mapping"
        if isinstance(node, yaml.SequenceNode):
            return "a list"
        return f"{node.value!r}"
