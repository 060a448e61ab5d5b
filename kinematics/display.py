"""Exact numbers shown the way the book writes them: unicode text and presentation MathML.

``√2/2``, ``(12 − √3)/18``, ``½(−1, √2, 0)``: :func:`exact_text` and :func:`vector_text` give
text, :func:`mathml`, :func:`mathml_vector` and :func:`mathml_matrix` give MathML fragments.
The simplification (and the common factor of a vector) is :mod:`kinematics.radicals`'s; this
module only lays the result out. Inexact, huge or slow-to-simplify values are shown as
floats (:func:`format_float`, 6 significant digits).
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable
from typing import Any

import sympy

from kinematics.decimals import MINUS, format_float
from kinematics.errors import InputError
from kinematics.radicals import display_form, float_of, is_surd, split_common_factor

__all__ = [
    "MINUS",
    "exact_text",
    "format_float",
    "mathml",
    "mathml_matrix",
    "mathml_row_vector",
    "mathml_vector",
    "matrix_text",
    "vector_text",
]

_UNIT_FRACTIONS = {2: "½", 3: "⅓", 4: "¼", 5: "⅕", 6: "⅙", 8: "⅛", 10: "⅒"}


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
    return ("float", float_of(e))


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
    if is_surd(rest):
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
    form = display_form(expr)
    if form is None:
        return format_float(float_of(expr), 6)
    return _t(_tree(form))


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


def vector_text(exprs: Iterable[Any], rational: bool = False) -> str:
    """A vector as the book writes it, common factor in front: ``½(−1, √2, 0)``,
    ``(0, 0, 1)``, ``(12 − √3)/18·(√2, 1, 0)``.

    Unit fractions with a glyph (½ ⅓ ¼ ⅕ ⅙ ⅛ ⅒) are written before the parenthesis; any
    other factor is followed by ``·``. Inexact entries give floats (6 significant digits).
    ``rational``: factor out a rational number only (see
    :func:`~kinematics.radicals.split_common_factor`).
    """
    values = list(exprs)
    split = split_common_factor(values, rational)
    if split is None:
        return "(" + ", ".join(format_float(float_of(v), 6) for v in values) + ")"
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
    form = display_form(expr)
    if form is None:
        return _mn_float(float_of(expr))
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


MARK_STYLE = "border: 2px solid #D55E00; padding: 0 0.2em"
"""How a marked matrix entry is drawn (an offending entry): a box, in Okabe–Ito vermillion,
besides the words that name the entry."""


def _mtable(rows: list[list[str]], marked: frozenset[tuple[int, int]] = frozenset()) -> str:
    def cell(r: int, c: int, content: str) -> str:
        if (r, c) in marked:
            return f'<mtd style="{MARK_STYLE}" data-marked="true">{content}</mtd>'
        return f"<mtd>{content}</mtd>"

    body = "".join("<mtr>" + "".join(cell(r, c, x) for c, x in enumerate(row)) + "</mtr>"
                   for r, row in enumerate(rows))
    return _mrow(_mo("["), f"<mtable>{body}</mtable>", _mo("]"))


def _cells(values: list[Any], rational: bool) -> tuple[list[str], str]:
    """The entries' MathML with their common factor taken out, and that factor's prefix
    ("" when there is none, or when a value is not exact: then decimals)."""
    split = split_common_factor(values, rational)
    if split is None:
        return [_mn_float(float_of(v)) for v in values], ""
    factor, entries = split
    return [_m(_tree(e)) for e in entries], _prefix_mathml(factor)


def _mathml_grid(values: list[Any], shape: tuple[int, int],
                 marked: frozenset[tuple[int, int]] = frozenset(), rational: bool = False) -> str:
    n_rows, n_cols = shape
    cells, prefix = _cells(values, rational)
    rows = [cells[r * n_cols:(r + 1) * n_cols] for r in range(n_rows)]
    table = _mtable(rows, marked)
    return _mrow(prefix, table) if prefix else table


def mathml_vector(exprs: Iterable[Any], rational: bool = False) -> str:
    """Presentation MathML for a column vector, common factor in front (a fragment; a
    rational factor only when ``rational``)."""
    values = list(exprs)
    return _mathml_grid(values, (len(values), 1), rational=rational)


def mathml_row_vector(exprs: Iterable[Any], rational: bool = False) -> str:
    """Presentation MathML for a vector written as a row, as :func:`vector_text` writes it
    (common factor in front): ½(−1, √2, 0) — the results panel's one orientation, the same
    as its decimals (a fragment; a rational factor only when ``rational``)."""
    cells, prefix = _cells(list(exprs), rational)
    row = _mrow(_mo("("), _mo(",").join(cells), _mo(")"))
    return _mrow(prefix, row) if prefix else row


def mathml_matrix(rows: Iterable[Iterable[Any]], marked: Iterable[tuple[int, int]] = (),
                  rational: bool = False) -> str:
    """Presentation MathML for a matrix (rows of numbers), common factor in front (a rational
    one only when ``rational``); the ``marked`` entries ((row, column), 0-based) are boxed
    (:data:`MARK_STYLE`)."""
    grid = [list(row) for row in rows]
    n_cols = len(grid[0]) if grid else 0
    if any(len(row) != n_cols for row in grid):
        raise InputError("expected rows of equal length")
    return _mathml_grid([x for row in grid for x in row], (len(grid), n_cols),
                        frozenset(marked), rational)


def matrix_text(rows: Iterable[Iterable[Any]], rational: bool = False) -> str:
    """A matrix as text, common factor in front (a rational one only when ``rational``), rows
    in brackets: ``⅓[[0, −1, 1], [1, 0, −1], [−1, 1, 0]]`` (floats: 6 significant digits)."""
    grid = [list(row) for row in rows]
    n_cols = len(grid[0]) if grid else 0
    if any(len(row) != n_cols for row in grid):
        raise InputError("expected rows of equal length")
    values = [x for row in grid for x in row]
    split = split_common_factor(values, rational)
    if split is None:
        cells = [format_float(float_of(v), 6) for v in values]
        prefix = ""
    else:
        factor, entries = split
        cells = [_t(_tree(e)) for e in entries]
        prefix = _prefix_text(factor)
    body = ", ".join("[" + ", ".join(cells[r * n_cols:(r + 1) * n_cols]) + "]"
                     for r in range(len(grid)))
    return f"{prefix}[{body}]"
