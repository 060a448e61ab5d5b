"""Exact input (a whitelist parser, never eval) and exact display (kinematics.exact)."""

from __future__ import annotations

import math
import string
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import sympy
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from kinematics import exact
from kinematics.errors import ExpressionError, InputError
from kinematics.exact import (
    MAX_DEPTH,
    exact_text,
    format_float,
    is_exact,
    mathml,
    mathml_matrix,
    mathml_vector,
    parse_expression,
    parse_value,
    parse_vectors,
    radical_form,
    vector_text,
)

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
    assume(len(text) <= exact.MAX_LENGTH and text.count("(") < 20)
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
        assert abs(float(value)) <= exact.MAX_MAGNITUDE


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


@settings(max_examples=300, deadline=500)
@given(text=_formulas())
def test_hostile_formulas_are_answered_quickly_with_a_value_or_expression_error(
        text: str) -> None:
    try:
        value = parse_expression(text)
    except ExpressionError:
        return
    assert is_exact(value)
    assert abs(float(value)) <= exact.MAX_MAGNITUDE


# ------------------------------------------------------------------------------ radicals


@pytest.mark.parametrize("value, form", [
    ((12 - S3) / 18, R(2, 3) - S3 / 18),
    (1 / (1 + S2), S2 - 1),
    ((1 + S2) ** -3, 5 * S2 - 7),
    (1 / (S2 + S3), S3 - S2),
    (S2 * S3 / S6, sympy.Integer(1)),
    ((1 + S2) ** 2 - 3 - 2 * S2, sympy.Integer(0)),
])
def test_radical_form_multiplies_out_and_rationalizes(value: sympy.Expr,
                                                      form: sympy.Expr) -> None:
    assert radical_form(value) == form


def test_radical_form_refuses_what_is_not_a_sum_of_square_roots() -> None:
    for value in (sympy.pi / 2, sympy.sin(1), 2 ** R(1, 3), sympy.sqrt(1 + S2)):
        assert radical_form(value) is None


_SURDS = st.sampled_from([sympy.Integer(1), S2, S3, sympy.sqrt(5), S6])
_SMALL_SURD_SUMS = st.lists(st.tuples(st.integers(-5, 5), _SURDS), min_size=1,
                            max_size=3).map(lambda ts: sympy.Add(*(k * r for k, r in ts)))


@settings(max_examples=80, deadline=None)
@given(a=_SMALL_SURD_SUMS, b=_SMALL_SURD_SUMS, c=_SMALL_SURD_SUMS)
def test_radical_form_is_exact_and_has_rational_denominators(a: sympy.Expr, b: sympy.Expr,
                                                              c: sympy.Expr) -> None:
    assume(b != 0)
    value = (a * c + 1) / b
    form = radical_form(value)
    assert form is not None
    assert sympy.N(form - value, 50) == pytest.approx(0, abs=1e-40)
    assert all(sympy.fraction(t)[1].is_Integer for t in sympy.Add.make_args(form))
    assert radical_form(form * b - a * c - 1) == 0


# ------------------------------------------------------------------------------ display


@pytest.mark.parametrize("value, text", [
    (S2 / 2, "√2/2"),
    (R(-1, 2), "−1/2"),
    ((12 - S3) / 18, "(12 − √3)/18"),
    (sympy.pi / 6, "π/6"),
    (2 * S3 / 3, "2√3/3"),
    (-(8 * S3 + 3 * S6) / 24, "−(8√3 + 3√6)/24"),
    ((-6 + 4 * S3) / 24, "(−3 + 2√3)/12"),
    (1 / (1 + S2), "−1 + √2"),
    (sympy.sin(sympy.pi / 12), "(√6 − √2)/4"),
    (-(192 * sympy.sqrt(10) + 354 * S3) / 513, "−(118√3 + 64√10)/171"),
    (sympy.Integer(0), "0"),
    (sympy.Integer(-3), "−3"),
    (3 * sympy.pi / 2, "3π/2"),
])
def test_exact_text_writes_numbers_the_way_the_book_does(value: sympy.Expr, text: str) -> None:
    assert exact_text(value) == text


def test_exact_text_of_an_inexact_value_is_the_float() -> None:
    assert exact_text(0.1234567) == "0.123457"
    assert exact_text(sympy.Float(-2.5)) == "−2.5"


def test_exact_text_falls_back_to_the_float_for_a_huge_expression() -> None:
    huge = (1 + S2 + S3 + sympy.sqrt(5) + sympy.sqrt(7)) ** 64
    start = time.perf_counter()
    assert exact_text(huge) == format_float(float(huge), 6)
    # A guard against hanging in sympy (expanding this power takes minutes), not a speed
    # test: the complexity check answers in milliseconds; a loaded CI machine is slower.
    assert time.perf_counter() - start < 5.0


@pytest.mark.parametrize("vector, text", [
    ([R(-1, 2), S2 / 2, 0], "½(−1, √2, 0)"),
    ([0, 0, 1], "(0, 0, 1)"),
    ([S2 * (12 - S3) / 18, (12 - S3) / 18, 0], "(12 − √3)/18·(√2, 1, 0)"),
    ([-S3 / 3, S6 / 3, 0], "√3/3·(−1, √2, 0)"),
    ([0, 0, (4 - S2) / 4], "(4 − √2)/4·(0, 0, 1)"),
    ([-1, -2, 0], "(−1, −2, 0)"),
    ([R(1, 2), R(1, 3), 0], "⅙(3, 2, 0)"),
    ([R(-1, 24), R(-1, 12), 0], "−1/24·(1, 2, 0)"),
])
def test_vector_text_pulls_out_the_common_factor(vector: list, text: str) -> None:
    assert vector_text(vector) == text


def test_vector_text_of_omega_shows_the_radical_and_the_minus_sign() -> None:
    text = vector_text([R(-1, 2), S2 / 2, 0])
    assert "√2" in text and "−1" in text


def test_vector_text_with_a_float_entry_shows_floats() -> None:
    assert vector_text([0.5, S2, 0]) == "(0.5, 1.41421, 0)"


@given(st.lists(st.tuples(st.integers(-6, 6), st.integers(-6, 6), st.integers(1, 6),
                          st.sampled_from([2, 3, 6])), min_size=3, max_size=3))
@settings(max_examples=60, deadline=None)
def test_common_factor_times_the_entries_is_the_vector(spec: list) -> None:
    vector = [(a + b * sympy.sqrt(r)) / d for a, b, d, r in spec]
    split = exact._split_common(vector)
    assert split is not None
    factor, entries = split
    for original, entry in zip(vector, entries, strict=True):
        assert sympy.simplify(factor * entry - original) == 0


@pytest.mark.parametrize("x, text", [
    (0.70710678, "0.7071"), (-0.5, "−0.5"), (0.0, "0"), (-0.0, "0"), (2.0, "2"),
    (12345.678, "1.235×10⁴"), (-1e-7, "−1×10⁻⁷"), (float("inf"), "∞"),
])
def test_format_float_uses_significant_digits_and_the_real_minus(x: float, text: str) -> None:
    assert format_float(x) == text


def test_format_float_never_prints_negative_zero() -> None:
    for x in (-0.0, -1e-300 * 1e-300):
        assert format_float(x) == "0"
        assert "-" not in format_float(x) and "−" not in format_float(x)


_MATHML_TAGS = {"math", "mrow", "mn", "mi", "mo", "mfrac", "msqrt", "mroot", "msup",
                "mtable", "mtr", "mtd"}


def _parse_mathml(fragment: str) -> ET.Element:
    return ET.fromstring(f'<math xmlns="http://www.w3.org/1998/Math/MathML">{fragment}</math>')


@pytest.mark.parametrize("fragment", [
    mathml((12 - S3) / 18),
    mathml(-(8 * S3 + 3 * S6) / 24),
    mathml(sympy.sin(1) / sympy.pi),
    mathml(2 ** R(1, 5) * 3),
    mathml(0.25),
    mathml_vector([R(-1, 2), S2 / 2, 0]),
    mathml_vector([S2 * (12 - S3) / 18, (12 - S3) / 18, 0]),
    mathml_vector([0.5, -1.5, 2]),
    mathml_matrix([[3, 0, -3], [-S3, 2 * S3, -S3], [0, 0, 0]]),
])
def test_mathml_is_well_formed_presentation_markup(fragment: str) -> None:
    root = _parse_mathml(fragment)
    tags = {el.tag.split("}")[-1] for el in root.iter()}
    assert tags <= _MATHML_TAGS
    assert not fragment.startswith("<math")


def test_mathml_vector_is_a_bracketed_column_with_the_factor_in_front() -> None:
    root = _parse_mathml(mathml_vector([R(-1, 2), S2 / 2, 0]))
    table = next(el for el in root.iter() if el.tag.endswith("mtable"))
    assert len(list(table)) == 3  # three rows of one cell
    assert any(el.tag.endswith("mfrac") for el in root.iter())  # the ½ in front


@pytest.mark.parametrize("text", ["<script>alert(1)</script>", "1<2", "&amp;", "1 & 2",
                                  '"><mi>x</mi>'])
def test_markup_in_user_text_never_reaches_the_output(text: str) -> None:
    with pytest.raises(ExpressionError):
        parse_expression(text)


def test_mathml_text_nodes_hold_no_raw_markup() -> None:
    fragment = mathml_vector([S2 / 2, sympy.pi, sympy.tan(1)])
    for el in _parse_mathml(fragment).iter():
        assert "<" not in (el.text or "") and ">" not in (el.text or "")
    assert exact._esc('<a & "b">') == "&lt;a &amp; &quot;b&quot;&gt;"
