"""Grading one answer: the student's text against its answer key, with feedback.

Pure: an answer key of :mod:`kinematics.answer_keys` (plain numbers) and the text the
student typed, a typed :class:`~kinematics.answer_keys.Grade` out (the tolerance is derived
there). It knows nothing of presets, sessions or viser; :mod:`scenes.exercise` builds the keys
from a preset and the core's computation. Text goes through the project's one whitelisted
grammar, evaluated in floating point with error bounds (:mod:`kinematics.grammar_float`, the
same values and errors as :func:`~kinematics.expressions.parse_vector_text`, within 10⁻¹²,
and without sympy unless a value is undecided — grading runs in the serving process):
exact expressions (``sqrt(2)/2``) and decimals (``0.7071``) alike, never evaluated as code.
Several vectors in one text (a segment's ends, a line's point and direction) are separated
by ``;``.

Feedback never contains the expected value: it names components (``x``, ``y``, ``z``), says
"sign reversed" or "right direction, wrong magnitude", or names a confusable quantity of the
same problem (``alternatives``: "this is the velocity of P3, not the velocity of P2").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from kinematics.answer_keys import (
    COMPONENTS,
    REL_TOL,
    SLACK_TOL,
    ZERO_FRACTION,
    AnswerKey,
    ChoiceKey,
    Feedback,
    Grade,
    LineKey,
    NumberKey,
    PointSetKey,
    Response,
    TextKey,
    VectorKey,
    Verdict,
    YesNoKey,
)
from kinematics.errors import ExpressionError, InputError
from kinematics.expressions import MAX_VECTOR_LENGTH
from kinematics.grammar_float import read_text, read_vector_text

__all__ = [
    "COMPONENTS", "MAX_ANSWER_LENGTH", "REL_TOL", "SLACK_TOL", "ZERO_FRACTION", "AnswerKey",
    "ChoiceKey", "Feedback", "Grade", "LineKey", "NumberKey", "PointSetKey", "Response",
    "TextKey", "Verdict", "VectorKey", "YesNoKey", "grade", "grade_choice", "grade_line",
    "grade_number", "grade_point_set", "grade_vector", "grade_yes_no", "split_vectors",
]

MAX_ANSWER_LENGTH = 2500
"""Longest graded answer text, in characters: room for three vectors of the longest field
(``MAX_VECTOR_LENGTH`` each) and their separators, said as a round number (a student read
"at most 2408" as a mistake)."""
assert MAX_ANSWER_LENGTH >= 3 * MAX_VECTOR_LENGTH + 8

Vector = np.ndarray


# ----------------------------------------------------------------------------- helpers


def _ok(message: str = "Correct.") -> Grade:
    return Grade(Verdict.CORRECT, Feedback.CORRECT, message)


def _wrong(code: Feedback, message: str, *, components: tuple[int, ...] = (),
           alternative: str | None = None, too_large: bool | None = None) -> Grade:
    return Grade(Verdict.WRONG, code, message, components=components, alternative=alternative,
                 too_large=too_large)


class _Unparsable(Exception):
    def __init__(self, message: str, position: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.position = position


def _join(names: Sequence[str]) -> str:
    if len(names) == 1:
        return names[0]
    return ", ".join(names[:-1]) + " and " + names[-1]


def _size(x: np.ndarray) -> float:
    return float(np.max(np.abs(x))) if x.size else 0.0


def _tolerance(expected: np.ndarray, floor: float) -> float:
    """REL_TOL times the answer's own size, or ``floor`` when the answer is smaller."""
    return REL_TOL * max(_size(expected), floor)


def _within(got: np.ndarray, expected: np.ndarray, floor: float) -> bool:
    return bool(np.all(np.abs(got - expected) <= _tolerance(expected, floor)))


def _floor(scale: float, fraction: float) -> float:
    scale = float(scale)
    return abs(scale) * fraction if math.isfinite(scale) else 0.0


def _text_of(response: Response) -> str:
    if isinstance(response, str):
        return response
    if isinstance(response, Sequence) and all(isinstance(r, str) for r in response):
        return "; ".join(response)
    raise _Unparsable(f"expected text, got {type(response).__name__}")


def _answer_text(response: Response) -> str:
    """The response's text, refused when empty or too long."""
    text = _text_of(response)
    if not text.strip():
        raise _Unparsable("no answer given")
    if len(text) > MAX_ANSWER_LENGTH:
        raise _Unparsable(f"the answer is too long: {len(text)} characters (at most "
                          f"{MAX_ANSWER_LENGTH})")
    return text


def split_vectors(text: str) -> list[tuple[int, str]]:
    """``"x1, y1, z1; x2, y2, z2"`` → the vectors' texts with their offsets (``;`` separates
    vectors: the expression grammar never uses it)."""
    pieces: list[tuple[int, str]] = []
    start = 0
    for k, ch in enumerate(text):
        if ch == ";":
            pieces.append((start, text[start:k]))
            start = k + 1
    pieces.append((start, text[start:]))
    return pieces


def _vectors(response: Response, counts: tuple[int, ...], names: Sequence[str],
             shape: str) -> list[Vector]:
    """Parse ``response`` into one of ``counts`` vectors named ``names`` (raises
    :class:`_Unparsable`; ``shape`` says what was expected, for the message)."""
    text = _answer_text(response)
    pieces = split_vectors(text)
    if pieces and not pieces[-1][1].strip() and len(pieces) > 1:
        pieces.pop()  # a trailing ";"
    if len(pieces) not in counts:
        raise _Unparsable(f"expected {shape}, got {len(pieces)} vectors separated by ';'"
                          if len(pieces) > 1 else f"expected {shape}, got one vector")
    out = []
    for k, (offset, piece) in enumerate(pieces):
        try:
            values, _ = read_vector_text(piece, "")
        except (ExpressionError, InputError) as exc:
            reason = getattr(exc, "reason", str(exc))
            position = getattr(exc, "position", None)
            label = f"{names[k]}: " if len(pieces) > 1 else ""
            raise _Unparsable(label + _with_position(reason, position, offset),
                              None if position is None else offset + position) from None
        out.append(values)
    return out


def _with_position(reason: str, position: int | None, offset: int) -> str:
    if position is None:
        return reason
    return f"{reason} at character {offset + position + 1}"


def _unparsable(exc: _Unparsable) -> Grade:
    code = Feedback.EMPTY if exc.message == "no answer given" else Feedback.PARSE_ERROR
    return Grade(Verdict.UNPARSABLE, code, exc.message[0].upper() + exc.message[1:] + ".",
                 position=exc.position)


# ----------------------------------------------------------------------------- vectors


def grade_vector(key: VectorKey, response: Response) -> Grade:
    """A 3-vector: parse, compare per component, then say what is off (see the module)."""
    try:
        (got,) = _vectors(response, (1,), ("the vector",), "one vector")
    except _Unparsable as exc:
        return _unparsable(exc)
    x = np.asarray(key.expected, dtype=float)
    floor = _floor(key.scale, ZERO_FRACTION)
    if _within(got, x, floor):
        return _ok()
    for name, alt in key.alternatives:
        alt = np.asarray(alt, dtype=float)
        if not _within(alt, x, floor) and _within(got, alt, floor):
            return _wrong(Feedback.ALTERNATIVE, f"This is {name}, not {key.what}.",
                          alternative=name)
    size = _size(x)
    if size > floor:  # not zero at the problem's scale
        if _size(got) <= _tolerance(x, floor):
            return _wrong(Feedback.ZERO_GIVEN, f"The zero vector is not {key.what}.")
        if _within(-got, x, floor):
            return _wrong(Feedback.SIGN_REVERSED,
                          "Sign reversed: your vector points the opposite way.")
        cross = float(np.linalg.norm(np.cross(got, x)))
        k = float(got @ x) / float(x @ x)
        parallel = cross <= SLACK_TOL * float(np.linalg.norm(got)) * float(np.linalg.norm(x))
        if parallel and not _within(k * x, x, floor):  # the size is off, not a component
            if k > 0:
                return _wrong(Feedback.WRONG_MAGNITUDE,
                              "Right direction, wrong magnitude ("
                              + ("too large" if k > 1 else "too small") + ").",
                              too_large=k > 1)
            return _wrong(Feedback.OPPOSITE_DIRECTION, "Your vector is parallel to the answer "
                          "but points the opposite way, and its magnitude is wrong too.",
                          too_large=-k > 1)
    off = tuple(int(i) for i in np.nonzero(np.abs(got - x) > _tolerance(x, floor))[0])
    names = [key.components[i] for i in off]
    if len(off) == 3:
        message = "All three components are off."
    else:
        right = [key.components[i] for i in range(3) if i not in off]
        message = (f"The {_join(names)} component{'s are' if len(off) > 1 else ' is'} off; "
                   f"{_join(right)} {'are' if len(right) > 1 else 'is'} right.")
    return _wrong(Feedback.COMPONENTS_OFF, message, components=off)


# ----------------------------------------------------------------------------- numbers


def _number(response: Response) -> float:
    text = _answer_text(response)
    body = text.strip()
    lead = len(text) - len(text.lstrip())
    try:
        x, _ = read_text(body, "")
    except (ExpressionError, InputError) as exc:
        reason = getattr(exc, "reason", str(exc))
        position = getattr(exc, "position", None)
        if "," in body:
            reason = "expected one number, not a list"
            position = None
        raise _Unparsable(_with_position(reason, position, lead),
                          None if position is None else lead + position) from None
    return float(x)


def grade_number(key: NumberKey, response: Response) -> Grade:
    """A number: as :func:`grade_vector`, with too large / too small in place of components."""
    try:
        got = _number(response)
    except _Unparsable as exc:
        return _unparsable(exc)
    x = float(key.expected)
    floor = _floor(key.scale, ZERO_FRACTION)
    tol = REL_TOL * max(abs(x), floor)
    if abs(got - x) <= tol:
        return _ok()
    for name, alt in key.alternatives:
        if abs(alt - x) > tol and abs(got - alt) <= REL_TOL * max(abs(alt), floor):
            return _wrong(Feedback.ALTERNATIVE, f"This is {name}, not {key.what}.",
                          alternative=name)
    if abs(x) > floor:  # not zero at the problem's scale
        if abs(got) <= tol:
            return _wrong(Feedback.ZERO_GIVEN, f"Zero is not {key.what}.")
        if abs(got + x) <= tol:
            return _wrong(Feedback.SIGN_REVERSED, "Sign reversed.")
        larger = abs(got) > abs(x)
        if (got > 0) == (x > 0):
            return _wrong(Feedback.WRONG_MAGNITUDE, "Right sign, but too "
                          + ("large" if larger else "small") + " in magnitude.",
                          too_large=larger)
        return _wrong(Feedback.OPPOSITE_DIRECTION, "Wrong sign, and the magnitude is off too.",
                      too_large=larger)
    return _wrong(Feedback.WRONG_VALUE, f"That is not {key.what}.")


# ----------------------------------------------------------------------------- yes / no, choice

YES = ("yes", "y", "true")
NO = ("no", "n", "false")


def grade_yes_no(key: YesNoKey, response: Response) -> Grade:
    """``yes``/``no`` (also ``y``/``n``, ``true``/``false``, any case)."""
    text = response if isinstance(response, str) else " ".join(response)
    word = text.strip().lower().rstrip(".!")
    if not word:
        return _unparsable(_Unparsable("no answer given"))
    if word not in YES + NO:
        shown = text.strip()
        if len(shown) > 40:
            shown = shown[:40] + "…"
        return _unparsable(_Unparsable(f"expected yes or no, got {shown!r}"))
    reply = word in YES
    if reply == key.expected:
        return _ok()
    for name, value in key.alternatives:
        if value == reply:
            return _wrong(Feedback.ALTERNATIVE, f"That holds for {name}, not for {key.subject}.",
                          alternative=name)
    # The panel prefixes "Not right yet:"; the hint is the message, or the reply refused.
    said = "yes" if reply else "no"
    return _wrong(Feedback.WRONG_CHOICE, key.hint or f"The answer is not “{said}”.")


def _option_of(text: str, options: Sequence[str]) -> str | None:
    word = text.strip().strip(".").strip()
    if word.startswith("(") and word.endswith(")"):
        word = word[1:-1].strip()
    elif word.endswith(")"):
        word = word[:-1].strip()
    for option in options:
        if word.lower() == option.lower():
            return option
    return None


def grade_choice(key: ChoiceKey, response: Response) -> Grade:
    """One option label, as ``c``, ``(c)``, ``c)`` or ``C``."""
    text = response if isinstance(response, str) else " ".join(response)
    if not text.strip():
        return _unparsable(_Unparsable("no answer given"))
    option = _option_of(text, key.options)
    if option is None:
        listed = ", ".join(f"({o})" for o in key.options)
        return _unparsable(_Unparsable(f"expected one of {listed}"))
    if option == key.expected:
        return _ok()
    hint = key.hints.get(option, "")
    return _wrong(Feedback.WRONG_CHOICE, f"Not ({option})." + (f" {hint}" if hint else ""))


# ----------------------------------------------------------------------------- points, lines


def _same_set(got: list[Vector], expected: np.ndarray, floor: float) -> bool:
    rows = [np.asarray(r, dtype=float) for r in expected]
    if len(got) != len(rows):
        return False
    if len(rows) == 1:
        return _within(got[0], rows[0], floor)
    return ((_within(got[0], rows[0], floor) and _within(got[1], rows[1], floor))
            or (_within(got[0], rows[1], floor) and _within(got[1], rows[0], floor)))


def _on_segment(x: Vector, a: Vector, b: Vector, floor: float) -> bool:
    d = b - a
    dd = float(d @ d)
    s = 0.0 if dd == 0 else min(1.0, max(0.0, float((x - a) @ d) / dd))
    return _within(x, a + s * d, floor)


def grade_point_set(key: PointSetKey, response: Response) -> Grade:
    """A point (``x, y, z``) or a segment (``x1, y1, z1; x2, y2, z2``, either order)."""
    try:
        got = _vectors(response, (1, 2), ("first end", "second end"),
                       "a point, or a segment as two points separated by ';'")
    except _Unparsable as exc:
        return _unparsable(exc)
    expected = np.atleast_2d(np.asarray(key.expected, dtype=float))
    floor = _floor(key.scale, 1.0)
    if len(got) == 2 and _within(got[0], got[1], floor):
        got = got[:1]  # a segment of zero length is a point
    if _same_set(got, expected, floor):
        return _ok()
    for name, alt in key.alternatives:
        alt = np.atleast_2d(np.asarray(alt, dtype=float))
        if not _same_set([r for r in alt], expected, floor) and _same_set(got, alt, floor):
            return _wrong(Feedback.ALTERNATIVE, f"This is {name}, not {key.what}.",
                          alternative=name)
    if key.contains is not None:
        outside = [k for k, x in enumerate(got) if not key.contains(x)]
        if outside:
            which = ("Your point is" if len(got) == 1 else
                     "Both ends are" if len(outside) == 2 else
                     f"The {'first' if outside[0] == 0 else 'second'} end is")
            return _wrong(Feedback.NOT_ON_BODY, f"{which} not a point of the body.")
    if len(expected) == 2:
        a, b = expected
        if len(got) == 1:
            if _on_segment(got[0], a, b, floor):
                return _wrong(Feedback.SET_IS_SEGMENT, "Your point is one of them, but the set "
                              "is a segment: give its two end points.")
            return _wrong(Feedback.NOT_SLOWEST, f"Your point is not in {key.what}.")
        hits = [any(_within(x, e, floor) for e in (a, b)) for x in got]
        if any(hits):
            return _wrong(Feedback.ENDPOINT_OFF, "One end point is right, the other is off.")
        return _wrong(Feedback.NOT_SLOWEST, f"Neither end point is an end of {key.what}.")
    if len(got) == 2:
        return _wrong(Feedback.SET_IS_POINT, f"{key.what[0].upper()}{key.what[1:]} is a single "
                      "point, not a segment.")
    return _wrong(Feedback.NOT_SLOWEST, f"Your point is not in {key.what}.")


def _on_line(x: Vector, point: Vector, direction: Vector, floor: float) -> bool:
    u = direction / float(np.linalg.norm(direction))
    foot = point + float((x - point) @ u) * u
    return float(np.linalg.norm(x - foot)) <= SLACK_TOL * max(float(np.linalg.norm(foot)), floor)


def _parallel(a: Vector, b: Vector) -> bool:
    cross = float(np.linalg.norm(np.cross(a, b)))
    return cross <= SLACK_TOL * float(np.linalg.norm(a)) * float(np.linalg.norm(b))


def _same_line(x: Vector, d: Vector, point: Vector, direction: Vector, floor: float) -> bool:
    return _parallel(d, direction) and _on_line(x, point, direction, floor)


def grade_line(key: LineKey, response: Response) -> Grade:
    """A line as ``point; direction`` (any point of the line; either sign of the direction
    unless the key is ``oriented``)."""
    try:
        x, d = _vectors(response, (2,), ("point", "direction"),
                        "a point and a direction separated by ';'")
    except _Unparsable as exc:
        return _unparsable(exc)
    if not float(np.linalg.norm(d)) > 0:
        return _wrong(Feedback.ZERO_DIRECTION, "The direction must not be the zero vector.")
    point = np.asarray(key.point, dtype=float)
    direction = np.asarray(key.direction, dtype=float)
    floor = _floor(key.scale, 1.0)
    on_line = _on_line(x, point, direction, floor)
    parallel = _parallel(d, direction)
    if on_line and parallel:
        if key.oriented and float(d @ direction) < 0:
            return _wrong(Feedback.DIRECTION_REVERSED, "Right line, but the direction is "
                          "reversed.")
        return _ok()
    for name, alt_point, alt_dir in key.alternatives:
        alt_point = np.asarray(alt_point, dtype=float)
        alt_dir = np.asarray(alt_dir, dtype=float)
        if (not _same_line(alt_point, alt_dir, point, direction, floor)
                and _same_line(x, d, alt_point, alt_dir, floor)):
            return _wrong(Feedback.ALTERNATIVE, f"This is {name}, not {key.what}.",
                          alternative=name)
    if parallel:
        return _wrong(Feedback.LINE_POINT_OFF, f"Right direction, but {key.what} does not pass "
                      "through your point.")
    if on_line:
        return _wrong(Feedback.LINE_DIRECTION_OFF, f"Your point is on {key.what}, but the "
                      "direction is wrong.")
    return _wrong(Feedback.LINE_OFF, "Neither the point nor the direction is right.")


# ----------------------------------------------------------------------------- dispatch


def grade(key: AnswerKey, response: Response) -> Grade:
    """Grade ``response`` (the student's text) against ``key``; never raises on bad text (it
    is :attr:`Verdict.UNPARSABLE`, with the parse error in the message)."""
    if isinstance(key, TextKey):
        text = response if isinstance(response, str) else " ".join(response)
        if not text.strip():  # (an empty "Done" would show the model explanation for nothing)
            return Grade(Verdict.UNPARSABLE, Feedback.EMPTY, "Nothing written yet: write your "
                         "explanation, then click Done (Reveal shows the model one).")
        return Grade(Verdict.UNGRADED, Feedback.UNGRADED, "Not graded (free text): answered.")
    graders: dict[type, Callable[[object, Response], Grade]] = {
        VectorKey: grade_vector,  # type: ignore[dict-item]
        NumberKey: grade_number,  # type: ignore[dict-item]
        YesNoKey: grade_yes_no,  # type: ignore[dict-item]
        ChoiceKey: grade_choice,  # type: ignore[dict-item]
        PointSetKey: grade_point_set,  # type: ignore[dict-item]
        LineKey: grade_line,  # type: ignore[dict-item]
    }
    grader = graders.get(type(key))
    if grader is None:
        raise TypeError(f"not an answer key: {type(key).__name__}")
    try:
        return grader(key, response)
    except _Unparsable as exc:  # a response of the wrong type
        return _unparsable(exc)
