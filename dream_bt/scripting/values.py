"""Values of the scripting language: BehaviorTree.CPP's ``BT::Any`` typing rules, the errors and the environment.

See :mod:`dream_bt.scripting` for the language as a whole and ``docs/scripting.md`` for the rules.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from typing import Any, Protocol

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
