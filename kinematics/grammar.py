"""The whitelisted grammar of exact expressions: tokenizer, parser and bounds.

Students type the book's values as short expressions — ``"sqrt(2)/4"``, ``"(4-sqrt(3))/4"``,
``"pi/6"``, ``"0.5"``. :func:`parse_text` turns such text into an exact sympy number; the
public entry points for input values and fields are in :mod:`kinematics.expressions`.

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

import math
from dataclasses import dataclass

import sympy

from kinematics.errors import ExpressionError
from kinematics.radicals import float_of

__all__ = ["MAX_DEPTH", "MAX_LENGTH", "MAX_MAGNITUDE", "parse_text"]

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


def _tiny_is_zero(expr: sympy.Expr) -> bool:
    """Whether ``expr``, whose float is below the zero tolerance, is exactly zero (``sin(pi)``,
    ``(1 + sqrt(2))^2 - 3 - 2*sqrt(2)``) rather than merely tiny (``sin(1e-99)``)."""
    return bool(expr.equals(0))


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
        value = float_of(expr)
        if not abs(value) < _ZERO_TOLERANCE:  # False for nan: the final check decides
            return False
        return _tiny_is_zero(expr)

    def _is_negative(self, node: _Node) -> bool:
        expr = node.expr
        if expr.is_Rational:
            return bool(expr < 0)
        value = float_of(expr)
        if abs(value) >= _ZERO_TOLERANCE or value != value:
            return value < 0
        # Too small for a float to tell its sign (−sin(1e-99)): ask sympy, whose evalf keeps
        # relative precision however small the value.
        return not _tiny_is_zero(expr) and bool(expr.evalf(30).is_negative)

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
        divisor = b.approx if b.approx != 0.0 else float_of(b.expr)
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
        magnitude = abs(base.approx) if base.approx != 0.0 else abs(float_of(base.expr))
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



def parse_text(text: str, where: str = "") -> tuple[sympy.Expr, float]:
    """``text`` (an expression of the grammar above) → its exact value and that value as a
    float. Raises :class:`~kinematics.errors.ExpressionError` carrying ``where`` (e.g.
    ``"velocities[0][1]"``) on anything outside the grammar, on a non-real or non-finite
    value and on absurd magnitudes."""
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
