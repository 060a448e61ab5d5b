"""The presets' parts as answer keys: every expected value passes typed exactly and to 4
figures, the alternatives computed by the core name what a student confused, nothing of a
part not yet earned is given away, and no feedback holds the answer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinematics import analyze
from kinematics.display import exact_text, vector_text
from kinematics.grading import Feedback, Verdict, grade
from scenes.exercise import answer_key, facts, grade_part
from scenes.presets import load_presets

PRESETS = load_presets()
S2, S3, S6 = math.sqrt(2), math.sqrt(3), math.sqrt(6)


def exact_answer(part) -> str:  # type: ignore[no-untyped-def]
    """The expected value as a student would type it exactly (the file's own strings)."""
    e = part.expected
    if part.input_kind == "yes_no":
        return "yes" if part.expected_reply else "no"
    if part.input_kind == "line":
        return ", ".join(e["point"]) + "; " + ", ".join(e["direction"])
    if part.input_kind == "point_or_segment":
        return "; ".join(", ".join(row) for row in e)
    if part.input_kind == "vector":
        return ", ".join(e)
    return str(e)


def decimal_answer(part, digits: int = 4) -> str:  # type: ignore[no-untyped-def]
    v = part.expected_value
    if part.input_kind == "line":
        return "; ".join(", ".join(f"{x:.{digits}g}" for x in v[k]) for k in ("point",
                                                                              "direction"))
    if part.input_kind in ("vector", "point_or_segment"):
        rows = np.atleast_2d(v)
        return "; ".join(", ".join(f"{x:.{digits}g}" for x in row) for row in rows)
    return f"{v:.{digits}g}"


GRADED = [(pid, part.label) for pid, p in PRESETS.items() for part in p.parts if part.graded]


@pytest.mark.parametrize(("pid", "label"), GRADED, ids=[f"{p}-{lab}" for p, lab in GRADED])
def test_every_expected_value_passes_typed_exactly_and_to_4_figures(pid: str, label: str) -> None:
    p = PRESETS[pid]
    part = p.part(label)
    everything = [q.label for q in p.parts]
    assert grade_part(p, label, exact_answer(part), everything).correct, exact_answer(part)
    if part.input_kind not in ("yes_no", "choice"):
        for digits in (4, 5, 8):
            text = decimal_answer(part, digits)
            assert grade_part(p, label, text, everything).correct, text


def test_text_parts_are_ungraded_and_unknown_labels_refused() -> None:
    p = PRESETS["exercise-8.1"]
    assert grade_part(p, "b", "The edge P2P3 is rigid.").verdict is Verdict.UNGRADED
    with pytest.raises(KeyError):
        answer_key(p, "z")


def test_the_choice_of_example_8_2_1_is_the_only_compatible_proposal() -> None:
    compatible = {}
    for option in ("a", "b", "c"):
        q = PRESETS[f"example-8.2.1{option}"]
        compatible[option] = analyze(q.points, q.velocities).velocity.compatible
    assert compatible == {"a": False, "b": False, "c": True}
    p = PRESETS["example-8.2.1c"]
    assert p.part("c").expected == "c"
    g = grade_part(p, "c", "(b)")
    assert g.code is Feedback.WRONG_CHOICE and "P1P2" in g.message


def test_exercise_8_1_a_names_the_velocity_of_p1_and_hides_that_of_p3_until_earned() -> None:
    p = PRESETS["exercise-8.1"]
    g = grade_part(p, "a", "0, sqrt(3)/3, sqrt(6)/3")
    assert g.code is Feedback.ALTERNATIVE and g.message == (
        "This is the velocity of P1, not the velocity of P2.")
    p3 = "1, 2*sqrt(3)/3, 0"
    hidden = grade_part(p, "a", p3)
    assert hidden.code is not Feedback.ALTERNATIVE and "P3" not in hidden.message
    shown = grade_part(p, "a", p3, earned={"c"})
    assert shown.message == "This is the velocity of P3, not the velocity of P2."
    assert grade_part(p, "a", "-1, 0, 0").code is Feedback.SIGN_REVERSED
    assert grade_part(p, "a", "2, 0, 0").code is Feedback.WRONG_MAGNITUDE


def test_exercise_8_1_e_knows_the_body() -> None:
    p = PRESETS["exercise-8.1"]
    assert grade_part(p, "e", "0.25, 0.433, 0").correct
    g = grade_part(p, "e", "3/10, sqrt(3)/5, -sqrt(6)/10")
    assert g.message == ("This is the point of the screw axis nearest the origin, not the set "
                         "of the slowest points.")
    assert grade_part(p, "e", "0, 0, -1").code is Feedback.NOT_ON_BODY
    assert grade_part(p, "e", "0, 0.5, 0.2").code is Feedback.NOT_SLOWEST  # inside, not slowest
    assert grade_part(p, "e", "0, 0, 0").message == ("This is the point P1, not the set of the "
                                                     "slowest points.")
    g = grade_part(p, "f", "sqrt(10)/5")
    assert g.message == "This is the speed on the screw axis, which misses the body, not the " \
                        "least speed."
    assert facts(p).contains is not None and facts(p).contains(np.array([0.25, S3 / 4, 0]))


def test_the_accelerations_parts_name_the_usual_slips() -> None:
    plate = PRESETS["example-8.3.1"]
    cube = PRESETS["exercise-8.8"]
    # P̈ = O there: forgetting Ω²R in (8.32) gives ω̇ = 0.
    g = grade_part(cube, "b", "0, 0, 0")
    assert g.alternative == "2J⁻¹vect(P̈Pᵀ), without the term Ω²R of (8.32)"
    g = grade_part(cube, "b", "1, -1, 1", earned={"a"})
    assert g.message == "This is ω, the angular velocity, not ω̇."
    g = grade_part(cube, "b", "-5/3, 1/3, -17/3")
    assert g.code is Feedback.ALTERNATIVE and "trace form" in g.message
    g = grade_part(cube, "a", "yes")
    assert g.message == "That holds for the velocities, not for the accelerations."
    g = grade_part(plate, "d", "no")  # the velocities part (a) is not earned: no comparison
    assert g.code is Feedback.WRONG_CHOICE and "(8.28)" in g.message


def test_the_wrench_of_exercise_8_11() -> None:
    p = PRESETS["exercise-8.11"]
    assert grade_part(p, "c", "0, sqrt(3)/4, 0; 0, -1, -sqrt(2)").correct
    g = grade_part(p, "c", "0, sqrt(3)/3, 0; 0, sqrt(3)/3, sqrt(6)/3")
    assert g.message == "This is the line through the centroid along f, not the line of action."
    assert grade_part(p, "d", "0, 0, 0").correct and grade_part(p, "d", "1e-9, 0, 0").correct
    g = grade_part(p, "d", "-sqrt(2)/4, 0, 0")
    assert g.code is Feedback.ALTERNATIVE and "P1" in g.message
    assert grade_part(p, "b", "0, -sqrt(3)/3, -sqrt(6)/3").code is Feedback.SIGN_REVERSED


def test_exercise_8_2_pitch_and_8_13_in_millimetres() -> None:
    p = PRESETS["exercise-8.2"]
    assert grade_part(p, "d", "1").correct and grade_part(p, "d", "1.000").correct
    assert grade_part(p, "d", "3").message == "This is ω·ċ, not yet divided by ‖ω‖², not the pitch."
    assert grade_part(p, "b", "yes").code is Feedback.WRONG_CHOICE
    ball = PRESETS["exercise-8.13"]
    assert grade_part(ball, "b", "2.000, 2.000, 2.000").correct
    assert grade_part(ball, "b", "2, 2, 2.01").components == (2,)


def _forbidden(part) -> list[str]:  # type: ignore[no-untyped-def]
    """The part's answer as decimals (3–6 figures) and as exact text."""
    v = part.expected_value
    values = (list(np.ravel(v["point"])) + list(np.ravel(v["direction"]))
              if isinstance(v, dict) else list(np.ravel(v)))
    out = []
    for x in values:
        for k in range(3, 7):
            s = f"{x:.{k}g}"
            if "." in s:
                out += [s, s.replace("-", "−")]
    exact = part.expected_exact
    if exact is not None and not isinstance(exact, dict):
        rows = exact if part.input_kind == "point_or_segment" else [exact]
        if part.input_kind == "number":
            rows = [[exact]]
        for row in rows:
            out.append(vector_text(list(row)))
            out += [t for t in (exact_text(e) for e in row) if not t.lstrip("−").isdigit()]
    return out


def test_no_feedback_of_any_preset_holds_the_answer() -> None:
    """Wrong answers of every kind (sign, factor, each alternative, off components) for every
    value part of every preset: the answer's decimals and exact form never appear."""
    checked = 0
    for p in PRESETS.values():
        everything = [q.label for q in p.parts]
        for part in p.parts:
            if not part.graded or part.input_kind in ("yes_no", "choice"):
                continue
            key = answer_key(p, part.label, everything)
            hidden = _forbidden(part)
            texts = []
            v = part.expected_value
            if part.input_kind in ("vector", "number", "point_or_segment"):
                arr = np.atleast_2d(np.asarray(v, dtype=float))
                for k in (-1.0, 2.0, 0.5, 1.3):
                    text = "; ".join(", ".join(repr(float(x)) for x in np.atleast_1d(row))
                                     for row in k * arr)
                    if np.any(arr != 0):  # a sign or factor error of a nonzero answer
                        assert not grade(key, text).correct, (p.id, part.label, text)
                    texts.append(text)
                texts.append("; ".join(", ".join(repr(float(x) + 0.3) for x in
                                                 np.atleast_1d(row)) for row in arr))
            else:
                texts.append("1, 2, 3; 0, 0, 1")
            for _, alt, *rest in getattr(key, "alternatives", ()):
                rows = [alt, *rest] if rest else np.atleast_2d(np.asarray(alt, dtype=float))
                texts.append("; ".join(", ".join(repr(float(x)) for x in np.atleast_1d(r))
                                       for r in rows))
            for text in texts:
                g = grade(key, text)
                if g.correct:  # an alternative equal to the answer (never reported)
                    continue
                leaked = [s for s in hidden if s in g.message]
                assert not leaked, (p.id, part.label, text, g.message, leaked)
                checked += 1
    assert checked > 100


def test_distance_to_the_body_is_zero_inside_and_the_gap_outside() -> None:
    from kinematics.bodyset import distance_to_body
    from scenes.bodies import build_body

    cube = build_body(PRESETS["example-8.2.1c"].body)  # the unit cube [0, 1]³
    d = distance_to_body(cube.vertices, cube.faces,
                         np.array([[0.5, 0.5, 0.5], [0.5, 0.5, 2.0], [2.0, 2.0, 0.5], [1, 1, 1]]))
    assert d[0] == 0.0 and math.isclose(d[1], 1.0) and math.isclose(d[2], S2)
    assert d[3] <= 1e-12


@pytest.mark.parametrize("preset_id, wrong, says, not_says", [
    # Rigid data, "no": the student thought a condition fails (a reviewer found the hint for
    # the opposite mistake here: "not only the three on the diagonal").
    ("exercise-8.2", "no", "again", "diagonal"),
    ("example-8.2.1c", "no", "again", "diagonal"),
    ("exercise-8.7", "no", "2ṖᵀṖ", "Check the six"),
    # Non-rigid data, "yes": the student checked too few conditions.
    ("example-8.2.1a", "yes", "not only the three on the diagonal", "again"),
])
def test_a_wrong_compatibility_reply_gets_the_hint_for_its_own_mistake(
        preset_id: str, wrong: str, says: str, not_says: str) -> None:
    g = grade_part(PRESETS[preset_id], "a", wrong)
    assert not g.correct and says in g.message and not_says not in g.message, g.message
