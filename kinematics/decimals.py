"""Floats as the book and the panel write them: ``0.7071``, ``−0.5``, ``1.235×10⁴``.

Plain Python (no sympy): the server formats every decimal it shows with :func:`format_float`;
:mod:`kinematics.display` lays out exact numbers and uses it for their fallbacks.
"""

from __future__ import annotations

import math

__all__ = ["MINUS", "format_float"]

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
    s = f"{x:.{max(1, int(digits))}g}"
    if "e" in s:
        mantissa, exp = s.split("e")
        s = f"{mantissa}×10{str(int(exp)).translate(_SUPERSCRIPTS)}"
    return s.replace("-", MINUS)
