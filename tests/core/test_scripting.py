"""The BehaviorTree.CPP v4 scripting language: grammar, precedence, BT::Any typing, assignments, errors, hostile input.

Expected values follow BehaviorTree.CPP 4.x (``operators.hpp``, ``script_tokenizer.cpp``,
``tests/script_parser_test.cpp``); see ``docs/scripting.md`` for the rules and the deliberate differences.
"""

from __future__ import annotations

import contextlib
import html
import math
import re
import time
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dream_bt.scripting import (
    MAX_NESTING,
    MAX_SOURCE_LENGTH,
    DictEnvironment,
    Script,
    ScriptError,
    evaluate,
    is_truthy,
    parse_script,
)


def run(source: str, values: dict[str, Any] | None = None, enums: dict[str, int] | None = None) -> Any:
    """Evaluate ``source`` in a fresh dict environment."""
    return evaluate(source, DictEnvironment(values, enums))


def same(actual: Any, expected: Any) -> bool:
    """Equal value and equal Python type (so ``1.0`` is not ``1`` and ``True`` is not ``1``)."""
    if isinstance(expected, float) and math.isnan(expected):
        return isinstance(actual, float) and math.isnan(actual)
    return type(actual) is type(expected) and actual == expected


# ---------------------------------------------------------------------------------------------------------------
# Literals


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("628", 628),
        ("0x100", 256),
        ("0X100", 256),
        ("0xff", 255),
        ("3.14", 3.14),
        ("3.14e2", 314.0),
        ("3.14e-2", 0.0314),
        ("3e2", 300.0),
        ("3E+2", 300.0),
        ("3e-2", 0.03),
        ("'hello world '", "hello world "),
        ('"double quoted"', "double quoted"),
        ("''", ""),
        ("true", True),
        ("false", False),
        ("9223372036854775807", 2**63 - 1),
    ],
)
def test_literal_value_and_type(source: str, expected: Any) -> None:
    assert same(run(source), expected)


def test_strings_have_no_escapes() -> None:
    with pytest.raises(ScriptError, match="expected ';' or the end of the script, but found ''s''"):
        parse_script("'it''s'")


def test_negative_literal_is_unary_minus_giving_a_double() -> None:
    # BT.CPP 4.10 tokenizes '-628' as '-' and 628; ExprUnaryArithmetic returns a double.
    assert same(run("-628"), -628.0)


def test_negative_real_literal() -> None:
    assert same(run("-3.14"), -3.14)


@pytest.mark.parametrize(
    "source",
    ["0X100g", "0X100.", "3foo", "65.", "65.43foo", "0x", "0xG", "3e", "3e+", "1.2.3", ".5", "9223372036854775808"],
)
def test_malformed_number_is_a_syntax_error(source: str) -> None:
    with pytest.raises(ScriptError, match="syntax error"):
        parse_script(source)


def test_unterminated_string_is_a_syntax_error_at_the_quote() -> None:
    with pytest.raises(ScriptError) as caught:
        parse_script("x := 'hello")
    assert caught.value.position == 5


def test_identifier_that_is_not_defined_fails_only_when_evaluated() -> None:
    script = parse_script("foo")
    with pytest.raises(ScriptError, match="variable 'foo' is not defined"):
        script.evaluate(DictEnvironment())


@pytest.mark.parametrize("name", ["x", "_x", "x1", "snake_case_2", "@x", "@root_var", "CamelCase"])
def test_identifier_forms(name: str) -> None:
    assert run(name, {name: 7}) == 7


def test_true_is_a_keyword_but_capitalised_true_is_a_name() -> None:
    assert run("True", {"True": "a name"}) == "a name"


# ---------------------------------------------------------------------------------------------------------------
# Arithmetic and typing


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("1 + 2", 3.0),
        ("7 - 10", -3.0),
        ("3 * 4", 12.0),
        ("5 / 2", 2.5),
        ("6 / 3", 2.0),
        ("1.5 + 1.5", 3.0),
        ("true + true", 2.0),
        ("-(3 + 2)", -5.0),
        ("10 + -3", 7.0),
        ("- -3", 3.0),
        ("--3", 3.0),
    ],
)
def test_arithmetic_always_gives_a_double(source: str, expected: float) -> None:
    assert same(run(source), expected)


def test_integer_literal_stays_an_integer_until_arithmetic() -> None:
    assert same(run("x := 3; x"), 3)


@pytest.mark.parametrize(
    ("source", "expected"),
    [("1/0", math.inf), ("-1/0", -math.inf), ("1/-0.0", -math.inf), ("0/0", math.nan), ("x:=1.0; x/=0; x", math.inf)],
)
def test_division_by_zero_follows_ieee_doubles(source: str, expected: float) -> None:
    assert same(run(source), expected)


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("5 & 3", 1.0),
        ("5 | 3", 7.0),
        ("5 ^ 3", 6.0),
        ("6.0 & 3", 2.0),
        ("-1 & 255", 255.0),
        ("~0", -1.0),
        ("~5", -6.0),
        ("~5.7", -6.0),
        ("0xF0 | 0x0F", 255.0),
    ],
)
def test_bitwise_operators(source: str, expected: float) -> None:
    assert same(run(source), expected)


@pytest.mark.parametrize("source", ["5 ^ 5.1", "1.5 & 1", "1 | 0.5", "'a' & 1", "~'a'", "~(1/0)"])
def test_bitwise_needs_integers(source: str) -> None:
    with pytest.raises(ScriptError):
        run(source)


def test_bitwise_error_names_the_operator() -> None:
    with pytest.raises(ScriptError, match=r"operator '\^' needs integer operands"):
        run("y ^ 5.1", {"y": 5})


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("'hello' + ' ' + 'world'", "hello world"),
        ("'a' .. 'b'", "ab"),
        ("'n=' .. 42", "n=42"),
        ("42 .. '!'", "42!"),
        ("'pi=' .. 3.14", "pi=3.140000"),  # std::to_string(double) is printf %f
        ("'x' .. (1 + 1)", "x2.000000"),
        ("'flag=' .. true", "flag=1"),
        ("'a' .. 1 + 2", "a3.000000"),  # '..' is looser than '+'
    ],
)
def test_string_concatenation(source: str, expected: str) -> None:
    assert same(run(source), expected)


def test_concat_after_integer_literal_is_not_a_real() -> None:
    assert run("A:='65'; B:='66'; A..B") == "6566"


@pytest.mark.parametrize("source", ["1 .. 2", "'a' + 1", "1 + 'a'", "'a' - 'b'", "'a' * 2", "-'a'"])
def test_operations_not_permitted_on_strings(source: str) -> None:
    with pytest.raises(ScriptError):
        run(source)


def test_minus_on_string_names_the_operator() -> None:
    with pytest.raises(ScriptError, match="operator '-' cannot be applied to the string 'a'"):
        run("-'a'")


def test_arithmetic_on_an_object_is_an_error() -> None:
    with pytest.raises(ScriptError, match="operator '\\+' cannot be applied"):
        run("p + 1", {"p": object()})


# ---------------------------------------------------------------------------------------------------------------
# Comparisons


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("3 < 5", 1.0),
        ("5 > 3", 1.0),
        ("5 != 3", 1.0),
        ("5 == 3", 0.0),
        ("3 <= 3", 1.0),
        ("3 >= 4", 0.0),
        ("'hello' == 'hello'", 1.0),
        ("'hello' != 'world'", 1.0),
        ("'hello' < 'world'", 1.0),
        ("'hello' > 'world'", 0.0),
        ("0.1 + 0.2 == 0.3", 1.0),
        ("1 == 1.00000001", 1.0),  # doubles are equal within float epsilon, as in BT.CPP
        ("1 == 1.001", 0.0),
        ("true == 1", 1.0),
    ],
)
def test_comparison_gives_a_double_one_or_zero(source: str, expected: float) -> None:
    assert same(run(source), expected)


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("1 < 2 < 3", 1.0),
        ("3 > 2 > 1", 1.0),
        ("1 < 2 > 3", 0.0),
        ("5 == 5 == 5", 1.0),
        ("5 == 5 != 3", 1.0),
        ("1 <= 2 <= 3", 1.0),
        ("3 >= 2 >= 1", 1.0),
    ],
)
def test_chained_comparisons(source: str, expected: float) -> None:
    assert same(run(source), expected)


def test_chained_comparison_stops_at_the_first_false_pair() -> None:
    env = DictEnvironment()
    assert evaluate("2 < 1 < (x := 5)", env) == 0.0
    assert "x" not in env.values


@pytest.mark.parametrize(
    ("source", "values", "expected"),
    [
        ("s == 42", {"s": "42"}, 1.0),
        ("42 == s", {"s": "42"}, 1.0),
        ("s > 40", {"s": "42"}, 1.0),
        ("s == 2.5", {"s": " 2.5 "}, 1.0),
        ("s == true", {"s": "true"}, 1.0),
        ("s == 0", {"s": "false"}, 1.0),
        ("s == RED", {"s": "RED"}, 1.0),
        ("par1 == par2", {"par1": "3", "par2": 3}, 1.0),
        ("par1 != par2", {"par1": "3", "par2": 4}, 1.0),
    ],
)
def test_string_compared_with_number_is_converted(source: str, values: dict[str, Any], expected: float) -> None:
    assert same(run(source, values, {"RED": 1}), expected)


def test_non_numeric_string_compared_with_number_is_an_error() -> None:
    with pytest.raises(ScriptError, match="cannot convert the string 'hello' to a number"):
        run("s == 1", {"s": "hello"})


def test_comparing_unrelated_types_is_an_error() -> None:
    with pytest.raises(ScriptError, match="operator '==' cannot compare"):
        run("p == 1", {"p": [1]})


def test_comparison_with_negative_number_issue_832() -> None:
    assert run("A:=0; A!=-1") == 1.0
    assert run("A:=-1; A!=-1") == 0.0
    assert run("A:=0; A==-1") == 0.0
    assert run("A:=0; A>-1") == 1.0
    assert run("A:=0; A<-1") == 0.0


# ---------------------------------------------------------------------------------------------------------------
# Logic and truthiness


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("!true", 0.0),
        ("!false", 1.0),
        ("!!true", 1.0),
        ("!0", 1.0),
        ("!2.5", 0.0),
        ("true && false", 0.0),
        ("true || false", 1.0),
        ("1 && 2", 1.0),
        ("0 || 0.0", 0.0),
        ("false || true && true", 1.0),
        ("false && true || true", 1.0),
        ("true || true && false", 1.0),  # && binds tighter than ||
        ("true && (6 | 0)", 1.0),
        ("!s", 0.0),
    ],
)
def test_logical_operators_give_a_double(source: str, expected: float) -> None:
    assert same(run(source, {"s": "true"}), expected)


def test_logical_operators_evaluate_both_sides_like_bt_cpp() -> None:
    env = DictEnvironment()
    evaluate("false && (x := 1)", env)
    assert env.values["x"] == 1


def test_logical_operator_on_unconvertible_string_is_an_error() -> None:
    with pytest.raises(ScriptError, match="operator '&&' cannot convert the string 'abc'"):
        run("s && true", {"s": "abc"})


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (True, True),
        (False, False),
        (1, True),
        (0, False),
        (2, True),
        (0.0, False),
        (-0.5, True),
        (math.nan, True),
        ("true", True),
        ("True", True),
        ("FALSE", False),
        ("1", True),
        ("0", False),
        ("0.0", False),
        ("3.5", True),
    ],
)
def test_is_truthy(value: Any, expected: bool) -> None:
    assert is_truthy(value) is expected


@pytest.mark.parametrize("value", [None, "", "maybe", object(), [1]])
def test_is_truthy_rejects_values_without_a_boolean_reading(value: Any) -> None:
    with pytest.raises(ScriptError):
        is_truthy(value)


# ---------------------------------------------------------------------------------------------------------------
# Ternary


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("true ? 1 : 2", 1),
        ("false ? 1 : 2", 2),
        ("true ? 2 + 3 : 10", 5.0),
        ("false ? 10 : 2 + 3", 5.0),
        ("3 > 2 ? 'yes' : 'no'", "yes"),
        ("3 < 2 ? 'yes' : 'no'", "no"),
        ("0 ? 'a' : 1 ? 'b' : 'c'", "b"),  # the else branch nests to the right
        ("s ? 'a' : 'b'", "a"),
    ],
)
def test_ternary(source: str, expected: Any) -> None:
    assert same(run(source, {"s": "42"}), expected)


def test_ternary_evaluates_only_the_chosen_branch() -> None:
    assert run("true ? 1 : undefined_variable") == 1


def test_ternary_branch_may_assign() -> None:
    env = DictEnvironment()
    evaluate("true ? (x := 'set') : 0", env)
    assert env.values["x"] == "set"


def test_ternary_without_colon_is_a_syntax_error() -> None:
    with pytest.raises(ScriptError, match="expected ':'"):
        parse_script("a ? b")


# ---------------------------------------------------------------------------------------------------------------
# Precedence


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("2 + 3 * 4 - 1", 13.0),
        ("(2 + 3) * 4", 20.0),
        ("2 * (3 + 4)", 14.0),
        ("5 - 2 + 1", 4.0),
        ("10 - 3 - 2", 5.0),
        ("12 / 3 / 2", 2.0),
        ("12 / 3 * 2", 8.0),
        ("-2 * 3", -6.0),
        ("6 | 3 & 5", 7.0),
        ("1 | 2 ^ 3", 0.0),  # '|' and '^' share a level, left to right
        ("1 + 1 == 2", 1.0),
        ("4 & 1 == 0", 1.0),  # bitwise binds tighter than comparison
        ("1 < 2 == 1", 0.0),  # a chain, not (1 < 2) == 1: it compares 1 < 2 and 2 == 1
        ("y == x && x == 3", 0.0),
        ("y == x || x == 3", 1.0),
        ("!x == 0", 1.0),  # unary binds tightest: (!x) == 0
        ("x > 1 ? 'big' : 'small'", "big"),
    ],
)
def test_precedence(source: str, expected: Any) -> None:
    assert same(run(source, {"x": 3, "y": 5}), expected)


# ---------------------------------------------------------------------------------------------------------------
# Statements and assignment


def test_value_of_a_script_is_its_last_statement() -> None:
    assert run("a:=10; b:=20; a+b") == 30.0


def test_empty_statements_are_skipped() -> None:
    env = DictEnvironment()
    evaluate("a:=1;;; b:=2;;", env)
    assert env.values == {"a": 1, "b": 2}


def test_newlines_are_whitespace() -> None:
    env = DictEnvironment()
    evaluate("A:=5;\nB:=6\r\n", env)
    assert env.values == {"A": 5, "B": 6}


@pytest.mark.parametrize("source", ["", "   ", "\t\n\r", ";;"])
def test_empty_script_is_an_error(source: str) -> None:
    with pytest.raises(ScriptError, match="the script is empty"):
        parse_script(source)


def test_statements_need_a_separator() -> None:
    with pytest.raises(ScriptError) as caught:
        parse_script("a := 1 b := 2")
    assert caught.value.position == 7


def test_create_assignment_creates() -> None:
    env = DictEnvironment()
    assert evaluate("x := 3", env) == 3
    assert same(env.values["x"], 3)


def test_assign_existing_to_missing_variable_is_an_error() -> None:
    env = DictEnvironment()
    with pytest.raises(ScriptError, match="'new_var' does not exist \\(use ':=' to create it\\)"):
        evaluate("new_var = 69", env)
    assert env.values == {}


@pytest.mark.parametrize("op", ["+=", "-=", "*=", "/="])
def test_compound_assignment_to_missing_variable_is_an_error(op: str) -> None:
    with pytest.raises(ScriptError, match="does not exist"):
        run(f"missing {op} 1")


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("x += 1", 4),
        ("x -= 1", 2),
        ("x *= 2", 6),
        ("x /= 3", 1),
        ("r += 1", 3.5),
        ("r /= 2", 1.25),
        ("s += ' world'", "hello world"),
    ],
)
def test_compound_assignment_keeps_the_variable_type(source: str, expected: Any) -> None:
    env = DictEnvironment({"x": 3, "r": 2.5, "s": "hello"})
    result = evaluate(source, env)
    assert same(result, expected)


def test_compound_assignment_that_would_truncate_an_integer_is_an_error() -> None:
    with pytest.raises(ScriptError, match=r"cannot store the number 1\.5 in 'x'"):
        run("x := 3; x /= 2")


@pytest.mark.parametrize("source", ["s -= 'a'", "s *= 2", "n += 'a'", "u += 1"])
def test_compound_assignment_type_errors(source: str) -> None:
    with pytest.raises(ScriptError):
        run(source, {"s": "text", "n": 1, "u": None})


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("x = 5", 5),
        ("x := 5.0", 5),  # an integer variable stays an integer
        ("x = '7'", 7.0),  # a string into a number variable is converted (to a double)
        ("x = RED", 1),
        ("r = 1", 1.0),
        ("s = 'new'", "new"),
        ("b = 0", False),
        ("b = true", True),
        ("n = 'anything'", "anything"),  # an entry without a value takes any type
    ],
)
def test_assignment_to_existing_variable_converts_to_its_type(source: str, expected: Any) -> None:
    env = DictEnvironment({"x": 3, "r": 2.5, "s": "old", "b": True, "n": None}, {"RED": 1})
    evaluate(source, env)
    name = source.split()[0]
    assert same(env.values[name], expected)


@pytest.mark.parametrize("source", ["x = A", "x = 'msg'", "A = 1.0", "x := 2.5", "p = 1", "A = p"])
def test_assignment_cannot_change_a_variable_type(source: str) -> None:
    env = DictEnvironment({"x": 3, "A": "hello", "p": [1, 2]})
    with pytest.raises(ScriptError):
        evaluate(source, env)


def test_assignment_error_names_the_variable() -> None:
    with pytest.raises(ScriptError, match=r"cannot assign the number 1\.0 to 'A', which holds the string 'hello'"):
        run("A = 1.0", {"A": "hello"})


def test_assignment_of_an_object_of_the_same_type() -> None:
    env = DictEnvironment({"p": [1], "q": [2, 3]})
    evaluate("p = q", env)
    assert env.values["p"] == [2, 3]


@pytest.mark.parametrize("source", ["'hello' = 'world'", "'hello' = 2.0", "3.0 = 2.0", "a + b := 1", "(a) + 1 += 2"])
def test_assignment_to_a_non_variable_is_a_syntax_error(source: str) -> None:
    with pytest.raises(ScriptError, match="must be a variable name"):
        parse_script(source)


def test_parenthesized_name_is_assignable() -> None:
    assert run("(x) := 4; x") == 4


def test_assignment_is_right_associative() -> None:
    env = DictEnvironment()
    evaluate("a := b := 2", env)
    assert env.values == {"b": 2, "a": 2}


def test_assignment_of_uninitialized_value_is_an_error() -> None:
    with pytest.raises(ScriptError, match="right operand of ':=' has no value"):
        run("y := x", {"x": None})


def test_arithmetic_on_uninitialized_value_is_an_error() -> None:
    with pytest.raises(ScriptError, match="left operand of '\\+' has no value"):
        run("x + 1", {"x": None})


@pytest.mark.parametrize("source", ["x < 0", "x == 0", "x > 0", "x + 1", "x += 1", "!x", "-x", "x ? 1 : 2"])
def test_not_initialized_variable_is_an_error(source: str) -> None:
    with pytest.raises(ScriptError, match="no value"):
        run(source, {"x": None})


def test_root_blackboard_names_are_passed_as_written() -> None:
    env = DictEnvironment()
    evaluate("@count := 1; @count += 1", env)
    assert env.values == {"@count": 2}


# ---------------------------------------------------------------------------------------------------------------
# Enums


def test_enum_evaluates_to_its_number() -> None:
    # BT.CPP's ExprName returns Any(double(value)).
    assert same(run("RED", enums={"RED": 1}), 1.0)


def test_enums_are_looked_up_before_variables() -> None:
    assert run("RED", {"RED": "variable"}, {"RED": 1}) == 1.0


def test_enums_basic() -> None:
    env = DictEnvironment(enums={"RED": 1, "BLUE": 3, "GREEN": 5})
    evaluate("A:=RED; B:=RED; C:=BLUE", env)
    assert evaluate("A==B", env) == 1.0
    assert evaluate("A!=C", env) == 1.0
    assert env.values["C"] == 3


def test_enums_from_bt_cpp_xml_test() -> None:
    env = DictEnvironment(enums={"THE_ANSWER": 42, "RED": 1, "BLUE": 3, "GREEN": 5})
    evaluate("A:=THE_ANSWER; color1:=RED; color2:=BLUE; color3:=GREEN", env)
    assert env.values == {"A": 42.0, "color1": 1.0, "color2": 3.0, "color3": 5.0}


# ---------------------------------------------------------------------------------------------------------------
# BehaviorTree.CPP's own tests and tutorial


def test_bt_cpp_equations_sequence() -> None:
    """``ParserTest.Equations`` of BT.CPP's ``tests/script_parser_test.cpp``, step by step on one blackboard."""
    env = DictEnvironment()
    steps: list[tuple[str, Any]] = [
        ("x:= 3; y:=5; x+y", 8.0),
        ("x+=1", 4),
        ("x += 1", 5),
        ("x-=1", 4),
        ("x -= 1", 3),
        ("x*=2", 6),
        ("-x", -6.0),
        ("x/=2", 3),
        ("y", 5),
        ("y/2", 2.5),
        ("y*2", 10.0),
        ("y-x", 2.0),
        ("y & x", float(5 & 3)),
        ("y | x", float(5 | 3)),
        ("y ^ x", float(5 ^ 3)),
        ("A:='hello'; B:=' '; C:='world'; A+B+C", "hello world"),
        ("A= '   right'; B= ' center '; C= 'left    '  ", "left    "),
        ("x < y", 1.0),
        ("y > x", 1.0),
        ("y != x", 1.0),
        ("y == x", 0.0),
        ("y == x ? 'T' : 'F'", "F"),
        ("y != x ? 'T' : 'F'", "T"),
        ("y == 5", 1.0),
        ("x == 3", 1.0),
        (" true ", True),
        (" 'true' ", "true"),
        ("v1:= true; v2:= false", False),
        (" v2 = true ", True),
        (" v2 = !false ", True),
        (" v2 = !v2 ", False),
        ("v1 && v2", 0.0),
        ("v1 || v2", 1.0),
        ("(y == x) && (x == 3)", 0.0),
        ("(y == x) || (x == 3)", 1.0),
        (" y == x  &&  x == 3 ", 0.0),
        (" y == x  ||  x == 3 ", 1.0),
        (" par1:='3'; par2:=3; par1==par2", 1.0),
        (" par1:='3'; par2:=4; par1!=par2", 1.0),
    ]
    for source, expected in steps:
        assert same(evaluate(source, env), expected), source
    assert env.values["A"] == "   right"
    assert env.values["B"] == " center "


def test_bt_cpp_equations_errors() -> None:
    env = DictEnvironment({"x": 3, "y": 5, "A": "hello"})
    for source in ["x=A", "x='msg'", "A=1.0", " 'hello' = 'world' ", " 'hello' = 2.0 ", " 3.0 = 2.0 ", "new_var=69"]:
        with pytest.raises(ScriptError):
            evaluate(source, env)
    assert sorted(env.values) == ["A", "x", "y"]


def test_bt_cpp_operator_associativity_issue_1029() -> None:
    env = DictEnvironment()
    assert evaluate("A:='hello'; B:=' world'; A .. B", env) == "hello world"
    assert evaluate("A .. ' ' .. B", env) == "hello  world"


def _t09_scripts(shared_dir: Path) -> tuple[list[str], str]:
    text = (shared_dir / "data/bt_xml/btcpp_examples_embedded/t09_scripting.xml").read_text()
    codes = [html.unescape(code) for code in re.findall(r'<Script code="([^"]*)"', text)]
    condition = html.unescape(re.findall(r'<Precondition if="([^"]*)"', text)[0])
    return codes, condition


def test_t09_scripting_tutorial(shared_dir: Path) -> None:
    codes, condition = _t09_scripts(shared_dir)
    env = DictEnvironment(enums={"RED": 0, "BLUE": 1, "GREEN": 2, "THE_ANSWER": 42})
    for code in codes:
        evaluate(code, env)
    assert env.values == {"msg": "hello world", "A": 42.0, "B": 3.14, "color": 0.0}
    assert is_truthy(evaluate(condition, env))


def test_t09_precondition_variables(shared_dir: Path) -> None:
    _, condition = _t09_scripts(shared_dir)
    assert parse_script(condition).variables() == {"A", "B", "color", "BLUE"}


# ---------------------------------------------------------------------------------------------------------------
# Script API


def test_variables_and_assigned() -> None:
    script = parse_script("a := b + @c; d += 1; e = f ? g : h")
    assert script.variables() == {"a", "b", "@c", "d", "e", "f", "g", "h"}
    assert script.assigned() == {"a", "d", "e"}


def test_parse_script_is_cached() -> None:
    assert parse_script("x + 1") is parse_script("x + 1")


def test_script_equality_is_by_source() -> None:
    assert Script("x + 1") == parse_script("x + 1")


def test_script_is_immutable() -> None:
    script = parse_script("x")
    with pytest.raises(AttributeError):
        script.source = "y"  # type: ignore[misc]


def test_script_error_is_a_value_error() -> None:
    assert issubclass(ScriptError, ValueError)


def test_syntax_error_position_and_message() -> None:
    with pytest.raises(ScriptError) as caught:
        parse_script("x := (1 + )")
    assert caught.value.position == 10
    assert str(caught.value) == "syntax error at character 10: expected a value, a variable or '(', but found ')'"


def test_unclosed_parenthesis() -> None:
    with pytest.raises(ScriptError, match="expected '\\)' to close the '\\(' at character 0") as caught:
        parse_script("(1 + 2")
    assert caught.value.position == 6


@pytest.mark.parametrize(("source", "position"), [("x $ 1", 2), ("a = = b", 4), ("1 +", 3), ("@", 0), ("x := é", 5)])
def test_syntax_error_positions(source: str, position: int) -> None:
    with pytest.raises(ScriptError) as caught:
        parse_script(source)
    assert caught.value.position == position


def test_runtime_error_carries_the_position_of_the_name() -> None:
    with pytest.raises(ScriptError) as caught:
        run("1 + missing")
    assert caught.value.position == 4


def test_runtime_error_message_is_one_sentence() -> None:
    with pytest.raises(ScriptError) as caught:
        run("missing")
    assert str(caught.value) == "variable 'missing' is not defined"


def test_huge_integer_from_environment_is_a_script_error() -> None:
    with pytest.raises(ScriptError):
        run("x + 1", {"x": 10**400})


# ---------------------------------------------------------------------------------------------------------------
# Hostile input


def test_source_longer_than_the_limit_is_rejected() -> None:
    with pytest.raises(ScriptError, match=f"at most {MAX_SOURCE_LENGTH}"):
        parse_script("1" + " " * MAX_SOURCE_LENGTH)


def test_source_at_the_limit_is_accepted() -> None:
    assert run("1" + " " * (MAX_SOURCE_LENGTH - 1)) == 1


@pytest.mark.parametrize(
    "source",
    [
        "(" * 10000,
        "(" * 4000,
        "(" * (MAX_NESTING + 1) + "1" + ")" * (MAX_NESTING + 1),
        "-" * 4000 + "1",
        "!" * 100 + "x",
        "a ? " * 1000 + "1",
        "x := " * 800 + "1",
        "1 + (" * 600 + "1" + ")" * 600,
    ],
)
def test_deep_nesting_is_rejected_quickly(source: str) -> None:
    started = time.perf_counter()
    with pytest.raises(ScriptError):
        parse_script(source)
    assert time.perf_counter() - started < 1.0


def test_nesting_at_the_limit_is_accepted() -> None:
    depth = MAX_NESTING - 1
    assert run("(" * depth + "1" + ")" * depth) == 1


def test_deeply_nested_error_message() -> None:
    with pytest.raises(ScriptError, match=f"nested deeper than {MAX_NESTING} levels"):
        parse_script("(" * 100 + "1" + ")" * 100)


def test_long_flat_chain_is_accepted_and_evaluates() -> None:
    source = "+".join(["1"] * 2000)
    assert run(source) == 2000.0


def test_many_statements_are_accepted() -> None:
    env = DictEnvironment()
    evaluate("x := 0;" + "x += 1;" * 500, env)
    assert env.values["x"] == 500


# ---------------------------------------------------------------------------------------------------------------
# Properties


def _expressions() -> st.SearchStrategy[tuple[str, float]]:
    """Random arithmetic over small integers with its reference value, computed the way C++ doubles would."""
    leaves = st.integers(min_value=0, max_value=9).map(lambda n: (str(n), float(n)))

    def extend(children: st.SearchStrategy[tuple[str, float]]) -> st.SearchStrategy[tuple[str, float]]:
        def combine(left: tuple[str, float], op: str, right: tuple[str, float]) -> tuple[str, float]:
            value = {"+": left[1] + right[1], "-": left[1] - right[1], "*": left[1] * right[1]}[op]
            return f"({left[0]} {op} {right[0]})", value

        binary = st.builds(combine, children, st.sampled_from("+-*"), children)
        negated = children.map(lambda child: (f"-{child[0]}", -child[1]))
        return binary | negated

    return st.recursive(leaves, extend, max_leaves=20)


@settings(max_examples=200, deadline=None)
@given(_expressions())
def test_parenthesized_arithmetic_matches_reference(case: tuple[str, float]) -> None:
    source, expected = case
    assert run(source) == expected


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.integers(min_value=0, max_value=20), min_size=1, max_size=12),
    st.lists(st.sampled_from("+-*"), min_size=11, max_size=11),
)
def test_flat_arithmetic_follows_precedence(numbers: list[int], ops: list[str]) -> None:
    source = str(numbers[0])
    terms: list[float] = [float(numbers[0])]
    signs: list[str] = ["+"]
    for number, op in zip(numbers[1:], ops, strict=False):
        source += f" {op} {number}"
        if op == "*":
            terms[-1] = terms[-1] * number
        else:
            terms.append(float(number))
            signs.append(op)
    expected = terms[0]
    for sign, term in zip(signs[1:], terms[1:], strict=True):
        expected = expected + term if sign == "+" else expected - term
    assert run(source) == expected


@settings(max_examples=200, deadline=None)
@given(st.integers(min_value=0, max_value=2**63 - 1))
def test_integer_literal_round_trip(number: int) -> None:
    assert same(run(str(number)), number)


@settings(max_examples=200, deadline=None)
@given(st.integers(min_value=0, max_value=2**63 - 1))
def test_hex_literal_round_trip(number: int) -> None:
    assert same(run(hex(number)), number)


@settings(max_examples=200, deadline=None)
@given(st.floats(min_value=0.0, allow_nan=False, allow_infinity=False))
def test_real_literal_round_trip(number: float) -> None:
    text = repr(number)
    if "." not in text and "e" not in text:
        text += ".0"
    assert same(run(text), number)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.characters(codec="utf-8", exclude_characters="'"), max_size=50))
def test_string_literal_round_trip(text: str) -> None:
    assert same(run(f"'{text}'"), text)


@settings(max_examples=200, deadline=None)
@given(st.integers(min_value=-50, max_value=50), st.integers(min_value=-50, max_value=50))
def test_comparisons_match_python(left: int, right: int) -> None:
    env = DictEnvironment({"a": left, "b": right})
    assert evaluate("a < b", env) == float(left < right)
    assert evaluate("a >= b", env) == float(left >= right)
    assert evaluate("a == b", env) == float(left == right)
    assert evaluate("a & b", env) == float(left & right)


@settings(max_examples=500, deadline=None)
@given(st.text(alphabet="ab1 0x.'\"@_+-*/&|^~!<>=?:();e", max_size=40))
def test_any_text_either_works_or_raises_script_error(source: str) -> None:
    try:
        script = parse_script(source)
    except ScriptError:
        return
    with contextlib.suppress(ScriptError):
        script.evaluate(DictEnvironment({"a": 1, "b": "2"}))
