"""Exact input and exact display of numbers.

Students type the book's values as short expressions — ``"sqrt(2)/4"``, ``"(4-sqrt(3))/4"``,
``"pi/6"``, ``"0.5"``. This module turns such text into exact sympy numbers and prints exact
numbers back the way the book writes them (``√2/2``, ``(12 − √3)/18``, ``½(−1, √2, 0)``).

Safety: user text is **never** executed or handed to sympy's string parser (no ``eval``,
``exec``, ``sympify``, ``parse_expr``). A hand-written tokenizer and precedence-climbing
parser accept exactly this grammar and build sympy objects directly::

    expr    := term (('+' | '-') term)*
    term    := factor (('*' | '/') factor)*          # no implicit multiplication
    factor  := ('+' | '-') factor | power            # -2^2 = -(2^2) = -4
    power   := primary (('^' | '**') factor)?        # right-associative: 2^3^2 = 2^9
    primary := number | 'pi' | 'π' | func '(' expr ')' | '(' expr ')' | '√' primary
    func    := 'sqrt' | 'sin' | 'cos' | 'tan'
    number  := 12 | 0.5 | .5 | 1e-3 | 2.5E+2          # decimals become exact rationals

Also accepted, because students paste from the book: ``−`` (U+2212) for minus, ``×``, ``·``,
``⋅`` for times, ``÷`` for divide. Names are case-insensitive (``Pi``, ``SQRT``).

Absurd values are refused before sympy evaluates them: the text is at most
:data:`MAX_LENGTH` characters and :data:`MAX_DEPTH` levels deep; an exponent must be a rational
``p/q`` with ``|p| ≤ 64`` and ``q ≤ 12``; every intermediate value must stay within
``1e100`` in magnitude (estimated with logarithms before a power is built); and a size budget
(roughly the number of bits of the exact numbers) stops towers such as ``((1.0001^64)^64)^64``.
Everything refused raises :class:`~kinematics.errors.ExpressionError` with the 0-based position
of the offending character (or ``None`` when the whole text is at fault).
"""

from __future__ import annotations

import html
import math
import numbers
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy

from kinematics.errors import ExpressionError, InputError

__all__ = [
    "MAX_DEPTH",
    "MAX_LENGTH",
    "MAX_MAGNITUDE",
    "exact_text",
    "expression_cost",
    "format_float",
    "is_exact",
    "mathml",
    "mathml_matrix",
    "mathml_vector",
    "parse_expression",
    "parse_value",
    "parse_vectors",
    "radical_form",
    "vector_text",
]

MAX_LENGTH = 200
"""Longest accepted expression text, in characters."""
MAX_DEPTH = 32
"""Deepest accepted nesting (parentheses, function calls, unary signs, exponents)."""
MAX_MAGNITUDE = 1e100
"""Largest accepted magnitude of the value and of every intermediate value."""
MAX_EXPONENT_NUMERATOR = 64
MAX_EXPONENT_DENOMINATOR = 12
MAX_SIZE = 4096
"""Budget for the size (≈ bits) of the exact numbers an expression may make sympy build."""
MAX_NUMBER_EXPONENT_DIGITS = 3

FUNCTIONS = ("sqrt", "sin", "cos", "tan")
CONSTANTS = ("pi",)
_ALLOWED = "sqrt, sin, cos, tan, pi"

_TOO_MANY_DIGITS = ("exact value too large to handle: it would need more than about "
                    f"{int(MAX_SIZE * math.log10(2)) // 100 * 100} digits")
_RATIONAL_LIMIT = sympy.Integer(10) ** 100
_ZERO_TOLERANCE = 1e-40
"""A non-rational value within this of zero (at 30+ digits) is treated as zero."""

_DIGITS = frozenset("0123456789")
_ASCII_LETTERS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ")
_OPERATORS = {
    "+": "+", "-": "-", "\u2212": "-",
    "*": "*", "\u00d7": "*", "\u00b7": "*", "\u22c5": "*",
    "/": "/", "\u00f7": "/",
    "^": "^", "(": "(", ")": ")", "\u221a": "√",
}
MINUS = "\u2212"


# ============================================================================ tokenizer


@dataclass(frozen=True)
class _Token:
    kind: str  # "num", "name", "op", "end"
    text: str  # as typed
    pos: int
    op: str = ""  # canonical operator for kind "op": + - * / ^ ( ) √
    number: sympy.Rational | None = None
    name: str = ""  # lower-case name for kind "name"

    def describe(self) -> str:
        if self.kind == "end":
            return "the end of the expression"
        if self.kind == "num":
            return f"the number {self.text!r}"
        if self.kind == "name":
            return f"the name {self.text!r}"
        return repr(self.text)


def _fail(message: str, text: str, position: int | None) -> ExpressionError:
    return ExpressionError(message, text=text, position=position)


def _scan_number(text: str, start: int) -> tuple[_Token, int]:
    """Scan ``12``, ``0.5``, ``.5``, ``1e-3`` at ``start``; decimals become exact rationals."""
    n = len(text)
    i = start
    while i < n and text[i] in _DIGITS:
        i += 1
    int_part = text[start:i]
    frac = ""
    if i < n and text[i] == ".":
        i += 1
        j = i
        while i < n and text[i] in _DIGITS:
            i += 1
        frac = text[j:i]
    if not int_part and not frac:
        raise _fail("malformed number '.': expected digits", text, start)
    exponent = 0
    if i < n and text[i] in "eE":
        j = i + 1
        sign = 1
        if j < n and text[j] in "+-":
            sign = -1 if text[j] == "-" else 1
            j += 1
        k = j
        while k < n and text[k] in _DIGITS:
            k += 1
        if k == j:
            raise _fail(f"malformed number {text[start:j]!r}: expected digits after "
                        f"{text[i]!r}", text, j if j < n else n)
        if k - j > MAX_NUMBER_EXPONENT_DIGITS:
            raise _fail(f"value too large: the exponent in {text[start:k]!r} has more than "
                        f"{MAX_NUMBER_EXPONENT_DIGITS} digits", text, start)
        exponent = sign * int(text[j:k])
        i = k
    if i < n and (text[i] == "." or text[i] in _DIGITS):
        raise _fail(f"malformed number {text[start:i + 1]!r}: unexpected {text[i]!r}", text, i)
    mantissa = int(int_part + frac) if (int_part + frac) else 0
    shift = exponent - len(frac)
    if shift >= 0:
        value = sympy.Integer(mantissa * 10 ** shift)
    else:
        value = sympy.Rational(mantissa, 10 ** (-shift))
    return _Token("num", text[start:i], start, number=value), i


def _next_token(text: str, i: int) -> tuple[_Token, int]:
    """The token at or after index ``i`` (skipping whitespace), and the index after it.

    Tokens are scanned on demand, so the first fault reported is the leftmost one.
    """
    n = len(text)
    while i < n and text[i].isspace():
        i += 1
    if i >= n:
        return _Token("end", "", n), n
    ch = text[i]
    if ch in _DIGITS or (ch == "." and i + 1 < n and text[i + 1] in _DIGITS):
        return _scan_number(text, i)
    if ch == ".":
        raise _fail("malformed number '.': expected digits", text, i)
    if ch in _ASCII_LETTERS:
        j = i + 1
        while j < n and (text[j] in _ASCII_LETTERS or text[j] in _DIGITS):
            j += 1
        word = text[i:j]
        return _Token("name", word, i, name=word.lower()), j
    if ch == "\u03c0":  # π
        return _Token("name", ch, i, name="pi"), i + 1
    if ch == "*" and i + 1 < n and text[i + 1] == "*":
        return _Token("op", "**", i, op="^"), i + 2
    if ch in _OPERATORS:
        return _Token("op", ch, i, op=_OPERATORS[ch]), i + 1
    raise _fail(f"unexpected character {ch!r}; expected a number, an operator "
                f"(+ - * / ^), a parenthesis or one of {_ALLOWED}", text, i)


# ============================================================================ parser


@dataclass(frozen=True)
class _Node:
    """A parsed sub-expression: exact value, float estimate, size estimate (≈ bits)."""

    expr: sympy.Expr
    approx: float
    size: int


def _bits(r: sympy.Rational) -> int:
    return int(r.p).bit_length() + int(r.q).bit_length()


def _short(n: int) -> str:
    """An integer for a message: in full up to 12 digits, else ``about 10^k``."""
    digits = len(str(abs(n)))
    return str(n) if digits <= 12 else f"{'-' if n < 0 else ''}about 10^{digits - 1}"


def _float_of(expr: sympy.Expr) -> float:
    """Real part of ``expr`` as a float, via 30-digit evaluation (never raises)."""
    try:
        value = expr.evalf(30)
        re, _ = value.as_real_imag()
        return float(re)
    except (TypeError, ValueError, OverflowError, ArithmeticError, AttributeError):
        return math.nan


class _Parser:
    """Precedence-climbing parser that builds sympy objects directly (see module docstring)."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.tok, self._end = _next_token(text, 0)
        self.previous: _Token | None = None

    # ------------------------------------------------------------------ helpers
    def _advance(self) -> _Token:
        tok = self.tok
        self.previous = tok
        self.tok, self._end = _next_token(self.text, self._end)
        return tok

    def _error(self, message: str, position: int | None) -> ExpressionError:
        return _fail(message, self.text, position)

    def _enter(self, tok: _Token, depth: int) -> int:
        if depth + 1 > MAX_DEPTH:
            raise self._error(f"too deeply nested (more than {MAX_DEPTH} levels)", tok.pos)
        return depth + 1

    def _starts_operand(self, tok: _Token) -> bool:
        return tok.kind in ("num", "name") or tok.op in ("(", "√")

    def _check(self, tok: _Token, expr: sympy.Expr, approx: float, size: int) -> _Node:
        """Refuse a non-finite, non-real, too large or too complex intermediate value."""
        if expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            raise self._error("not a finite number", tok.pos)
        if expr.is_Rational:
            size = _bits(expr)
            if abs(expr) > _RATIONAL_LIMIT:
                raise self._error("value too large (more than 1e100 in magnitude)", tok.pos)
            approx = float(expr)
        if size > MAX_SIZE:
            raise self._error(_TOO_MANY_DIGITS, tok.pos)
        if not math.isfinite(approx) or abs(approx) > MAX_MAGNITUDE:
            raise self._error("value too large (more than 1e100 in magnitude)", tok.pos)
        return _Node(expr, approx, size)

    def _is_zero(self, node: _Node) -> bool:
        expr = node.expr
        if expr.is_Rational:
            return bool(expr == 0)
        value = _float_of(expr)
        return abs(value) < _ZERO_TOLERANCE  # False for nan: the final check decides

    def _is_negative(self, node: _Node) -> bool:
        expr = node.expr
        if expr.is_Rational:
            return bool(expr < 0)
        return _float_of(expr) < -_ZERO_TOLERANCE

    # ------------------------------------------------------------------ grammar
    def parse(self) -> _Node:
        if self.tok.kind == "end":
            raise self._error("empty expression", None)
        node = self._expr(0)
        tok = self.tok
        if tok.kind != "end":
            if tok.op == ")":
                raise self._error("unmatched ')'", tok.pos)
            raise self._error(f"unexpected {tok.describe()}; expected an operator "
                              "(+ - * / ^) or the end of the expression", tok.pos)
        return node

    def _expr(self, depth: int) -> _Node:
        node = self._term(depth)
        while self.tok.op in ("+", "-"):
            op = self._advance()
            rhs = self._term(depth)
            if op.op == "+":
                node = self._check(op, node.expr + rhs.expr, node.approx + rhs.approx,
                                   node.size + rhs.size)
            else:
                node = self._check(op, node.expr - rhs.expr, node.approx - rhs.approx,
                                   node.size + rhs.size)
        return node

    def _term(self, depth: int) -> _Node:
        node = self._factor(depth)
        while True:
            tok = self.tok
            if tok.op in ("*", "/"):
                self._advance()
                rhs = self._factor(depth)
                node = self._multiply(tok, node, rhs) if tok.op == "*" else \
                    self._divide(tok, node, rhs)
            elif self._starts_operand(tok):
                raise self._error(f"missing operator before {tok.describe()}: implicit "
                                  "multiplication is not allowed, write '*' "
                                  "(e.g. 2*sqrt(3))", tok.pos)
            else:
                return node

    def _factor(self, depth: int) -> _Node:
        tok = self.tok
        if tok.op in ("+", "-"):
            self._advance()
            operand = self._factor(self._enter(tok, depth))
            if tok.op == "+":
                return operand
            return _Node(-operand.expr, -operand.approx, operand.size)
        return self._power(depth)

    def _power(self, depth: int) -> _Node:
        base = self._primary(depth)
        tok = self.tok
        if tok.op != "^":
            return base
        self._advance()
        exponent = self._factor(self._enter(tok, depth))
        return self._raise(tok, base, exponent)

    def _primary(self, depth: int) -> _Node:
        tok = self.tok
        if tok.kind == "num":
            assert tok.number is not None
            node = self._check(tok, tok.number, 0.0, _bits(tok.number))
            self._advance()
            return node
        if tok.kind == "name":
            if tok.name not in FUNCTIONS and tok.name not in CONSTANTS:
                raise self._error(f"unknown name {tok.text!r}; allowed: {_ALLOWED}", tok.pos)
            self._advance()
            if tok.name == "pi":
                return _Node(sympy.pi, math.pi, 2)
            if tok.name in FUNCTIONS:
                opening = self.tok
                if opening.op != "(":
                    raise self._error(f"expected '(' after {tok.text!r}, found "
                                      f"{opening.describe()}", opening.pos)
                self._advance()
                argument = self._expr(self._enter(opening, depth))
                self._close(opening)
                return self._apply(tok, argument)
        if tok.op == "(":
            self._advance()
            inner = self._expr(self._enter(tok, depth))
            self._close(tok)
            return inner
        if tok.op == "√":
            self._advance()
            operand = self._primary(self._enter(tok, depth))
            return self._apply(tok, operand, "sqrt")
        where = f" after {self.previous.text!r}" if self.previous is not None else ""
        raise self._error(f"expected a number, '(', pi or a function (sqrt, sin, cos, tan)"
                          f"{where}, found {tok.describe()}", tok.pos)

    def _close(self, opening: _Token) -> None:
        tok = self.tok
        if tok.op == ")":
            self._advance()
            return
        if tok.kind == "end":
            raise self._error("missing ')': this '(' is never closed", opening.pos)
        raise self._error(f"expected ')' or an operator, found {tok.describe()}", tok.pos)

    # ------------------------------------------------------------------ operations
    def _multiply(self, tok: _Token, a: _Node, b: _Node) -> _Node:
        if a.size + b.size > MAX_SIZE:
            raise self._error(_TOO_MANY_DIGITS, tok.pos)
        return self._check(tok, a.expr * b.expr, a.approx * b.approx, a.size + b.size)

    def _divide(self, tok: _Token, a: _Node, b: _Node) -> _Node:
        if self._is_zero(b):
            raise self._error("division by zero", tok.pos)
        if a.size + b.size > MAX_SIZE:
            raise self._error(_TOO_MANY_DIGITS, tok.pos)
        divisor = b.approx if b.approx != 0.0 else _float_of(b.expr)
        approx = a.approx / divisor if divisor != 0.0 else math.inf
        return self._check(tok, a.expr / b.expr, approx, a.size + b.size)

    def _raise(self, tok: _Token, base: _Node, exponent: _Node) -> _Node:
        """``base ^ exponent`` — every bound is checked before sympy builds the power."""
        e = exponent.expr
        if not e.is_Rational:
            raise self._error("the exponent must be a rational number (like 2, -1 or 1/2)",
                              tok.pos)
        p, q = int(e.p), int(e.q)
        if self._is_zero(base):
            if p < 0:
                raise self._error("division by zero (zero to a negative power)", tok.pos)
            return _Node(sympy.Integer(1 if p == 0 else 0), 1.0 if p == 0 else 0.0, 1)
        magnitude = abs(base.approx) if base.approx != 0.0 else abs(_float_of(base.expr))
        if magnitude > 0.0 and math.isfinite(magnitude):
            try:
                ratio = p / q
            except OverflowError:  # p and q have hundreds of digits
                ratio = math.copysign(math.inf, p)
            log10 = math.log10(magnitude) * ratio  # nan (not refused here) for 1^huge
            if log10 > math.log10(MAX_MAGNITUDE):
                raise self._error(f"value too large (about 10^{round(log10)}; at most 1e100)",
                                  tok.pos)
        if abs(p) > MAX_EXPONENT_NUMERATOR:
            raise self._error(f"exponent too large: {_short(p)} (at most "
                              f"{MAX_EXPONENT_NUMERATOR} in magnitude)", tok.pos)
        if q > MAX_EXPONENT_DENOMINATOR:
            raise self._error(f"root too deep: denominator {_short(q)} in the exponent (at "
                              f"most {MAX_EXPONENT_DENOMINATOR})", tok.pos)
        size = base.size * max(1, abs(p))
        if size > MAX_SIZE:
            raise self._error(_TOO_MANY_DIGITS, tok.pos)
        negative = self._is_negative(base)
        if negative and q % 2 == 0:
            raise self._error("not a real number: even root of a negative number", tok.pos)
        try:
            approx = magnitude ** (p / q)
        except (OverflowError, ZeroDivisionError):
            approx = math.inf
        if negative:
            sign = -1 if p % 2 else 1
            expr = sign * (-base.expr) ** e  # real odd root: (-8)^(1/3) = -2
            approx = sign * approx
        else:
            expr = base.expr ** e
        return self._check(tok, expr, approx, size)

    def _apply(self, tok: _Token, argument: _Node, name: str | None = None) -> _Node:
        name = name or tok.name
        a = argument.expr
        if name == "sqrt":
            if self._is_negative(argument):
                raise self._error("not a real number: square root of a negative number",
                                  tok.pos)
            expr = sympy.sqrt(a)
            approx = math.sqrt(max(argument.approx, 0.0))
        elif name == "sin":
            expr, approx = sympy.sin(a), math.sin(argument.approx)
        elif name == "cos":
            expr, approx = sympy.cos(a), math.cos(argument.approx)
        else:
            expr, approx = sympy.tan(a), math.tan(argument.approx)
            if expr.has(sympy.zoo, sympy.nan):
                raise self._error("tan is undefined here: its argument is an odd multiple "
                                  "of π/2", tok.pos)
        return self._check(tok, expr, approx, argument.size + 1)


def _parse(text: str, where: str) -> tuple[sympy.Expr, float]:
    if not isinstance(text, str):
        raise InputError(f"expected an expression string, got {_describe(text)}", where)
    try:
        if len(text) > MAX_LENGTH:
            raise _fail(f"expression too long: {len(text)} characters (at most {MAX_LENGTH})",
                        text, None)
        node = _Parser(text).parse()
        expr = node.expr
        value = expr.evalf(30)
        if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            raise _fail("not a finite number", text, None)
        re, im = value.as_real_imag()
        if not (re.is_number and im.is_number):
            raise _fail("not a number", text, None)
        if abs(im) > 1e-25 * (1 + abs(re)):
            raise _fail("not a real number", text, None)
        x = float(re)
        if not math.isfinite(x) or abs(x) > MAX_MAGNITUDE:
            raise _fail("value too large (more than 1e100 in magnitude)", text, None)
        return expr, x
    except ExpressionError as exc:
        if where and not exc.where:
            raise ExpressionError(exc.reason, text=exc.text, position=exc.position,
                                  where=where) from None
        raise


def parse_expression(text: str, where: str = "") -> sympy.Expr:
    """Parse an exact expression such as ``"(4-sqrt(3))/4"`` into a sympy number.

    Decimals stay exact (``"0.1"`` → ``1/10``). Raises
    :class:`~kinematics.errors.ExpressionError` (carrying ``where``, e.g.
    ``"velocities[0][1]"``, and the 0-based position of the fault) on anything outside the
    grammar of this module, on a non-real or non-finite value, and on absurd magnitudes.
    """
    return _parse(text, where)[0]


# ============================================================================ values


def _describe(value: Any) -> str:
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
        expr, x = _parse(value, where)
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
    raise InputError(f"expected a number or an expression string, got {_describe(value)}",
                     where)


def parse_vectors(rows: Any, name: str) -> tuple[np.ndarray, list[list[sympy.Expr]] | None]:
    """A list of ``[x, y, z]`` rows → ``(float array (n, 3), exact rows or None)``.

    The exact rows are ``None`` as soon as one entry has no exact form (a float). Errors
    name the entry, e.g. ``velocities[1][2]``.
    """
    if isinstance(rows, np.ndarray):
        rows = rows.tolist()
    if not isinstance(rows, (list, tuple)):
        raise InputError("expected a list of [x, y, z] triples", name)
    values = np.empty((len(rows), 3), dtype=float)
    exact: list[list[sympy.Expr]] = []
    all_exact = True
    for i, row in enumerate(rows):
        where = f"{name}[{i}]"
        if isinstance(row, np.ndarray):
            row = row.tolist()
        if not isinstance(row, (list, tuple)):
            raise InputError(f"expected [x, y, z] (a list of 3 components), got "
                             f"{_describe(row) if not isinstance(row, str) else 'a string'}",
                             where)
        if len(row) != 3:
            raise InputError(f"expected 3 components, got {len(row)}", where)
        exact_row: list[sympy.Expr] = []
        for j, entry in enumerate(row):
            x, e = parse_value(entry, f"{where}[{j}]")
            values[i, j] = x
            if e is None:
                all_exact = False
            else:
                exact_row.append(e)
        exact.append(exact_row)
    return values, (exact if all_exact else None)


def is_exact(expr: Any) -> bool:
    """True for an exact real number: an ``int`` or a sympy number without floats."""
    if isinstance(expr, (bool, np.bool_)):
        return False
    if isinstance(expr, numbers.Integral):
        return True
    if not isinstance(expr, sympy.Expr):
        return False
    if not expr.is_number or expr.has(sympy.Float):
        return False
    return not expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo, sympy.I)


def expression_cost(expr: sympy.Expr, limit: int = 10_000) -> int:
    """A rough cost of simplifying ``expr``: its node count, plus ``|n|·size(b)`` for every
    power ``b^n`` of a sum (which expansion would multiply out). Stops counting at ``limit``.
    """
    total = 0
    for node in sympy.preorder_traversal(expr):
        total += 1
        if node.is_Pow and node.exp.is_Integer and node.base.is_Add:
            total += abs(int(node.exp)) * sum(1 for _ in sympy.preorder_traversal(node.base))
        if total > limit:
            break
    return total


# ============================================================================ radicals

MAX_RADICALS = 6
"""Most independent square roots :func:`radical_form` works with (2^6 basis terms)."""
_HALF = sympy.Rational(1, 2)


class _Outside(Exception):
    """The expression is not a rational combination of square roots of integers."""


def _is_surd(e: sympy.Expr) -> bool:
    """``√n`` for a positive integer ``n`` (sympy keeps ``n`` square-free when it can)."""
    return bool(e.is_Pow and e.exp == _HALF and e.base.is_Integer and e.base > 0)


def _surds(e: sympy.Expr) -> dict[int, sympy.Expr]:
    return {int(a.base): a for a in e.atoms(sympy.Pow) if _is_surd(a)}


def _coprime_base(values: Iterable[int]) -> list[int]:
    """Pairwise-coprime integers > 1 whose products give every value (gcd splitting; no
    factoring, so it stays fast for large radicands)."""
    base = {n for n in values if n > 1}
    while True:
        pair = next(((a, b) for a in base for b in base if a < b and math.gcd(a, b) > 1),
                    None)
        if pair is None:
            return sorted(base)
        a, b = pair
        g = math.gcd(a, b)
        base = (base - {a, b}) | {x for x in (g, a // g, b // g) if x > 1}


def _inverse(d: sympy.Expr, check: Callable[[], None]) -> sympy.Expr:
    """``1/d`` for ``d`` in expanded radical form, with a rational denominator.

    Multiplies by conjugates (``√n → −√n`` for the radicands sharing a factor) until the
    denominator is rational. Whatever the conjugates, ``1/d = Πc / (d·Πc)`` holds; the loop
    only has to reach a rational ``d·Πc``, which it checks.
    """
    conjugates = sympy.Integer(1)
    for _ in range(MAX_RADICALS + 1):
        if d.is_Rational:
            if d == 0:
                raise ZeroDivisionError("division by zero")
            return sympy.expand(conjugates / d)
        surds = _surds(d)
        base = _coprime_base(surds)
        if not base or len(base) > MAX_RADICALS:
            raise _Outside
        flip = {atom: -atom for n, atom in surds.items() if n % base[0] == 0}
        c = d.xreplace(flip)
        conjugates = sympy.expand(conjugates * c)
        d = sympy.expand(d * c)
        check()
    raise _Outside


def radical_form(expr: sympy.Expr, check: Callable[[], None] | None = None
                 ) -> sympy.Expr | None:
    """Canonical form of a rational combination of square roots of integers.

    ``(12 − √3)/18 → 2/3 − √3/18``, ``1/(1 + √2) → −1 + √2``: sums, products, integer
    powers and quotients are multiplied out and every denominator is made rational, so two
    such numbers are equal exactly when their forms are (``radical_form(a − b) == 0``) —
    given square-free radicands, which sympy ensures unless a radicand has a square factor
    above 2^15 (then a zero may fail to show as ``0``; it is never shown wrongly).
    Returns ``None`` when ``expr`` involves anything else (π, sin, cube roots, nested
    roots) or more than :data:`MAX_RADICALS` independent roots. ``check`` is called between
    steps (it may raise to abandon the computation).
    """
    tick = check or (lambda: None)

    def walk(e: sympy.Expr) -> sympy.Expr:
        if e.is_Rational or _is_surd(e):
            return e
        if e.is_Add:
            return sympy.Add(*(walk(a) for a in e.args))
        if e.is_Mul:
            out: sympy.Expr = sympy.Integer(1)
            for a in e.args:
                out = sympy.expand(out * walk(a))
                tick()
            return out
        if e.is_Pow and e.exp.is_Integer:
            base = walk(e.base)
            n = int(e.exp)
            if n < 0:
                base, n = _inverse(base, tick), -n
            return sympy.expand(base ** n)
        raise _Outside

    if not isinstance(expr, sympy.Expr):
        return None
    try:
        form = walk(expr)
    except _Outside:
        return None
    return form if len(_coprime_base(_surds(form))) <= MAX_RADICALS else None


# ============================================================================ display

MAX_DISPLAY_COST = 400
"""Expressions costlier than this (see :func:`expression_cost`) are shown as floats."""
SIMPLIFY_BUDGET = 0.5
"""Seconds a simplification for display may take before its result is abandoned (a sympy
call cannot be interrupted without threads or signals, so :func:`expression_cost` screens
expressions first; this is the safety net). A vector's common-factor search stops after
:data:`FACTOR_SEARCH_BUDGET` seconds."""
FACTOR_SEARCH_BUDGET = 1.0

_UNIT_FRACTIONS = {2: "½", 3: "⅓", 4: "¼", 5: "⅕", 6: "⅙", 8: "⅛", 10: "⅒"}
_SUPERSCRIPTS = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
_SIMPLIFY_ERRORS = (TypeError, ValueError, ArithmeticError, AttributeError, RecursionError,
                    sympy.PolynomialError)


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


def _display_form(expr: Any) -> sympy.Expr | None:
    """``expr`` simplified for display, or ``None`` when it is inexact, huge or slow."""
    if isinstance(expr, numbers.Integral) and not isinstance(expr, (bool, np.bool_)):
        return sympy.Integer(int(expr))
    if not is_exact(expr):
        return None
    if expr.is_Rational:
        return expr
    if expression_cost(expr) > MAX_DISPLAY_COST:
        return None
    start = time.perf_counter()
    try:
        form = radical_form(expr)
        if form is None:
            form = sympy.expand(sympy.radsimp(sympy.sqrtdenest(expr)))
    except _SIMPLIFY_ERRORS:
        return None
    if time.perf_counter() - start > SIMPLIFY_BUDGET:
        return None
    if expression_cost(form) > MAX_DISPLAY_COST or not is_exact(form):
        return None
    return form


def _float_value(expr: Any) -> float:
    try:
        if isinstance(expr, sympy.Expr):
            return _float_of(expr)
        return float(expr)
    except (TypeError, ValueError, OverflowError):
        return math.nan


# ---------------------------------------------------------------------- layout tree
# A display tree is a tuple (kind, ...):
#   ("num", n) n ≥ 0 int  | ("sym", text) | ("float", x) | ("neg", node)
#   ("sum", [(negative, node), ...]) | ("prod", [node, ...]) | ("frac", num, den)
#   ("sqrt", node) | ("root", node, k) | ("pow", base, exponent) | ("func", name, node)
Tree = tuple


def _tree(e: sympy.Expr) -> Tree:
    if e.is_Rational:
        n = abs(e)
        node: Tree = ("num", int(n.p)) if n.q == 1 else ("frac", ("num", int(n.p)),
                                                          ("num", int(n.q)))
        return ("neg", node) if e < 0 else node
    if e.is_Float:
        return ("float", float(e))
    if e is sympy.pi:
        return ("sym", "π")
    if e is sympy.E:
        return ("sym", "e")
    if e.is_Add:
        return _sum_tree(e)
    if e.is_Mul or e.is_Pow:
        return _mul_tree(e)
    if isinstance(e, sympy.Function) and len(e.args) == 1:
        return ("func", type(e).__name__.lower(), _tree(e.args[0]))
    return ("float", _float_value(e))


def _factor_tree(f: sympy.Expr) -> Tree:
    """A factor with a positive exponent."""
    if f.is_Pow and f.exp.is_Rational and not f.exp.is_Integer:
        p, q = int(f.exp.p), int(f.exp.q)
        if p == 1 and q == 2:
            return ("sqrt", _tree(f.base))
        if p == 1 and q in (3, 4):
            return ("root", _tree(f.base), q)
    if f.is_Pow:
        return ("pow", _tree(f.base), _tree(f.exp))
    return _tree(f)


def _mul_tree(e: sympy.Expr) -> Tree:
    coeff, rest = e.as_coeff_Mul()
    numer: list[sympy.Expr] = []
    denom: list[sympy.Expr] = []
    for f in sympy.Mul.make_args(rest):
        if f == 1:
            continue
        if f.is_Pow and f.exp.is_Rational and f.exp < 0:
            denom.append(sympy.Pow(f.base, -f.exp))
        else:
            numer.append(f)
    coeff = sympy.Rational(coeff)
    negative = coeff < 0
    c = abs(coeff)
    numer.sort(key=sympy.default_sort_key)
    denom.sort(key=sympy.default_sort_key)
    num_nodes: list[Tree] = [("num", int(c.p))] if (c.p != 1 or not numer) else []
    num_nodes += [_factor_tree(f) for f in numer]
    den_nodes: list[Tree] = [("num", int(c.q))] if c.q != 1 else []
    den_nodes += [_factor_tree(f) for f in denom]
    node = num_nodes[0] if len(num_nodes) == 1 else ("prod", num_nodes)
    if den_nodes:
        node = ("frac", node, den_nodes[0] if len(den_nodes) == 1 else ("prod", den_nodes))
    return ("neg", node) if negative else node


def _term_order(rest: sympy.Expr) -> tuple:
    """Order of the terms of a sum: square roots by radicand (√2, √3, √10), then the rest."""
    if _is_surd(rest):
        return (0, int(rest.base), ())
    return (1, 0, sympy.default_sort_key(rest))


def _sum_tree(e: sympy.Expr) -> Tree:
    """``a + b√2 + ...`` over a common denominator: ``(12 − √3)/18``, ``−(8√3 + 3√6)/24``."""
    terms = [t.as_coeff_Mul() for t in sympy.Add.make_args(e)]
    if any(sympy.fraction(rest)[1] != 1 for _, rest in terms):
        num, den = sympy.fraction(sympy.together(e))
        if den != 1:
            return ("frac", _tree(num), _tree(den))
    coeffs = [sympy.Rational(c) for c, _ in terms]
    lcm = math.lcm(*(int(c.q) for c in coeffs))
    ints = [int(c * lcm) for c in coeffs]  # their gcd is coprime to lcm: already reduced
    negative = all(k < 0 for k in ints)
    if negative:
        ints = [-k for k in ints]
    # the book's order: the rational term first, then the radicals by radicand; without a
    # rational term, positive terms first ("√6 − √2" rather than "−√2 + √6")
    has_constant = any(rest == 1 for _, rest in terms)
    items = sorted(zip(ints, (rest for _, rest in terms), strict=True),
                   key=lambda kr: (kr[1] != 1, not has_constant and kr[0] < 0,
                                   _term_order(kr[1])))
    parts: list[tuple[bool, Tree]] = []
    for k, rest in items:
        parts.append((k < 0, _mul_tree(sympy.Mul(abs(k), rest))))
    node: Tree = ("sum", parts)
    if lcm > 1:
        node = ("frac", node, ("num", lcm))
    return ("neg", node) if negative else node


# ---------------------------------------------------------------------- text emitter


def _t(node: Tree) -> str:
    kind = node[0]
    if kind == "num":
        return str(node[1])
    if kind == "sym":
        return node[1]
    if kind == "float":
        return format_float(node[1], 6)
    if kind == "neg":
        child = node[1]
        inner = _t(child)
        return MINUS + (f"({inner})" if child[0] in ("sum", "neg") else inner)
    if kind == "sum":
        out = ""
        for index, (negative, term) in enumerate(node[1]):
            text = _t(term)
            if index == 0:
                out = (MINUS + text) if negative else text
            else:
                out += f" {MINUS} {text}" if negative else f" + {text}"
        return out
    if kind == "prod":
        out = ""
        previous: Tree | None = None
        for factor in node[1]:
            text = _t(factor)
            if factor[0] in ("sum", "neg", "frac"):
                text = f"({text})"
            if previous is not None:
                joined = previous[0] == "num" and not text[0].isdigit()
                out += "" if joined else "·"
            out += text
            previous = factor
        return out
    if kind == "frac":
        num, den = node[1], node[2]
        a, b = _t(num), _t(den)
        if num[0] in ("sum", "neg"):
            a = f"({a})"
        if den[0] not in ("num", "sym", "sqrt", "root", "func"):
            b = f"({b})"
        return f"{a}/{b}"
    if kind == "sqrt":
        child = node[1]
        inner = _t(child)
        return "√" + (inner if child[0] in ("num", "sym") else f"({inner})")
    if kind == "root":
        child = node[1]
        inner = _t(child)
        sign = "∛" if node[2] == 3 else "∜"
        return sign + (inner if child[0] in ("num", "sym") else f"({inner})")
    if kind == "pow":
        base, exponent = node[1], node[2]
        b, x = _t(base), _t(exponent)
        if base[0] not in ("num", "sym", "func"):
            b = f"({b})"
        if exponent[0] != "num":
            x = f"({x})"
        return f"{b}^{x}"
    if kind == "func":
        return f"{node[1]}({_t(node[2])})"
    raise AssertionError(f"unknown display node {kind!r}")


def exact_text(expr: Any) -> str:
    """An exact number as the book writes it: ``√2/2``, ``−1/2``, ``(12 − √3)/18``, ``π/6``.

    Inexact, huge or slow-to-simplify values fall back to the float with 6 significant
    digits (:func:`format_float`).
    """
    form = _display_form(expr)
    if form is None:
        return format_float(_float_value(expr), 6)
    return _t(_tree(form))


# ---------------------------------------------------------------------- common factor


def _content(e: sympy.Expr) -> sympy.Rational:
    return sympy.Rational(e.as_content_primitive()[0])


def _rational_split(entries: list[sympy.Expr]) -> tuple[sympy.Expr, list[sympy.Expr]]:
    """Pull out ``gcd(numerators)/lcm(denominators)`` when some entry has a denominator."""
    nonzero = [e for e in entries if e != 0]
    if not nonzero:
        return sympy.Integer(1), entries
    contents = [_content(e) for e in nonzero]
    lcm = math.lcm(*(int(c.q) for c in contents))
    if lcm == 1:
        factor: sympy.Expr = sympy.Integer(1)
    else:
        factor = sympy.Rational(math.gcd(*(int(c.p) for c in contents)), lcm)
    if factor != 1 and all(e.could_extract_minus_sign() for e in nonzero):
        factor = -factor
    if factor == 1:
        return factor, entries
    return factor, [sympy.expand(e / factor) for e in entries]


def _layout_cost(factor: sympy.Expr, entries: list[sympy.Expr]) -> int:
    """Entries count twice: a factor written once is worth simpler entries."""
    return expression_cost(factor) + 2 * sum(expression_cost(e) for e in entries)


def _candidates(entries: list[sympy.Expr]) -> list[sympy.Expr]:
    """Irrational common-factor candidates: the primitive parts of the entries and their
    factors (``12 − √3``, ``√3``, ...), in entry order."""
    out: list[sympy.Expr] = []
    for e in entries:
        if e == 0:
            continue
        prim = e.as_content_primitive()[1]
        if prim.could_extract_minus_sign():
            prim = -prim
        _, rest = prim.as_coeff_Mul()
        options = [prim] if prim.is_Add else []
        options += [f for f in sympy.Mul.make_args(rest) if not f.is_Number]
        for f in options:
            if f.is_Number or f in out:
                continue
            out.append(f)
    return out


def _split_common(values: Sequence[Any]) -> tuple[sympy.Expr, list[sympy.Expr]] | None:
    """``values`` → ``(factor, entries)`` with ``factor·entries == values``, choosing the
    common factor (rational and/or irrational) that makes the layout simplest; ``None`` when
    some value has no (affordable) exact form."""
    forms = [_display_form(v) for v in values]
    if any(f is None for f in forms):
        return None
    entries: list[sympy.Expr] = [f for f in forms if f is not None]
    if all(e.is_Rational for e in entries):
        return _rational_split(entries)
    start = time.perf_counter()
    best = _rational_split(entries)
    best_key = (_layout_cost(*best), 0)
    for f in _candidates(entries):
        if time.perf_counter() - start > FACTOR_SEARCH_BUDGET:
            break
        quotients: list[sympy.Expr] = []
        for e in entries:
            q = _display_form(e / f) if e != 0 else sympy.Integer(0)
            if q is None or expression_cost(q) > expression_cost(e):
                break  # this factor does not simplify the entry
            quotients.append(q)
        if len(quotients) < len(entries):
            continue
        r, rest = _rational_split(quotients)
        key = (_layout_cost(f * r, rest), expression_cost(f))
        if key < best_key:
            best, best_key = (sympy.Mul(f, r), rest), key
    return best


def _prefix_text(factor: sympy.Expr) -> str:
    if factor == 1:
        return ""
    if factor == -1:
        return MINUS
    if factor.is_Rational and abs(factor.p) == 1 and int(factor.q) in _UNIT_FRACTIONS:
        return (MINUS if factor < 0 else "") + _UNIT_FRACTIONS[int(factor.q)]
    tree = _tree(factor)
    text = _t(tree)
    if tree[0] == "sum":
        text = f"({text})"
    return text + "·"


def vector_text(exprs: Iterable[Any]) -> str:
    """A vector as the book writes it, common factor in front: ``½(−1, √2, 0)``,
    ``(0, 0, 1)``, ``(12 − √3)/18·(√2, 1, 0)``.

    Unit fractions with a glyph (½ ⅓ ¼ ⅕ ⅙ ⅛ ⅒) are written before the parenthesis; any
    other factor is followed by ``·``. Inexact entries give floats (6 significant digits).
    """
    values = list(exprs)
    split = _split_common(values)
    if split is None:
        return "(" + ", ".join(format_float(_float_value(v), 6) for v in values) + ")"
    factor, entries = split
    return _prefix_text(factor) + "(" + ", ".join(_t(_tree(e)) for e in entries) + ")"


# ---------------------------------------------------------------------- MathML emitter


def _esc(text: str) -> str:
    return html.escape(text, quote=True)


def _mrow(*parts: str) -> str:
    return "<mrow>" + "".join(parts) + "</mrow>"


def _mo(text: str) -> str:
    return f"<mo>{_esc(text)}</mo>"


def _paren(content: str) -> str:
    return _mrow(_mo("("), content, _mo(")"))


def _mn_float(x: float) -> str:
    text = format_float(x, 6)
    if text.startswith(MINUS):
        return _mrow(_mo(MINUS), f"<mn>{_esc(text[1:])}</mn>")
    return f"<mn>{_esc(text)}</mn>"


def _m(node: Tree) -> str:
    kind = node[0]
    if kind == "num":
        return f"<mn>{_esc(str(node[1]))}</mn>"
    if kind == "sym":
        return f"<mi>{_esc(node[1])}</mi>"
    if kind == "float":
        return _mn_float(node[1])
    if kind == "neg":
        child = node[1]
        inner = _m(child)
        return _mrow(_mo(MINUS), _paren(inner) if child[0] in ("sum", "neg") else inner)
    if kind == "sum":
        parts: list[str] = []
        for index, (negative, term) in enumerate(node[1]):
            if negative:
                parts.append(_mo(MINUS))
            elif index > 0:
                parts.append(_mo("+"))
            parts.append(_m(term))
        return _mrow(*parts)
    if kind == "prod":
        parts = []
        for index, factor in enumerate(node[1]):
            text = _m(factor)
            if factor[0] in ("sum", "neg"):
                text = _paren(text)
            if index > 0:
                numeric = factor[0] in ("num", "float") or (
                    factor[0] == "pow" and factor[1][0] == "num")
                parts.append(_mo("·" if numeric else "\u2062"))
            parts.append(text)
        return _mrow(*parts)
    if kind == "frac":
        return f"<mfrac>{_mrow(_m(node[1]))}{_mrow(_m(node[2]))}</mfrac>"
    if kind == "sqrt":
        return f"<msqrt>{_m(node[1])}</msqrt>"
    if kind == "root":
        return f"<mroot>{_mrow(_m(node[1]))}<mn>{node[2]}</mn></mroot>"
    if kind == "pow":
        base = _m(node[1])
        if node[1][0] not in ("num", "sym", "func"):
            base = _paren(base)
        return f"<msup>{_mrow(base)}{_mrow(_m(node[2]))}</msup>"
    if kind == "func":
        return _mrow(f"<mi>{_esc(node[1])}</mi>", _mo("\u2061"), _paren(_m(node[2])))
    raise AssertionError(f"unknown display node {kind!r}")


def mathml(expr: Any) -> str:
    """Presentation MathML for one number (a fragment, without the ``<math>`` element)."""
    form = _display_form(expr)
    if form is None:
        return _mn_float(_float_value(expr))
    return _m(_tree(form))


def _prefix_mathml(factor: sympy.Expr) -> str:
    if factor == 1:
        return ""
    if factor == -1:
        return _mo(MINUS)
    tree = _tree(factor)
    text = _m(tree)
    if tree[0] == "sum":
        text = _paren(text)
    return text + _mo("\u2062")


def _mtable(rows: list[list[str]]) -> str:
    body = "".join("<mtr>" + "".join(f"<mtd>{cell}</mtd>" for cell in row) + "</mtr>"
                   for row in rows)
    return _mrow(_mo("["), f"<mtable>{body}</mtable>", _mo("]"))


def _mathml_grid(values: list[Any], shape: tuple[int, int]) -> str:
    n_rows, n_cols = shape
    split = _split_common(values)
    if split is None:
        cells = [_mn_float(_float_value(v)) for v in values]
        prefix = ""
    else:
        factor, entries = split
        cells = [_m(_tree(e)) for e in entries]
        prefix = _prefix_mathml(factor)
    rows = [cells[r * n_cols:(r + 1) * n_cols] for r in range(n_rows)]
    return _mrow(prefix, _mtable(rows)) if prefix else _mtable(rows)


def mathml_vector(exprs: Iterable[Any]) -> str:
    """Presentation MathML for a column vector, common factor in front (a fragment)."""
    values = list(exprs)
    return _mathml_grid(values, (len(values), 1))


def mathml_matrix(rows: Iterable[Iterable[Any]]) -> str:
    """Presentation MathML for a matrix (rows of numbers), common factor in front."""
    grid = [list(row) for row in rows]
    n_cols = len(grid[0]) if grid else 0
    if any(len(row) != n_cols for row in grid):
        raise InputError("expected rows of equal length")
    return _mathml_grid([x for row in grid for x in row], (len(grid), n_cols))
