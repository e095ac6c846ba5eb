"""The scripting language of BehaviorTree.CPP v4: a small, safe expression language over the blackboard.

BehaviorTree.CPP runs these scripts in ``<Script code="..."/>``, ``<ScriptCondition code="..."/>``, the
``_skipIf``/``_successIf``/``_failureIf``/``_while`` preconditions and the ``_onSuccess``/``_onFailure``/
``_post``/``_onHalted`` postconditions. This module is a hand-written tokenizer, a precedence-climbing parser
into an AST of small frozen dataclasses, and an evaluator that follows the typing rules of BehaviorTree.CPP's
``BT::Any`` (``include/behaviortree_cpp/scripting/operators.hpp``). User text is never handed to Python's
``eval``/``exec``/``compile``. The grammar, the typing rules and every deliberate difference from
BehaviorTree.CPP are written down in ``docs/scripting.md``.

Value model (Python for ``BT::Any``): ``int`` for BT.CPP's int64, ``float`` for double, ``str`` for strings,
``bool`` for the ``true``/``false`` literals (a subclass of ``int``, so every integer rule applies), ``None``
for a blackboard entry that exists but holds no value, and any other object is passed through opaquely.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

from dream_bt.scripting.parser import _parse, _walk
from dream_bt.scripting.syntax import Assignment, Binary, Comparison, Literal, Name, Node, Ternary, Unary
from dream_bt.scripting.values import (
    MAX_NESTING,
    MAX_SOURCE_LENGTH,
    DictEnvironment,
    ScriptEnvironment,
    ScriptError,
    is_truthy,
)

__all__ = [
    "MAX_NESTING",
    "MAX_SOURCE_LENGTH",
    "Assignment",
    "Binary",
    "Comparison",
    "DictEnvironment",
    "Literal",
    "Name",
    "Node",
    "Script",
    "ScriptEnvironment",
    "ScriptError",
    "Ternary",
    "Unary",
    "evaluate",
    "is_truthy",
    "parse_script",
]


# --------------------------------------------------------------------------------------------------------------
# Public API


@dataclass(frozen=True)
class Script:
    """A parsed script: one or more statements separated by ``;``. Immutable, so it can be cached and shared.

    ``Script(source)`` parses ``source`` (prefer :func:`parse_script`, which caches).

    Raises:
        ScriptError: on a syntax error, an over-long source or too deep nesting.
    """

    source: str
    statements: tuple[Node, ...] = field(default=(), repr=False, compare=False)
    _reads: frozenset[str] = field(default=frozenset(), init=False, repr=False, compare=False)
    _writes: frozenset[str] = field(default=frozenset(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.statements:
            object.__setattr__(self, "statements", _parse(self.source))
        reads: set[str] = set()
        writes: set[str] = set()
        for statement in self.statements:
            for node in _walk(statement):
                if isinstance(node, Name):
                    reads.add(node.name)
                elif isinstance(node, Assignment):
                    writes.add(node.name)
        object.__setattr__(self, "_reads", frozenset(reads))
        object.__setattr__(self, "_writes", frozenset(writes))

    def variables(self) -> frozenset[str]:
        """Every name the script reads or writes, as written (``"@x"``, ``"y"``).

        Identifiers that are registered enums at run time are names too, so they are included.
        """
        return self._reads | self._writes

    def assigned(self) -> frozenset[str]:
        """The names the script writes (the targets of ``:=``, ``=``, ``+=``, ``-=``, ``*=``, ``/=``)."""
        return self._writes

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """Run every statement in order and return the value of the last one.

        Args:
            env: the blackboard and enums the script reads and writes.

        Raises:
            ScriptError: an undefined variable, a type mismatch, an assignment that would change a variable's type.
        """
        result: Any = None
        try:
            for statement in self.statements:
                result = statement.evaluate(env)
        except ScriptError:
            raise
        except (ArithmeticError, RecursionError) as error:
            raise ScriptError(f"the script could not be evaluated: {error}") from error
        return result


@functools.lru_cache(maxsize=2048)
def parse_script(source: str) -> Script:
    """Parse a script (cached: the same source gives the same immutable :class:`Script`).

    Args:
        source: the script text, e.g. ``"A:=THE_ANSWER; B:=3.14"``.

    Raises:
        ScriptError: on a syntax error (with ``position``), a source over 4096 characters or nesting deeper
            than 64 levels.
    """
    return Script(source)


def evaluate(source: str, env: ScriptEnvironment) -> Any:
    """Parse (cached) and evaluate ``source`` in ``env``; the value of its last statement.

    Raises:
        ScriptError: on a syntax or runtime error.
    """
    return parse_script(source).evaluate(env)
