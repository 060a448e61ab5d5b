"""Exact algebra and exact display: radical forms, the common factor of a vector, unicode
text and MathML (kinematics.radicals, kinematics.display)."""

from __future__ import annotations

import time
import xml.etree.ElementTree as ET

import pytest
import sympy
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from kinematics import display
from kinematics.display import (
    exact_text,
    format_float,
    mathml,
    mathml_matrix,
    mathml_vector,
    vector_text,
)
from kinematics.errors import ExpressionError
from kinematics.expressions import parse_expression
from kinematics.radicals import radical_form, split_common_factor

R = sympy.Rational
S2, S3, S6 = sympy.sqrt(2), sympy.sqrt(3), sympy.sqrt(6)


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
    split = split_common_factor(vector)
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
    assert display._esc('<a & "b">') == "&lt;a &amp; &quot;b&quot;&gt;"

