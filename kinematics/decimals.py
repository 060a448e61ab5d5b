"""Floats as the book and the panel write them: ``0.7071``, ``−0.5``, ``1.235×10⁴``.

Plain Python (no sympy): the server formats every decimal it shows with :func:`format_float`;
:mod:`kinematics.display` lays out exact numbers and uses it for their fallbacks.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

__all__ = ["MINUS", "ROUND_OFF", "format_float", "format_typable", "without_round_off"]

MINUS = "\u2212"
"""The real minus sign, as the book prints it."""

_SUPERSCRIPTS = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def format_float(x: float, digits: int = 4) -> str:
    """``x`` with ``digits`` significant digits: ``0.7071``, ``−0.5``, ``0``, ``1.235×10⁴``.

    Uses the real minus sign (U+2212) and never prints a negative zero.
    """
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "∞" if x > 0 else MINUS + "∞"
    if x == 0.0:
        return "0"
    mantissa, exp = _significant(x, digits)
    s = mantissa if exp is None else f"{mantissa}×10{str(exp).translate(_SUPERSCRIPTS)}"
    return s.replace("-", MINUS)


def format_typable(x: float, digits: int = 4) -> str:
    """``x`` as a data field shows it: :func:`format_float`'s digits in text that the fields'
    parser reads back (an ASCII minus, and ``1.235e4`` / ``-1.5e-5`` where the panel writes
    ``1.235×10⁴``): a student may edit one component and keep the others as they are."""
    x = float(x)
    if x == 0.0:
        return "0"
    mantissa, exp = _significant(x, digits)
    return mantissa if exp is None else f"{mantissa}e{exp}"


def _significant(x: float, digits: int) -> tuple[str, int | None]:
    """``x`` rounded to ``digits`` significant digits: its mantissa's text and its power of
    ten where Python's ``g`` format writes one (``("1.235", 4)`` for 12345, ``("-0.5",
    None)``)."""
    s = f"{x:.{max(1, int(digits))}g}"
    if "e" not in s:
        return s, None
    mantissa, exp = s.split("e")
    return mantissa, int(exp)


ROUND_OFF = 1e-12
"""A component below this fraction of its vector's largest is round-off (such as 2.5×10⁻¹⁶
next to components of order 1, or a dragged point's −1.4×10⁻⁴⁷): it is shown as 0."""


def without_round_off(values: Iterable[float], scale: float = 0.0) -> list[float]:
    """``values`` as floats, those below :data:`ROUND_OFF` of the largest (or of ``scale``,
    the problem's own size of this quantity, so that a vector that is round-off as a whole,
    P₀′ ≈ 10⁻¹⁷ on a unit cube, is 0 too) replaced by 0 (display only)."""
    arr = values.tolist() if hasattr(values, "tolist") else [float(x) for x in values]
    big = max((abs(x) for x in arr if math.isfinite(x)), default=0.0)
    scale = float(scale)
    big = max(big, scale if math.isfinite(scale) else 0.0)
    return [0.0 if abs(x) <= ROUND_OFF * big else float(x) for x in arr]
