"""The whitelisted grammar of exact expressions: tokenizer, parser and bounds.

Students type the book's values as short expressions — ``"sqrt(2)/4"``, ``"(4-sqrt(3))/4"``,
``"pi/6"``, ``"0.5"``. The public entry points for input values and fields are in
:mod:`kinematics.expressions` (exact, sympy) and :mod:`kinematics.grammar_float` (floats and
the canonical text, for a server that must answer a keystroke without sympy).

Safety: user text is **never** executed or handed to sympy's string parser (no ``eval``,
``exec``, ``sympify``, ``parse_expr``). A hand-written tokenizer and precedence-climbing
parser accept exactly this grammar::

    expr    := term (('+' | '-') term)*
    term    := factor (('*' | '/') factor)*          # no implicit multiplication
    factor  := ('+' | '-') factor | power            # -2^2 = -(2^2) = -4
    power   := primary (('^' | '**') factor)?        # right-associative: 2^3^2 = 2^9
    primary := number | 'pi' | 'π' | func '(' expr ')' | '(' expr ')' | '√' primary
    func    := 'sqrt' | 'sin' | 'cos' | 'tan'
    number  := 12 | 0.5 | .5 | 1e-3 | 2.5E+2          # decimals become exact rationals

Also accepted, because students paste from the book: ``−`` (U+2212) for minus, ``×``, ``·``,
``⋅`` for times, ``÷`` for divide. Names are case-insensitive (``Pi``, ``SQRT``).

Absurd values are refused before they are built: the text is at most :data:`MAX_LENGTH`
characters and :data:`MAX_DEPTH` levels deep; an exponent must be a rational ``p/q`` with
``|p| ≤ 64`` and ``q ≤ 12``; every intermediate value must stay within ``1e100`` in magnitude
(estimated with logarithms before a power is built); and a size budget (roughly the number of
bits of the exact numbers) stops towers such as ``((1.0001^64)^64)^64``. Everything refused
raises :class:`~kinematics.errors.ExpressionError` with the 0-based position of the offending
character (or ``None`` when the whole text is at fault).

:class:`Parser` holds the grammar and every rule and message; what a node *is* belongs to its
subclasses: :class:`kinematics.grammar_exact.ExactParser` builds sympy numbers, and
:class:`kinematics.grammar_float.FloatParser` computes floats with error bounds (and says
when it cannot decide what the exact parser would). Both give the same
:attr:`Parser.canonical` text: the tokens without spaces, in one spelling (``"√2/3"`` and
``"sqrt( 2 ) / 3"`` → ``"√2/3"`` and ``"sqrt(2)/3"``; ``"2**3"`` → ``"2^3"``), which parses to
the same value. This module imports no sympy.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from fractions import Fraction
from typing import Generic, Protocol, TypeVar

from kinematics.errors import ExpressionError

__all__ = ["MAX_DEPTH", "MAX_LENGTH", "MAX_MAGNITUDE", "MAX_VECTOR_LENGTH", "Parser"]

MAX_LENGTH = 200
"""Longest accepted expression text, in characters."""
MAX_VECTOR_LENGTH = 4 * MAX_LENGTH
"""Longest accepted vector field, in characters: three components of at most
:data:`MAX_LENGTH` each, with room for brackets, commas and spaces."""
MAX_DEPTH = 32
"""Deepest accepted nesting (parentheses, function calls, unary signs, exponents)."""
MAX_MAGNITUDE = 1e100
"""Largest accepted magnitude of the value and of every intermediate value."""
MAX_EXPONENT_NUMERATOR = 64
MAX_EXPONENT_DENOMINATOR = 12
MAX_SIZE = 4096
"""Budget for the size (≈ bits) of the exact numbers an expression may build."""
MAX_NUMBER_EXPONENT_DIGITS = 3

FUNCTIONS = ("sqrt", "sin", "cos", "tan")
CONSTANTS = ("pi",)
_ALLOWED = "sqrt, sin, cos, tan, pi"

TOO_MANY_DIGITS = ("exact value too large to handle: it would need more than about "
                   f"{int(MAX_SIZE * math.log10(2)) // 100 * 100} digits")
TOO_LARGE = "value too large (more than 1e100 in magnitude)"
RATIONAL_LIMIT = 10 ** 100
ZERO_TOLERANCE = 1e-40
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
class Token:
    kind: str  # "num", "name", "op", "end"
    text: str  # as typed
    pos: int
    op: str = ""  # canonical operator for kind "op": + - * / ^ ( ) √
    number: Fraction | None = None
    name: str = ""  # lower-case name for kind "name"

    def describe(self) -> str:
        if self.kind == "end":
            return "the end of the expression"
        if self.kind == "num":
            return f"the number {self.text!r}"
        if self.kind == "name":
            return f"the name {self.text!r}"
        return repr(self.text)

    @property
    def canonical(self) -> str:
        """The token in one spelling (what :attr:`Parser.canonical` joins)."""
        if self.kind == "num":
            return self.text.lower()
        return self.name if self.kind == "name" else self.op


def fail(message: str, text: str, position: int | None) -> ExpressionError:
    return ExpressionError(message, text=text, position=position)


def _scan_number(text: str, start: int) -> tuple[Token, int]:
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
        raise fail("malformed number '.': expected digits", text, start)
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
            raise fail(f"malformed number {text[start:j]!r}: expected digits after "
                       f"{text[i]!r}", text, j if j < n else n)
        if k - j > MAX_NUMBER_EXPONENT_DIGITS:
            raise fail(f"value too large: the exponent in {text[start:k]!r} has more than "
                       f"{MAX_NUMBER_EXPONENT_DIGITS} digits", text, start)
        exponent = sign * int(text[j:k])
        i = k
    if i < n and (text[i] == "." or text[i] in _DIGITS):
        raise fail(f"malformed number {text[start:i + 1]!r}: unexpected {text[i]!r}", text, i)
    mantissa = int(int_part + frac) if (int_part + frac) else 0
    shift = exponent - len(frac)
    value = Fraction(mantissa * 10 ** shift) if shift >= 0 else Fraction(mantissa, 10 ** -shift)
    return Token("num", text[start:i], start, number=value), i


def _next_token(text: str, i: int) -> tuple[Token, int]:
    """The token at or after index ``i`` (skipping whitespace), and the index after it.

    Tokens are scanned on demand, so the first fault reported is the leftmost one.
    """
    n = len(text)
    while i < n and text[i].isspace():
        i += 1
    if i >= n:
        return Token("end", "", n), n
    ch = text[i]
    if ch in _DIGITS or (ch == "." and i + 1 < n and text[i + 1] in _DIGITS):
        return _scan_number(text, i)
    if ch == ".":
        raise fail("malformed number '.': expected digits", text, i)
    if ch in _ASCII_LETTERS:
        j = i + 1
        while j < n and (text[j] in _ASCII_LETTERS or text[j] in _DIGITS):
            j += 1
        word = text[i:j]
        return Token("name", word, i, name=word.lower()), j
    if ch == "\u03c0":  # π
        return Token("name", ch, i, name="pi"), i + 1
    if ch == "*" and i + 1 < n and text[i + 1] == "*":
        return Token("op", "**", i, op="^"), i + 2
    if ch in _OPERATORS:
        return Token("op", ch, i, op=_OPERATORS[ch]), i + 1
    raise fail(f"unexpected character {ch!r}; expected a number, an operator "
               f"(+ - * / ^), a parenthesis or one of {_ALLOWED}", text, i)


# ============================================================================ parser


class Node(Protocol):
    """What the grammar's rules read of a parsed sub-expression (its subclasses add the
    value itself): a float estimate and a size estimate (≈ bits)."""

    @property
    def approx(self) -> float: ...

    @property
    def size(self) -> int: ...


N = TypeVar("N", bound=Node)


def bits(numerator: int, denominator: int) -> int:
    """Size of a rational: the bits of its numerator and denominator."""
    return int(numerator).bit_length() + int(denominator).bit_length()


def _short(n: int) -> str:
    """An integer for a message: in full up to 12 digits, else ``about 10^k``."""
    digits = len(str(abs(n)))
    return str(n) if digits <= 12 else f"{'-' if n < 0 else ''}about 10^{digits - 1}"


class Parser(ABC, Generic[N]):
    """Precedence-climbing parser of the grammar above, over nodes of type ``N``.

    The rules, the bounds and every message are here; a subclass says what a number, a sum, a
    power … is (:meth:`_number` … :meth:`_function`), answers the questions the bounds ask
    (:meth:`_is_zero`, :meth:`_is_negative`, :meth:`_exponent`, :meth:`_over`) and checks
    each new value (:meth:`_check`).
    """

    def __init__(self, text: str) -> None:
        self.text = text
        self._tokens: list[str] = []
        self.tok, self._end = _next_token(text, 0)
        self.previous: Token | None = None

    @property
    def canonical(self) -> str:
        """The tokens read so far, without spaces, in one spelling: the same value."""
        return "".join(self._tokens)

    # ------------------------------------------------------------------ what a node is
    @abstractmethod
    def _number(self, tok: Token, value: Fraction) -> N: ...

    @abstractmethod
    def _pi(self) -> N: ...

    @abstractmethod
    def _constant(self, value: int) -> N:
        """0 or 1 (a power of zero)."""

    @abstractmethod
    def _negate(self, a: N) -> N: ...

    @abstractmethod
    def _arith(self, op: str, a: N, b: N) -> N:
        """``a op b`` for op in ``+ - * /`` (b is not zero), size ``a.size + b.size``."""

    @abstractmethod
    def _power(self, base: N, p: int, q: int, negative: bool, approx: float, size: int) -> N:
        """``base^(p/q)``, the real root for a ``negative`` base and odd ``q``."""

    @abstractmethod
    def _function(self, name: str, a: N) -> N:
        """``sqrt``, ``sin``, ``cos`` or ``tan`` of ``a`` (sqrt: ``a`` is not negative)."""

    @abstractmethod
    def _tan_undefined(self, node: N) -> bool:
        """``node`` (a tangent) has no value: its argument is an odd multiple of π/2."""

    @abstractmethod
    def _check(self, tok: Token, node: N) -> N:
        """Refuse a non-finite, too large or too complex new value (:meth:`_bounds`)."""

    @abstractmethod
    def _is_zero(self, node: N) -> bool: ...

    @abstractmethod
    def _is_negative(self, node: N) -> bool: ...

    @abstractmethod
    def _exponent(self, node: N) -> tuple[int, int] | None:
        """``(p, q)`` when ``node`` is the rational ``p/q``, else None."""

    @abstractmethod
    def _magnitude(self, node: N) -> float:
        """``|node|`` as a float (for the bound on a power)."""

    def _over(self, x: float, limit: float, *nodes: N) -> bool:
        """``x > limit``, where ``x`` was estimated from ``nodes`` (a subclass that only
        estimates may refuse to decide when ``x`` is close to ``limit``)."""
        return x > limit

    def _size_over(self, size: int, *nodes: N) -> bool:
        """``size > MAX_SIZE`` for a size estimated from ``nodes``."""
        return size > MAX_SIZE

    def _bounds(self, tok: Token, node: N) -> N:
        """The bounds every new value must keep: size and magnitude."""
        if self._size_over(node.size, node):
            raise self._error(TOO_MANY_DIGITS, tok.pos)
        approx = node.approx
        if not math.isfinite(approx) or self._over(abs(approx), MAX_MAGNITUDE, node):
            raise self._error(TOO_LARGE, tok.pos)
        return node

    # ------------------------------------------------------------------ helpers
    def _advance(self) -> Token:
        tok = self.tok
        self.previous = tok
        self._tokens.append(tok.canonical)
        self.tok, self._end = _next_token(self.text, self._end)
        return tok

    def _error(self, message: str, position: int | None) -> ExpressionError:
        return fail(message, self.text, position)

    def _enter(self, tok: Token, depth: int) -> int:
        if depth + 1 > MAX_DEPTH:
            raise self._error(f"too deeply nested (more than {MAX_DEPTH} levels)", tok.pos)
        return depth + 1

    def _starts_operand(self, tok: Token) -> bool:
        return tok.kind in ("num", "name") or tok.op in ("(", "√")

    # ------------------------------------------------------------------ grammar
    def parse(self) -> N:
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

    def _expr(self, depth: int) -> N:
        node = self._term(depth)
        while self.tok.op in ("+", "-"):
            op = self._advance()
            rhs = self._term(depth)
            node = self._check(op, self._arith(op.op, node, rhs))
        return node

    def _term(self, depth: int) -> N:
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

    def _factor(self, depth: int) -> N:
        tok = self.tok
        if tok.op in ("+", "-"):
            self._advance()
            operand = self._factor(self._enter(tok, depth))
            return operand if tok.op == "+" else self._negate(operand)
        return self._power_rule(depth)

    def _power_rule(self, depth: int) -> N:
        base = self._primary(depth)
        tok = self.tok
        if tok.op != "^":
            return base
        self._advance()
        exponent = self._factor(self._enter(tok, depth))
        return self._raise(tok, base, exponent)

    def _primary(self, depth: int) -> N:
        tok = self.tok
        if tok.kind == "num":
            assert tok.number is not None
            node = self._check(tok, self._number(tok, tok.number))
            self._advance()
            return node
        if tok.kind == "name":
            if tok.name not in FUNCTIONS and tok.name not in CONSTANTS:
                raise self._error(f"unknown name {tok.text!r}; allowed: {_ALLOWED}", tok.pos)
            self._advance()
            if tok.name == "pi":
                return self._pi()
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

    def _close(self, opening: Token) -> None:
        tok = self.tok
        if tok.op == ")":
            self._advance()
            return
        if tok.kind == "end":
            raise self._error("missing ')': this '(' is never closed", opening.pos)
        raise self._error(f"expected ')' or an operator, found {tok.describe()}", tok.pos)

    # ------------------------------------------------------------------ operations
    def _multiply(self, tok: Token, a: N, b: N) -> N:
        if self._size_over(a.size + b.size, a, b):
            raise self._error(TOO_MANY_DIGITS, tok.pos)
        return self._check(tok, self._arith("*", a, b))

    def _divide(self, tok: Token, a: N, b: N) -> N:
        if self._is_zero(b):
            raise self._error("division by zero", tok.pos)
        if self._size_over(a.size + b.size, a, b):
            raise self._error(TOO_MANY_DIGITS, tok.pos)
        return self._check(tok, self._arith("/", a, b))

    def _raise(self, tok: Token, base: N, exponent: N) -> N:
        """``base ^ exponent`` — every bound is checked before the power is built."""
        ratio = self._exponent(exponent)
        if ratio is None:
            raise self._error("the exponent must be a rational number (like 2, -1 or 1/2)",
                              tok.pos)
        p, q = ratio
        if self._is_zero(base):
            if p < 0:
                raise self._error("division by zero (zero to a negative power)", tok.pos)
            return self._constant(1 if p == 0 else 0)
        magnitude = self._magnitude(base)
        if magnitude > 0.0 and math.isfinite(magnitude):
            try:
                r = p / q
            except OverflowError:  # p and q have hundreds of digits
                r = math.copysign(math.inf, p)
            log10 = math.log10(magnitude) * r  # nan (not refused here) for 1^huge
            if self._over(log10, math.log10(MAX_MAGNITUDE), base):
                raise self._error(f"value too large (about 10^{round(log10)}; at most 1e100)",
                                  tok.pos)
        if abs(p) > MAX_EXPONENT_NUMERATOR:
            raise self._error(f"exponent too large: {_short(p)} (at most "
                              f"{MAX_EXPONENT_NUMERATOR} in magnitude)", tok.pos)
        if q > MAX_EXPONENT_DENOMINATOR:
            raise self._error(f"root too deep: denominator {_short(q)} in the exponent (at "
                              f"most {MAX_EXPONENT_DENOMINATOR})", tok.pos)
        size = base.size * max(1, abs(p))
        if self._size_over(size, base):
            raise self._error(TOO_MANY_DIGITS, tok.pos)
        negative = self._is_negative(base)
        if negative and q % 2 == 0:
            raise self._error("not a real number: even root of a negative number", tok.pos)
        try:
            approx = magnitude ** (p / q)
        except (OverflowError, ZeroDivisionError):
            approx = math.inf
        if negative and p % 2:
            approx = -approx  # real odd root: (-8)^(1/3) = -2
        return self._check(tok, self._power(base, p, q, negative, approx, size))

    def _apply(self, tok: Token, argument: N, name: str | None = None) -> N:
        name = name or tok.name
        if name == "sqrt" and self._is_negative(argument):
            raise self._error("not a real number: square root of a negative number", tok.pos)
        node = self._function(name, argument)
        if name == "tan" and self._tan_undefined(node):
            raise self._error("tan is undefined here: its argument is an odd multiple "
                              "of π/2", tok.pos)
        return self._check(tok, node)


def check_length(text: str) -> None:
    """Refuse a text longer than :data:`MAX_LENGTH` before parsing it."""
    if len(text) > MAX_LENGTH:
        raise fail(f"expression too long: {len(text)} characters (at most {MAX_LENGTH})",
                   text, None)


def with_where(exc: ExpressionError, where: str) -> ExpressionError:
    """``exc`` naming the value ``where`` (unless it already names one)."""
    if where and not exc.where:
        return ExpressionError(exc.reason, text=exc.text, position=exc.position, where=where)
    return exc
