"""Exact input: the whitelisted grammar (never eval) and the value and vector-field parsers
(kinematics.grammar, kinematics.expressions)."""

from __future__ import annotations

import math
import string
import time

import numpy as np
import pytest
import sympy
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from kinematics.errors import ExpressionError, InputError
from kinematics.expressions import (
    parse_expression,
    parse_value,
    parse_vector_text,
    parse_vectors,
)
from kinematics.grammar import MAX_DEPTH, MAX_LENGTH, MAX_MAGNITUDE
from kinematics.radicals import is_exact

R = sympy.Rational
S2, S3, S6 = sympy.sqrt(2), sympy.sqrt(3), sympy.sqrt(6)


def same(a: sympy.Expr, b: sympy.Expr) -> bool:
    return sympy.simplify(a - b) == 0


# ------------------------------------------------------------------------------ parsing


@pytest.mark.parametrize("text, value", [
    ("sqrt(2)/4", S2 / 4),
    ("(4-sqrt(3))/4", (4 - S3) / 4),
    ("-1/2", R(-1, 2)),
    ("2*sqrt(3)/3", 2 * S3 / 3),
    ("pi/6", sympy.pi / 6),
    ("3^2", sympy.Integer(9)),
    ("2**3", sympy.Integer(8)),
    ("(12 - sqrt(3))/18", (12 - S3) / 18),
    ("-(8*sqrt(3) + 3*sqrt(6))/24", -(8 * S3 + 3 * S6) / 24),
    ("sin(pi/6)", R(1, 2)),
    ("cos(pi/4)", S2 / 2),
    ("tan(pi/3)", S3),
    ("  1 +\t2 ", sympy.Integer(3)),
    ("Pi/2", sympy.pi / 2),
    ("SQRT(4)", sympy.Integer(2)),
])
def test_book_style_strings_parse_to_the_exact_value(text: str, value: sympy.Expr) -> None:
    assert same(parse_expression(text), value)


def test_power_binds_tighter_than_unary_minus() -> None:
    assert parse_expression("-2^2") == -4
    assert parse_expression("(-2)^2") == 4
    assert parse_expression("-2**2") == -4


def test_power_is_right_associative_and_takes_a_signed_exponent() -> None:
    assert parse_expression("2^3^2") == 512
    assert parse_expression("2^-1") == R(1, 2)
    assert parse_expression("4^(1/2)") == 2
    assert parse_expression("8^-(1/3)") == R(1, 2)


def test_odd_root_of_a_negative_number_is_the_real_root() -> None:
    assert parse_expression("(-8)^(1/3)") == -2


@pytest.mark.parametrize("text, value", [
    ("0.1", R(1, 10)),
    ("0.5", R(1, 2)),
    (".5", R(1, 2)),
    ("1e-3", R(1, 1000)),
    ("2.5E+2", sympy.Integer(250)),
    ("1.", sympy.Integer(1)),
    ("0.7071", R(7071, 10000)),
])
def test_decimal_input_stays_exact_rational(text: str, value: sympy.Rational) -> None:
    parsed = parse_expression(text)
    assert parsed.is_Rational
    assert parsed == value


def test_decimal_sum_is_exact_not_floating_point() -> None:
    assert parse_expression("0.1 + 0.2") == R(3, 10)


@pytest.mark.parametrize("text, value", [
    ("−1/2", R(-1, 2)),           # U+2212, as pasted from the book
    ("π/6", sympy.pi / 6),
    ("√3/2", S3 / 2),
    ("(4 − √2)/4", (4 - S2) / 4),
    ("2×3", sympy.Integer(6)),
    ("2·3", sympy.Integer(6)),
    ("6÷4", R(3, 2)),
])
def test_unicode_from_the_book_is_accepted(text: str, value: sympy.Expr) -> None:
    assert same(parse_expression(text), value)


@pytest.mark.parametrize("text, position, fragment", [
    ("2sqrt(3)", 1, "implicit multiplication"),
    ("2√3", 1, "implicit multiplication"),
    ("(1)(2)", 3, "implicit multiplication"),
    ("__import__('os')", 0, "unexpected character '_'"),
    ("import os", 0, "unknown name 'import'; allowed: sqrt, sin, cos, tan, pi"),
    ("x", 0, "unknown name 'x'"),
    ("e", 0, "unknown name 'e'"),
    ("1/0", 1, "division by zero"),
    ("1/(sqrt(2) - sqrt(2))", 1, "division by zero"),
    ("0^-1", 1, "division by zero"),
    ("sqrt(-1)", 0, "not a real number"),
    ("(-1)^(1/2)", 4, "not a real number"),
    ("(1+2", 0, "missing ')'"),
    ("1)", 1, "unmatched ')'"),
    ("1+", 2, "found the end of the expression"),
    ("1+*2", 2, "found '*'"),
    ("sin 2", 4, "expected '(' after 'sin'"),
    ("tan(pi/2)", 0, "tan is undefined"),
    ("2^sqrt(2)", 1, "rational"),
    ("2^pi", 1, "rational"),
    ("1e", 2, "expected digits after 'e'"),
    ("1.2.3", 3, "malformed number"),
    ("10^1000", 2, "too large"),
    ("10^64*10^64", 5, "too large"),
    ("1e101", 0, "too large"),
    ("1^65", 1, "exponent too large"),
    ("2^(1/13)", 1, "root too deep"),
    ("((1.0001^64)^64)^64", 12, "too large"),  # 1.0001^4096: 16,000 digits
    ("2^(1e-99^4+1)", 1, "exponent too large"),  # numerator of 397 digits: no float
    ("1 < 2", 2, "unexpected character '<'"),
    ("a=1", 0, "unknown name 'a'"),
    ("1;2", 1, "unexpected character ';'"),
    ("\u00b2", 0, "unexpected character"),   # superscript two is not a digit here
    ("\u0663", 0, "unexpected character"),   # Arabic-Indic digit three
])
def test_refused_text_reports_the_offending_position(text: str, position: int,
                                                     fragment: str) -> None:
    with pytest.raises(ExpressionError) as info:
        parse_expression(text)
    assert info.value.position == position
    assert fragment in info.value.reason
    assert info.value.text == text


@pytest.mark.parametrize("text", ["", "   ", "\t\n"])
def test_empty_text_is_refused_as_a_whole(text: str) -> None:
    with pytest.raises(ExpressionError) as info:
        parse_expression(text)
    assert info.value.position is None
    assert info.value.reason == "empty expression"


def test_power_tower_is_refused_within_milliseconds() -> None:
    start = time.perf_counter()
    with pytest.raises(ExpressionError) as info:
        parse_expression("9**9**9**9")
    assert time.perf_counter() - start < 0.2
    assert "too large" in info.value.reason
    assert info.value.position == 4  # 9**(9**387420489): the second '**'


def test_ten_thousand_characters_are_refused_before_parsing() -> None:
    text = "1+" * 4999 + "1"
    start = time.perf_counter()
    with pytest.raises(ExpressionError) as info:
        parse_expression(text)
    assert time.perf_counter() - start < 0.2
    assert info.value.position is None
    assert "too long" in info.value.reason


def test_nesting_deeper_than_the_limit_is_refused_at_the_first_excess_level() -> None:
    deep = "(" * (MAX_DEPTH + 8) + "1" + ")" * (MAX_DEPTH + 8)
    with pytest.raises(ExpressionError) as info:
        parse_expression(deep)
    assert info.value.position == MAX_DEPTH
    assert "nested" in info.value.reason
    assert parse_expression("(" * MAX_DEPTH + "1" + ")" * MAX_DEPTH) == 1


def test_unary_sign_chains_count_as_nesting() -> None:
    with pytest.raises(ExpressionError) as info:
        parse_expression("-" * 60 + "1")
    assert "nested" in info.value.reason
    assert parse_expression("--1") == 1


def test_error_carries_where_and_names_it_in_the_message() -> None:
    with pytest.raises(ExpressionError) as info:
        parse_expression("2x", "velocities[0][1]")
    assert info.value.where == "velocities[0][1]"
    assert str(info.value).startswith("velocities[0][1]: ")


# ------------------------------------------------------------------------------ values


def test_int_value_has_an_exact_integer_form() -> None:
    x, e = parse_value(3)
    assert x == 3.0 and isinstance(x, float)
    assert e == sympy.Integer(3)


def test_float_value_has_no_exact_form() -> None:
    assert parse_value(0.5) == (0.5, None)


def test_string_value_gives_float_and_exact_form() -> None:
    x, e = parse_value("sqrt(2)/2")
    assert e == S2 / 2
    assert x == pytest.approx(math.sqrt(2) / 2, rel=1e-15)


@pytest.mark.parametrize("value, fragment", [
    (True, "expected a number or an expression string, got true"),
    (False, "got false"),
    (None, "got null"),
    ([1, 2], "got a list"),
    ({"a": 1}, "got an object"),
    (float("nan"), "expected a finite number, got nan"),
    (float("inf"), "expected a finite number, got inf"),
    (-float("inf"), "expected a finite number, got -inf"),
    (10 ** 101, "too large"),
    (1e200, "too large"),
])
def test_parse_value_refuses_non_numbers_naming_what_it_got(value: object,
                                                            fragment: str) -> None:
    with pytest.raises(InputError) as info:
        parse_value(value, "points[0][0]")
    assert fragment in info.value.reason
    assert info.value.where == "points[0][0]"


def test_parse_value_accepts_numpy_scalars() -> None:
    assert parse_value(np.int64(2)) == (2.0, sympy.Integer(2))
    assert parse_value(np.float64(0.25)) == (0.25, None)


def test_parse_vectors_returns_floats_and_the_exact_rows() -> None:
    values, rows = parse_vectors([["1/2", "-sqrt(3)/6", 0], [0, "sqrt(3)/3", 0]], "points")
    assert values.shape == (2, 3)
    assert values[0, 1] == pytest.approx(-math.sqrt(3) / 6)
    assert rows == [[R(1, 2), -S3 / 6, 0], [0, S3 / 3, 0]]


def test_parse_vectors_has_no_exact_form_if_any_entry_is_a_float() -> None:
    values, rows = parse_vectors([[1, 2, 3], [0.5, "1/2", 0]], "points")
    assert rows is None
    assert values[1].tolist() == [0.5, 0.5, 0.0]


@pytest.mark.parametrize("bad, error", [("x", ExpressionError), (True, InputError),
                                        (float("nan"), InputError)])
def test_parse_vectors_error_names_the_entry(bad: object, error: type) -> None:
    rows = [[0, 0, 0], [1, 2, bad]]
    with pytest.raises(error) as info:
        parse_vectors(rows, "velocities")
    assert info.value.where == "velocities[1][2]"
    assert str(info.value).startswith("velocities[1][2]: ")


def test_parse_vectors_refuses_a_non_list() -> None:
    with pytest.raises(InputError) as info:
        parse_vectors("1, 2, 3", "points")
    assert info.value.where == "points"
    assert info.value.reason == "expected a list of [x, y, z] triples"


def test_parse_vectors_refuses_a_row_of_two() -> None:
    with pytest.raises(InputError) as info:
        parse_vectors([[0, 0, 0], [1, 2]], "points")
    assert info.value.where == "points[1]"
    assert info.value.reason == "expected 3 components, got 2"


def test_parse_vectors_reads_a_string_row_as_a_typed_vector() -> None:
    values, rows = parse_vectors(["1/2, -sqrt(3)/6, 0", [0, "sqrt(3)/3", 0]], "points")
    assert values[0].tolist() == pytest.approx([0.5, -math.sqrt(3) / 6, 0.0])
    assert rows == [[R(1, 2), -S3 / 6, 0], [0, S3 / 3, 0]]


def test_parse_vectors_error_in_a_string_row_names_the_row_and_the_character() -> None:
    with pytest.raises(ExpressionError) as info:
        parse_vectors([[0, 0, 0], "1, 2, 3*y"], "velocities")
    assert info.value.where == "velocities[1]" and info.value.text == "1, 2, 3*y"
    assert info.value.position == 8
    assert str(info.value).startswith("velocities[1]: component 3: unknown name 'y'")


def test_is_exact_distinguishes_exact_numbers_from_floats() -> None:
    assert is_exact(S2 / 2) and is_exact(3) and is_exact(sympy.pi)
    assert not is_exact(0.5) and not is_exact(sympy.Float(0.5)) and not is_exact(True)
    assert not is_exact(None) and not is_exact(sympy.I)


# ------------------------------------------------------------------------------ properties

# Arithmetic trees over small integers: ("num", n) | ("bin", op, a, b) | ("neg", a)
# | ("pow", a, k). Printed with the fewest parentheses the precedence rules allow.
_PREC = {"+": 1, "-": 1, "*": 2, "/": 2}


def _trees() -> st.SearchStrategy:
    leaves = st.integers(0, 9).map(lambda n: ("num", n))

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(
            st.tuples(st.just("bin"), st.sampled_from("+-*/"), children, children),
            st.tuples(st.just("neg"), children),
            st.tuples(st.just("pow"), children, st.integers(-2, 3)),
        )

    return st.recursive(leaves, extend, max_leaves=8)


def _print(node: tuple, power: str, space: str) -> tuple[str, int]:
    """(text, precedence): 1 sum, 2 product, 3 unary, 4 power, 5 atom."""
    kind = node[0]
    if kind == "num":
        return str(node[1]), 5
    if kind == "bin":
        op, prec = node[1], _PREC[node[1]]
        (a, pa), (b, pb) = _print(node[2], power, space), _print(node[3], power, space)
        a = f"({a})" if pa < prec else a
        b = f"({b})" if pb <= prec else b
        return f"{a}{space}{op}{space}{b}", prec
    if kind == "neg":
        a, pa = _print(node[1], power, space)
        return "-" + (f"({a})" if pa < 3 else a), 3
    a, pa = _print(node[1], power, space)
    return f"{a if pa == 5 else f'({a})'}{power}{node[2]}", 4


class _Undefined(Exception):
    pass


def _value(node: tuple, big: list[bool]) -> sympy.Rational:
    """The tree built directly with sympy (no text involved)."""
    kind = node[0]
    if kind == "num":
        out = sympy.Integer(node[1])
    elif kind == "neg":
        out = -_value(node[1], big)
    elif kind == "pow":
        base = _value(node[1], big)
        if base == 0 and node[2] < 0:
            raise _Undefined
        out = base ** sympy.Integer(node[2])
    else:
        a, b = _value(node[2], big), _value(node[3], big)
        if node[1] == "/" and b == 0:
            raise _Undefined
        out = {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b != 0 else 0}[node[1]]
    if abs(out) > sympy.Integer(10) ** 80:
        big[0] = True
    return out


@settings(max_examples=300, deadline=None)
@given(tree=_trees(), power=st.sampled_from(["^", "**"]), space=st.sampled_from(["", " "]))
def test_printed_arithmetic_parses_to_the_tree_built_with_sympy(tree: tuple, power: str,
                                                                space: str) -> None:
    text, _ = _print(tree, power, space)
    assume(len(text) <= MAX_LENGTH and text.count("(") < 20)
    big = [False]
    try:
        expected = _value(tree, big)
    except _Undefined:
        with pytest.raises(ExpressionError):
            parse_expression(text)
        return
    assume(not big[0])
    assert parse_expression(text) == expected


_ALPHABET = string.printable + "π√−×·÷²½éΩ\u00a0\u2028"
_NEAR_VALID = "0123456789.e+-*/^() sqrtincoapπ√−"


@settings(max_examples=400)
@given(text=st.one_of(st.text(alphabet=_ALPHABET, max_size=60),
                      st.text(alphabet=_NEAR_VALID, max_size=40), st.text(max_size=30)))
def test_random_text_raises_nothing_but_expression_error(text: str) -> None:
    try:
        value = parse_expression(text)
    except ExpressionError as exc:
        assert exc.position is None or 0 <= exc.position <= len(text)
    else:
        assert is_exact(value)
        assert abs(float(value)) <= MAX_MAGNITUDE


_ATOMS = st.sampled_from(["9", "99", "1e99", "1e-99", "0.0001", "pi", "sqrt(2)", "2", "64",
                          "1/12", "-1", "0"])


def _formulas() -> st.SearchStrategy:
    def extend(inner: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(
            st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "^", "**"]), inner).map(
                lambda t: f"{t[0]}{t[1]}{t[2]}"),
            st.tuples(st.sampled_from(["sqrt", "sin", "cos", "tan", ""]), inner).map(
                lambda t: f"{t[0]}({t[1]})"),
            inner.map(lambda x: "-" + x),
        )

    return st.recursive(_ATOMS, extend, max_leaves=12)


@pytest.mark.parametrize("text, value", [
    ("sqrt(sin(1e-99))", 10**-49.5),
    ("(sin(1e-99))^(1/2)", 10**-49.5),
    ("1/sin(1e-99)", 1e99),
    ("sqrt(sin(pi))", 0.0),
    ("((1+sqrt(2))^2-3-2*sqrt(2))^(1/2)", 0.0),
])
def test_values_too_small_for_a_float_keep_their_sign_and_are_not_taken_for_zero(
        text: str, value: float) -> None:
    assert float(parse_expression(text)) == pytest.approx(value, rel=1e-12)


@pytest.mark.parametrize("text", ["sqrt(-sin(1e-99))", "(-sin(1e-99))^(1/2)",
                                  "1/((1+sqrt(2))^2-3-2*sqrt(2))"])
def test_tiny_negative_roots_and_exact_zero_divisors_are_refused(text: str) -> None:
    with pytest.raises(ExpressionError):
        parse_expression(text)


@settings(max_examples=300, deadline=500)
@example(text="sqrt(-sin(1e-99))")
@given(text=_formulas())
def test_hostile_formulas_are_answered_quickly_with_a_value_or_expression_error(
        text: str) -> None:
    try:
        value = parse_expression(text)
    except ExpressionError:
        return
    assert is_exact(value)
    assert abs(float(value)) <= MAX_MAGNITUDE


# ------------------------------------------------------------------------------ vector fields


@pytest.mark.parametrize("text, values", [
    ("sqrt(2)/2, 0, -1/2", [math.sqrt(2) / 2, 0, -0.5]),
    ("[1, −1, 1]", [1, -1, 1]),  # brackets and the real minus sign
    ("(0.5, 2.5e-1, 3)", [0.5, 0.25, 3]),
    ("  ( 1,2 ,3 )  ", [1, 2, 3]),
    ("(1+2)*3, 0, (4)", [9, 0, 4]),  # the first '(' closes early: not an enclosing pair
    ("sqrt(4), cos(pi/3), 2^(1/2)", [2, 0.5, math.sqrt(2)]),
])
def test_vector_text_gives_the_floats_and_the_exact_forms(text: str, values: list) -> None:
    floats, exprs = parse_vector_text(text, "v")
    assert floats.shape == (3,) and floats.tolist() == pytest.approx(values, abs=1e-15)
    assert exprs is not None
    assert [float(e) for e in exprs] == pytest.approx(values, abs=1e-15)


def test_vector_text_decimals_stay_exact() -> None:
    _, exprs = parse_vector_text("0.1, 0.2, 0.3", "v")
    assert exprs == (R(1, 10), R(1, 5), R(3, 10))


@pytest.mark.parametrize("text, char, reason", [
    ("1, 2sqrt(3), 0", "s", "component 2: missing operator"),
    ("__import__('os'), 0, 0", "_", "component 1: unexpected character '_'"),
    ("  [1, 2, x]", "x", "component 3: unknown name 'x'"),
    ("(1, 2, 3/0)", "/", "component 3: division by zero"),
    ("1, 2, sqrt(-1)", "s", "component 3: not a real number"),
])
def test_vector_text_error_points_at_the_character_in_the_whole_field(
        text: str, char: str, reason: str) -> None:
    with pytest.raises(ExpressionError) as info:
        parse_vector_text(text, "velocities[0]")
    err = info.value
    assert err.text == text and err.where == "velocities[0]"
    assert err.position is not None and text[err.position] == char
    assert err.reason.startswith(reason)
    assert str(err).startswith(f"velocities[0]: {reason}")


@pytest.mark.parametrize("text, reason", [
    ("1, 2", "expected 3 components separated by commas, got 2"),
    ("1, 2, 3, 4", "expected 3 components separated by commas, got 4"),
    ("(1, 2), (3)", "expected 3 components separated by commas, got 2"),
    ("", "the entry is empty: expected 3 components separated by commas"),
    ("  ", "the entry is empty: expected 3 components separated by commas"),
    ("1 2 3", "expected 3 components separated by commas, got 1 (separate them with commas: "
              "1, 2, 3)"),
    ("abc", "expected 3 components separated by commas, got 1"),
    ("1, " * 300 + "1", "the entry is too long: 901 characters (at most 800)"),
])
def test_vector_text_refuses_the_whole_field_without_a_position(text: str, reason: str) -> None:
    with pytest.raises(ExpressionError) as info:
        parse_vector_text(text, "v")
    assert info.value.reason == reason and info.value.position is None
    assert info.value.text == text


def test_vector_text_empty_component_points_at_where_it_should_be() -> None:
    with pytest.raises(ExpressionError, match="component 2 is empty") as info:
        parse_vector_text("1, , 2", "v")
    assert info.value.position == 2


def test_vector_text_refuses_a_non_string() -> None:
    with pytest.raises(InputError, match="expected a string of 3 components, got a list"):
        parse_vector_text([1, 2, 3], "v")  # type: ignore[arg-type]


@settings(max_examples=300)
@given(text=st.text(alphabet=",()[] 0123456789.+-*/^xπ√", max_size=40))
@example(text="0,0,")  # an empty last component: the comma before it, not past the end
def test_vector_text_raises_only_expression_errors_pointing_inside_the_field(text: str) -> None:
    try:
        floats, _ = parse_vector_text(text, "v")
    except ExpressionError as exc:
        assert exc.text == text and exc.where == "v"
        assert exc.position is None or 0 <= exc.position < len(text)
        return
    assert floats.shape == (3,) and np.isfinite(floats).all()
