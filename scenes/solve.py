"""Solve mode of an exercise: the student's attempt, part by part, and what it lets the browser
see (pure: no viser).

:class:`Attempt` records, per part, the answers checked (the grades from
:func:`scenes.exercise.grade_part`), the attempts counted and whether the part was revealed.
A part is *earned* once answered correctly, revealed, or (free text) attempted: its data
(:attr:`~scenes.presets.Part.reveals`) become given, its scene elements (``shows``) and its
derivation steps (``steps``) are switched on, and its answer and worked solution may be sent.
:meth:`Attempt.view` is the one place that says what may be shown (a
:class:`~scenes.state.SolveView`); Explore is :data:`EXPLORE` (everything).

The HTML helpers escape everything that comes from the preset file; the expected value is
written by :func:`answer_html` only, which the panel calls for earned parts only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from kinematics.answer_keys import Feedback, Grade, Verdict
from kinematics.display import format_float
from scenes.answer_sheet import answers_document
from scenes.exercise import grade_part
from scenes.math_text import typeset
from scenes.presets import Part, Preset
from scenes.results_html import (
    esc,
    exact_scalar,
    exact_vector,
    field_label,
    float_vector,
    number,
)
from scenes.state import SolveView

__all__ = ["Attempt", "PartProgress", "answer_html", "answer_text", "feedback_html",
           "given_html", "has_parts", "hint_of", "opens_in_solve", "solution_html"]

INPUT_HINTS = {
    "vector": "x, y, z — exact forms work: sqrt(3)/3, 1/2",
    "number": "a number, e.g. sqrt(2)/2 or 0.7071",
    "point_or_segment": "a point x, y, z — or a segment: x, y, z; x, y, z",
    "line": "a point of the line; a direction: x, y, z; x, y, z",
    "text": "your explanation (not graded)",
}
UNANSWERED = "—"
"""The first option of a yes/no or choice field: nothing chosen yet."""


def has_parts(preset: Preset) -> bool:
    return bool(preset.parts)


def opens_in_solve(preset: Preset) -> bool:
    """Exercises open in Solve mode; examples and demos in Explore."""
    return preset.kind == "exercise" and has_parts(preset)


def hint_of(part: Part) -> str:
    return INPUT_HINTS.get(part.input_kind, "")


@dataclass
class PartProgress:
    attempts: int = 0
    """Answers checked that could be read (an unreadable one is not counted)."""
    response: str = ""
    """The last readable answer checked (what "Download my answers" saves)."""
    grade: Grade | None = None
    """The grade of the last readable answer."""
    error: Grade | None = None
    """The last answer could not be read (a specific message); the last grade stays."""
    correct: bool = False
    revealed: bool = False


@dataclass
class Attempt:
    """One student's work on one preset's parts."""

    preset: Preset
    explore: bool = False
    progress: dict[str, PartProgress] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for part in self.preset.parts:
            self.progress.setdefault(part.label, PartProgress())

    # ---- what the student did --------------------------------------------------------

    def check(self, label: str, response: str) -> Grade:
        """Grade ``response`` to part ``label`` on the server (KeyError: no such part)."""
        part = self.preset.part(label)
        pp = self.progress[label]
        if part.answer != "text" and part.expected is None:
            g = Grade(Verdict.UNGRADED, Feedback.UNGRADED, "Not graded: this part is a proof.")
        else:
            g = grade_part(self.preset, label, response, self.earned())
        if g.verdict is Verdict.UNPARSABLE:
            pp.error = g
            return g
        pp.error = None
        pp.response = response
        pp.grade = g
        pp.attempts += 1
        if g.correct:
            pp.correct = True
        return g

    def reveal(self, label: str) -> None:
        self.preset.part(label)
        self.progress[label].revealed = True

    def to_explore(self) -> None:
        """Explore: every part counts as revealed."""
        self.explore = True
        for pp in self.progress.values():
            pp.revealed = True

    # ---- what it allows ------------------------------------------------------------------

    def earned(self) -> set[str]:
        """Labels of the parts answered correctly, revealed, or (free text) attempted."""
        out = set()
        for part in self.preset.parts:
            pp = self.progress[part.label]
            if pp.revealed or pp.correct or (not part.graded and pp.attempts > 0):
                out.add(part.label)
        return out

    def is_earned(self, label: str) -> bool:
        return label in self.earned()

    def view(self) -> SolveView | None:
        """What may be shown: None in Explore (everything), else the given data (the
        question's and the earned parts'), the scene elements and derivation steps of the
        earned parts."""
        if self.explore:
            return None
        earned = self.earned()
        given = {k: list(v) for k, v in self.preset.given.items()}
        elements: set[str] = set()
        steps: list[str] = []
        for part in self.preset.parts:
            if part.label not in earned:
                continue
            for kind, names in part.reveals.items():
                for name in names:
                    given[kind][self.preset.labels.index(name)] = True
            elements.update(part.shows)
            steps += [s for s in part.steps if s not in steps]
        return SolveView({k: tuple(v) for k, v in given.items()}, frozenset(elements),
                         tuple(steps), frozenset(earned))

    def answers(self) -> dict[str, str]:
        """The last answer of every part (for "Download my answers")."""
        return {label: pp.response for label, pp in self.progress.items() if pp.response}

    def document(self) -> dict[str, Any]:
        return answers_document(self.preset.id, self.answers())


# ----------------------------------------------------------------------------- HTML


def feedback_html(part: Part, pp: PartProgress) -> str:
    """The verdict of the last answer (icon and words), the attempts, a parse error."""
    out = []
    if pp.error is not None:
        out.append(f'<div class="verdict warn" role="alert"><span class="icon" '
                   f'aria-hidden="true">⚠</span> <b>Cannot read this answer:</b> '
                   f"{esc(pp.error.message)}</div>")
    g = pp.grade
    if g is not None:
        if g.verdict is Verdict.UNGRADED:
            out.append('<div class="verdict info" role="status"><span class="icon" '
                       'aria-hidden="true">✎</span> <b>Noted (not graded)</b> — compare '
                       "with the model explanation.</div>")
        elif g.correct:
            out.append('<div class="verdict ok" role="status"><span class="icon" '
                       'aria-hidden="true">✔</span> <b>Correct.</b></div>')
        else:
            out.append(f'<div class="verdict bad" role="status"><span class="icon" '
                       f'aria-hidden="true">✖</span> <b>Not right yet:</b> '
                       f"{esc(g.message)}</div>")
    if pp.attempts:
        s = "" if pp.attempts == 1 else "s"
        out.append(f'<p class="attempts">{pp.attempts} attempt{s}</p>')
    return "".join(out)


def _joined(parts: Sequence[Any]) -> str:
    return ", ".join(str(x) for x in parts)


def answer_text(part: Part) -> str | None:
    """The expected answer as a student would type it (None: nothing to type)."""
    e = part.expected
    if e is None or part.answer == "text":
        return None
    if part.input_kind == "yes_no":
        return "yes" if part.expected_reply else "no"
    if part.answer == "choice":
        return str(e)
    if part.answer == "line_of_action":
        return f"{_joined(e['point'])}; {_joined(e['direction'])}"
    if part.answer == "min_speed_set":
        return "; ".join(_joined(row) for row in e)
    if part.input_kind == "vector":
        return _joined(e)
    return str(e)


def _vector_math(exact: Any, value: Any) -> str:
    shown = exact_vector(exact) if exact is not None else float_vector(value)
    if exact is not None:
        shown += " ≈ " + float_vector(value)
    return shown


def answer_html(part: Part) -> str:
    """The expected answer (typeset, with decimals, and as typed): for earned parts only."""
    text = answer_text(part)
    if text is None:
        return ""
    if part.input_kind == "yes_no":
        math = "<b>" + ("yes" if part.expected_reply else "no") + "</b>"
    elif part.answer == "choice":
        math = f"<b>({esc(text)})</b>"
    elif part.input_kind == "vector":
        math = _vector_math(part.expected_exact, part.expected_value)
    elif part.input_kind == "number":
        if part.expected_exact is not None:
            math = (exact_scalar(part.expected_exact) + " ≈ "
                    + number(float(part.expected_value)))
        else:
            math = number(float(part.expected_value))
    elif part.answer == "min_speed_set":
        values = np.atleast_2d(part.expected_value)
        exact = part.expected_exact
        math = " to ".join(_vector_math(None if exact is None else exact[k], row)
                           for k, row in enumerate(values))
    else:  # line
        ev, ex = part.expected_value, part.expected_exact or {}
        math = (f"through {_vector_math(ex.get('point'), ev['point'])}, along "
                f"{_vector_math(ex.get('direction'), ev['direction'])}")
    return (f'<div class="k8-answer"><b>Answer:</b> {math} <span class="typed">(typed: '
            f"<code>{esc(text)}</code>)</span></div>")


def solution_html(part: Part) -> str:
    """The worked solution, typeset (vectors and matrices as MathML)."""
    if not part.explanation.strip():
        return ""
    return (f'<div class="k8-solution"><b>Worked solution.</b> '
            f"{typeset(part.explanation.strip())}</div>")


def given_html(preset: Preset, given: Mapping[str, Sequence[bool]]) -> str:
    """The data the question gives (and the earned parts revealed), exact where written."""
    rows = []
    for kind in ("points", "velocities", "accelerations", "moments"):
        values = getattr(preset, kind)
        if values is None or kind not in given:
            continue
        exact = getattr(preset, f"{kind}_exact")
        for i, label in enumerate(preset.labels):
            if not given[kind][i]:
                rows.append(f"<tr><th>{esc(field_label(kind, label))}</th><td "
                            f'class="asked">? — asked for</td></tr>')
                continue
            shown = (exact_vector(exact[i]) if exact is not None
                     else float_vector(values[i]))
            rows.append(f"<tr><th>{esc(field_label(kind, label))}</th><td>{shown}</td></tr>")
    if preset.fixed_point is not None:
        shown = (exact_vector(preset.fixed_point_exact)
                 if preset.fixed_point_exact is not None else float_vector(preset.fixed_point))
        rows.append(f"<tr><th>fixed point</th><td>{shown}</td></tr>")
    return (f'<div class="k8-given"><b>Given</b><table>{"".join(rows)}</table>'
            f'<p class="k8-help">Solve mode: the data are fixed; answer each part below.'
            f"</p></div>")


def decimals(x: float, figures: int) -> str:
    """``x`` to ``figures`` significant figures as :func:`format_float` writes it."""
    return format_float(x, figures)
