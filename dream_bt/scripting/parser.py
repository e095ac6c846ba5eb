"""The tokenizer and the precedence-climbing parser of scripts, hardened against hostile input."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from dream_bt.scripting.syntax import Assignment, Binary, Comparison, Literal, Name, Node, Ternary, Unary
from dream_bt.scripting.values import (
    _ASSIGN_OPS,
    _BINARY_LEVEL,
    _COMPARISON_LEVEL,
    _INT64_MAX,
    _ONE_CHAR_OPS,
    _TWO_CHAR_OPS,
    _UNARY_OPS,
    MAX_NESTING,
    MAX_SOURCE_LENGTH,
    ScriptError,
    _syntax_error,
)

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
