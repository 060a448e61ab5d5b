"""``python -m kinematics check``: a teacher's stack of answers, run as a subprocess; bad
files get one ``error:`` line naming the file and the field, exit status 2."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from scenes.answer_sheet import SheetError, answers_document, grade_answers, sheet_from_data
from scenes.exercise import grade_part
from scenes.presets import load_presets
from tests.test_cli import strict_json

ROOT = Path(__file__).resolve().parents[1]
PRESETS = load_presets()
RIGHT_8_1 = {"a": "1, 0, 0", "b": "The edge P2P3 is rigid: ṗ3 has ṗ2's component along it.",
             "c": "1, 2*sqrt(3)/3, 0", "d": "-2*sqrt(2)/3, 0, -2*sqrt(3)/3",
             "e": "0.25, 0.4330, 0", "f": "0.7071"}


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "kinematics", "check", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def sheet(tmp_path: Path, data: object, name: str = "answers.json") -> str:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data, ensure_ascii=False),
                    encoding="utf-8")
    return str(path)


def test_the_issue_example_prints_one_line_per_part_then_the_score(tmp_path: Path) -> None:
    path = sheet(tmp_path, {"preset": "exercise-8.1",
                            "answers": {"a": "1, 0, 0", "d": "-2*sqrt(2)/3, 0, -2*sqrt(3)/3"}})
    out = run(path)
    assert out.returncode == 1, out.stderr
    assert out.stdout.splitlines() == [
        "exercise-8.1 — Exercise 8.1: Regular tetrahedron: completing the velocity data",
        "(a) correct", "(b) not graded (free text, no answer)", "(c) unanswered",
        "(d) correct", "(e) unanswered", "(f) unanswered", "score 2/5"]


def test_json_shape_verdicts_and_the_apps_feedback(tmp_path: Path) -> None:
    answers = dict(RIGHT_8_1, c="1, 1, 0", e="")
    out = run(sheet(tmp_path, {"preset": "exercise-8.1", "answers": answers}), "--json")
    assert out.returncode == 1, out.stderr
    data = strict_json(out.stdout)
    assert isinstance(data, dict)
    assert set(data) == {"preset", "parts", "score", "out_of"}
    assert data["preset"] == "exercise-8.1" and (data["score"], data["out_of"]) == (3, 5)
    verdicts = {p["label"]: p["verdict"] for p in data["parts"]}
    assert verdicts == {"a": "correct", "b": "ungraded", "c": "wrong", "d": "correct",
                        "e": "unanswered", "f": "correct"}
    wrong = next(p for p in data["parts"] if p["label"] == "c")
    app = grade_part(PRESETS["exercise-8.1"], "c", "1, 1, 0")
    assert wrong["feedback"] == app.message == "The y component is off; x and z are right."
    assert all(set(p) == {"label", "verdict", "feedback"} for p in data["parts"])


def test_a_part_revealed_before_it_was_answered_scores_nothing(tmp_path: Path) -> None:
    """The app's "Download my answers" after Reveal (c), then the right (c): the file says
    (c) was revealed; ``check`` reports it so and does not count it."""
    from scenes.solve import Attempt

    attempt = Attempt(PRESETS["exercise-8.1"])
    assert attempt.check("a", "1, 0, 0").correct
    attempt.reveal("a")  # already answered: still counts
    attempt.reveal("c")
    assert attempt.check("c", RIGHT_8_1["c"]).correct
    doc = attempt.document()
    assert doc["revealed"] == ["c"] and doc["answers"]["c"] == RIGHT_8_1["c"]
    out = run(sheet(tmp_path, doc))
    assert out.returncode == 1, out.stderr
    lines = out.stdout.splitlines()
    assert "(a) correct" in lines and "(c) revealed (not counted)" in lines
    assert lines[-1] == "score 1/5"
    data = strict_json(run(sheet(tmp_path, doc), "--json").stdout)
    assert isinstance(data, dict)
    assert {p["label"]: p["verdict"] for p in data["parts"]}["c"] == "revealed"
    # Explore shows every answer: the parts not answered right by then are revealed.
    attempt.to_explore()
    assert attempt.document()["revealed"] == ["c", "d", "e", "f"]


def test_all_correct_exits_0(tmp_path: Path) -> None:
    out = run(sheet(tmp_path, {"preset": "exercise-8.1", "answers": RIGHT_8_1}), "--json")
    assert out.returncode == 0, (out.stdout, out.stderr)
    assert strict_json(out.stdout)["score"] == 5  # type: ignore[index]


def test_every_exercise_answered_right_scores_full_marks(tmp_path: Path) -> None:
    from tests.test_exercise import exact_answer

    for pid, p in PRESETS.items():
        if p.kind != "exercise":
            continue
        answers = {part.label: exact_answer(part) if part.graded else "see the explanation"
                   for part in p.parts}
        report = grade_answers(p, answers)
        assert report.all_correct and report.out_of == sum(q.graded for q in p.parts), pid
        doc = answers_document(pid, answers, "A. Student")
        back = sheet_from_data(json.loads(json.dumps(doc)), "x.json")
        assert back.preset_id == pid and back.student == "A. Student"
        assert grade_answers(p, back.answers).to_json() == report.to_json()


def test_a_folder_gives_one_row_per_file_and_csv(tmp_path: Path) -> None:
    sheet(tmp_path, {"preset": "exercise-8.1", "answers": RIGHT_8_1}, "ada.json")
    sheet(tmp_path, {"preset": "exercise-8.2", "student": "Bo",
                     "answers": {"a": "no", "c": "1, 1, 1"}}, "bo.json")
    (tmp_path / "notes.txt").write_text("not an answer file", encoding="utf-8")
    out = run(str(tmp_path))
    assert out.returncode == 1, out.stderr
    assert out.stdout.splitlines() == [
        "ada.json  exercise-8.1  5/5  a:correct b:ungraded c:correct d:correct e:correct "
        "f:correct",
        "bo.json  exercise-8.2  1/4  a:wrong b:unanswered c:correct d:unanswered"]
    rows = list(csv.reader(io.StringIO(run(str(tmp_path), "--csv").stdout)))
    assert rows[0] == ["file", "preset", "student", "score", "out_of", "a", "b", "c", "d", "e",
                       "f"]
    assert rows[2] == ["bo.json", "exercise-8.2", "Bo", "1", "4", "wrong", "unanswered",
                       "correct", "unanswered", "", ""]
    listed = strict_json(run(str(tmp_path), "--json").stdout)
    assert [r["file"] for r in listed] == ["ada.json", "bo.json"]  # type: ignore[index,union-attr]


HOSTILE = "__import__('os').system('echo hacked')"


@pytest.mark.parametrize(("content", "expected"), [
    ("{not json", "answers.json: invalid JSON at line 1, column 2"),
    ("[1, 2]", "answers.json: expected a JSON object with keys 'preset' and 'answers'"),
    ({"answers": {}}, "answers.json: preset: missing"),
    ({"preset": "exercise-9.9", "answers": {}}, "answers.json: preset: unknown preset "
                                               "'exercise-9.9'"),
    ({"preset": "exercise-8.1", "answers": {"z": "1, 0, 0"}},
     "answers.json: answers.z: no part 'z' in exercise-8.1 (its parts: a, b, c, d, e, f)"),
    ({"preset": "exercise-8.1", "answers": {"a": "1, 0"}},
     "answers.json: answers.a: Expected 3 components separated by commas, got 2"),
    ({"preset": "exercise-8.1", "answers": {"a": HOSTILE}},
     "answers.json: answers.a: Expected 3 components separated by commas, got 1"),
    ({"preset": "exercise-8.1", "answers": {"a": f"{HOSTILE}, 0, 0"}},
     "answers.json: answers.a: Component 1: unexpected character '_'"),
    ({"preset": "exercise-8.1", "answers": {"a": "1" * 5000}},
     "answers.json: answers.a: The answer is too long: 5000 characters"),
    ({"preset": "exercise-8.1", "answers": {"b": "x" * 20000}},
     "answers.json: answers.b: the answer is too long: 20000 characters (at most 10000)"),
    ({"preset": "exercise-8.2", "answers": {"a": "perhaps"}},
     "answers.json: answers.a: Expected yes or no, got 'perhaps'"),
    ({"preset": "exercise-8.2", "answers": {"a": True}},
     "answers.json: answers.a: expected the answer as a string"),
    ({"preset": "exercise-8.1", "answers": ["1, 0, 0"]},
     "answers.json: answers: expected an object (part label → answer), got a list of 1"),
    ({"preset": "exercise-8.1", "answers": {}, "grade": "A"},
     "answers.json: unknown key 'grade'"),
    ('{"preset": "exercise-8.2", "answers": {"d": NaN}}',
     "answers.json: expected a finite number, got NaN"),
    ({"preset": "exercise-8.11", "answers": {"c": {"point": "0, 0, 0"}}},
     "answers.json: answers.c: expected a line as"),
    ({"preset": "exercise-8.1", "answers": {}, "revealed": "c"},
     "answers.json: revealed: expected a list of part labels, got a string"),
    ({"preset": "exercise-8.1", "answers": {}, "revealed": ["z"]},
     "answers.json: revealed: no part 'z' in exercise-8.1"),
])
def test_bad_files_exit_2_with_one_error_line(tmp_path: Path, content: object,
                                              expected: str) -> None:
    out = run(sheet(tmp_path, content))
    assert out.returncode == 2, (out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), out.stderr
    assert expected in lines[0], lines[0]
    assert "Traceback" not in out.stderr and out.stdout == "" and "hacked" not in out.stdout


def test_a_bad_file_in_a_folder_is_named_and_the_others_still_graded(tmp_path: Path) -> None:
    sheet(tmp_path, {"preset": "exercise-8.1", "answers": RIGHT_8_1}, "good.json")
    sheet(tmp_path, "{", "broken.json")
    out = run(str(tmp_path))
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "error: broken.json: invalid JSON at line 1, column 2: Expecting property name "
        "enclosed in double quotes"]
    assert out.stdout.startswith("good.json  exercise-8.1  5/5")


def test_missing_path_and_empty_folder_exit_2(tmp_path: Path) -> None:
    for args, expected in (([str(tmp_path / "nope.json")], "no such file or folder"),
                           ([str(tmp_path)], "no *.json answer files")):
        out = run(*args)
        assert out.returncode == 2 and expected in out.stderr and "Traceback" not in out.stderr


def test_a_line_may_be_a_pair_or_an_object_and_the_sheet_error_names_its_field() -> None:
    p = PRESETS["exercise-8.11"]
    for answer in (["0, sqrt(3)/4, 0", "0, 1, sqrt(2)"],):
        assert grade_answers(p, {"c": answer}).parts[2].verdict == "correct"
    doc = sheet_from_data({"preset": p.id, "answers": {"c": {"point": "0, sqrt(3)/4, 0",
                                                            "direction": "0, 1, sqrt(2)"}}},
                          "x.json")
    assert grade_answers(p, doc.answers).parts[2].verdict == "correct"
    with pytest.raises(SheetError) as info:
        grade_answers(p, {"c": "0, 0, 0"}, "x.json")
    assert (info.value.file, info.value.field) == ("x.json", "answers.c")


def test_grading_typed_answers_never_runs_sympy(monkeypatch: pytest.MonkeyPatch) -> None:
    """Check runs in the serving process: exact text (``2*sqrt(3)/3``) and decimals are graded
    by the float grammar with error bounds, not by sympy (patched to fail here)."""
    import kinematics.expressions as expressions
    import kinematics.grammar_exact as grammar_exact

    preset = PRESETS["exercise-8.1"]
    for label in RIGHT_8_1:  # warm the per-preset facts (the core's analysis, no sympy)
        grade_part(preset, label, "0, 0, 0" if label in "acd" else "0")

    def refuse(*_: object, **__: object) -> None:
        raise AssertionError("sympy parser called while grading")

    monkeypatch.setattr(grammar_exact, "parse_canonical", refuse)
    monkeypatch.setattr(expressions, "parse_text", refuse)
    grades = {label: grade_part(preset, label, text, earned="abcdef")
              for label, text in RIGHT_8_1.items() if label != "b"}
    assert all(g.correct for g in grades.values()), grades
    wrong = grade_part(preset, "d", "2*sqrt(2)/3, 0, 2*sqrt(3)/3", earned="abc")
    assert not wrong.correct
    refused = grade_part(preset, "c", "1, 2*sqrt(3)/, 0", earned="ab")
    assert not refused.correct and refused.message
