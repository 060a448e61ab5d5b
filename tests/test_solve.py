"""Solve mode's attempt (scenes/solve.py) and its HTML (scenes/solve_html.py), without a
browser: what a part earns, what the attempt lets be shown, what is written for the student.
"""

from __future__ import annotations

import json

from kinematics.answer_keys import Verdict
from scenes.answer_sheet import grade_answers, sheet_from_data
from scenes.presets import load_presets
from scenes.solve import Attempt, opens_in_solve
from scenes.solve_html import answer_html, feedback_html, given_html, given_rows, solution_html

PRESETS = load_presets()
EX = PRESETS["exercise-8.1"]


def test_exercises_open_in_solve_examples_and_demos_in_explore() -> None:
    for preset in PRESETS.values():
        assert opens_in_solve(preset) == (preset.kind == "exercise"), preset.id


def test_exercise_8_1_gives_p1_dot_only_and_nothing_computed() -> None:
    view = Attempt(EX).view()
    assert view is not None
    assert view.given["velocities"] == (True, False, False)
    assert view.given["points"] == (True, True, True)
    assert view.elements == frozenset() and view.steps == () and view.earned == frozenset()


def test_a_wrong_answer_counts_an_attempt_and_earns_nothing() -> None:
    a = Attempt(EX)
    g = a.check("a", "1, 0, 1")
    assert g.verdict is Verdict.WRONG and g.components == (2,)
    assert a.progress["a"].attempts == 1 and a.earned() == set()
    html = feedback_html(EX.part("a"), a.progress["a"])
    assert "✖" in html and "Not right yet" in html and "1 attempt" in html
    assert "last readable" not in html
    assert "1, 0, 0" not in html and "(1, 0, 0)" not in html


def test_unreadable_answer_is_an_error_and_the_last_grade_stays() -> None:
    a = Attempt(EX)
    a.check("a", "1, 0, 1")
    g = a.check("a", "1, 0,")
    assert g.verdict is Verdict.UNPARSABLE
    pp = a.progress["a"]
    assert pp.attempts == 1 and pp.grade is not None and pp.grade.verdict is Verdict.WRONG
    assert pp.response == "1, 0, 1"  # what "Download my answers" saves
    html = feedback_html(EX.part("a"), pp)
    assert "⚠" in html and "Component 3 is empty" in html and "Not right yet" in html
    # ... and says that this verdict is of the earlier answer, not of the unreadable one.
    assert html.index("Cannot read") < html.index("your last readable answer") < html.index(
        "Not right yet")


def test_right_answer_earns_the_part_and_its_datum() -> None:
    a = Attempt(EX)
    assert a.check("a", "1, 0, 0").correct
    view = a.view()
    assert view is not None and view.earned == {"a"}
    assert view.given["velocities"] == (True, True, False)
    assert "✔" in feedback_html(EX.part("a"), a.progress["a"])


def test_reveal_switches_on_the_parts_elements_and_steps() -> None:
    a = Attempt(EX)
    a.reveal("e")
    view = a.view()
    assert view is not None
    assert view.elements == {"screw_axis", "min_speed_set"}
    assert "screw_axis" in view.steps and "centroid" in view.steps
    assert view.given["velocities"] == (True, False, False)  # (e) reveals no datum


def test_an_element_that_draws_another_part_s_answer_waits_for_that_part() -> None:
    """Revealing Exercise 8.1 (f), how fast the slowest points move, drew the slowest points:
    the answer to (e) (found by a reviewer). They are drawn once (e) is earned too."""
    a = Attempt(EX)
    a.reveal("f")
    view = a.view()
    assert view is not None and view.elements == {"screw_axis"}
    a.reveal("e")
    view = a.view()
    assert view is not None and view.elements == {"screw_axis", "min_speed_set"}
    # Example 8.3.1: the pair checks of the velocities (a) would also show whether the
    # accelerations (d) disagree: they wait for (d).
    b = Attempt(PRESETS["example-8.3.1"])
    b.reveal("a")
    view = b.view()
    assert view is not None and "pair_checks" not in view.elements
    b.reveal("d")
    view = b.view()
    assert view is not None and "pair_checks" in view.elements


def test_free_text_is_not_graded_and_earns_the_model_explanation() -> None:
    a = Attempt(EX)
    g = a.check("b", "Because the edge P2P3 would shrink.")
    assert g.verdict is Verdict.UNGRADED and a.earned() == {"b"}
    assert "not graded" in feedback_html(EX.part("b"), a.progress["b"])


def test_an_empty_explanation_is_not_done_and_earns_nothing() -> None:
    """"Done" with nothing written says so and does not show the model explanation (it
    would be a reveal that is not counted as one)."""
    a = Attempt(EX)
    g = a.check("b", "   ")
    assert g.verdict is Verdict.UNPARSABLE and a.earned() == set()
    assert a.progress["b"].attempts == 0 and not a.progress["b"].revealed
    assert "Nothing written yet" in feedback_html(EX.part("b"), a.progress["b"])


def test_explore_reveals_everything() -> None:
    a = Attempt(EX)
    a.to_explore()
    assert a.view() is None and a.earned() == {p.label for p in EX.parts}


def test_answer_and_solution_html() -> None:
    d = answer_html(EX.part("d"))
    assert 'aria-label="(−2√2/3, 0, −2√3/3)"' in d and "−0.9428" in d
    assert "<code>-2*sqrt(2)/3, 0, -2*sqrt(3)/3</code>" in d
    plain = answer_html(EX.part("d"), exact=False)  # no sympy: decimals and the typed form
    assert "−0.9428" in plain and "√" not in plain.replace("<code>", "")
    assert "<code>-2*sqrt(2)/3, 0, -2*sqrt(3)/3</code>" in plain
    assert "Worked solution" in solution_html(EX.part("d"))
    assert answer_html(EX.part("b")) == ""  # free text: no answer to show
    assert "yes" in answer_html(PRESETS["exercise-8.2"].part("a")) or "no" in answer_html(
        PRESETS["exercise-8.2"].part("a"))


def test_an_answer_says_how_to_type_it_and_whole_numbers_have_no_decimals_beside() -> None:
    a = answer_html(EX.part("a"))  # ṗ2 = (1, 0, 0)
    assert "(type it as <code>1, 0, 0</code>)" in a and "typed:" not in a
    assert "≈" not in a
    assert "≈" in answer_html(EX.part("d"))  # (−2√2/3, 0, −2√3/3) ≈ (−0.9428, 0, −1.155)
    yes_no = answer_html(PRESETS["exercise-8.2"].part("a"))
    assert "<code>" not in yes_no  # "Answer: no" is typed as it reads


def test_a_wrong_yes_or_no_says_not_right_once() -> None:
    ex = PRESETS["exercise-8.2"]
    a = Attempt(ex)
    part = ex.part("a")
    right = "yes" if part.expected_reply else "no"
    a.check("a", "no" if right == "yes" else "yes")
    html = feedback_html(part, a.progress["a"])
    assert html.count("Not right") == 1 and "Not right yet:" in html, html


def test_given_html_lists_the_asked_data_as_asked() -> None:
    html = given_html(EX, EX.given, given_rows(EX))
    assert html.count("asked for") == 2
    assert 'aria-label="(0, √3/3, √6/3)"' in html  # ṗ1 exact, as given
    assert "2√3/3" not in html  # ṗ3 = (1, 2√3/3, 0) is asked for
    assert "1.155" not in html  # nor its decimals
    # Before a worker's layout arrives: the decimals, the same data asked for.
    plain = given_html(EX, EX.given)
    assert plain.count("asked for") == 2 and "(0, 0.5774, 0.8165)" in plain and "√" not in plain


def test_download_document_is_what_check_grades() -> None:
    a = Attempt(EX)
    a.check("a", "1, 0, 0")
    a.check("d", "0, 0, 1")
    doc = json.loads(json.dumps(a.document()))
    assert doc == {"preset": "exercise-8.1", "answers": {"a": "1, 0, 0", "d": "0, 0, 1"}}
    sheet = sheet_from_data(doc, "answers.json")
    report = grade_answers(EX, sheet.answers)
    verdicts = {r.label: r.verdict for r in report.parts}
    assert verdicts["a"] == "correct" and verdicts["d"] == "wrong"


def test_a_right_answer_after_reveal_says_it_is_not_counted() -> None:
    a = Attempt(EX)
    a.reveal("c")
    assert a.check("c", "1, 2*sqrt(3)/3, 0").correct
    html = feedback_html(EX.part("c"), a.progress["c"])
    assert "✔" in html and "not counted" in html
    b = Attempt(EX)
    assert b.check("c", "1, 2*sqrt(3)/3, 0").correct
    b.reveal("c")  # answered first: it counts
    assert "not counted" not in feedback_html(EX.part("c"), b.progress["c"])
    assert b.document().get("revealed") is None
