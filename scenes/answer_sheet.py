"""A student's answers as a file, and their grading: what ``python -m kinematics check`` reads.

An answer sheet is one JSON object (what the app's "Download my answers" saves)::

    {"preset": "exercise-8.1",
     "answers": {"a": "1, 0, 0", "d": "-2*sqrt(2)/3, 0, -2*sqrt(3)/3"},
     "student": "A. Student"}

``answers`` maps a part label of the preset to the answer as typed in the app's field: a
vector as ``"x, y, z"``; a number; ``"yes"``/``"no"``; an option label (``"c"``); a point, or a
segment as two points separated by ``;``; a line as ``"point; direction"`` (or a list of two
strings, or ``{"point": …, "direction": …}``); any text for an explanation. A part left out
(or ``null``, or blank) is unanswered. ``student`` is optional; so is ``revealed``, the list of
parts whose answer the app showed before the student answered them correctly (the app writes
it; such a part scores nothing). Answers go through the
project's whitelisted parser (:mod:`kinematics.grading`), never evaluated.

:func:`grade_answers` grades a mapping of answers (the app calls it for "Download my
answers"), :func:`read_sheet` and :func:`grade_sheet` a file; every refusal is one
:class:`SheetError` naming the file and the field (``answers.d``).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from kinematics.answer_keys import Verdict
from kinematics.grading import MAX_ANSWER_LENGTH
from scenes.exercise import grade_part
from scenes.presets import Part, Preset

__all__ = ["MAX_FILE_BYTES", "MAX_TEXT_LENGTH", "PartResult", "Report", "Sheet", "SheetError",
           "answers_document", "csv_text", "grade_answers", "grade_sheet", "read_sheet",
           "report_lines", "sheet_from_data"]

MAX_FILE_BYTES = 1_000_000
"""Largest answer file read."""
MAX_TEXT_LENGTH = 10_000
"""Longest free-text answer (an explanation); graded answers are bounded by the parser."""
SHEET_KEYS = ("preset", "answers", "student", "revealed")

Answer = str | tuple[str, ...]


class SheetError(ValueError):
    """A bad answer sheet: ``str()`` is ``"file: field: reason"``."""

    def __init__(self, reason: str, file: str = "", field: str = "") -> None:
        self.file, self.field, self.reason = file, field, reason
        super().__init__(": ".join(x for x in (file, field, reason) if x))


@dataclass(frozen=True)
class Sheet:
    preset_id: str
    answers: Mapping[str, Answer]
    student: str | None = None
    source: str = ""
    revealed: tuple[str, ...] = ()
    """The parts whose answer the app showed before the student answered them correctly."""


@dataclass(frozen=True)
class PartResult:
    """``verdict`` is ``correct``, ``wrong``, ``unanswered``, ``ungraded`` or ``revealed`` (the
    app showed the answer before the student gave it: not counted); ``feedback`` the sentence
    the app shows (never the expected value); ``code`` the grader's feedback code."""

    label: str
    verdict: str
    feedback: str
    code: str | None = None
    answered: bool = False


@dataclass(frozen=True)
class Report:
    preset: str
    parts: tuple[PartResult, ...]
    score: int
    out_of: int
    source: str = ""
    student: str | None = None

    @property
    def all_correct(self) -> bool:
        """Every graded part correct (the exit status 0 of ``check``)."""
        return self.score == self.out_of

    def to_json(self) -> dict[str, Any]:
        """``{"preset", "parts": [{"label", "verdict", "feedback"}], "score", "out_of"}``."""
        return {"preset": self.preset,
                "parts": [{"label": r.label, "verdict": r.verdict, "feedback": r.feedback}
                          for r in self.parts],
                "score": self.score, "out_of": self.out_of}


# ----------------------------------------------------------------------------- reading


def _describe(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, str):
        return "a string"
    return type(value).__name__


def _answer(value: Any, source: str, field: str) -> Answer | None:
    """One answer of the file as text (None: unanswered)."""
    if value is None:
        return None
    if isinstance(value, bool):
        raise SheetError(f"expected the answer as a string (\"yes\"/\"no\" for yes or no), "
                         f"got {_describe(value)}", source, field)
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise SheetError("expected a finite number", source, field)
        return repr(value)
    if isinstance(value, str):
        if len(value) > MAX_TEXT_LENGTH:
            raise SheetError(f"the answer is too long: {len(value)} characters (at most "
                             f"{MAX_TEXT_LENGTH})", source, field)
        return value if value.strip() else None
    if isinstance(value, dict):
        keys = set(value)
        if keys != {"point", "direction"}:
            raise SheetError("expected a line as {\"point\": \"x, y, z\", \"direction\": "
                             f"\"x, y, z\"}}, got keys {sorted(keys)}", source, field)
        value = [value["point"], value["direction"]]
    if isinstance(value, list):
        if not value or not all(isinstance(x, str) for x in value):
            raise SheetError("expected a list of strings (one per vector)", source, field)
        if sum(len(x) for x in value) > MAX_ANSWER_LENGTH:
            raise SheetError("the answer is too long", source, field)
        return tuple(value)
    raise SheetError(f"expected a string, got {_describe(value)}", source, field)


def sheet_from_data(data: Any, source: str) -> Sheet:
    """Validate the decoded JSON of an answer sheet (labels are checked by :func:`grade_sheet`,
    which knows the preset)."""
    if not isinstance(data, dict):
        raise SheetError("expected a JSON object with keys 'preset' and 'answers'", source)
    unknown = sorted(set(data) - set(SHEET_KEYS))
    if unknown:
        raise SheetError(f"unknown key {unknown[0]!r} (expected preset, answers, student, "
                         "revealed)", source)
    if "preset" not in data:
        raise SheetError("missing", source, "preset")
    if not isinstance(data["preset"], str) or not data["preset"].strip():
        raise SheetError(f"expected a preset id, got {_describe(data['preset'])}", source,
                         "preset")
    if "answers" not in data:
        raise SheetError("missing", source, "answers")
    raw = data["answers"]
    if not isinstance(raw, dict):
        raise SheetError(f"expected an object (part label → answer), got {_describe(raw)}",
                         source, "answers")
    answers: dict[str, Answer] = {}
    for label, value in raw.items():
        answer = _answer(value, source, f"answers.{label}")
        if answer is not None:
            answers[label] = answer
    student = data.get("student")
    if student is not None and not isinstance(student, str):
        raise SheetError(f"expected a name, got {_describe(student)}", source, "student")
    revealed = data.get("revealed", [])
    if not isinstance(revealed, list) or not all(isinstance(x, str) for x in revealed):
        raise SheetError(f"expected a list of part labels, got {_describe(revealed)}", source,
                         "revealed")
    return Sheet(data["preset"], answers, student, source, tuple(revealed))


def read_sheet(path: str | Path) -> Sheet:
    """Read an answer file; every refusal names the file (and the field)."""
    path = Path(path)
    name = path.name
    try:
        raw = path.read_bytes()[:MAX_FILE_BYTES + 1]
    except OSError as exc:
        raise SheetError(f"cannot read the file ({exc.strerror or exc})", name) from None
    if len(raw) > MAX_FILE_BYTES:
        raise SheetError(f"the file is larger than {MAX_FILE_BYTES} bytes", name)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SheetError(f"not UTF-8 text (byte {exc.start})", name) from None

    def refuse(constant: str) -> None:
        raise SheetError(f"expected a finite number, got {constant}", name)

    try:
        data = json.loads(text, parse_constant=refuse)
    except json.JSONDecodeError as exc:
        raise SheetError(f"invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}",
                         name) from None
    except RecursionError:
        raise SheetError("invalid JSON: nested too deeply", name) from None
    return sheet_from_data(data, name)


def answers_document(preset_id: str, answers: Mapping[str, str | Sequence[str]],
                     student: str | None = None, revealed: Sequence[str] = ()
                     ) -> dict[str, Any]:
    """The answer sheet of these answers (what "Download my answers" saves; ``check`` reads
    it back). Blank answers are left out; ``revealed`` lists the parts whose answer was shown
    before they were answered (kept only when there are some)."""
    out: dict[str, Any] = {"preset": preset_id, "answers": {}}
    if revealed:
        out["revealed"] = list(revealed)
    for label, answer in answers.items():
        if isinstance(answer, str):
            if answer.strip():
                out["answers"][label] = answer
        elif any(a.strip() for a in answer):
            out["answers"][label] = list(answer)
    if student:
        out["student"] = student
    return out


# ----------------------------------------------------------------------------- grading


def _result(part: Part, answer: Answer | None, preset: Preset, earned: set[str], source: str
            ) -> PartResult:
    if not part.graded:
        said = "answered" if answer is not None else "no answer given"
        return PartResult(part.label, "ungraded", f"Not graded (free text): {said}.",
                          "ungraded", answer is not None)
    if answer is None:
        return PartResult(part.label, "unanswered", "No answer given.")
    g = grade_part(preset, part.label, answer if isinstance(answer, str) else list(answer),
                   earned)
    if g.verdict is Verdict.UNPARSABLE:
        raise SheetError(g.message.rstrip("."), source, f"answers.{part.label}")
    verdict = "correct" if g.correct else "wrong"
    return PartResult(part.label, verdict, "Correct." if g.correct else g.message, g.code.value,
                      True)


def grade_answers(preset: Preset, answers: Mapping[str, str | Sequence[str]],
                  source: str = "", student: str | None = None,
                  revealed: Sequence[str] = ()) -> Report:
    """Grade a mapping of part label → answer against ``preset``, part by part in the preset's
    order (:class:`SheetError` on an unknown label or an answer that does not parse). A
    graded part in ``revealed`` (its answer was shown first) scores nothing.

    The feedback may name another part's answer only if the student answered that part
    correctly (see :mod:`scenes.exercise`)."""
    labels = [p.label for p in preset.parts]
    for label in answers:
        if label not in labels:
            raise SheetError(f"no part {label!r} in {preset.id} (its parts: "
                             f"{', '.join(labels)})", source, f"answers.{label}")
    for label in revealed:
        if label not in labels:
            raise SheetError(f"no part {label!r} in {preset.id} (its parts: "
                             f"{', '.join(labels)})", source, "revealed")
    normalized: dict[str, Answer] = {}
    for label, answer in answers.items():
        value = _answer(answer if isinstance(answer, str) else list(answer), source,
                        f"answers.{label}")
        if value is not None:
            normalized[label] = value
    first = [_result(p, normalized.get(p.label), preset, set(), source) for p in preset.parts]
    earned = {r.label for r in first if r.verdict == "correct"} | set(revealed)
    results = tuple(
        PartResult(p.label, "revealed", "The answer was shown before it was given: not "
                   "counted.", None, p.label in normalized)
        if p.graded and p.label in revealed
        else _result(p, normalized.get(p.label), preset, earned, source)
        for p in preset.parts)
    graded = [r for r in results if r.verdict != "ungraded"]
    return Report(preset.id, results, sum(r.verdict == "correct" for r in graded), len(graded),
                  source, student)


def grade_sheet(sheet: Sheet, presets: Mapping[str, Preset]) -> Report:
    """Grade a sheet read by :func:`read_sheet` against its preset."""
    if sheet.preset_id not in presets:
        raise SheetError(f"unknown preset {sheet.preset_id!r} (`python -m kinematics presets` "
                         "lists them)", sheet.source, "preset")
    return grade_answers(presets[sheet.preset_id], sheet.answers, sheet.source, sheet.student,
                         sheet.revealed)


# ----------------------------------------------------------------------------- output

_WORDS = {"correct": "correct", "wrong": "wrong", "unanswered": "unanswered",
          "ungraded": "not graded", "revealed": "revealed (not counted)"}


def report_lines(report: Report, title: str = "") -> list[str]:
    """One line per part, then the score."""
    head = report.preset + (f" — {title}" if title else "")
    if report.student:
        head += f" — {report.student}"
    lines = [head]
    for r in report.parts:
        line = f"({r.label}) {_WORDS[r.verdict]}"
        if r.verdict == "wrong":
            line += f" — {r.feedback}"
        elif r.verdict == "ungraded":
            line += " (free text" + (", answered)" if r.answered else ", no answer)")
        lines.append(line)
    lines.append(f"score {report.score}/{report.out_of}")
    return lines


def csv_text(reports: Sequence[Report]) -> str:
    """One row per file: file, preset, student, score, out_of, then one column per part label
    (in the order the files' presets give them; blank where a preset has no such part)."""
    labels: list[str] = []
    for report in reports:
        for r in report.parts:
            if r.label not in labels:
                labels.append(r.label)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["file", "preset", "student", "score", "out_of", *labels])
    for report in reports:
        verdicts = {r.label: r.verdict for r in report.parts}
        writer.writerow([report.source, report.preset, report.student or "", report.score,
                         report.out_of, *(verdicts.get(label, "") for label in labels)])
    return out.getvalue()
