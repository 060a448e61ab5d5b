"""The grammar of :mod:`kinematics.grammar` evaluated exactly: sympy numbers.

:func:`parse_text` is what the command line, the preset files and the exact-results workers
read an expression with: its exact value (``"(4-sqrt(3))/4"`` → ``1 − √3/4``), that value as a
float, and the canonical text. The sympy objects are built directly by
:class:`ExactParser`, never from a string.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import sympy

from kinematics.errors import ExpressionError
from kinematics.grammar import (
    MAX_MAGNITUDE,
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
from kinematics.radicals import float_of

__all__ = ["ExactParser", "parse_text"]

_LIMIT = sympy.Integer(RATIONAL_LIMIT)


def _tiny_is_zero(expr: sympy.Expr) -> bool:
    """Whether ``expr``, whose float is below the zero tolerance, is exactly zero (``sin(pi)``,
    ``(1 + sqrt(2))^2 - 3 - 2*sqrt(2)``) rather than merely tiny (``sin(1e-99)``)."""
    return bool(expr.equals(0))


@dataclass(frozen=True)
class ExactNode:
    """A parsed sub-expression: exact value, float estimate, size estimate (≈ bits)."""

    expr: sympy.Expr
    approx: float
    size: int


class ExactParser(Parser[ExactNode]):
    """The grammar building sympy objects directly (see :mod:`kinematics.grammar`)."""

    def _number(self, tok: Token, value: Fraction) -> ExactNode:
        p, q = value.numerator, value.denominator
        return ExactNode(sympy.Rational(p, q), 0.0, bits(p, q))

    def _pi(self) -> ExactNode:
        return ExactNode(sympy.pi, math.pi, 2)

    def _constant(self, value: int) -> ExactNode:
        return ExactNode(sympy.Integer(value), float(value), 1)

    def _negate(self, a: ExactNode) -> ExactNode:
        return ExactNode(-a.expr, -a.approx, a.size)

    def _arith(self, op: str, a: ExactNode, b: ExactNode) -> ExactNode:
        size = a.size + b.size
        if op == "+":
            return ExactNode(a.expr + b.expr, a.approx + b.approx, size)
        if op == "-":
            return ExactNode(a.expr - b.expr, a.approx - b.approx, size)
        if op == "*":
            return ExactNode(a.expr * b.expr, a.approx * b.approx, size)
        divisor = b.approx if b.approx != 0.0 else float_of(b.expr)
        approx = a.approx / divisor if divisor != 0.0 else math.inf
        return ExactNode(a.expr / b.expr, approx, size)

    def _power(self, base: ExactNode, p: int, q: int, negative: bool, approx: float,
               size: int) -> ExactNode:
        e = sympy.Rational(p, q)
        if negative:
            sign = -1 if p % 2 else 1
            return ExactNode(sign * (-base.expr) ** e, approx, size)  # the real odd root
        return ExactNode(base.expr ** e, approx, size)

    def _function(self, name: str, a: ExactNode) -> ExactNode:
        size = a.size + 1
        if name == "sqrt":
            return ExactNode(sympy.sqrt(a.expr), math.sqrt(max(a.approx, 0.0)), size)
        if name == "sin":
            return ExactNode(sympy.sin(a.expr), math.sin(a.approx), size)
        if name == "cos":
            return ExactNode(sympy.cos(a.expr), math.cos(a.approx), size)
        return ExactNode(sympy.tan(a.expr), math.tan(a.approx), size)

    def _tan_undefined(self, node: ExactNode) -> bool:
        return bool(node.expr.has(sympy.zoo, sympy.nan))

    def _check(self, tok: Token, node: ExactNode) -> ExactNode:
        expr = node.expr
        if expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            raise self._error("not a finite number", tok.pos)
        if expr.is_Rational:
            if abs(expr) > _LIMIT:
                raise self._error(TOO_LARGE, tok.pos)
            node = ExactNode(expr, float(expr), bits(expr.p, expr.q))
        return self._bounds(tok, node)

    def _is_zero(self, node: ExactNode) -> bool:
        expr = node.expr
        if expr.is_Rational:
            return bool(expr == 0)
        if not abs(float_of(expr)) < ZERO_TOLERANCE:  # False for nan: the final check decides
            return False
        return _tiny_is_zero(expr)

    def _is_negative(self, node: ExactNode) -> bool:
        expr = node.expr
        if expr.is_Rational:
            return bool(expr < 0)
        value = float_of(expr)
        if abs(value) >= ZERO_TOLERANCE or value != value:
            return value < 0
        # Too small for a float to tell its sign (−sin(1e-99)): ask sympy, whose evalf keeps
        # relative precision however small the value.
        return not _tiny_is_zero(expr) and bool(expr.evalf(30).is_negative)

    def _exponent(self, node: ExactNode) -> tuple[int, int] | None:
        e = node.expr
        return (int(e.p), int(e.q)) if e.is_Rational else None

    def _magnitude(self, node: ExactNode) -> float:
        return abs(node.approx) if node.approx != 0.0 else abs(float_of(node.expr))


def parse_text(text: str, where: str = "") -> tuple[sympy.Expr, float]:
    """``text`` (an expression of :mod:`kinematics.grammar`) → its exact value and that value
    as a float. Raises :class:`~kinematics.errors.ExpressionError` carrying ``where`` (e.g.
    ``"velocities[0][1]"``) on anything outside the grammar, on a non-real or non-finite
    value and on absurd magnitudes."""
    expr, x, _ = parse_canonical(text, where)
    return expr, x


def parse_canonical(text: str, where: str = "") -> tuple[sympy.Expr, float, str]:
    """:func:`parse_text` and the canonical text of ``text``
    (:attr:`kinematics.grammar.Parser.canonical`)."""
    try:
        check_length(text)
        parser = ExactParser(text)
        expr = parser.parse().expr
        value = expr.evalf(30)
        if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            raise fail("not a finite number", text, None)
        re, im = value.as_real_imag()
        if not (re.is_number and im.is_number):
            raise fail("not a number", text, None)
        if abs(im) > 1e-25 * (1 + abs(re)):
            raise fail("not a real number", text, None)
        x = float(re)
        if not math.isfinite(x) or abs(x) > MAX_MAGNITUDE:
            raise fail(TOO_LARGE, text, None)
        return expr, x, parser.canonical
    except ExpressionError as exc:
        raise with_where(exc, where) from None
