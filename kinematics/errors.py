"""Errors raised by the kinematics core.

Every error is a ``ValueError`` subclass whose message a student can read: it says
which value is wrong and what was expected.
"""

from __future__ import annotations


class KinematicsError(ValueError):
    """Base class of every error raised on bad or degenerate data."""


class _NamedValueError(KinematicsError):
    """An error about one value: ``where`` names it (or is ``""``), ``reason`` is the message
    without that name."""

    def __init__(self, message: str, where: str = "") -> None:
        super().__init__(f"{where}: {message}" if where else message)
        self.where = where
        self.reason = message


class InputError(_NamedValueError):
    """Malformed input: wrong shape, too few points, NaN/inf, mismatched counts.

    ``where`` names the offending value, e.g. ``"velocities[0][0]"`` (or ``""``).
    """


class CollinearPointsError(KinematicsError):
    """The points are collinear (or coincident): J is singular, ω is not determined."""


class FormulationSingularError(KinematicsError):
    """The trace formulation's D = ½[tr(P)1 − P] is singular (eqs. 8.10–8.12)."""


class ExpressionError(KinematicsError):
    """An exact-expression string was refused.

    ``position`` is the 0-based index of the offending character in ``text``
    (or ``None`` when the whole expression is at fault, e.g. too large).
    """

    def __init__(self, message: str, text: str = "", position: int | None = None,
                 where: str = "") -> None:
        self.text = text
        self.position = position
        self.where = where
        self.reason = message
        full = message
        if position is not None and text:
            full = f"{message} at position {position + 1} of {text!r}"
        if where:
            full = f"{where}: {full}"
        super().__init__(full)



class ResultError(_NamedValueError):
    """A result cannot be given: e.g. one of its values is not a finite number (data beyond the
    range the analysis can represent). ``where`` names the value, e.g. ``"omega[1]"``."""
