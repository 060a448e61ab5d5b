"""Algebra of exact numbers: what is exact, the canonical form of sums of square roots, the
simplest form to show, and the common factor of a vector.

The exact values come from :mod:`kinematics.expressions` (what students type) and
:mod:`kinematics.symbolic` (the chapter's formulas in closed form); :mod:`kinematics.display`
prints what this module simplifies. Every simplification is screened by
:func:`expression_cost` and bounded in time, so a hostile input falls back to floats instead of
hanging.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
import sympy

__all__ = [
    "FACTOR_SEARCH_BUDGET",
    "MAX_DISPLAY_COST",
    "MAX_RADICALS",
    "SIMPLIFY_BUDGET",
    "display_form",
    "expression_cost",
    "float_of",
    "is_exact",
    "is_surd",
    "radical_form",
    "split_common_factor",
]

MAX_RADICALS = 6
"""Most independent square roots :func:`radical_form` works with (2^6 basis terms)."""
MAX_DISPLAY_COST = 400
"""Expressions costlier than this (see :func:`expression_cost`) are shown as floats."""
SIMPLIFY_BUDGET = 0.5
"""Seconds a simplification for display may take before its result is abandoned (a sympy
call cannot be interrupted without threads or signals, so :func:`expression_cost` screens
expressions first; this is the safety net). A vector's common-factor search stops after
:data:`FACTOR_SEARCH_BUDGET` seconds."""
FACTOR_SEARCH_BUDGET = 1.0

_HALF = sympy.Rational(1, 2)
_SIMPLIFY_ERRORS = (TypeError, ValueError, ArithmeticError, AttributeError, RecursionError,
                    sympy.PolynomialError)


# ============================================================================ exact numbers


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



def float_of(value: Any) -> float:
    """``value`` (a sympy number or a Python/numpy number) as a float: the real part, via
    30-digit evaluation for sympy; ``nan`` when it has no value (never raises)."""
    try:
        if isinstance(value, sympy.Basic):
            re, _ = value.evalf(30).as_real_imag()
            return float(re)
        return float(value)
    except (TypeError, ValueError, OverflowError, ArithmeticError, AttributeError):
        return math.nan


# ============================================================================ radicals


class _Outside(Exception):
    """The expression is not a rational combination of square roots of integers."""


def is_surd(e: sympy.Expr) -> bool:
    """``√n`` for a positive integer ``n`` (sympy keeps ``n`` square-free when it can)."""
    return bool(e.is_Pow and e.exp == _HALF and e.base.is_Integer and e.base > 0)


def _surds(e: sympy.Expr) -> dict[int, sympy.Expr]:
    return {int(a.base): a for a in e.atoms(sympy.Pow) if is_surd(a)}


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
        if e.is_Rational or is_surd(e):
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


# ============================================================================ display form


def display_form(expr: Any) -> sympy.Expr | None:
    """``expr`` simplified for display — :func:`radical_form` when it applies, else sympy's
    ``radsimp(sqrtdenest(·))`` expanded — or ``None`` when it is inexact, huge or slow."""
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


# ============================================================================ common factor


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


def split_common_factor(values: Sequence[Any], rational: bool = False
                        ) -> tuple[sympy.Expr, list[sympy.Expr]] | None:
    """``values`` → ``(factor, entries)`` with ``factor·entries == values``, choosing the
    common factor (rational and/or irrational) that makes the layout simplest — a rational one
    only when ``rational``, as the book lays out its matrices, ``(1/12)[[√3 − 3√2, …]]`` —;
    ``None`` when some value has no (affordable) exact form."""
    if any(type(v) is float for v in values):
        return None  # a float has no exact form (display_form would say so, slower)
    forms = [display_form(v) for v in values]
    if any(f is None for f in forms):
        return None
    entries: list[sympy.Expr] = [f for f in forms if f is not None]
    if rational or all(e.is_Rational for e in entries):
        return _rational_split(entries)
    start = time.perf_counter()
    best = _rational_split(entries)
    best_key = (_layout_cost(*best), 0)
    for f in _candidates(entries):
        if time.perf_counter() - start > FACTOR_SEARCH_BUDGET:
            break
        quotients: list[sympy.Expr] = []
        for e in entries:
            q = display_form(e / f) if e != 0 else sympy.Integer(0)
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

