"""Numbers and vectors as students and files give them: floats plus exact forms.

Every text goes through the whitelisted grammar of :mod:`kinematics.grammar` (never ``eval``,
``exec``, ``sympify`` or ``parse_expr``):

* :func:`parse_expression` — one expression (``"(4-sqrt(3))/4"``) → its exact sympy value;
* :func:`parse_value` — one input number (int, float or expression string) → float and exact
  form (``None`` for a float);
* :func:`parse_vector_text` — the project's one parser of a typed vector field
  (``"sqrt(2)/2, 0, -1/2"``, ``"[1, −1, 1]"``) → three floats and the exact forms;
* :func:`parse_row` — one ``[x, y, z]`` (a list, or a string for :func:`parse_vector_text`);
* :func:`parse_vectors` — rows of ``[x, y, z]`` (lists, or strings read by
  :func:`parse_vector_text`) → an n×3 float array and the exact rows.

Refusals raise :class:`~kinematics.errors.ExpressionError` (bad text: ``where`` names the
value, ``position`` the 0-based index of the offending character in the whole text) or
:class:`~kinematics.errors.InputError` (a value of the wrong kind or shape).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
import sympy

from kinematics.errors import InputError
from kinematics.grammar import MAX_MAGNITUDE, MAX_VECTOR_LENGTH
from kinematics.grammar_exact import parse_text
from kinematics.radicals import is_exact
from kinematics.vector_fields import describe, parse_vector_with

__all__ = [
    "MAX_VECTOR_LENGTH",
    "parse_expression",
    "parse_row",
    "parse_value",
    "parse_vector_text",
    "parse_vectors",
]

def parse_expression(text: str, where: str = "") -> sympy.Expr:
    """Parse an exact expression such as ``"(4-sqrt(3))/4"`` into a sympy number.

    Decimals stay exact (``"0.1"`` → ``1/10``). Raises
    :class:`~kinematics.errors.ExpressionError` (carrying ``where``, e.g.
    ``"velocities[0][1]"``, and the 0-based position of the fault) on anything outside the
    grammar of :mod:`kinematics.grammar`, on a non-real or non-finite value, and on absurd
    magnitudes; :class:`~kinematics.errors.InputError` when ``text`` is not a string.
    """
    if not isinstance(text, str):
        raise InputError(f"expected an expression string, got {describe(text)}", where)
    return parse_text(text, where)[0]


def parse_value(value: Any, where: str = "") -> tuple[float, sympy.Expr | None]:
    """One input number → ``(float, exact sympy value or None)``.

    * ``int`` → its float and ``sympy.Integer``;
    * ``float`` → the float and ``None`` (a float has no exact form); NaN and ±inf refused;
    * ``str`` → :func:`parse_expression` and its float value;
    * anything else (``bool``, ``None``, lists, ...) → :class:`~kinematics.errors.InputError`.

    Magnitudes above 1e100 are refused, as in expressions.
    """
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"expected a number or an expression string, got "
                         f"{'true' if value else 'false'}", where)
    if isinstance(value, str):
        expr, x = parse_text(value, where)
        return x, expr
    if isinstance(value, numbers.Integral):
        n = int(value)
        if abs(n) > 10 ** 100:
            raise InputError("value too large (more than 1e100 in magnitude)", where)
        return float(n), sympy.Integer(n)
    if isinstance(value, numbers.Real):
        x = float(value)
        if not math.isfinite(x):
            raise InputError(f"expected a finite number, got {x}", where)
        if abs(x) > MAX_MAGNITUDE:
            raise InputError("value too large (more than 1e100 in magnitude)", where)
        return x, None
    raise InputError(f"expected a number or an expression string, got {describe(value)}",
                     where)


def parse_vectors(rows: Any, name: str) -> tuple[np.ndarray, list[list[sympy.Expr]] | None]:
    """A list of rows → ``(float array (n, 3), exact rows or None)``.

    A row is ``[x, y, z]`` (each entry as :func:`parse_value` takes it) or one string of three
    components, read by :func:`parse_vector_text` (``"sqrt(2)/2, 0, -1/2"``). The exact rows
    are ``None`` as soon as one entry has no exact form (a float). Errors name the entry,
    e.g. ``velocities[1][2]`` (``velocities[1]`` for a string row).
    """
    if isinstance(rows, np.ndarray):
        rows = rows.tolist()
    if not isinstance(rows, (list, tuple)):
        raise InputError("expected a list of [x, y, z] triples", name)
    values = np.empty((len(rows), 3), dtype=float)
    exact: list[list[sympy.Expr]] = []
    for i, row in enumerate(rows):
        values[i], exact_row = parse_row(row, f"{name}[{i}]")
        if exact_row is not None:
            exact.append(list(exact_row))
    return values, (exact if len(exact) == len(rows) else None)


def parse_row(row: Any, where: str) -> tuple[np.ndarray, tuple[sympy.Expr, ...] | None]:
    """One vector: ``[x, y, z]`` (a list, tuple or array of numbers or expression strings)
    or a string for :func:`parse_vector_text` → ``(3 floats, exact forms or None)``."""
    if isinstance(row, str):
        return parse_vector_text(row, where)
    if isinstance(row, np.ndarray):
        row = row.tolist()
    if not isinstance(row, (list, tuple)):
        raise InputError(f"expected [x, y, z] (a list of 3 components), got {describe(row)}",
                         where)
    if len(row) != 3:
        raise InputError(f"expected 3 components, got {len(row)}", where)
    parsed = [parse_value(entry, f"{where}[{j}]") for j, entry in enumerate(row)]
    exprs = [e for _, e in parsed if e is not None]
    return (np.array([x for x, _ in parsed], dtype=float),
            tuple(exprs) if len(exprs) == 3 else None)


# ============================================================================ vector fields


def parse_vector_text(text: str, where: str) -> tuple[np.ndarray, tuple[sympy.Expr, ...] | None]:
    """A typed vector → ``(3 floats, exact forms or None)``.

    ``text`` is three components separated by top-level commas, optionally inside one pair of
    brackets ``(…)`` or ``[…]`` around the whole vector; each component is an expression of
    :mod:`kinematics.grammar` (``"sqrt(2)/2, 0, -1/2"``, ``"[1, −1, 1]"``). The floats are
    always returned; the exact forms only when every component is exact.

    Raises :class:`~kinematics.errors.ExpressionError` with ``where``, ``text`` = the whole
    field, ``position`` = the 0-based index in it of the offending character (``None`` when
    the whole field is at fault: too long, not three components) and ``reason`` without the
    position (``"component 2: division by zero"``).
    """
    parts = parse_vector_with(text, where, parse_text)
    values = np.array([x for _, x in parts], dtype=float)
    exprs = tuple(e for e, _ in parts)
    return values, (exprs if all(is_exact(e) for e in exprs) else None)
