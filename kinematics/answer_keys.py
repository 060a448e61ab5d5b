"""Answer keys and grades: the typed inputs and results of :mod:`kinematics.grading`.

One key type per kind of answer — :class:`VectorKey` (a velocity, ω, ω̇, a force, the least
moment), :class:`NumberKey` (a pitch, a speed), :class:`YesNoKey`, :class:`ChoiceKey`
(labelled options), :class:`PointSetKey` (a point or a segment: the minimum-speed set),
:class:`LineKey` (point and direction) and :class:`TextKey` (free text, never graded) — holding
plain numbers; a :class:`Grade` says correct / wrong / ungraded / unparsable, why
(:class:`Feedback`, a code) and a sentence that never holds the expected value.

The tolerance, derived
----------------------
A student who types a value to 4 significant figures, rounding or truncating, makes an error
below one unit of the 4th figure: for ``x = m·10^e`` (1 ≤ m < 10), ``|x̃ − x| < 10^(e−3) ≤
10⁻³|x|``. Hence :data:`REL_TOL` = 10⁻³, applied per component against the size of the answer
itself, ``|x̃ᵢ − xᵢ| ≤ REL_TOL·M`` with ``M = max(‖x‖∞, floor)``: every component typed to 4
figures passes (its error is below ``10⁻³|xᵢ| ≤ 10⁻³‖x‖∞``), while a factor error ``k·x`` with
``|k − 1| > 10⁻³`` leaves its largest component off by ``|k − 1|‖x‖∞ > REL_TOL·‖x‖∞`` and fails,
and so does a sign error (off by ``2‖x‖∞``). The ``floor`` is the problem's own scale of the
quantity times :data:`ZERO_FRACTION` for free vectors and numbers (so that an answer of zero
is judged against the data, not against itself), and the problem's length scale itself for
positions (a point's coordinates depend on where the origin is). Everything is relative: the
same verdict in millimetres and in metres.

Where a comparison is measured from the student's value instead (the angle between two
directions, the distance from a point to a line), a 10⁻³ relative error of the typed vector
``d̃ = d + e`` (``‖e‖ ≤ 10⁻³‖d‖``) gives ``sin∠(d, d̃) ≤ ‖e‖/‖d̃‖ ≤ 10⁻³/(1 − 10⁻³)``:
:data:`SLACK_TOL`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

__all__ = [
    "COMPONENTS", "REL_TOL", "SLACK_TOL", "ZERO_FRACTION", "AnswerKey", "ChoiceKey", "Feedback",
    "Grade", "LineKey", "NumberKey", "PointSetKey", "Response", "TextKey", "Verdict",
    "VectorKey", "YesNoKey",
]

REL_TOL = 1e-3
"""Relative tolerance of every comparison: one unit of the 4th significant figure (see the
module's docstring)."""
SLACK_TOL = REL_TOL / (1.0 - REL_TOL)
"""The same tolerance for comparisons measured from the student's own value (angles,
distances from a line)."""
ZERO_FRACTION = 1e-3
"""A free vector or number smaller than this fraction of the problem's scale of that quantity
counts as zero at that scale (the floor of the tolerance)."""

COMPONENTS = ("x", "y", "z")


class Verdict(StrEnum):
    """What the grade says of the answer."""

    CORRECT = "correct"
    WRONG = "wrong"
    UNGRADED = "ungraded"
    """Free text: shown beside the model explanation, never graded."""
    UNPARSABLE = "unparsable"
    """The text is not an answer of this kind (a specific parse error in ``message``)."""


class Feedback(StrEnum):
    """Why: the app and the command line act on the code, the student reads the message."""

    CORRECT = "correct"
    EMPTY = "empty"
    PARSE_ERROR = "parse_error"
    COMPONENTS_OFF = "components_off"
    """Some components differ; :attr:`Grade.components` lists them."""
    SIGN_REVERSED = "sign_reversed"
    WRONG_MAGNITUDE = "wrong_magnitude"
    """Right direction (or sign, for a number), wrong size; :attr:`Grade.too_large`."""
    OPPOSITE_DIRECTION = "opposite_direction"
    """Parallel but pointing the other way, and of the wrong size."""
    ZERO_GIVEN = "zero_given"
    """The zero vector (or 0) for an answer that is not zero."""
    WRONG_VALUE = "wrong_value"
    ALTERNATIVE = "alternative"
    """The value of another quantity of the problem; :attr:`Grade.alternative` names it."""
    WRONG_CHOICE = "wrong_choice"
    NOT_ON_BODY = "not_on_body"
    NOT_SLOWEST = "not_slowest"
    """A point of the body, but not one of the set asked for."""
    SET_IS_SEGMENT = "set_is_segment"
    """One point of the set given, but the set is a segment (give both ends)."""
    SET_IS_POINT = "set_is_point"
    """Two points given, but the set is a single point."""
    ENDPOINT_OFF = "endpoint_off"
    """A segment with one end right and the other off."""
    LINE_POINT_OFF = "line_point_off"
    """Right direction, but the point is not on the line."""
    LINE_DIRECTION_OFF = "line_direction_off"
    """The point is on the line, the direction is wrong."""
    LINE_OFF = "line_off"
    DIRECTION_REVERSED = "direction_reversed"
    ZERO_DIRECTION = "zero_direction"
    UNGRADED = "ungraded"


@dataclass(frozen=True)
class Grade:
    """The grade of one answer. ``message`` is a sentence for the student; it never holds the
    expected value. ``components`` are 0-based indices of the components that are off,
    ``alternative`` the name of the quantity the answer matched, ``position`` the 0-based
    index of the offending character of a parse error (``None`` if the whole text is)."""

    verdict: Verdict
    code: Feedback
    message: str
    components: tuple[int, ...] = ()
    alternative: str | None = None
    too_large: bool | None = None
    position: int | None = None

    @property
    def correct(self) -> bool:
        return self.verdict is Verdict.CORRECT


Vector = np.ndarray


@dataclass(frozen=True)
class VectorKey:
    """A 3-vector answer: ``expected``, the problem's ``scale`` of this quantity (a speed for a
    velocity, speed/length for ω, …), what it is (``"the velocity of P2"``, used in the
    messages) and named ``alternatives`` (other quantities of the same problem)."""

    expected: Vector
    scale: float
    what: str = "the answer"
    alternatives: tuple[tuple[str, Vector], ...] = ()
    components: tuple[str, str, str] = COMPONENTS


@dataclass(frozen=True)
class NumberKey:
    """A number (a pitch, a speed), as :class:`VectorKey`."""

    expected: float
    scale: float
    what: str = "the answer"
    alternatives: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class YesNoKey:
    """Yes or no: ``expected`` is True for yes. ``alternatives`` are the replies to the same
    question about other data (``("the velocities", True)``): a wrong reply that is right for
    one of them is told so. ``subject`` names the data asked about (``"the accelerations"``);
    ``hint`` is shown after a wrong reply."""

    expected: bool
    subject: str = "these data"
    alternatives: tuple[tuple[str, bool], ...] = ()
    hint: str = ""


@dataclass(frozen=True)
class ChoiceKey:
    """One of the labelled ``options`` (``("a", "b", "c")``); ``hints`` maps a wrong option to a
    sentence shown when it is chosen."""

    options: tuple[str, ...]
    expected: str
    hints: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class PointSetKey:
    """A point (one row) or a segment (two rows, either order) of ``expected``; ``scale`` is
    the problem's length scale. ``contains(x)`` says whether ``x`` is a point of the body
    (``None``: not known); ``alternatives`` are named point sets (one or two rows)."""

    expected: np.ndarray
    scale: float
    what: str = "the set"
    alternatives: tuple[tuple[str, np.ndarray], ...] = ()
    contains: Callable[[np.ndarray], bool] | None = None


@dataclass(frozen=True)
class LineKey:
    """A line: any ``point`` of it and a ``direction`` along it. The student may give any
    point of the line; either sign of the direction is accepted unless ``oriented``.
    ``scale`` is the problem's length scale; ``alternatives`` are named lines."""

    point: Vector
    direction: Vector
    scale: float
    what: str = "the line"
    oriented: bool = False
    alternatives: tuple[tuple[str, Vector, Vector], ...] = ()


@dataclass(frozen=True)
class TextKey:
    """Free text: never graded (the model explanation is shown beside it)."""


AnswerKey = VectorKey | NumberKey | YesNoKey | ChoiceKey | PointSetKey | LineKey | TextKey
Response = str | Sequence[str]
"""A typed answer: one text, or one text per vector (a segment's two ends, a line's point and
direction); one text may also hold several vectors separated by ``;``."""
