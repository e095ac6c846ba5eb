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
import math
import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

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

MAX_SOURCE_LENGTH = 4096
"""The longest script accepted, in characters (longer input is treated as hostile)."""

MAX_NESTING = 64
"""The deepest nesting accepted: parentheses, operators and branches inside each other."""

# BT.CPP compares doubles for (in)equality with |a - b| <= numeric_limits<float>::epsilon().
_EQUALITY_EPSILON = 1.1920928955078125e-07
_INT64_MIN = -(2**63)
_INT64_MAX = 2**63 - 1

_ASSIGN_OPS = frozenset({":=", "=", "+=", "-=", "*=", "/="})
_COMPARISON_OPS = frozenset({"==", "!=", "<", "<=", ">", ">="})
_TWO_CHAR_OPS = frozenset({"..", "&&", "||", "==", "!=", "<=", ">=", ":=", "+=", "-=", "*=", "/="})
_ONE_CHAR_OPS = frozenset("+-*/&|^~!<>=?:();")
_UNARY_OPS = frozenset({"-", "!", "~"})

# Binary operators, loosest first; operators on one level associate to the left.
_BINARY_LEVELS: tuple[frozenset[str], ...] = (
    frozenset({"||"}),
    frozenset({"&&"}),
    _COMPARISON_OPS,
    frozenset({"|", "^"}),
    frozenset({"&"}),
    frozenset({".."}),
    frozenset({"+", "-"}),
    frozenset({"*", "/"}),
)
_BINARY_LEVEL = {op: level for level, ops in enumerate(_BINARY_LEVELS) for op in ops}
_COMPARISON_LEVEL = 2

_NUMERIC_TEXT = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


class ScriptError(ValueError):
    """A script that cannot be parsed or evaluated.

    ``str()`` is one clear sentence. Syntax errors say where in the source they are; runtime errors name the
    variable or operator at fault.

    Args:
        message: the sentence.
        position: the 0-based character offset in the script source, or ``None`` when there is none.
    """

    message: str
    position: int | None

    def __init__(self, message: str, position: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.position = position

    def __str__(self) -> str:
        return self.message

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.message, self.position))


def _syntax_error(message: str, position: int) -> ScriptError:
    return ScriptError(f"syntax error at character {position}: {message}", position)


# --------------------------------------------------------------------------------------------------------------
# Environment


class ScriptEnvironment(Protocol):
    """What a script reads and writes: the blackboard (names as written, e.g. ``"@x"``) and the enums table."""

    @property
    def enums(self) -> Mapping[str, int]:
        """Registered scripting enums: identifiers that evaluate to numbers (BT.CPP's ``EnumsTable``)."""
        ...

    def has(self, name: str) -> bool:
        """Whether the variable exists (it may exist and still hold ``None``, i.e. no value yet)."""
        ...

    def get(self, name: str) -> Any:
        """The variable's value; may be a string written by SetBlackboard (``"42"``, ``"true"``)."""
        ...

    def set(self, name: str, value: Any) -> None:
        """Create or overwrite the variable."""
        ...


class DictEnvironment:
    """A dict-backed :class:`ScriptEnvironment` for tests and the CLI.

    Args:
        values: the initial variables (kept, not copied, so the caller sees what the script writes).
        enums: the scripting enums.
    """

    values: dict[str, Any]
    enums: Mapping[str, int]

    def __init__(self, values: dict[str, Any] | None = None, enums: Mapping[str, int] | None = None) -> None:
        self.values = values if values is not None else {}
        self.enums = enums if enums is not None else {}

    def has(self, name: str) -> bool:
        """Whether ``name`` is a key of :attr:`values`."""
        return name in self.values

    def get(self, name: str) -> Any:
        """The value of ``name``.

        Raises:
            KeyError: when it does not exist.
        """
        return self.values[name]

    def set(self, name: str, value: Any) -> None:
        """Store ``value`` under ``name``."""
        self.values[name] = value

    def __repr__(self) -> str:
        return f"DictEnvironment(values={self.values!r}, enums={dict(self.enums)!r})"


def _enums_of(env: ScriptEnvironment) -> Mapping[str, int]:
    enums = getattr(env, "enums", None)
    return enums if enums is not None else {}


# --------------------------------------------------------------------------------------------------------------
# Value helpers (BT::Any's rules)


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, str)


def _is_integral(value: Any) -> bool:
    return isinstance(value, numbers.Integral)


def _describe(value: Any) -> str:
    if value is None:
        return "no value"
    if isinstance(value, bool):
        return f"the boolean {'true' if value else 'false'}"
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        return f"the string '{shown}'"
    if _is_integral(value):
        return f"the integer {int(value)}"
    if _is_number(value):
        return f"the number {float(value)!r}"
    return f"a value of type {type(value).__name__}"


def _to_float(value: Any, op: str, position: int | None) -> float:
    try:
        return float(value)
    except OverflowError:
        raise ScriptError(f"operator '{op}': {_describe(value)} is too large for a number", position) from None


def _number_text(value: Any) -> str:
    """A number as BT.CPP writes it into a string (``std::to_string``: integers plain, doubles ``%f``)."""
    if _is_integral(value):
        return str(int(value))
    return "%f" % float(value)  # noqa: UP031 - printf's %f is exactly the rule being copied


def _parse_number_text(text: str) -> float | None:
    stripped = text.strip()
    if not _NUMERIC_TEXT.fullmatch(stripped):
        return None
    result = float(stripped)
    return result if math.isfinite(result) else None


def _string_to_number(text: str, env: ScriptEnvironment, op: str, position: int | None) -> float:
    """BT.CPP's ``StringToDouble``: ``true``/``false``, a registered enum, or numeric text."""
    if text == "true":
        return 1.0
    if text == "false":
        return 0.0
    enums = _enums_of(env)
    if text in enums:
        return float(enums[text])
    result = _parse_number_text(text)
    if result is None:
        raise ScriptError(
            f"operator '{op}' cannot convert the string '{text}' to a number "
            "(expected numeric text, true, false or an enum name)",
            position,
        )
    return result


def _condition(value: Any, env: ScriptEnvironment, op: str, position: int | None) -> bool:
    """Truthiness of an operand of ``!``, ``&&``, ``||`` or of the condition of ``?:``."""
    if value is None:
        raise ScriptError(f"the operand of '{op}' has no value (the variable is not initialized)", position)
    if isinstance(value, bool):
        return value
    if _is_number(value):
        return bool(value != 0)
    if isinstance(value, str):
        return _string_to_number(value, env, op, position) != 0.0
    raise ScriptError(f"operator '{op}' cannot use {_describe(value)} as a condition", position)


def is_truthy(value: Any) -> bool:
    """Whether a script's value counts as true for preconditions and ScriptCondition (BT.CPP's ``cast<bool>``).

    Numbers are true when non-zero; booleans are themselves; strings ``true``/``false`` (any case) or numeric text
    are read as such.

    Args:
        value: what :meth:`Script.evaluate` returned (or a blackboard value).

    Raises:
        ScriptError: when the value has no boolean reading (``None``, other strings, other objects).
    """
    if isinstance(value, bool):
        return value
    if _is_number(value):
        return bool(value != 0)
    if isinstance(value, str):
        lowered = value.strip().lower()
        if lowered == "true":
            return True
        if lowered == "false":
            return False
        number = _parse_number_text(value)
        if number is not None:
            return number != 0.0
        raise ScriptError(f"the string '{value}' is not a boolean; expected true, false or a number")
    if value is None:
        raise ScriptError("the script gave no value, so it cannot be used as a condition")
    raise ScriptError(f"{_describe(value)} cannot be used as a boolean condition")


def _to_int64(value: Any, op: str, position: int | None) -> int:
    if _is_integral(value):
        result = int(value)
    else:
        number = float(value)
        if not (math.isfinite(number) and number.is_integer()):
            raise ScriptError(f"operator '{op}' needs integer operands, but got {_describe(value)}", position)
        result = int(number)
    if not _INT64_MIN <= result <= _INT64_MAX:
        raise ScriptError(f"operator '{op}': {_describe(value)} is outside the 64-bit integer range", position)
    return result


def _divide(left: float, right: float) -> float:
    if right != 0.0:
        return left / right
    # IEEE 754, as C++ doubles: x/0 is an infinity, 0/0 and nan/0 are nan.
    if left == 0.0 or math.isnan(left):
        return math.nan
    return math.copysign(math.inf, left) * math.copysign(1.0, right)


def _arithmetic(op: str, left: float, right: float) -> float:
    if op == "+":
        return left + right
    if op == "-":
        return left - right
    if op == "*":
        return left * right
    return _divide(left, right)


def _not_initialized(side: str, op: str, position: int | None) -> ScriptError:
    return ScriptError(f"the {side} operand of '{op}' has no value (the variable is not initialized)", position)


def _binary(op: str, left: Any, right: Any, env: ScriptEnvironment, position: int) -> Any:
    if left is None:
        raise _not_initialized("left", op, position)
    if right is None:
        raise _not_initialized("right", op, position)
    if op in ("&&", "||"):
        lhs = _condition(left, env, op, position)
        rhs = _condition(right, env, op, position)
        return 1.0 if (lhs and rhs if op == "&&" else lhs or rhs) else 0.0
    if op == "..":
        if (isinstance(left, str) or isinstance(right, str)) and (
            (isinstance(left, str) or _is_number(left)) and (isinstance(right, str) or _is_number(right))
        ):
            left_text = left if isinstance(left, str) else _number_text(left)
            right_text = right if isinstance(right, str) else _number_text(right)
            return left_text + right_text
        raise ScriptError(
            f"operator '..' joins strings (one side may be a number), but got {_describe(left)} and {_describe(right)}",
            position,
        )
    if _is_number(left) and _is_number(right):
        if op in ("&", "|", "^"):
            lhs_int = _to_int64(left, op, position)
            rhs_int = _to_int64(right, op, position)
            if op == "&":
                return float(lhs_int & rhs_int)
            if op == "|":
                return float(lhs_int | rhs_int)
            return float(lhs_int ^ rhs_int)
        return _arithmetic(op, _to_float(left, op, position), _to_float(right, op, position))
    if op == "+" and isinstance(left, str) and isinstance(right, str):
        return left + right
    raise ScriptError(f"operator '{op}' cannot be applied to {_describe(left)} and {_describe(right)}", position)


def _compare(op: str, left: Any, right: Any, env: ScriptEnvironment, position: int) -> bool:
    if left is None:
        raise _not_initialized("left", op, position)
    if right is None:
        raise _not_initialized("right", op, position)
    lhs: Any
    rhs: Any
    if _is_number(left) and _is_number(right):
        if _is_integral(left) and _is_integral(right):
            lhs, rhs = int(left), int(right)
            equal = lhs == rhs
        else:
            lhs, rhs = _to_float(left, op, position), _to_float(right, op, position)
            equal = lhs == rhs or abs(lhs - rhs) <= _EQUALITY_EPSILON
    elif isinstance(left, str) and isinstance(right, str):
        lhs, rhs = left, right
        equal = lhs == rhs
    elif isinstance(left, str) and _is_number(right):
        lhs, rhs = _string_to_number(left, env, op, position), _to_float(right, op, position)
        equal = lhs == rhs or abs(lhs - rhs) <= _EQUALITY_EPSILON
    elif _is_number(left) and isinstance(right, str):
        lhs, rhs = _to_float(left, op, position), _string_to_number(right, env, op, position)
        equal = lhs == rhs or abs(lhs - rhs) <= _EQUALITY_EPSILON
    else:
        raise ScriptError(f"operator '{op}' cannot compare {_describe(left)} with {_describe(right)}", position)
    if op == "==":
        return equal
    if op == "!=":
        return not equal
    if op == "<":
        return bool(lhs < rhs)
    if op == "<=":
        return bool(lhs <= rhs)
    if op == ">":
        return bool(lhs > rhs)
    return bool(lhs >= rhs)


def _store_number(name: str, current: Any, result: Any, op: str, position: int) -> Any:
    """``Any::copyInto`` for numbers: the variable keeps its type (an integer stays an integer)."""
    if not _is_integral(current):
        return _to_float(result, op, position)
    if _is_integral(result):
        integer = int(result)
    else:
        number = float(result)
        if not (math.isfinite(number) and number.is_integer()):
            raise ScriptError(
                f"operator '{op}' cannot store {_describe(result)} in '{name}', which holds {_describe(current)} "
                "(an integer variable keeps its type)",
                position,
            )
        integer = int(number)
    if not _INT64_MIN <= integer <= _INT64_MAX:
        raise ScriptError(f"operator '{op}': {integer} does not fit the 64-bit integer '{name}'", position)
    if isinstance(current, bool) and integer in (0, 1):
        return bool(integer)
    return integer


def _assign_value(name: str, current: Any, value: Any, env: ScriptEnvironment, op: str, position: int) -> Any:
    """What ``:=``/``=`` stores into an existing variable (BT.CPP: the first value sets the type, then it stays)."""
    if current is None:
        return value
    if isinstance(value, str):
        if isinstance(current, str):
            return value
        if _is_number(current):
            return _string_to_number(value, env, op, position)
    elif _is_number(value) and _is_number(current):
        return _store_number(name, current, value, op, position)
    elif not isinstance(current, str) and not _is_number(current) and type(value) is type(current):
        return value
    raise ScriptError(
        f"operator '{op}' cannot assign {_describe(value)} to '{name}', which holds {_describe(current)} "
        "(a variable keeps its type once created)",
        position,
    )


def _compound_value(name: str, current: Any, value: Any, op: str, position: int) -> Any:
    if current is None:
        raise ScriptError(f"the left operand of '{op}' has no value ('{name}' is not initialized)", position)
    if _is_number(value):
        if not _is_number(current):
            raise ScriptError(
                f"operator '{op}' needs a numeric variable, but '{name}' holds {_describe(current)}", position
            )
        result = _arithmetic(op[0], _to_float(current, op, position), _to_float(value, op, position))
        return _store_number(name, current, result, op, position)
    if isinstance(value, str):
        if op != "+=":
            raise ScriptError(f"operator '{op}' cannot be used with strings", position)
        if not isinstance(current, str):
            raise ScriptError(
                f"operator '+=' cannot append a string to '{name}', which holds {_describe(current)}", position
            )
        return current + value
    raise ScriptError(f"operator '{op}' cannot be applied to {_describe(value)}", position)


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


# --------------------------------------------------------------------------------------------------------------
# Tokenizer


@dataclass(frozen=True, slots=True)
class _Token:
    kind: str  # "number", "string", "name", "op", "end"
    text: str
    position: int
    value: Any = None


def _is_ascii_digit(char: str) -> bool:
    return "0" <= char <= "9"


def _is_ident_start(char: str) -> bool:
    return ("a" <= char <= "z") or ("A" <= char <= "Z") or char == "_" or char == "@"


def _is_ident_char(char: str) -> bool:
    return ("a" <= char <= "z") or ("A" <= char <= "Z") or char == "_" or _is_ascii_digit(char)


def _skip_garbage(source: str, index: int) -> int:
    while index < len(source) and (_is_ident_char(source[index]) or source[index] == "."):
        index += 1
    return index


def _scan_number(source: str, start: int) -> tuple[_Token, int]:
    length = len(source)
    index = start
    if source[index] == "0" and index + 1 < length and source[index + 1] in "xX":
        index += 2
        digits_start = index
        while index < length and source[index] in "0123456789abcdefABCDEF":
            index += 1
        if index == digits_start or (index < length and (_is_ident_char(source[index]) or source[index] == ".")):
            end = _skip_garbage(source, index)
            raise _syntax_error(f"invalid hexadecimal literal '{source[start:end]}'", start)
        return _integer_token(source, start, index, int(source[digits_start:index], 16)), index
    while index < length and _is_ascii_digit(source[index]):
        index += 1
    is_real = False
    if index < length and source[index] == ".":
        if index + 1 < length and source[index + 1] == ".":
            pass  # "65..66" is 65 .. 66
        elif index + 1 < length and _is_ascii_digit(source[index + 1]):
            is_real = True
            index += 1
            while index < length and _is_ascii_digit(source[index]):
                index += 1
        else:
            end = _skip_garbage(source, index + 1)
            raise _syntax_error(f"invalid number literal '{source[start:end]}' (a digit must follow '.')", start)
    if index < length and source[index] in "eE":
        is_real = True
        index += 1
        if index < length and source[index] in "+-":
            index += 1
        if index >= length or not _is_ascii_digit(source[index]):
            end = _skip_garbage(source, index)
            raise _syntax_error(f"invalid number literal '{source[start:end]}' (the exponent has no digits)", start)
        while index < length and _is_ascii_digit(source[index]):
            index += 1
    if index < length and (
        _is_ident_start(source[index])
        or (source[index] == "." and not (index + 1 < length and source[index + 1] == "."))
    ):
        end = _skip_garbage(source, index)
        raise _syntax_error(f"invalid number literal '{source[start:end]}'", start)
    text = source[start:index]
    if is_real:
        value = float(text)
        if not math.isfinite(value):
            raise _syntax_error(f"the number literal '{text}' is too large", start)
        return _Token("number", text, start, value), index
    return _integer_token(source, start, index, int(text)), index


def _integer_token(source: str, start: int, end: int, value: int) -> _Token:
    if value > _INT64_MAX:
        raise _syntax_error(f"the integer literal '{source[start:end]}' does not fit 64 bits", start)
    return _Token("number", source[start:end], start, value)


def _tokenize(source: str) -> list[_Token]:
    tokens: list[_Token] = []
    length = len(source)
    index = 0
    while index < length:
        char = source[index]
        if char in " \t\n\r":
            index += 1
            continue
        start = index
        if char in "'\"":
            end = source.find(char, index + 1)
            if end < 0:
                raise _syntax_error(f"unterminated string literal (no closing {char})", start)
            tokens.append(_Token("string", source[start : end + 1], start, source[start + 1 : end]))
            index = end + 1
        elif _is_ascii_digit(char):
            token, index = _scan_number(source, index)
            tokens.append(token)
        elif _is_ident_start(char):
            index += 1
            while index < length and _is_ident_char(source[index]):
                index += 1
            text = source[start:index]
            if text == "@":
                raise _syntax_error("'@' must be followed by a variable name", start)
            if text in ("true", "false"):
                tokens.append(_Token("number", text, start, text == "true"))
            else:
                tokens.append(_Token("name", text, start, text))
        elif source[index : index + 2] in _TWO_CHAR_OPS:
            tokens.append(_Token("op", source[index : index + 2], start))
            index += 2
        elif char in _ONE_CHAR_OPS:
            tokens.append(_Token("op", char, start))
            index += 1
        else:
            raise _syntax_error(f"unexpected character {char!r}", start)
    tokens.append(_Token("end", "", length))
    return tokens


# --------------------------------------------------------------------------------------------------------------
# Parser


def _describe_token(token: _Token) -> str:
    if token.kind == "end":
        return "the end of the script"
    return f"'{token.text}'"


class _Parser:
    """Precedence climbing over the token list; nesting is bounded so hostile input cannot exhaust the stack."""

    def __init__(self, tokens: list[_Token]) -> None:
        self._tokens = tokens
        self._index = 0
        self._nesting = 0

    def _peek(self) -> _Token:
        return self._tokens[self._index]

    def _advance(self) -> _Token:
        token = self._tokens[self._index]
        if token.kind != "end":
            self._index += 1
        return token

    def _at_op(self, *ops: str) -> bool:
        token = self._tokens[self._index]
        return token.kind == "op" and token.text in ops

    def _enter(self, position: int) -> None:
        self._nesting += 1
        if self._nesting > MAX_NESTING:
            raise _syntax_error(f"the script is nested deeper than {MAX_NESTING} levels", position)

    def _leave(self) -> None:
        self._nesting -= 1

    @staticmethod
    def _depth(position: int, *children: Node) -> int:
        depth = 1 + max(child.depth for child in children)
        if depth > MAX_NESTING:
            raise _syntax_error(f"the script is nested deeper than {MAX_NESTING} levels", position)
        return depth

    def parse_statements(self) -> tuple[Node, ...]:
        statements: list[Node] = []
        while True:
            while self._at_op(";"):
                self._advance()
            if self._peek().kind == "end":
                break
            statements.append(self._expression())
            token = self._peek()
            if token.kind != "end" and not self._at_op(";"):
                raise _syntax_error(
                    f"expected ';' or the end of the script, but found {_describe_token(token)}", token.position
                )
        if not statements:
            raise _syntax_error("the script is empty", 0)
        return tuple(statements)

    def _expression(self) -> Node:
        left = self._ternary()
        token = self._peek()
        if token.kind == "op" and token.text in _ASSIGN_OPS:
            if not isinstance(left, Name):
                raise _syntax_error(f"the left side of '{token.text}' must be a variable name", token.position)
            self._advance()
            self._enter(token.position)
            value = self._expression()
            self._leave()
            return Assignment(left.name, token.text, value, token.position, self._depth(token.position, value))
        return left

    def _ternary(self) -> Node:
        condition = self._binary(0)
        if not self._at_op("?"):
            return condition
        question = self._advance()
        self._enter(question.position)
        then = self._expression()
        colon = self._peek()
        if not self._at_op(":"):
            raise _syntax_error(
                f"expected ':' of the '?' at character {question.position}, but found {_describe_token(colon)}",
                colon.position,
            )
        self._advance()
        otherwise = self._ternary()
        self._leave()
        depth = self._depth(question.position, condition, then, otherwise)
        return Ternary(condition, then, otherwise, question.position, depth)

    def _binary(self, min_level: int) -> Node:
        left = self._unary()
        while True:
            token = self._peek()
            level = _BINARY_LEVEL.get(token.text) if token.kind == "op" else None
            if level is None or level < min_level:
                return left
            rest: list[tuple[str, int, Node]] = []
            while token.kind == "op" and _BINARY_LEVEL.get(token.text) == level:
                self._advance()
                self._enter(token.position)
                right = self._binary(level + 1)
                self._leave()
                rest.append((token.text, token.position, right))
                token = self._peek()
            depth = self._depth(rest[0][1], left, *(node for _, _, node in rest))
            if level == _COMPARISON_LEVEL:
                left = Comparison(left, tuple(rest), depth)
            else:
                left = Binary(left, tuple(rest), depth)

    def _unary(self) -> Node:
        token = self._peek()
        if token.kind == "op" and token.text in _UNARY_OPS:
            self._advance()
            self._enter(token.position)
            operand = self._unary()
            self._leave()
            return Unary(token.text, operand, token.position, self._depth(token.position, operand))
        return self._primary()

    def _primary(self) -> Node:
        token = self._advance()
        if token.kind in ("number", "string"):
            return Literal(token.value, token.position)
        if token.kind == "name":
            return Name(token.text, token.position)
        if token.kind == "op" and token.text == "(":
            self._enter(token.position)
            inner = self._expression()
            self._leave()
            closing = self._peek()
            if not self._at_op(")"):
                raise _syntax_error(
                    f"expected ')' to close the '(' at character {token.position}, "
                    f"but found {_describe_token(closing)}",
                    closing.position,
                )
            self._advance()
            return inner
        raise _syntax_error(f"expected a value, a variable or '(', but found {_describe_token(token)}", token.position)


def _walk(node: Node) -> list[Node]:
    found: list[Node] = []
    pending: list[Node] = [node]
    while pending:
        current = pending.pop()
        found.append(current)
        if isinstance(current, Unary):
            pending.append(current.operand)
        elif isinstance(current, Binary | Comparison):
            pending.append(current.first)
            pending.extend(child for _, _, child in current.rest)
        elif isinstance(current, Ternary):
            pending.extend((current.condition, current.then, current.otherwise))
        elif isinstance(current, Assignment):
            pending.append(current.value)
    return found


def _parse(source: str) -> tuple[Node, ...]:
    if not isinstance(source, str):
        raise ScriptError(f"a script must be a string, not {type(source).__name__}")
    if len(source) > MAX_SOURCE_LENGTH:
        raise ScriptError(f"the script is {len(source)} characters long; at most {MAX_SOURCE_LENGTH} are allowed")
    return _Parser(_tokenize(source)).parse_statements()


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
