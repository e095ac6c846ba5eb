"""Port values: blackboard references, text-to-type conversion and the type names palettes show.

Ports themselves are py_trees' :class:`py_trees.ports.PortInformation`, declared by each node class in
``INPUT_PORTS`` / ``OUTPUT_PORTS``. This module adds what BehaviorTree.CPP files need on top: a port written
as ``{key}`` reads the blackboard, anything else is a literal converted from text to the port's type, and a
blackboard entry that holds text (as ``SetBlackboard`` writes) is converted when a typed port reads it.

A domain type converts from text when it defines ``from_bt_string(text) -> instance`` (raising ValueError).
"""

from __future__ import annotations

import math
import re
import types
import typing
from enum import Enum
from typing import Any

from py_trees.ports_utils import convert_str_to_type, is_instance_of_type

_BLACKBOARD_REF = re.compile(r"^\s*\{([^{}]*)\}\s*$")
_KEY = re.compile(r"^@?[A-Za-z_][A-Za-z0-9_.\-]*$|^=$")
_TRUE = ("true", "1", "yes", "on")
_FALSE = ("false", "0", "no", "off")

# What BehaviorTree.CPP reads as a number when a text has no declared type: an optional minus sign, then
# digits (an int; Python's int also holds every int64), or a decimal/exponent form (a double).
_INT_TEXT = re.compile(r"^-?[0-9]+$")
_REAL_TEXT = re.compile(r"^-?([0-9]+\.[0-9]*|\.[0-9]+|[0-9]+(\.[0-9]*)?[eE][-+]?[0-9]+|\.[0-9]+[eE][-+]?[0-9]+)$")

_CPP_NAMES: dict[Any, str] = {str: "std::string", int: "int", float: "double", bool: "bool"}


def blackboard_key(text: str) -> str | None:
    """The key of a ``{key}`` reference, or ``None`` when ``text`` is a literal."""
    match = _BLACKBOARD_REF.match(text)
    return match.group(1).strip() if match else None


def is_valid_key(key: str) -> bool:
    """Whether ``key`` may name a blackboard entry (an identifier, optionally ``@``-prefixed, or ``=``)."""
    return bool(_KEY.match(key))


def type_name(data_type: Any) -> str:
    """The name a Groot2 palette shows for a port type (C++ names for the basic types)."""
    if data_type in _CPP_NAMES:
        return _CPP_NAMES[data_type]
    if typing.get_origin(data_type) is list:
        (inner,) = typing.get_args(data_type) or (str,)
        return f"std::vector<{type_name(inner)}>"
    return getattr(data_type, "__name__", str(data_type))


def literal_value(text: str) -> int | float | str:
    """A literal with no declared type, typed by its text: ``"3"`` is an int, ``"2.5"`` a double, else a string.

    This is how BehaviorTree.CPP types a literal SubTree port (``<SubTree ID="X" n="3"/>``): an integer text
    is an int (``"10000000000"`` included: BT.CPP's int64), a decimal or exponent text is a double, anything
    else (``"kitchen"``, ``"true"``, ``" 3"``, ``"0x10"``) stays the text. So ``n + 1`` inside the subtree is
    arithmetic, and a port of type ``str`` that reads the entry gets the number back as text.
    """
    if _INT_TEXT.match(text):
        return int(text)
    if _REAL_TEXT.match(text):
        return float(text)
    return text


def parse_text(text: str, data_type: Any) -> Any:
    """Convert port text to ``data_type`` the way BehaviorTree.CPP's ``convertFromString`` does.

    Raises:
        ValueError: with a message that says what was expected.
    """
    if data_type is str or data_type is Any:
        return text
    stripped = text.strip()
    if data_type is bool:
        lowered = stripped.lower()
        if lowered in _TRUE:
            return True
        if lowered in _FALSE:
            return False
        raise ValueError(f"'{text}' is not a boolean (expected true or false)")
    if data_type is int:
        try:
            return int(stripped, 0) if stripped.lower().startswith(("0x", "-0x")) else int(stripped)
        except ValueError:
            raise ValueError(f"'{text}' is not an integer") from None
    if data_type is float:
        try:
            value = float(stripped)
        except ValueError:
            raise ValueError(f"'{text}' is not a number") from None
        return value
    converter = getattr(data_type, "from_bt_string", None)
    if converter is not None:
        return converter(text)
    if isinstance(data_type, type) and issubclass(data_type, Enum):
        try:
            return data_type[stripped]
        except KeyError:
            names = ", ".join(m.name for m in data_type)
            raise ValueError(f"'{text}' is not one of {names}") from None
    ok, value = convert_str_to_type(text, data_type)
    if not ok:
        raise ValueError(f"'{text}' cannot be read as {type_name(data_type)}")
    return value


def coerce(value: Any, data_type: Any) -> Any:
    """Make a blackboard value fit a port's type, converting text and numbers as BehaviorTree.CPP's Any does.

    Raises:
        TypeError: when the value cannot be this type.
    """
    if data_type is Any or _is_instance(value, data_type):
        return value
    if isinstance(value, str):
        try:
            return parse_text(value, data_type)
        except ValueError as exc:
            raise TypeError(str(exc)) from None
    if data_type is float and isinstance(value, int | bool):
        return float(value)
    if data_type is int and isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    if data_type is int and isinstance(value, bool):
        return int(value)
    if data_type is bool and isinstance(value, int | float):
        return value != 0
    if data_type is str and isinstance(value, int | float | bool):
        return format_value(value)
    raise TypeError(f"a {type(value).__name__} value ({value!r}) cannot be used as {type_name(data_type)}")


def format_value(value: Any) -> str:
    """A value as BehaviorTree.CPP would write it to text (booleans lowercase, lists with ';')."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return ";".join(format_value(v) for v in value)
    return str(value)


def _is_instance(value: Any, data_type: Any) -> bool:
    if data_type is float and isinstance(value, bool):
        return False
    if data_type is int and isinstance(value, bool):
        return False
    if isinstance(data_type, types.UnionType) or typing.get_origin(data_type) is not None:
        try:
            return is_instance_of_type(value, data_type)
        except NotImplementedError:
            return False
    return isinstance(data_type, type) and isinstance(value, data_type)
