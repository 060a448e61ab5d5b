"""The grammar of :mod:`kinematics.grammar` evaluated in floating point, with error bounds.

A server answering a keystroke needs the floats of a typed value and a key for its exact form
— not the exact form itself, which another process computes. :func:`read_text` gives both
without sympy: the value as a float (within 10⁻¹² of the exact value, relatively) and the
canonical text (:attr:`kinematics.grammar.Parser.canonical`, the key), or the very
:class:`~kinematics.errors.ExpressionError` the exact parser raises.

:class:`FloatParser` keeps rationals exact (:class:`fractions.Fraction`: decimals, integer
powers, perfect roots) and carries, for every other value, a bound on the distance of its
float from the exact value. Where a rule of the grammar asks a question those bounds cannot
answer for sure — is this divisor zero (``1/(sqrt(2)^2 - 2)``), is that exponent rational
(``2^sin(pi/6)``), is the value within 10⁻¹² — it raises :class:`Undecided`, and
:func:`read_text` asks :func:`kinematics.grammar_exact.parse_canonical` instead (sympy, rare for
typed data). So both always agree; ``tests/test_grammar_float.py`` checks it on random text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from kinematics.errors import ExpressionError
from kinematics.grammar import (
    MAX_MAGNITUDE,
    MAX_SIZE,
    RATIONAL_LIMIT,
    TOO_LARGE,
    ZERO_TOLERANCE,
    Parser,
    Token,
    bits,
    check_length,
    fail,
    with_where,
)
from kinematics.vector_fields import parse_vector_with

__all__ = ["ACCURACY", "FloatParser", "Undecided", "float_text", "read_text", "read_vector_text"]

EPS = 2.0 ** -52
"""Twice the unit round-off of a float: the relative error of one correctly rounded step."""
ACCURACY = 1e-12
"""Largest relative error bound of a value returned without the exact parser."""
_BAND = 1e-9
"""Relative margin around a bound (1e100, the size budget) inside which the float parser does
not decide."""


class Undecided(Exception):
    """The float evaluation cannot tell for sure what the exact parser would decide."""


@dataclass(frozen=True, slots=True)
class FloatNode:
    """A parsed sub-expression: its value when rational, else None; the float estimate, a
    bound on that estimate's error, and the size estimate of :mod:`kinematics.grammar`."""

    value: Fraction | None
    approx: float
    err: float
    size: int


def _iroot(n: int, k: int) -> int:
    """⌊n^(1/k)⌋ for n ≥ 0 (integer Newton iteration)."""
    if n < 2:
        return n
    x = 1 << -(-n.bit_length() // k)
    while True:
        y = ((k - 1) * x + n // x ** (k - 1)) // k
        if y >= x:
            return x
        x = y


def _exact_root(r: Fraction, q: int) -> Fraction | None:
    """``r^(1/q)`` for ``r ≥ 0`` when it is rational (numerator and denominator perfect
    ``q``-th powers: sympy then gives a Rational too), else None."""
    n, d = _iroot(r.numerator, q), _iroot(r.denominator, q)
    if n ** q == r.numerator and d ** q == r.denominator:
        return Fraction(n, d)
    return None


def _rational(value: Fraction, size: int) -> FloatNode:
    """A rational node (its float and size are set by :meth:`FloatParser._check`)."""
    return FloatNode(value, 0.0, 0.0, size)


def _rel(node: FloatNode) -> float:
    """The relative error bound of ``node``'s float."""
    if node.approx == 0.0:
        return 0.0 if node.value is not None else math.inf
    return node.err / abs(node.approx)


class FloatParser(Parser[FloatNode]):
    """The grammar in floats with error bounds; :class:`Undecided` where they cannot tell."""

    def _number(self, tok: Token, value: Fraction) -> FloatNode:
        return _rational(value, bits(value.numerator, value.denominator))

    def _pi(self) -> FloatNode:
        return FloatNode(None, math.pi, math.pi * EPS, 2)

    def _constant(self, value: int) -> FloatNode:
        return FloatNode(Fraction(value), float(value), 0.0, 1)

    def _negate(self, a: FloatNode) -> FloatNode:
        return FloatNode(None if a.value is None else -a.value, -a.approx, a.err, a.size)

    def _arith(self, op: str, a: FloatNode, b: FloatNode) -> FloatNode:
        size = a.size + b.size
        if a.value is not None and b.value is not None:
            if op == "+":
                return _rational(a.value + b.value, size)
            if op == "-":
                return _rational(a.value - b.value, size)
            if op == "*":
                return _rational(a.value * b.value, size)
            return _rational(a.value / b.value, size)
        x, y, ex, ey = a.approx, b.approx, a.err, b.err
        if op in "+-":
            approx = x + y if op == "+" else x - y
            err = ex + ey + abs(approx) * EPS
        elif op == "*":
            approx = x * y
            err = abs(x) * ey + abs(y) * ex + ex * ey + abs(approx) * EPS
        else:
            if abs(y) <= ey:
                raise Undecided
            approx = x / y
            err = (abs(x) * ey + abs(y) * ex) / (abs(y) * (abs(y) - ey)) + abs(approx) * EPS
        return FloatNode(None, approx, err, size)

    def _power(self, base: FloatNode, p: int, q: int, negative: bool, approx: float,
               size: int) -> FloatNode:
        if base.value is not None:
            root = base.value if q == 1 else _exact_root(abs(base.value), q)
            if root is not None:
                value = root ** p
                return _rational(-value if negative and q > 1 and p % 2 else value, size)
        ratio = abs(p / q)
        rel = _rel(base)
        if ratio * rel > 1e-3:
            raise Undecided
        return FloatNode(None, approx, abs(approx) * (2 * ratio * rel + 4 * EPS), size)

    def _function(self, name: str, a: FloatNode) -> FloatNode:
        size = a.size + 1
        if a.value == 0:
            return FloatNode(Fraction(1 if name == "cos" else 0), 0.0, 0.0, size)
        if name == "sqrt":
            if a.value is not None:
                root = _exact_root(a.value, 2)
                if root is not None:
                    return _rational(root, size)
            low = a.approx - a.err
            if low <= 0.0:
                raise Undecided
            approx = math.sqrt(a.approx)
            return FloatNode(None, approx, a.err / (2 * math.sqrt(low)) + approx * EPS, size)
        x, ex = a.approx, a.err
        if name == "sin":
            approx = math.sin(x)
            return FloatNode(None, approx, ex + 2 * abs(approx) * EPS, size)
        if name == "cos":
            approx = math.cos(x)
            return FloatNode(None, approx, ex + 2 * abs(approx) * EPS, size)
        if abs(math.cos(x)) <= 4 * ex + EPS:
            raise Undecided  # near a pole: the exact parser may find tan undefined
        approx = math.tan(x)
        return FloatNode(None, approx, 1.01 * ex * (1 + approx * approx) + 2 * abs(approx) * EPS,
                         size)

    def _tan_undefined(self, node: FloatNode) -> bool:
        return False  # a tangent near its pole is Undecided in _function

    def _check(self, tok: Token, node: FloatNode) -> FloatNode:
        if node.value is not None:
            if abs(node.value) > RATIONAL_LIMIT:
                raise self._error(TOO_LARGE, tok.pos)
            approx = float(node.value)
            node = FloatNode(node.value, approx, abs(approx) * EPS / 2,
                             bits(node.value.numerator, node.value.denominator))
        elif not (math.isfinite(node.approx) and math.isfinite(node.err)):
            raise Undecided
        return self._bounds(tok, node)

    def _is_zero(self, node: FloatNode) -> bool:
        if node.value is not None:
            return node.value == 0
        if abs(node.approx) - node.err > ZERO_TOLERANCE:
            return False
        raise Undecided  # below the tolerance the exact parser asks whether it is exactly 0

    def _is_negative(self, node: FloatNode) -> bool:
        if node.value is not None:
            return node.value < 0
        if node.approx + node.err < -ZERO_TOLERANCE:
            return True
        if node.approx - node.err > ZERO_TOLERANCE:
            return False
        raise Undecided  # too small for a float to tell its sign: the exact parser's evalf can

    def _exponent(self, node: FloatNode) -> tuple[int, int] | None:
        if node.value is None:
            raise Undecided  # sympy may find it rational (2^(sqrt(2)^2)), or not (2^pi)
        return node.value.numerator, node.value.denominator

    def _magnitude(self, node: FloatNode) -> float:
        if node.value is None and node.approx == 0.0:
            raise Undecided
        return abs(node.approx)

    def _over(self, x: float, limit: float, *nodes: FloatNode) -> bool:
        if all(n.value is not None for n in nodes):
            return x > limit
        if math.isnan(x):
            raise Undecided
        band = _BAND * max(abs(limit), 1.0) + max(abs(x), abs(limit)) * sum(
            _rel(n) for n in nodes)
        if abs(x - limit) <= band:
            raise Undecided
        return x > limit

    def _size_over(self, size: int, *nodes: FloatNode) -> bool:
        if all(n.value is not None for n in nodes):
            return size > MAX_SIZE
        if size > MAX_SIZE // 4:
            raise Undecided  # sympy may have made a part rational, and smaller
        return False


def float_text(text: str) -> tuple[float, str]:
    """:func:`read_text` without the exact fallback: raises :class:`Undecided` where the
    float evaluation cannot tell what the exact parser would give."""
    check_length(text)
    parser = FloatParser(text)
    node = parser.parse()
    if node.value is not None:
        x = float(node.value)
    else:
        x = node.approx
        if not math.isfinite(x) or node.err > ACCURACY * abs(x):
            raise Undecided
    if parser._over(abs(x), MAX_MAGNITUDE, node):
        raise fail(TOO_LARGE, text, None)
    return x, parser.canonical


def read_text(text: str, where: str = "") -> tuple[float, str]:
    """One expression → its value as a float and its canonical text, as
    :func:`kinematics.grammar_exact.parse_canonical` gives them, without sympy unless the
    float evaluation is :class:`Undecided`. Raises the same
    :class:`~kinematics.errors.ExpressionError` (carrying ``where``)."""
    try:
        try:
            return float_text(text)
        except Undecided:
            pass
        from kinematics.grammar_exact import parse_canonical  # sympy: only when undecided

        _, x, canonical = parse_canonical(text)
        return x, canonical
    except ExpressionError as exc:
        raise with_where(exc, where) from None


def read_vector_text(text: str, where: str) -> tuple[np.ndarray, tuple[str, str, str]]:
    """A typed vector (as :func:`kinematics.expressions.parse_vector_text` reads it) → its
    three floats and the canonical texts of its components (the key of its exact form)."""
    parts = parse_vector_with(text, where, read_text)
    x, y, z = (canonical for _, canonical in parts)
    return np.array([value for value, _ in parts], dtype=float), (x, y, z)
