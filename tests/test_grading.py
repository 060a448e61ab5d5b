"""The grader: exact and decimal answers, a scale-free tolerance tested on both sides, each
kind of feedback, specific parse errors, and feedback that never gives the answer away."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kinematics.display import exact_text, vector_text
from kinematics.grading import (
    REL_TOL,
    SLACK_TOL,
    ChoiceKey,
    Feedback,
    LineKey,
    NumberKey,
    PointSetKey,
    TextKey,
    VectorKey,
    Verdict,
    YesNoKey,
    grade,
)

S2, S3, S6 = math.sqrt(2), math.sqrt(3), math.sqrt(6)
OMEGA_8_1 = np.array([-2 * S2 / 3, 0.0, -2 * S3 / 3])
OMEGA_KEY = VectorKey(OMEGA_8_1, scale=1.0, what="ω",
                      alternatives=(("vect(ṖPᵀ)", np.array([-S2 / 6, 0.0, -S3 / 3])),))


def text_of(v: np.ndarray, digits: int = 17) -> str:
    return ", ".join(f"{x:.{digits}g}" for x in v)


# ----------------------------------------------------------------------------- vectors


def test_exact_expressions_and_4_figure_decimals_are_correct() -> None:
    for answer in ("-2*sqrt(2)/3, 0, -2*sqrt(3)/3", "(−2·√2/3, 0, −2·√3/3)",
                   "-0.9428, 0, -1.155", "[-0.94281, 0.0, -1.1547]", "-0.9428, 0.0000, -1.154"):
        g = grade(OMEGA_KEY, answer)
        assert g.verdict is Verdict.CORRECT and g.code is Feedback.CORRECT, (answer, g)
    assert grade(VectorKey(np.array([S2 / 2, 0.0, -0.5]), 1.0), "0.7071, 0, -0.5").correct


def test_vector_tolerance_is_one_unit_of_the_4th_figure_of_the_largest_component() -> None:
    x = np.array([1.0, -2.5, 0.3])
    key = VectorKey(x, scale=1.0)
    step = REL_TOL * 2.5
    for k in range(3):
        inside, outside = x.copy(), x.copy()
        inside[k] += 0.999 * step
        outside[k] += 1.001 * step
        assert grade(key, text_of(inside)).correct
        g = grade(key, text_of(outside))
        assert g.verdict is Verdict.WRONG and g.components == (k,)


def test_truncating_every_component_to_4_figures_passes() -> None:
    x = np.array([1.99999, -0.0123456, 7.77777])
    truncated = [math.trunc(v * 10 ** (3 - math.floor(math.log10(abs(v))))) /
                 10 ** (3 - math.floor(math.log10(abs(v)))) for v in x]
    assert truncated == [1.999, -0.01234, 7.777]
    assert grade(VectorKey(x, 1.0), ", ".join(map(str, truncated))).correct


@pytest.mark.parametrize("unit", [1e-3, 1.0, 1e3, 1e9])
def test_the_same_verdict_in_any_unit(unit: float) -> None:
    key = VectorKey(OMEGA_8_1 * unit, scale=unit, what="ω")
    assert grade(key, text_of(OMEGA_8_1 * unit, 4)).correct
    assert grade(key, text_of(-OMEGA_8_1 * unit, 4)).code is Feedback.SIGN_REVERSED
    assert grade(key, text_of(1.01 * OMEGA_8_1 * unit)).code is Feedback.WRONG_MAGNITUDE
    zero = VectorKey(np.zeros(3), scale=unit)
    assert grade(zero, text_of(np.array([1e-7, 0, 0]) * unit)).correct
    assert not grade(zero, text_of(np.array([1e-5, 0, 0]) * unit)).correct


def test_vector_feedback_kinds() -> None:
    def code(text: str) -> Feedback:
        return grade(OMEGA_KEY, text).code

    assert code("0.9428, 0, 1.155") is Feedback.SIGN_REVERSED
    g = grade(OMEGA_KEY, "-1.8856, 0, -2.3094")
    assert g.code is Feedback.WRONG_MAGNITUDE and g.too_large is True
    assert "Right direction, wrong magnitude" in g.message
    g = grade(OMEGA_KEY, "-0.4714, 0, -0.5774")  # ω/2: the factor 2 of (8.20) forgotten
    assert g.code is Feedback.WRONG_MAGNITUDE and g.too_large is False
    assert code("1.8856, 0, 2.3094") is Feedback.OPPOSITE_DIRECTION
    assert code("0, 0, 0") is Feedback.ZERO_GIVEN
    g = grade(OMEGA_KEY, "-0.9428, 1, -1.155")
    assert g.code is Feedback.COMPONENTS_OFF and g.components == (1,)
    assert g.message == "The y component is off; x and z are right."
    g = grade(OMEGA_KEY, "1, 2, 3")
    assert g.components == (0, 1, 2) and g.message == "All three components are off."
    g = grade(OMEGA_KEY, "-sqrt(2)/6, 0, -sqrt(3)/3")
    assert g.code is Feedback.ALTERNATIVE and g.alternative == "vect(ṖPᵀ)"
    assert g.message == "This is vect(ṖPᵀ), not ω."


def test_an_alternative_equal_to_the_answer_is_never_reported() -> None:
    key = VectorKey(np.array([1.0, 0, 0]), 1.0, "ṗ2", alternatives=(
        ("the velocity of the centroid", np.array([1.0, 0, 0])),
        ("the velocity of P3", np.array([1.0, 1.1547, 0]))))
    assert grade(key, "1, 0, 0").correct
    assert grade(key, "1, 2*sqrt(3)/3, 0").message == "This is the velocity of P3, not ṗ2."


@pytest.mark.parametrize(("text", "expected"), [
    ("1, 2", "Expected 3 components separated by commas, got 2."),
    ("__import__('os'), 0, 0", "Component 1: unexpected character '_'"),
    ("1, 0, 2sqrt(2)", "Component 3: missing operator before the name 'sqrt'"),
    ("", "No answer given."),
    ("   ", "No answer given."),
    ("x" * 5000, "The answer is too long: 5000 characters (at most 2500)."),
    ("1, 0, 0; 1, 1, 1", "Expected one vector, got 2 vectors separated by ';'"),
    ("1/0, 0, 0", "Component 1: division by zero"),
])
def test_bad_text_gets_a_specific_parse_error(text: str, expected: str) -> None:
    g = grade(OMEGA_KEY, text)
    assert g.verdict is Verdict.UNPARSABLE, g
    assert g.message.startswith(expected), g.message
    assert g.code is (Feedback.EMPTY if not text.strip() else Feedback.PARSE_ERROR)


def test_the_longest_answer_holds_three_of_the_longest_fields() -> None:
    """The limit is a round number, and three vector fields of the longest length a data
    field takes, with separators, are within it (read, not refused as too long)."""
    from kinematics.grammar import MAX_VECTOR_LENGTH

    field = "1" + " " * (MAX_VECTOR_LENGTH - 7) + ", 0, 0"
    assert len(field) == MAX_VECTOR_LENGTH
    seg = PointSetKey(np.array([[1.0, 0, 0], [1, 0, 0]]), 1.0)
    g = grade(seg, f"{field};{field}")
    assert g.verdict is not Verdict.UNPARSABLE, g.message
    g = grade(OMEGA_KEY, ";".join([field] * 3))
    assert not g.message.startswith("The answer is too long"), g.message


def test_a_parse_error_points_at_the_character() -> None:
    g = grade(OMEGA_KEY, "1, 0, 2sqrt(2)")
    assert g.position == 7 and "at character 8" in g.message
    seg = PointSetKey(np.array([[0.0, 0, 0], [1, 0, 0]]), 1.0)
    g = grade(seg, "0, 0, 0; 1, 0, y")
    assert g.position == 15 and g.message.startswith("Second end: component 3: unknown name")


# ----------------------------------------------------------------------------- numbers


def test_number_feedback_kinds() -> None:
    pitch = NumberKey(-3 * S2 / 10, scale=1.0, what="the pitch",
                      alternatives=(("ω·ċ", -2 * S2 / 3),))
    assert grade(pitch, "-3*sqrt(2)/10").correct and grade(pitch, "-0.4243").correct
    assert grade(pitch, "0.4243").code is Feedback.SIGN_REVERSED
    g = grade(pitch, "-0.5")
    assert g.code is Feedback.WRONG_MAGNITUDE and g.too_large is True
    assert grade(pitch, "-0.3").too_large is False
    assert grade(pitch, "0.3").code is Feedback.OPPOSITE_DIRECTION
    assert grade(pitch, "0").code is Feedback.ZERO_GIVEN
    assert grade(pitch, "-2*sqrt(2)/3").message == "This is ω·ċ, not the pitch."
    assert grade(pitch, "1, 2").message == "Expected one number, not a list."
    zero = NumberKey(0.0, scale=1.0, what="the pitch")
    assert grade(zero, "0").correct and grade(zero, "1e-7").correct
    assert grade(zero, "0.01").code is Feedback.WRONG_VALUE


def test_number_tolerance_both_sides() -> None:
    key = NumberKey(S2 / 2, scale=1.0)
    step = REL_TOL * S2 / 2
    assert grade(key, repr(S2 / 2 + 0.999 * step)).correct
    assert not grade(key, repr(S2 / 2 + 1.001 * step)).correct
    assert grade(key, "0.7071").correct and grade(key, "0.7072").correct
    assert not grade(key, "0.7060").correct


# ----------------------------------------------------------------------------- yes/no, choice


def test_yes_no_words_and_the_other_data() -> None:
    key = YesNoKey(False, subject="the accelerations",
                   alternatives=(("the velocities", True),))
    for word in ("no", "No", " n ", "FALSE", "no."):
        assert grade(key, word).correct, word
    g = grade(key, "yes")
    assert g.code is Feedback.ALTERNATIVE
    assert g.message == "That holds for the velocities, not for the accelerations."
    g = grade(YesNoKey(True, hint="Check all six conditions, not only the diagonal."), "no")
    assert g.code is Feedback.WRONG_CHOICE and "six conditions" in g.message
    g = grade(key, "maybe")
    assert g.verdict is Verdict.UNPARSABLE and g.message == "Expected yes or no, got 'maybe'."


def test_choice_accepts_the_label_in_the_usual_forms() -> None:
    key = ChoiceKey(("a", "b", "c"), "c", {"a": "Compare ṗ1 and ṗ2 along P1P2."})
    for text in ("c", "(c)", "C", "c)", " (C). "):
        assert grade(key, text).correct, text
    g = grade(key, "a")
    assert g.code is Feedback.WRONG_CHOICE and g.message == "Not (a). Compare ṗ1 and ṗ2 along P1P2."
    assert grade(key, "b").message == "Not (b)."
    assert grade(key, "d").message == "Expected one of (a), (b), (c)."


# ----------------------------------------------------------------------------- points, lines

TETRA = np.array([[0, 0, 0], [0.5, S3 / 2, 0], [-0.5, S3 / 2, 0], [0, S3 / 3, S6 / 3]])


def in_tetrahedron(x: np.ndarray) -> bool:
    """Barycentric coordinates all ≥ −1e-3 (the grader's positional tolerance)."""
    t = np.linalg.solve((TETRA[1:] - TETRA[0]).T, x - TETRA[0])
    return bool(np.all(t >= -1e-3) and t.sum() <= 1 + 1e-3)


def test_point_set_feedback_kinds() -> None:
    axis_point = np.array([0.3, S3 / 5, -S6 / 10])
    key = PointSetKey(np.array([[0.25, S3 / 4, 0]]), scale=1.0, what="the set of slowest points",
                      alternatives=(("the point of the screw axis nearest the origin",
                                     axis_point[None]),),
                      contains=in_tetrahedron)
    assert grade(key, "1/4, sqrt(3)/4, 0").correct
    assert grade(key, "0.25, 0.433, 0").correct
    assert grade(key, "1/4, sqrt(3)/4, 0; 0.25, 0.433, 0").correct  # a segment of length 0
    g = grade(key, "3/10, sqrt(3)/5, -sqrt(6)/10")
    assert g.code is Feedback.ALTERNATIVE and "screw axis" in g.message
    assert grade(key, "0, 0, -1").code is Feedback.NOT_ON_BODY
    assert grade(key, "0, 0, 0").code is Feedback.NOT_SLOWEST
    assert grade(key, "0, 0, 0; 1/2, sqrt(3)/2, 0").code is Feedback.SET_IS_POINT


def test_segment_either_order_and_partial_answers() -> None:
    a, b = np.array([0.0, 0, 1]), np.array([0.0, 0, 3])
    key = PointSetKey(np.array([a, b]), scale=2.0, what="the segment")
    assert grade(key, "0, 0, 1; 0, 0, 3").correct and grade(key, "0,0,3;0,0,1").correct
    assert grade(key, ["0, 0, 3", "0, 0, 1"]).correct
    assert grade(key, "0, 0, 2").code is Feedback.SET_IS_SEGMENT
    assert grade(key, "0, 0, 5").code is Feedback.NOT_SLOWEST
    assert grade(key, "0, 0, 1; 0, 0, 4").code is Feedback.ENDPOINT_OFF
    assert grade(key, "1, 0, 1; 1, 0, 3").code is Feedback.NOT_SLOWEST


def test_line_any_point_of_it_and_either_sign_of_the_direction() -> None:
    point, direction = np.array([0, S3 / 6, -S6 / 12]), np.array([0, S3 / 3, S6 / 3])
    key = LineKey(point, direction, scale=1.0, what="the line of action",
                  alternatives=(("the line through the centroid", np.array([0, S3 / 3, 0]),
                                 direction),))
    assert grade(key, "0, sqrt(3)/6, -sqrt(6)/12; 0, sqrt(3)/3, sqrt(6)/3").correct
    assert grade(key, "0, sqrt(3)/4, 0; 0, -1, -sqrt(2)").correct   # other point, other sign
    assert grade(key, ["0, 0.4330, 0", "0, 0.5774, 0.8165"]).correct
    assert grade(key, "0, sqrt(3)/3, 0; 0, 1, sqrt(2)").code is Feedback.ALTERNATIVE
    assert grade(key, "1, 0, 0; 0, 1, sqrt(2)").code is Feedback.LINE_POINT_OFF
    assert grade(key, "0, sqrt(3)/4, 0; 1, 0, 0").code is Feedback.LINE_DIRECTION_OFF
    assert grade(key, "1, 0, 0; 1, 0, 0").code is Feedback.LINE_OFF
    assert grade(key, "0, 0, 0; 0, 0, 0").code is Feedback.ZERO_DIRECTION
    assert grade(key, "0, 0, 0").message == ("Expected a point and a direction separated by "
                                             "';', got one vector.")
    oriented = LineKey(point, direction, 1.0, oriented=True)
    assert grade(oriented, "0, sqrt(3)/4, 0; 0, -1, -sqrt(2)").code is Feedback.DIRECTION_REVERSED


def test_line_direction_tolerance_both_sides() -> None:
    key = LineKey(np.zeros(3), np.array([1.0, 0, 0]), scale=1.0)
    inside = math.tan(math.asin(0.999 * SLACK_TOL))
    outside = math.tan(math.asin(1.001 * SLACK_TOL))
    assert grade(key, f"0, 0, 0; 1, {inside!r}, 0").correct
    assert grade(key, f"0, 0, 0; 1, {outside!r}, 0").code is Feedback.LINE_DIRECTION_OFF


def test_free_text_is_never_graded() -> None:
    g = grade(TextKey(), "Because the edge P2P3 is rigid.")
    assert g.verdict is Verdict.UNGRADED and g.message == "Not graded (free text): answered."
    for empty in ("", "  \n ", ["", " "]):
        g = grade(TextKey(), empty)
        assert g.verdict is Verdict.UNPARSABLE and g.code is Feedback.EMPTY
        assert g.message == ("Nothing written yet: write your explanation, then click Done "
                             "(Reveal shows the model one).")


# ----------------------------------------------------------------------------- properties

SURDS = (sp.Integer(1), sp.sqrt(2), sp.sqrt(3), sp.sqrt(6))


@st.composite
def exact_numbers(draw: st.DrawFn) -> sp.Expr:
    """a + b√2 + c√3 + d√6 with small rational coefficients (the book's numbers)."""
    terms = []
    for surd in SURDS:
        if draw(st.booleans()):
            num = draw(st.integers(-12, 12))
            den = draw(st.sampled_from([1, 2, 3, 4, 6, 12, 24]))
            terms.append(sp.Rational(num, den) * surd)
    return sp.Add(*terms)


@st.composite
def exact_vectors(draw: st.DrawFn) -> list[sp.Expr]:
    v = [draw(exact_numbers()) for _ in range(3)]
    if all(e == 0 for e in v):
        v[draw(st.integers(0, 2))] = sp.Integer(1)
    return v


UNITS = st.sampled_from([1e-6, 1e-3, 1.0, 1e3, 1e6])
DIGITS = st.integers(4, 9)
FACTORS = st.one_of(st.floats(-10, 0.99), st.floats(1.01, 10))


def rounded(x: float, digits: int) -> str:
    return f"{x:.{digits}g}"


def forbidden(values: list[float], exact: list[sp.Expr] | None) -> list[str]:
    """The expected value's decimals (3–6 significant figures) and exact forms."""
    out = []
    for v in values:
        for k in range(3, 7):
            s = f"{v:.{k}g}"
            if "." in s or "e" in s:
                out += [s, s.replace("-", "−")]
                if s.lstrip("-").startswith("0."):
                    out.append(s.replace("0.", ".", 1))
    if exact is not None:
        out.append(vector_text(exact))
        out += [t for t in (exact_text(e) for e in exact) if not t.lstrip("−").isdigit()]
    return out


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(exact_vectors(), UNITS, DIGITS, FACTORS)
def test_property_vector(exact: list[sp.Expr], unit: float, digits: int, factor: float) -> None:
    """The answer, exact or rounded to ≥ 4 figures, passes in any unit; a sign flip or a
    factor ≠ 1 (|k − 1| ≥ 1 %) fails; no feedback holds the answer's decimals or exact form."""
    x = np.array([float(e) for e in exact]) * unit
    key = VectorKey(x, scale=float(np.max(np.abs(x))), what="ω",
                    alternatives=(("vect(ṖPᵀ)", x / 2),))
    exact_answer = ", ".join(f"({e})*{unit!r}".replace("**", "^") for e in exact)
    assert grade(key, exact_answer).correct
    assert grade(key, ", ".join(rounded(v, digits) for v in x)).correct
    wrong = [grade(key, text_of(-x)), grade(key, text_of(factor * x)),
             grade(key, text_of(x + np.array([0, 0, 0.5]) * np.max(np.abs(x))))]
    assert all(g.verdict is Verdict.WRONG for g in wrong)
    hidden = forbidden(list(x), exact if unit == 1.0 else None)
    for g in wrong:
        assert not any(s in g.message for s in hidden), (g.message, hidden)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(exact_numbers().filter(lambda e: e != 0), UNITS, DIGITS, FACTORS)
def test_property_number(exact: sp.Expr, unit: float, digits: int, factor: float) -> None:
    x = float(exact) * unit
    key = NumberKey(x, scale=abs(x), what="the pitch")
    assert grade(key, rounded(x, digits)).correct
    for g in (grade(key, repr(-x)), grade(key, repr(factor * x))):
        assert g.verdict is Verdict.WRONG
        assert not any(s in g.message for s in forbidden([x], [exact] if unit == 1 else None))


@settings(max_examples=100, deadline=None, derandomize=True)
@given(exact_vectors(), exact_vectors(), UNITS, DIGITS, st.booleans())
def test_property_line(point: list[sp.Expr], direction: list[sp.Expr], unit: float,
                       digits: int, flip: bool) -> None:
    """Any point of the line (rounded to ≥ 4 figures) with either sign of the direction
    passes in any unit."""
    x0 = np.array([float(e) for e in point]) * unit
    d = np.array([float(e) for e in direction])
    scale = unit * (1 + float(np.max(np.abs(x0))) / unit)
    key = LineKey(x0, d, scale=scale)
    other = x0 + 0.37 * scale * d / np.linalg.norm(d)
    answer = (", ".join(rounded(v, digits) for v in other) + "; "
              + ", ".join(rounded(v, digits) for v in (-d if flip else d)))
    assert grade(key, answer).correct
    off = other + scale * 0.1 * np.cross(d, [1.0, 0.3, 0.1]) / np.linalg.norm(
        np.cross(d, [1.0, 0.3, 0.1]))
    if np.linalg.norm(np.cross(d, [1.0, 0.3, 0.1])) > 1e-6 * np.linalg.norm(d):
        assert not grade(key, text_of(off) + "; " + text_of(d)).correct


@settings(max_examples=100, deadline=None, derandomize=True)
@given(exact_vectors(), UNITS, DIGITS, FACTORS)
def test_property_point(exact: list[sp.Expr], unit: float, digits: int, factor: float) -> None:
    """A point typed to ≥ 4 figures passes; scaled by a factor ≠ 1 it fails whenever it lies
    at least a tenth of the body's size from the origin."""
    x = np.array([float(e) for e in exact]) * unit
    size = float(np.max(np.abs(x)))
    key = PointSetKey(x[None], scale=size, what="the set")
    assert grade(key, ", ".join(rounded(v, digits) for v in x)).correct
    g = grade(key, text_of(factor * x))
    assert g.verdict is Verdict.WRONG
    assert not any(s in g.message for s in forbidden(list(x), exact if unit == 1 else None))
