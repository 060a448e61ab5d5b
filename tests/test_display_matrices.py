"""Matrices as text and MathML: the book's layout (a rational factor in front when asked),
marked entries boxed with a non-colour cue, floats without a common factor."""

from __future__ import annotations

import sympy as sp

from kinematics.display import MARK_STYLE, mathml_matrix, mathml_vector, matrix_text, vector_text

r2, r3 = sp.sqrt(2), sp.sqrt(3)


def test_matrix_text_puts_the_common_factor_in_front() -> None:
    m = sp.Matrix([[0, -1, 1], [1, 0, -1], [-1, 1, 0]]) / 3
    assert matrix_text(m.tolist()) == "⅓[[0, −1, 1], [1, 0, −1], [−1, 1, 0]]"
    assert matrix_text([[0.5, 1.25], [3.0, 4.0]]) == "[[0.5, 1.25], [3, 4]]"


def test_a_rational_factor_only_when_asked_as_the_book_lays_out_its_matrices() -> None:
    p_dot = [[0, 0, 0], [0, 0, 0], [(r3 - 3 * r2) / 12, -r3 / 6, (r3 + 3 * r2) / 12]]
    assert matrix_text(p_dot, rational=True) == (
        "1/12·[[0, 0, 0], [0, 0, 0], [√3 − 3√2, −2√3, 3√2 + √3]]")
    assert matrix_text(p_dot).startswith("√3/12·")  # the simplest layout, for the results
    assert vector_text([-r3 / 12, (3 * r2 - r3) / 24, 0], rational=True) == (
        "1/24·(−2√3, 3√2 − √3, 0)")
    assert "<mfrac><mrow><mn>1</mn></mrow><mrow><mn>12</mn></mrow></mfrac>" in mathml_matrix(
        p_dot, rational=True)
    assert "<mtable>" in mathml_vector([1, 2, 3], rational=True)


def test_marked_entries_are_boxed_and_flagged() -> None:
    ml = mathml_matrix([[1, 2], [3, 4]], marked=[(0, 1), (1, 0)])
    assert ml.count('data-marked="true"') == 2 and MARK_STYLE in ml
    assert "border" in MARK_STYLE  # a box: the colour is not the only cue
    assert 'data-marked' not in mathml_matrix([[1, 2], [3, 4]])
