"""The grammar in floats (kinematics.grammar_float) against the exact parser
(kinematics.grammar_exact): the same floats, the same canonical text, the same refusals, and
"undecided" rather than a different answer. What a server reads a keystroke with."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kinematics.errors import ExpressionError
from kinematics.grammar_exact import parse_canonical
from kinematics.grammar_float import ACCURACY, Undecided, float_text, read_text, read_vector_text
from tests.test_expressions import _ALPHABET, _NEAR_VALID, _formulas, _print, _trees

ROOT = Path(__file__).resolve().parent.parent

TYPED = ["sqrt(2)/3", "-1", "(4-sqrt(3))/4", "1/2", "-sqrt(3)/6", "0.25", "2.5e-1", "pi/6",
         "sqrt(12)", "(12 - sqrt(3))/18", "-(8*sqrt(3) + 3*sqrt(6))/24", "3^(1/3)",
         "(-8)^(1/3)", "2**-2", "√2/2", "−1/2", "2×3", "6÷4", "PI/2", "SQRT(4)", "sin(1/2)",
         "cos(pi/7)", "tan(1)", "1e-99", "99999999999*sqrt(99)", "(1+sqrt(2))^8", "4^(3/2)"]
"""Values as students type them: the float evaluation decides every one without sympy."""


def outcome(read, text: str) -> tuple:
    """("ok", float, canonical) or ("refused", reason, position)."""
    try:
        x, canonical = read(text)
    except ExpressionError as exc:
        return ("refused", exc.reason, exc.position)
    return ("ok", x, canonical)


def exact_outcome(text: str) -> tuple:
    return outcome(lambda t: parse_canonical(t)[1:], text)


def assert_agrees(text: str) -> bool:
    """The float evaluation gives what the exact parser gives, or is undecided (returns
    whether it decided)."""
    expected = exact_outcome(text)
    try:
        got = outcome(float_text, text)
    except Undecided:
        assert outcome(read_text, text) == expected  # the fallback is the exact parser
        return False
    if expected[0] == "refused" or got[0] == "refused":
        assert got == expected, text
    else:
        assert got[2] == expected[2], text
        assert math.isclose(got[1], expected[1], rel_tol=ACCURACY, abs_tol=1e-300), \
            (text, got, expected)
    assert outcome(read_text, text)[0] == expected[0]
    return True


@pytest.mark.parametrize("text", TYPED)
def test_typed_values_are_read_in_floats_as_the_exact_parser_reads_them(text: str) -> None:
    assert assert_agrees(text), f"{text!r} needed the exact parser"


@pytest.mark.parametrize("text", ["1/(sqrt(2) - sqrt(2))", "1/(sqrt(2)^2 - 2)",
                                  "2^(sqrt(2)^2)", "2^sin(pi/6)", "tan(pi/2)",
                                  "sqrt(sqrt(2) - 1.4142135623730950488016887242096980785697)",
                                  "sin(10^64)", "1/sin(pi)",
                                  # too small for a float to show a sign, or to be zero:
                                  "sqrt(sin(1e-99))", "sqrt(-sin(1e-99))", "1/sin(1e-99)",
                                  "sqrt(sin(pi))", "1/((1+sqrt(2))^2-3-2*sqrt(2))"])
def test_what_floats_cannot_decide_is_left_to_the_exact_parser(text: str) -> None:
    with pytest.raises(Undecided):
        float_text(text)
    assert outcome(read_text, text) == exact_outcome(text)


@pytest.mark.parametrize("text, position, fragment", [
    ("2sqrt(3)", 1, "implicit multiplication"),
    ("__import__('os')", 0, "unexpected character '_'"),
    ("1/0", 1, "division by zero"),
    ("0^-1", 1, "division by zero"),
    ("sqrt(-1)", 0, "not a real number"),
    ("(-1)^(1/2)", 4, "not a real number"),
    ("2^pi", 1, "rational"),
    ("10^1000", 2, "too large"),
    ("1e101", 0, "too large"),
    ("2^(1/13)", 1, "root too deep"),
    ("((1.0001^64)^64)^64", 12, "too large"),
    ("2^(1e-99^4+1)", 1, "exponent too large"),
    ("9**9**9**9", 4, "too large"),
    ("(" * 40 + "1" + ")" * 40, 32, "nested"),
])
def test_refusals_are_the_exact_parser_s_word_for_word(text: str, position: int,
                                                       fragment: str) -> None:
    got = outcome(read_text, text)
    assert got == exact_outcome(text)
    assert got[0] == "refused" and got[2] == position and fragment in got[1]


def test_canonical_text_is_one_spelling_of_the_same_value() -> None:
    assert read_text("  sqrt( 2 ) / 3 ")[1] == "sqrt(2)/3"
    assert read_text("√2 / 3")[1] == "√2/3"
    assert read_text("2 ** 3 × PI − 1")[1] == "2^3*pi-1"
    assert read_text("2.5E+2")[1] == "2.5e+2"
    for text in TYPED:
        x, canonical = read_text(text)
        assert read_text(canonical) == (x, canonical)  # a fixed point, the same float
        assert parse_canonical(canonical)[0] == parse_canonical(text)[0]


def test_a_vector_gives_floats_and_the_key_of_its_exact_form() -> None:
    values, key = read_vector_text("[sqrt(2)/2, 0, −1/2]", "v")
    assert values.tolist() == pytest.approx([math.sqrt(2) / 2, 0, -0.5], rel=1e-15)
    assert key == ("sqrt(2)/2", "0", "-1/2")
    assert read_vector_text("( sqrt(2) / 2,0 , -1/2 )", "v")[1] == key
    with pytest.raises(ExpressionError) as info:
        read_vector_text("1, 2, 3/0", "velocities[1]")
    assert info.value.reason == "component 3: division by zero"
    assert info.value.position == 7 and info.value.where == "velocities[1]"  # the "/"


def test_typed_values_are_read_without_loading_sympy() -> None:
    code = ("import sys; from kinematics.grammar_float import read_vector_text\n"
            f"for t in {TYPED!r}: read_vector_text(t + ', 0, 1', 'v')\n"
            "assert 'sympy' not in sys.modules, 'sympy was loaded'")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr


# ----------------------------------------------------------------------------- properties

_SETTINGS = settings(max_examples=400, deadline=None,
                     suppress_health_check=[HealthCheck.too_slow])


@_SETTINGS
@given(text=_formulas())
def test_hostile_formulas_agree_with_the_exact_parser(text: str) -> None:
    assert_agrees(text)


@_SETTINGS
@given(tree=_trees(), power=st.sampled_from(["^", "**"]), space=st.sampled_from(["", " "]))
def test_rational_arithmetic_is_decided_exactly(tree: tuple, power: str, space: str) -> None:
    text, _ = _print(tree, power, space)
    if len(text) <= 200:
        assert assert_agrees(text), f"{text!r}: rational arithmetic needs no sympy"


@_SETTINGS
@given(text=st.one_of(st.text(alphabet=_ALPHABET, max_size=60),
                      st.text(alphabet=_NEAR_VALID, max_size=40)))
def test_random_text_agrees_with_the_exact_parser(text: str) -> None:
    assert_agrees(text)


@_SETTINGS
@given(a=st.integers(1, 99), b=st.integers(1, 40), c=st.integers(-9, 9),
       f=st.sampled_from(["sqrt", "sin", "cos", "tan", ""]),
       k=st.integers(1, 12), op=st.sampled_from("+-*/"))
def test_surds_and_trigonometry_agree_with_the_exact_parser(a: int, b: int, c: int, f: str,
                                                            k: int, op: str) -> None:
    for text in (f"{f}({a})/{b} {op} {c}", f"({c} {op} sqrt({a}))^{k % 5}/{b}",
                 f"{f}(pi/{b}) {op} {a}^(1/{k})", f"{a}^({c}/{k}) {op} {f}({c}/{b})"):
        assert_agrees(text)
