"""The presets' worked solutions as HTML: matrices and vectors typeset as MathML.

The explanations are written in the book's plain notation — matrices as
``(1/3)[[0, −1, 1], [1, 0, −1], [−1, 1, 0]]``, vectors as ``(1/2, √3/2, 0)``, ``½(−1, √2, 0)``,
``(0, 2, 1)/3``, ``½ diag(1, 1, 0)`` —; :func:`typeset` finds those literals with a small
tokenizer (its own whitelist: numbers, single-letter names with their marks and indices,
``+ − · × /``, ``√``, parentheses, superscripts) and lays them out as MathML, with a common
factor in front (``(1/3)``, ``½``, ``((12 − √3)/18)``) or a divisor behind (``/3``, ``/√5``).
Everything else — the prose, and any parenthesis that is not a list of such entries, e.g.
"(Equivalently, the diagonal …)" — is HTML-escaped text. Nothing is evaluated: the MathML is
built from the tokens as written.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from scenes.results_html import MATH_FONTS, esc

__all__ = ["math_element", "typeset"]

MAX_ENTRY = 60
"""Longest entry of a vector or matrix literal, in characters."""

_GLYPHS = {"½": ("1", "2"), "⅓": ("1", "3"), "¼": ("1", "4"), "⅕": ("1", "5"), "⅙": ("1", "6"),
           "⅛": ("1", "8"), "⅒": ("1", "10")}
_MARKS = "\u0307\u0308\u0304\u0302"       # dot, double dot, bar, hat (combining)
_SUBS = "₀₁₂₃₄₅₆₇₈₉ᵢⱼₖ"
_SUB_PLAIN = str.maketrans("₀₁₂₃₄₅₆₇₈₉ᵢⱼₖ", "0123456789ijk")
_SUPS = "⁰¹²³⁴⁵⁶⁷⁸⁹⁻ᵀ"
_SUP_PLAIN = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻ᵀ", "0123456789−T")
_GREEK = "αβγδεζηθικλμνξοπρστυφχψωΩΔΣΦΨΓΘΛΠ"


def math_element(fragment: str, label: str, display: str = "inline") -> str:
    """A MathML fragment wrapped in ``<math>`` (with the math font stack: stretchy brackets
    need a math font), ``label`` (plain text) for screen readers."""
    return (f'<math display="{display}" aria-label="{esc(label)}" '
            f'style="font-family: {MATH_FONTS}">{fragment}</math>')


# ----------------------------------------------------------------------------- entries


@dataclass(frozen=True)
class _Tok:
    kind: str  # num, id, op, lp, rp, sqrt, slash, sup
    text: str


class _NotMath(Exception):
    """The text is not an entry of the notation."""


def _tokens(text: str) -> list[_Tok]:
    out: list[_Tok] = []
    k = 0
    while k < len(text):
        ch = text[k]
        if ch.isspace():
            k += 1
            continue
        if ch.isdigit() or (ch == "." and k + 1 < len(text) and text[k + 1].isdigit()):
            m = re.match(r"\d*\.?\d+", text[k:])
            assert m is not None
            out.append(_Tok("num", m.group()))
            k += len(m.group())
            continue
        if ch.isalpha() and (ch.isascii() or ch in _GREEK):
            j = k + 1
            while j < len(text) and text[j] in _MARKS:
                j += 1
            if j < len(text) and text[j].isalpha() and text[j] not in _SUBS:
                raise _NotMath  # a word, not a name
            name = text[k:j]
            while j < len(text) and text[j] in _SUBS:
                j += 1
            sub = text[k + len(name):j]
            out.append(_Tok("id", name + ("_" + sub.translate(_SUB_PLAIN) if sub else "")))
            k = j
            continue
        if ch in _SUPS:
            j = k
            while j < len(text) and text[j] in _SUPS:
                j += 1
            out.append(_Tok("sup", text[k:j].translate(_SUP_PLAIN)))
            k = j
            continue
        simple = {"+": "op", "−": "op", "-": "op", "·": "op", "×": "op", "(": "lp", ")": "rp",
                  "√": "sqrt", "/": "slash"}
        if ch in simple:
            out.append(_Tok(simple[ch], "−" if ch == "-" else ch))
            k += 1
            continue
        raise _NotMath
    return out


class _Entry:
    """Recursive descent over the tokens of one entry, building presentation MathML."""

    def __init__(self, tokens: list[_Tok]) -> None:
        self.t = tokens
        self.k = 0

    def peek(self) -> _Tok | None:
        return self.t[self.k] if self.k < len(self.t) else None

    def take(self) -> _Tok:
        tok = self.peek()
        if tok is None:
            raise _NotMath
        self.k += 1
        return tok

    def parse(self) -> str:
        out = self.expr()
        if self.peek() is not None:
            raise _NotMath
        return out

    def expr(self) -> str:
        parts = []
        tok = self.peek()
        if tok is not None and tok.kind == "op" and tok.text in "+−":
            parts.append(f"<mo>{self.take().text}</mo>")
        parts.append(self.term())
        while (tok := self.peek()) is not None and tok.kind == "op" and tok.text in "+−":
            parts.append(f"<mo>{self.take().text}</mo>")
            parts.append(self.term())
        return "<mrow>" + "".join(parts) + "</mrow>"

    def term(self) -> str:
        parts = [self.factor()]
        while (tok := self.peek()) is not None:
            if tok.kind == "op" and tok.text in "·×":
                parts.append(f"<mo>{self.take().text}</mo>")
                parts.append(self.factor())
            elif tok.kind in ("num", "id", "lp", "sqrt"):
                parts.append("<mo>&#x2062;</mo>")  # invisible times
                parts.append(self.factor())
            else:
                break
        return parts[0] if len(parts) == 1 else "<mrow>" + "".join(parts) + "</mrow>"

    def factor(self) -> str:
        base, bare = self.atom()
        while (tok := self.peek()) is not None and tok.kind == "slash":
            self.take()
            den, den_bare = self.atom()
            base = f"<mfrac><mrow>{bare}</mrow><mrow>{den_bare}</mrow></mfrac>"
            bare = base
        return base

    def atom(self) -> tuple[str, str]:
        """The atom's MathML, and the same without its outer parentheses (for a fraction)."""
        tok = self.take()
        if tok.kind == "num":
            out = f"<mn>{esc(tok.text)}</mn>"
            inner = out
        elif tok.kind == "id":
            name, _, sub = tok.text.partition("_")
            out = f"<mi>{esc(name)}</mi>"
            if sub:
                out = f"<msub>{out}<mn>{esc(sub)}</mn></msub>" if sub.isdigit() else \
                    f"<msub>{out}<mi>{esc(sub)}</mi></msub>"
            inner = out
        elif tok.kind == "sqrt":
            arg, arg_bare = self.atom()
            out = inner = f"<msqrt>{arg_bare}</msqrt>"
        elif tok.kind == "lp":
            inner = self.expr()
            if self.take().kind != "rp":
                raise _NotMath
            out = f"<mrow><mo>(</mo>{inner}<mo>)</mo></mrow>"
        else:
            raise _NotMath
        if (sup := self.peek()) is not None and sup.kind == "sup":
            self.take()
            power = sup.text
            mark = ('<mi mathvariant="normal">T</mi>' if power == "T"
                    else f"<mn>{esc(power)}</mn>")
            if power.startswith("−"):
                mark = f"<mrow><mo>−</mo><mn>{esc(power[1:])}</mn></mrow>"
            out = inner = f"<msup>{out}{mark}</msup>"
        return out, inner


def _entry(text: str) -> str:
    """One entry (``"√3 − 3√2"``) as MathML; :class:`_NotMath` if it is not one."""
    text = text.strip()
    if not text or len(text) > MAX_ENTRY:
        raise _NotMath
    return _Entry(_tokens(text)).parse()


# ----------------------------------------------------------------------------- literals


def _closings(text: str) -> dict[int, int]:
    """Each opening bracket's index → the index of the bracket closing it (one pass)."""
    out: dict[int, int] = {}
    stack: list[int] = []
    for k, ch in enumerate(text):
        if ch in "([":
            stack.append(k)
        elif ch in ")]" and stack:
            out[stack.pop()] = k
    return out


def _split(inner: str) -> list[str]:
    """Top-level comma-separated pieces."""
    pieces, depth, start = [], 0, 0
    for k, ch in enumerate(inner):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == "," and depth == 0:
            pieces.append(inner[start:k])
            start = k + 1
    pieces.append(inner[start:])
    return pieces


def _row(entries: list[str]) -> str:
    return "<mrow><mo>(</mo>" + "<mo>,</mo>".join(entries) + "<mo>)</mo></mrow>"


def _table(rows: list[list[str]]) -> str:
    body = "".join("<mtr>" + "".join(f"<mtd>{e}</mtd>" for e in row) + "</mtr>" for row in rows)
    return f"<mrow><mo>[</mo><mtable>{body}</mtable><mo>]</mo></mrow>"


def _matrix(text: str, start: int, end: int) -> tuple[str, int] | None:
    """A ``[[…], …]`` literal from ``start`` to ``end`` (its closing bracket): (MathML, the
    index after it) or None."""
    rows = []
    for piece in _split(text[start + 1:end]):
        piece = piece.strip()
        if not (piece.startswith("[") and piece.endswith("]")):
            return None
        try:
            rows.append([_entry(e) for e in _split(piece[1:-1])])
        except _NotMath:
            return None
    if not rows or len({len(r) for r in rows}) != 1:
        return None
    return _table(rows), end + 1


def _vector(text: str, start: int, end: int) -> tuple[str, int] | None:
    """A ``(a, b, …)`` literal of at least two entries from ``start`` to ``end``: (MathML, the
    index after it) or None."""
    pieces = _split(text[start + 1:end])
    if len(pieces) < 2:
        return None
    try:
        entries = [_entry(e) for e in pieces]
    except _NotMath:
        return None
    if text[max(0, start - 4):start] == "diag":
        n = len(entries)
        return _table([[entries[i] if i == j else "<mn>0</mn>" for j in range(n)]
                       for i in range(n)]), end + 1
    return _row(entries), end + 1


_PREFIX = re.compile(r"(\((?:[^()]|\([^()]*\))*\)|[½⅓¼⅕⅙⅛⅒]|\d+(?:/\d+)?)(\s?)$")
_SUFFIX = re.compile(r"/(√\d+|\d+)")


def _prefix(before: str) -> tuple[str, int] | None:
    """A common factor written just before a literal: (MathML, its length) or None."""
    m = _PREFIX.search(before)
    if m is None:
        return None
    factor, space = m.group(1), m.group(2)
    if space and factor not in _GLYPHS:
        return None  # only "½ diag(…)" takes a space
    if factor in _GLYPHS:
        num, den = _GLYPHS[factor]
        ml = f"<mfrac><mn>{num}</mn><mn>{den}</mn></mfrac>"
    else:
        if len(before) > len(m.group()) and (before[-len(m.group()) - 1].isalnum()
                                             or before[-len(m.group()) - 1] in _SUBS + _SUPS):
            return None  # part of a name: "J⁻¹(…)", "Q(…)", "x2(…)"
        try:
            ml = _entry(factor[1:-1] if factor.startswith("(") else factor)
        except _NotMath:
            return None
    return ml, len(m.group())


def typeset(text: str) -> str:
    """``text`` as HTML: its matrix and vector literals as inline MathML, the rest escaped."""
    out: list[str] = []
    closing = _closings(text)
    plain = 0  # start of the text not yet emitted
    k = 0
    while k < len(text):
        ch = text[k]
        found = None
        if k in closing and ch == "[" and text.startswith("[[", k):
            found = _matrix(text, k, closing[k])
        elif k in closing and ch == "(":
            found = _vector(text, k, closing[k])
        if found is None:
            k += 1
            continue
        ml, end = found
        start = k
        if text[max(0, k - 4):k] == "diag":
            start = k - 4
        prefix = _prefix(text[plain:start])
        if prefix is not None:
            factor_ml, length = prefix
            start -= length
            ml = f"<mrow>{factor_ml}<mo>&#x2062;</mo>{ml}</mrow>"
        m = _SUFFIX.match(text, end)
        if m is not None:
            try:
                ml = f"<mrow>{ml}<mo>/</mo>{_entry(m.group(1))}</mrow>"
                end = m.end()
            except _NotMath:
                pass
        out.append(esc(text[plain:start]))
        out.append(math_element(ml, text[start:end]))
        plain = k = end
    out.append(esc(text[plain:]))
    return "".join(out)
