"""The text of one vector field ("sqrt(2)/2, 0, -1/2") → three floats and their exact forms.

Interim home of the app's vector-field parser. ``kinematics.expressions.parse_vector_text``
(same arguments, raising ``ExpressionError`` with the same ``reason`` / ``text`` /
``position``) replaces it: the swap is the one import line in :mod:`scenes.state`, which is
where the rest of ``scenes`` takes :func:`parse_vector` and :class:`FieldError` from.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from kinematics.errors import ExpressionError
from kinematics.exact import parse_value

MAX_FIELD_LENGTH = 2000
"""Longest text accepted in one field (characters)."""


class FieldError(ValueError):
    """A typed vector that cannot be used.

    ``text`` is the whole field, ``position`` the 0-based index of the offending character
    in it (or ``None``), ``reason`` the message without the position.
    """

    def __init__(self, reason: str, text: str, position: int | None = None) -> None:
        self.reason = reason
        self.text = text
        self.position = position
        where = f" (character {position + 1})" if position is not None else ""
        super().__init__(f"{reason}{where}")


def _split_components(text: str) -> list[tuple[int, str]]:
    """Split ``text`` at top-level commas; each piece with its start offset in ``text``.

    One pair of enclosing brackets, ``(…)`` or ``[…]``, around the whole vector is allowed.
    """
    start, end = 0, len(text)
    stripped = text.strip()
    if len(stripped) >= 2 and (stripped[0], stripped[-1]) in (("(", ")"), ("[", "]")):
        # Only if the opening bracket closes at the very end.
        lead = text.index(stripped[0])
        depth = 0
        closes_at_end = True
        for k in range(lead, len(text.rstrip())):
            ch = text[k]
            if ch in "([":
                depth += 1
            elif ch in ")]":
                depth -= 1
                if depth == 0 and k != len(text.rstrip()) - 1:
                    closes_at_end = False
                    break
        if closes_at_end:
            start, end = lead + 1, len(text.rstrip()) - 1
    pieces: list[tuple[int, str]] = []
    depth = 0
    piece_start = start
    for k in range(start, end):
        ch = text[k]
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == "," and depth == 0:
            pieces.append((piece_start, text[piece_start:k]))
            piece_start = k + 1
    pieces.append((piece_start, text[piece_start:end]))
    return pieces


def parse_vector(text: str, where: str) -> tuple[np.ndarray, tuple[Any, ...] | None]:
    """Three comma-separated values (exact expressions or decimals) -> floats and sympy forms.

    Returns ``(values, exprs)``; ``exprs`` is ``None`` unless every component is exact.
    Raises :class:`FieldError` (with the character position in ``text``) on a bad entry.
    Every component goes through :func:`kinematics.exact.parse_value`, the whitelisted parser.
    """
    if len(text) > MAX_FIELD_LENGTH:
        raise FieldError("the entry is too long", text, None)
    pieces = _split_components(text)
    if len(pieces) != 3:
        raise FieldError(f"expected 3 components separated by commas, got {len(pieces)}", text,
                         None)
    values = np.empty(3)
    exprs: list[Any] = []
    for k, (offset, piece) in enumerate(pieces):
        lead = len(piece) - len(piece.lstrip())
        body = piece.strip()
        if not body:
            raise FieldError(f"component {k + 1} is empty", text, offset)
        try:
            value, expr = parse_value(body, f"{where}[{k}]")
        except ExpressionError as exc:
            pos = None if exc.position is None else offset + lead + int(exc.position)
            raise FieldError(f"component {k + 1}: {exc.reason}", text, pos) from None
        except (ValueError, TypeError, OverflowError) as exc:  # defensive: parser bug
            raise FieldError(f"component {k + 1}: {exc}", text, offset + lead) from None
        if not np.isfinite(value):
            raise FieldError(f"component {k + 1} is not a finite number", text, offset + lead)
        values[k] = value
        exprs.append(expr)
    exact = None if any(e is None for e in exprs) else tuple(exprs)
    return values, exact
