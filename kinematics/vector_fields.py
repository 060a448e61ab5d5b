"""A typed vector field: three expressions separated by top-level commas.

``"sqrt(2)/2, 0, -1/2"``, ``"[1, −1, 1]"``, ``"(0.5, 2.5e-1, 3)"``: :func:`parse_vector_with`
splits the field and reads each component with the evaluation the caller gives (exact, in
:func:`kinematics.expressions.parse_vector_text`; floats and canonical text, in
:func:`kinematics.grammar_float.read_vector_text`), placing every error in the whole field.
No sympy here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from kinematics.errors import ExpressionError, InputError
from kinematics.grammar import MAX_VECTOR_LENGTH

__all__ = ["describe", "parse_vector_with"]

T = TypeVar("T")

def parse_vector_with(text: str, where: str, component: Callable[[str], T]) -> list[T]:
    """A typed vector: three components, each read by ``component`` (one expression's text
    → its value; raises :class:`~kinematics.errors.ExpressionError` with positions in that
    text).

    ``text`` is three components separated by top-level commas, optionally inside one pair of
    brackets ``(…)`` or ``[…]`` around the whole vector. Errors carry ``where``, ``text`` =
    the whole field, ``position`` = the 0-based index in it of the offending character
    (``None`` when the whole field is at fault: too long, not three components) and
    ``reason`` without the position (``"component 2: division by zero"``).
    """
    if not isinstance(text, str):
        raise InputError(f"expected a string of 3 components, got {describe(text)}", where)
    if len(text) > MAX_VECTOR_LENGTH:
        raise ExpressionError(f"the entry is too long: {len(text)} characters (at most "
                              f"{MAX_VECTOR_LENGTH})", text=text, position=None, where=where)
    if not text.strip():
        raise ExpressionError("the entry is empty: expected 3 components separated by commas",
                              text=text, position=None, where=where)
    pieces = _split_components(text)
    if len(pieces) != 3:
        hint = ""
        if len(pieces) == 1 and len(text.split()) == 3:  # "1 2 3"
            hint = f" (separate them with commas: {', '.join(text.split())})"
        raise ExpressionError(f"expected 3 components separated by commas, got "
                              f"{len(pieces)}{hint}", text=text, position=None, where=where)
    out: list[T] = []
    for k, (offset, piece) in enumerate(pieces):
        start = offset + len(piece) - len(piece.lstrip())
        body = piece.strip()
        if not body:
            # The offending character: the first of the blank piece, else (an empty last
            # component, "1, 2,") the comma before it.
            at = offset if offset < len(text) else max(len(text) - 1, 0)
            raise ExpressionError(f"component {k + 1} is empty", text=text,
                                  position=at if text else None, where=where)
        try:
            out.append(component(body))
        except ExpressionError as exc:
            position = None if exc.position is None else start + exc.position
            raise ExpressionError(f"component {k + 1}: {exc.reason}", text=text,
                                  position=position, where=where) from None
    return out


def describe(value: object) -> str:
    """What a value of the wrong kind is, for a message: "a list", "null", …"""
    if value is True:
        return "true"
    if value is False:
        return "false"
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "an object (a table)"
    return f"a value of type {type(value).__name__}"


def _split_components(text: str) -> list[tuple[int, str]]:
    """Split ``text`` at top-level commas; each piece with its start offset in ``text``.

    One pair of enclosing brackets, ``(…)`` or ``[…]``, around the whole vector is dropped,
    but only if the opening bracket closes at the very end (``(1, 2), (3)`` keeps them).
    """
    start, end = 0, len(text)
    stripped = text.strip()
    if len(stripped) >= 2 and (stripped[0], stripped[-1]) in (("(", ")"), ("[", "]")):
        lead = text.index(stripped[0])
        last = len(text.rstrip()) - 1
        depth = 0
        for k in range(lead, last + 1):
            depth += (text[k] in "([") - (text[k] in ")]")
            if depth == 0:
                break
        if k == last:
            start, end = lead + 1, last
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
