"""The abstract syntax of scripts: small frozen dataclasses that evaluate themselves."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from dream_bt.scripting.values import (
    _INT64_MAX,
    _INT64_MIN,
    ScriptEnvironment,
    ScriptError,
    _assign_value,
    _binary,
    _compare,
    _compound_value,
    _condition,
    _describe,
    _enums_of,
    _is_integral,
    _is_number,
    _not_initialized,
    _to_float,
)

# --------------------------------------------------------------------------------------------------------------
# AST


@dataclass(frozen=True, slots=True)
class Literal:
    """A number, string or boolean written in the script."""

    value: Any
    position: int
    depth: int = 1

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """The literal's value."""
        return self.value


@dataclass(frozen=True, slots=True)
class Name:
    """A variable (blackboard key, as written: ``x``, ``@x``) or a registered enum."""

    name: str
    position: int
    depth: int = 1

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """The enum's value (as a number, like BT.CPP) or else the variable's value."""
        enums = _enums_of(env)
        if self.name in enums:
            return float(enums[self.name])
        if not env.has(self.name):
            raise ScriptError(f"variable '{self.name}' is not defined", self.position)
        return env.get(self.name)


@dataclass(frozen=True, slots=True)
class Unary:
    """``-x``, ``!x`` or ``~x``."""

    op: str
    operand: Node
    position: int
    depth: int

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """Negation, logical not or bitwise complement; the result is a number (float)."""
        value = self.operand.evaluate(env)
        if value is None:
            raise ScriptError(
                f"the operand of '{self.op}' has no value (the variable is not initialized)", self.position
            )
        if self.op == "!":
            return 0.0 if _condition(value, env, "!", self.position) else 1.0
        if not _is_number(value):
            raise ScriptError(f"operator '{self.op}' cannot be applied to {_describe(value)}", self.position)
        if self.op == "-":
            return -_to_float(value, "-", self.position)
        if _is_integral(value):
            integer = int(value)
        else:
            number = float(value)
            if not math.isfinite(number):
                raise ScriptError(f"operator '~' needs a finite number, but got {_describe(value)}", self.position)
            integer = math.trunc(number)  # BT.CPP: static_cast<int64_t>, which truncates toward zero
        if not _INT64_MIN <= integer <= _INT64_MAX:
            raise ScriptError(f"operator '~': {_describe(value)} is outside the 64-bit integer range", self.position)
        return float(~integer)


@dataclass(frozen=True, slots=True)
class Binary:
    """A left-associative run of operators of one precedence level: ``a + b - c``, ``a && b``, ``a .. b``."""

    first: Node
    rest: tuple[tuple[str, int, Node], ...]
    depth: int

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """Each operator applied in turn, left to right; both operands are always evaluated (no short circuit)."""
        value = self.first.evaluate(env)
        for op, position, node in self.rest:
            value = _binary(op, value, node.evaluate(env), env, position)
        return value


@dataclass(frozen=True, slots=True)
class Comparison:
    """A comparison or a chain of them: ``a < b``, ``1 < x <= 3`` (each adjacent pair is compared)."""

    first: Node
    rest: tuple[tuple[str, int, Node], ...]
    depth: int

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """1.0 when every adjacent pair compares true, else 0.0 (stopping at the first false pair)."""
        left = self.first.evaluate(env)
        for op, position, node in self.rest:
            right = node.evaluate(env)
            if not _compare(op, left, right, env, position):
                return 0.0
            left = right
        return 1.0


@dataclass(frozen=True, slots=True)
class Ternary:
    """``condition ? then : otherwise``."""

    condition: Node
    then: Node
    otherwise: Node
    position: int
    depth: int

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """The value of the branch the condition picks; only that branch is evaluated."""
        chosen = _condition(self.condition.evaluate(env), env, "?", self.position)
        return (self.then if chosen else self.otherwise).evaluate(env)


@dataclass(frozen=True, slots=True)
class Assignment:
    """``name := value`` (create or assign), ``name = value`` (existing only), ``+=``, ``-=``, ``*=``, ``/=``."""

    name: str
    op: str
    value: Node
    position: int
    depth: int

    def evaluate(self, env: ScriptEnvironment) -> Any:
        """Store and return the new value of the variable."""
        exists = env.has(self.name)
        if not exists and self.op != ":=":
            raise ScriptError(
                f"operator '{self.op}' needs an existing variable, but '{self.name}' does not exist "
                "(use ':=' to create it)",
                self.position,
            )
        value = self.value.evaluate(env)
        if value is None:
            raise _not_initialized("right", self.op, self.position)
        if not exists:
            new_value = value
        elif self.op in (":=", "="):
            new_value = _assign_value(self.name, env.get(self.name), value, env, self.op, self.position)
        else:
            new_value = _compound_value(self.name, env.get(self.name), value, self.op, self.position)
        env.set(self.name, new_value)
        return new_value


Node = Literal | Name | Unary | Binary | Comparison | Ternary | Assignment
