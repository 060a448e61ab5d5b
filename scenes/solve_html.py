"""Solve mode's HTML (pure functions, no viser, no grading): a part's question, the verdict
of its last answer, its answer and worked solution (written only for earned parts: the panel
asks for them only then), and the data the question gives.

Everything that comes from the preset file is escaped; math is typeset as MathML. The exact
forms (:func:`answer_html` with ``exact=True``, :func:`row_vector`) are sympy's: a worker
process of :mod:`scenes.exact_jobs` lays them out (:func:`scenes.exact_worker.typeset_preset`),
the serving process only pastes them in (``exact_rows`` of :func:`given_html`) or, until they
arrive, writes the decimals (``exact=False``: no sympy).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinematics.answer_keys import Feedback, Grade, Verdict
from kinematics.display import exact_text, format_float, mathml
from scenes.math_text import math_element, typeset
from scenes.presets import Part, Preset
from scenes.results_html import _math, esc, field_label, float_vector, number

__all__ = ["UNANSWERED", "PartProgress", "answer_html", "answer_text", "decimals",
           "feedback_html", "given_html", "given_rows", "hint_of", "row_vector", "solution_html"]

INPUT_HINTS = {  # no numbers: an example could be some part's answer
    "vector": "x, y, z — exact forms work: a/b, sqrt(n)/m",
    "number": "a number, exact (a/b, sqrt(n)/m) or a decimal",
    "point_or_segment": "a point x, y, z — or a segment: x, y, z; x, y, z",
    "line": "a point of the line; a direction: x, y, z; x, y, z",
    "text": "your explanation (not graded)",
}
UNANSWERED = "—"
"""The first option of a yes/no or choice field: nothing chosen yet."""


def exact_scalar(expr: Any) -> str:
    """An exact number as MathML with its plain text (an earned answer, typeset once per
    build of the exercise section)."""
    return _math(mathml(expr), exact_text(expr))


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
    shown_first: bool = False
    """The answer was revealed (or Explore chosen) before the part was answered correctly: a
    right answer after that is not counted ("Download my answers" says so)."""


def hint_of(part: Part) -> str:
    return INPUT_HINTS.get(part.input_kind, "")


# ----------------------------------------------------------------------------- HTML


def check_label(part: Part, pp: PartProgress) -> str:
    """The part's Check button, with the verdict of the last answer checked beside its words:
    on a small screen the feedback under the buttons may be out of sight, and the button is
    where the student looks after clicking it (icon and words, never colour alone)."""
    if not part.graded:
        return f"Done ({part.label}): show the model explanation"
    if pp.error is not None:
        return f"⚠ Cannot read it (see below) · Check ({part.label}) again"
    g = pp.grade
    if g is None:
        return f"Check ({part.label})"
    if g.correct:
        return f"✔ Correct ({part.label})"  # not "Check": a reviewer read it as a request
    return f"✖ Not right yet (see below) · Check ({part.label}) again"


def feedback_html(part: Part, pp: PartProgress) -> str:
    """The verdict of the last answer (icon and words), the attempts, a parse error."""
    out = []
    if pp.error is not None:
        heading = ("Nothing to check:" if pp.error.code is Feedback.EMPTY
                   else "Cannot read this answer:")
        out.append(f'<div class="verdict warn" role="alert"><span class="icon" '
                   f'aria-hidden="true">⚠</span> <b>{heading}</b> '
                   f"{esc(pp.error.message)}</div>")
    g = pp.grade
    # Beside a reading error, the verdict is that of an earlier answer: it says so (a
    # reviewer took "✖ Not right yet" under "⚠ Cannot read" for a verdict on the new text).
    last = "<i>your last readable answer:</i> " if pp.error is not None else ""
    if g is not None:
        if g.verdict is Verdict.UNGRADED:
            out.append(f'<div class="verdict info" role="status"><span class="icon" '
                       f'aria-hidden="true">✎</span> {last}<b>Noted (not graded)</b> — '
                       "compare with the model explanation.</div>")
        elif g.correct and pp.shown_first:
            out.append(f'<div class="verdict ok" role="status"><span class="icon" '
                       f'aria-hidden="true">✔</span> {last}<b>Correct</b> — after the answer '
                       "was shown, so it is not counted in the score.</div>")
        elif g.correct:
            out.append(f'<div class="verdict ok" role="status"><span class="icon" '
                       f'aria-hidden="true">✔</span> {last}<b>Correct.</b></div>')
        else:
            out.append(f'<div class="verdict bad" role="status"><span class="icon" '
                       f'aria-hidden="true">✖</span> {last}<b>Not right yet:</b> '
                       f"{esc(g.message)}</div>")
    if pp.attempts:
        s = "" if pp.attempts == 1 else "s"
        out.append(f'<p class="attempts">{pp.attempts} attempt{s}</p>')
    return f'<div class="k8-feedback">{"".join(out)}</div>' if out else ""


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


def row_vector(exprs: Sequence[Any]) -> str:
    """An exact vector as a row "(½, √3/2, 0)" in MathML (short enough for one line of the
    panel; the results' column vectors take five)."""
    inner = "<mo>,</mo>".join(mathml(x) for x in exprs)
    plain = "(" + ", ".join(exact_text(x) for x in exprs) + ")"
    return math_element(f"<mrow><mo>(</mo>{inner}<mo>)</mo></mrow>", plain)


def _integer(expr: Any) -> bool:
    """An exact form that is a whole number (its decimals would only repeat it)."""
    return bool(getattr(expr, "is_Integer", False))


def _vector_math(exact: Any, value: Any) -> str:
    shown = row_vector(exact) if exact is not None else float_vector(value)
    if exact is not None and not all(_integer(x) for x in exact):
        shown += " ≈ " + float_vector(value)
    return shown


def answer_html(part: Part, exact: bool = True) -> str:
    """The expected answer (typeset, with decimals, and as typed): for earned parts only.
    ``exact`` False: the decimals only, without sympy (until a worker's layout arrives)."""
    text = answer_text(part)
    if text is None:
        return ""
    if part.input_kind == "yes_no":
        math = "<b>" + ("yes" if part.expected_reply else "no") + "</b>"
    elif part.answer == "choice":
        math = f"<b>({esc(text)})</b>"
    elif part.input_kind == "vector":
        math = _vector_math(part.expected_exact if exact else None, part.expected_value)
    elif part.input_kind == "number":
        if exact and part.expected_exact is not None:
            math = exact_scalar(part.expected_exact)
            if not _integer(part.expected_exact):
                math += " ≈ " + number(float(part.expected_value))
        else:
            math = number(float(part.expected_value))
    elif part.answer == "min_speed_set":
        values = np.atleast_2d(part.expected_value)
        forms = part.expected_exact if exact else None
        math = " to ".join(_vector_math(None if forms is None else forms[k], row)
                           for k, row in enumerate(values))
    else:  # line
        ev, ex = part.expected_value, (part.expected_exact if exact else None) or {}
        math = (f"through {_vector_math(ex.get('point'), ev['point'])}, along "
                f"{_vector_math(ex.get('direction'), ev['direction'])}")
    if part.input_kind == "yes_no" or part.answer == "choice":
        return f'<div class="k8-answer"><b>Answer:</b> {math}</div>'  # typed as shown
    return (f'<div class="k8-answer"><b>Answer:</b> {math} <span class="typed">(type it as '
            f"<code>{esc(text)}</code>)</span></div>")


def solution_html(part: Part) -> str:
    """The worked solution, typeset (vectors and matrices as MathML)."""
    if not part.explanation.strip():
        return ""
    return (f'<div class="k8-solution"><b>Worked solution.</b> '
            f"{typeset(part.explanation.strip())}</div>")


def given_rows(preset: Preset) -> dict[tuple[str, int], str]:
    """Every exact datum of ``preset`` as a row vector in MathML, by (kind, point index), and
    the fixed point under ("fixed_point", 0) (sympy: a worker process's job)."""
    out: dict[tuple[str, int], str] = {}
    for kind in ("points", "velocities", "accelerations", "moments"):
        exact = getattr(preset, f"{kind}_exact")
        if exact is not None:
            for i, row in enumerate(exact):
                out[kind, i] = row_vector(row)
    if preset.fixed_point_exact is not None:
        out["fixed_point", 0] = row_vector(preset.fixed_point_exact)
    return out


def given_html(preset: Preset, given: Mapping[str, Sequence[bool]],
               exact_rows: Mapping[tuple[str, int], str] | None = None) -> str:
    """The data the question gives (and the earned parts revealed): ``exact_rows`` (from
    :func:`given_rows`, laid out by a worker) where there are, else the decimals."""
    exact_rows = exact_rows or {}
    rows = []
    for kind in ("points", "velocities", "accelerations", "moments"):
        values = getattr(preset, kind)
        if values is None or kind not in given:
            continue
        for i, label in enumerate(preset.labels):
            if not given[kind][i]:
                rows.append(f"<tr><th>{esc(field_label(kind, label))}</th><td "
                            f'class="asked">? — asked for</td></tr>')
                continue
            shown = exact_rows.get((kind, i)) or float_vector(values[i])
            rows.append(f"<tr><th>{esc(field_label(kind, label))}</th><td>{shown}</td></tr>")
    if preset.fixed_point is not None:
        shown = exact_rows.get(("fixed_point", 0)) or float_vector(preset.fixed_point)
        rows.append(f"<tr><th>fixed point</th><td>{shown}</td></tr>")
    return f'<div class="k8-given"><b>Given</b><table>{"".join(rows)}</table></div>'


def decimals(x: float, figures: int) -> str:
    """``x`` to ``figures`` significant figures as :func:`format_float` writes it."""
    return format_float(x, figures)
