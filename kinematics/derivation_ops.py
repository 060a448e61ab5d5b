"""The arithmetic of :mod:`kinematics.derivation`, exact (sympy) or in floats (numpy), and
the shown forms of its values (text and MathML through :mod:`kinematics.display`).

Both backends hold matrices as 2-D objects indexed ``m[i, j]`` (vectors as 3×1 columns), so
that the derivation is written once. The exact one keeps every entry in the canonical form of
:func:`kinematics.symbolic` (sums of square roots multiplied out, zero as ``0``), checks a
time budget between steps (:class:`Timeout`), and tests zero exactly; the float one cleans
round-off (an entry below 1e-12 of its matrix's largest shows as 0).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import sympy

from kinematics.display import (
    exact_text,
    format_float,
    mathml,
    mathml_matrix,
    mathml_vector,
    matrix_text,
    vector_text,
)
from kinematics.radicals import display_form, float_of, split_common_factor
from kinematics.symbolic import _COMPUTE_ERRORS, _Clock, _is_negligible, _simp, _Timeout

__all__ = ["COMPUTE_ERRORS", "SYMBOLS", "ExactOps", "FloatOps", "Ops", "Quantity", "System",
           "Timeout"]

Timeout = _Timeout
COMPUTE_ERRORS = _COMPUTE_ERRORS
ROUND_OFF = 1e-12
"""Float display: an entry below this fraction of its matrix's largest is shown as 0."""


@dataclass(frozen=True)
class Quantity:
    """One value shown in a step: a matrix, a column vector or a number.

    ``key`` names it for the renderer (``"P_dot"``, ``"vect_P_dot"``; see
    :data:`kinematics.derivation.SYMBOLS`), ``symbol`` is its plain-text name (``"Ṗ"``),
    ``text`` and ``mathml`` its value (the MathML a fragment, without ``<math>``),
    ``values`` its entries as floats, row by row (a vector is a column of 3 rows), ``marked``
    the (row, column) entries that break the condition the step checks, ``equation`` the
    chapter's equation number (``"8.4"``).
    """

    key: str
    symbol: str
    text: str
    mathml: str
    values: tuple[tuple[float, ...], ...]
    marked: tuple[tuple[int, int], ...] = ()
    equation: str = ""


@dataclass(frozen=True)
class System:
    """A 3×3 linear system written row by row as the chapter does (``3ω₁ = 3``): the rows'
    common factor cleared (exact data only)."""

    unknown: str
    rows_text: tuple[str, ...]
    rows_mathml: tuple[str, ...]


_SUBSCRIPTS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
_UNKNOWN_MATHML = {
    "ω": "<mi>ω</mi>",
    "ω̇": '<mover accent="true"><mi>ω</mi><mo>˙</mo></mover>',
    "f": "<mi>f</mi>",
}


class Ops:
    """What both backends do; the derivation only uses these."""

    exact: bool

    def matrix(self, rows: Sequence[Sequence[Any]]) -> Any:
        raise NotImplementedError

    def simp(self, m: Any) -> Any:
        raise NotImplementedError

    def scalar(self, x: Any) -> Any:
        raise NotImplementedError

    def is_zero(self, x: Any, scale: Any) -> bool:
        raise NotImplementedError

    def to_float(self, x: Any) -> float:
        raise NotImplementedError

    def sqrt(self, x: Any) -> Any:
        raise NotImplementedError

    def entry_text(self, x: Any) -> str:
        raise NotImplementedError

    def entry_mathml(self, x: Any) -> str:
        raise NotImplementedError

    # ---- shared

    def eye(self) -> Any:
        return self.matrix([[1, 0, 0], [0, 1, 0], [0, 0, 1]])

    def trace(self, m: Any) -> Any:
        return self.scalar(sum((m[i, i] for i in range(m.shape[0])), start=0 * m[0, 0]))

    def centered(self, rows: Any) -> tuple[Any, Any]:
        """Rows ``x_i`` (n×3) → the mean ``x̄`` (3×1) and ``[x_1 − x̄ … x_n − x̄]`` (3×n)."""
        m = rows.T
        n = m.shape[1]
        mean = self.simp(self.matrix([[sum((m[r, k] for k in range(n)), start=0 * m[r, 0]) / n]
                                      for r in range(3)]))
        return mean, self.simp(self.matrix([[m[r, k] - mean[r, 0] for k in range(n)]
                                            for r in range(3)]))

    def vect(self, a: Any) -> Any:
        """``vect(A) = ½[a32 − a23, a13 − a31, a21 − a12]ᵀ`` (the axial vector of A's skew
        part)."""
        return self.simp(self.matrix([[(a[2, 1] - a[1, 2]) / 2], [(a[0, 2] - a[2, 0]) / 2],
                                      [(a[1, 0] - a[0, 1]) / 2]]))

    def cpm(self, w: Any) -> Any:
        """``CPM(w)``, the cross-product matrix: ``CPM(w) x = w × x``."""
        x, y, z = w[0, 0], w[1, 0], w[2, 0]
        zero = 0 * x
        return self.matrix([[zero, -z, y], [z, zero, -x], [-y, x, zero]])

    def dot(self, a: Any, b: Any) -> Any:
        return self.scalar(sum((a[i, 0] * b[i, 0] for i in range(3)), start=0 * a[0, 0]))

    def det3(self, a: Any) -> Any:
        return self.scalar(
            a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1])
            - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
            + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]))

    def adjugate3(self, a: Any) -> Any:
        def minor(i: int, j: int) -> Any:
            r = [k for k in range(3) if k != i]
            c = [k for k in range(3) if k != j]
            return a[r[0], c[0]] * a[r[1], c[1]] - a[r[0], c[1]] * a[r[1], c[0]]

        return self.simp(self.matrix([[(-1) ** (i + j) * minor(j, i) for j in range(3)]
                                      for i in range(3)]))

    def inverse(self, a: Any, scale: Any) -> Any | None:
        """``a⁻¹`` by the adjugate, or None when ``det a`` is zero at ``scale`` (det's size)."""
        det = self.det3(a)
        if self.is_zero(det, scale):
            return None
        return self.simp(self.adjugate3(a) / det)

    def norm_fro(self, m: Any) -> float:
        return math.sqrt(sum(self.to_float(m[i, j]) ** 2 for i in range(m.shape[0])
                             for j in range(m.shape[1])))

    # ---- shown forms

    def floats(self, m: Any) -> tuple[tuple[float, ...], ...]:
        return tuple(tuple(self.to_float(m[i, j]) for j in range(m.shape[1]))
                     for i in range(m.shape[0]))

    def show(self, key: str, symbol: str, m: Any, equation: str = "",
             marked: Sequence[tuple[int, int]] = (), scale: float = 0.0) -> Quantity:
        """A matrix, or a vector when ``m`` has one column. ``scale``: the size of the terms
        it is made of (floats: an entry below :data:`ROUND_OFF` of it is round-off, shown 0)."""
        values = self.floats(m)
        shown = self._shown_entries(m, values, scale)
        if m.shape[1] == 1:
            column = [row[0] for row in shown]
            text, ml = vector_text(column, True), mathml_vector(column, True)
        else:
            text, ml = matrix_text(shown, True), mathml_matrix(shown, marked, True)
        return Quantity(key, symbol, text, ml, values, tuple(marked), equation)

    def show_scalar(self, key: str, symbol: str, x: Any, equation: str = "",
                    scale: float = 0.0) -> Quantity:
        """A number; ``scale`` as in :meth:`show`."""
        value = self.to_float(x)
        return Quantity(key, symbol, self.entry_text(x), self.entry_mathml(x), ((value,),),
                        (), equation)

    def _shown_entries(self, m: Any, values: tuple[tuple[float, ...], ...],
                       scale: float = 0.0) -> list[list[Any]]:
        return [[m[i, j] for j in range(m.shape[1])] for i in range(m.shape[0])]

    def system(self, a: Any, b: Any, unknown: str) -> System:
        """The rows of ``a x = b`` (3×3, 3×1) as equations in the unknown's components."""
        a, b = self._clean(a), self._clean(b)
        factor = self._row_factor(a)
        rows_text, rows_ml = [], []
        for i in range(3):
            coeffs = [self.scalar(a[i, j] / factor) for j in range(3)]
            rhs = self.scalar(b[i, 0] / factor)
            text, ml = self._equation(coeffs, rhs, unknown)
            rows_text.append(text)
            rows_ml.append(ml)
        return System(unknown, tuple(rows_text), tuple(rows_ml))

    def _row_factor(self, a: Any) -> Any:
        return 1

    def _clean(self, m: Any) -> Any:
        return m

    def _equation(self, coeffs: list[Any], rhs: Any, unknown: str) -> tuple[str, str]:
        texts: list[str] = []
        mls: list[str] = []
        name_ml = _UNKNOWN_MATHML[unknown]
        for j, c in enumerate(coeffs):
            value = self.to_float(c)
            if value == 0.0:
                continue
            negative = value < 0
            mag = self.scalar(-c) if negative else c
            one = abs(abs(value) - 1.0) == 0.0 and self.is_zero(self.scalar(mag - 1), 1)
            sub = str(j + 1)
            term_text = f"{unknown}{sub.translate(_SUBSCRIPTS)}"
            term_ml = f"<msub>{name_ml}<mn>{sub}</mn></msub>"
            if not one:
                coef_text, coef_ml = self.entry_text(mag), self.entry_mathml(mag)
                if self._is_sum(mag):
                    coef_text = f"({coef_text})"
                    coef_ml = f"<mrow><mo>(</mo>{coef_ml}<mo>)</mo></mrow>"
                term_text = coef_text + term_text
                term_ml = f"<mrow>{coef_ml}<mo>&#x2062;</mo>{term_ml}</mrow>"
            if texts:
                texts.append(" − " if negative else " + ")
                mls.append("<mo>−</mo>" if negative else "<mo>+</mo>")
            elif negative:
                texts.append("−")
                mls.append("<mo>−</mo>")
            texts.append(term_text)
            mls.append(term_ml)
        if not texts:
            texts, mls = ["0"], ["<mn>0</mn>"]
        lhs_ml = "<mrow>" + "".join(mls) + "</mrow>"
        return ("".join(texts) + " = " + self.entry_text(rhs),
                f"<mrow>{lhs_ml}<mo>=</mo>{self.entry_mathml(rhs)}</mrow>")

    def _is_sum(self, x: Any) -> bool:
        return False


class ExactOps(Ops):
    """sympy matrices, entries in canonical form; zero tested exactly."""

    exact = True

    def __init__(self, clock: _Clock) -> None:
        self.clock = clock

    def matrix(self, rows: Sequence[Sequence[Any]]) -> sympy.Matrix:
        return sympy.Matrix([list(r) for r in rows])

    def simp(self, m: sympy.Matrix) -> sympy.Matrix:
        return m.applyfunc(lambda e: _simp(_expr(e), self.clock))

    def scalar(self, x: Any) -> sympy.Expr:
        return _simp(_expr(x), self.clock)

    def is_zero(self, x: Any, scale: Any) -> bool:
        e = self.scalar(x)
        size = sympy.Float(scale, 30) if isinstance(scale, float) else _expr(scale)
        return bool(e == 0) or _is_negligible(e, size, self.clock)

    def to_float(self, x: Any) -> float:
        return float_of(x)

    def sqrt(self, x: Any) -> sympy.Expr:
        return _simp(sympy.sqrt(_expr(x)), self.clock)

    def entry_text(self, x: Any) -> str:
        return exact_text(x)

    def entry_mathml(self, x: Any) -> str:
        return mathml(x)

    def _row_factor(self, a: Any) -> Any:
        split = split_common_factor([a[i, j] for i in range(3) for j in range(3)], True)
        return 1 if split is None or split[0] == 0 else split[0]

    def _is_sum(self, x: Any) -> bool:
        form = display_form(x)
        return form is not None and bool(form.is_Add)


def _expr(x: Any) -> sympy.Expr:
    """An exact number as a sympy expression (ints become Integers; nothing is parsed)."""
    if isinstance(x, sympy.Basic):
        return x
    if isinstance(x, int):
        return sympy.Integer(x)
    raise TypeError(f"not an exact number: {type(x).__name__}")


class FloatOps(Ops):
    """numpy arrays; zero judged against a scale with the core's tolerances."""

    exact = False

    def __init__(self, tol: float) -> None:
        self.tol = tol

    def matrix(self, rows: Sequence[Sequence[Any]]) -> np.ndarray:
        return np.array([[float(x) for x in r] for r in rows], dtype=float)

    def simp(self, m: np.ndarray) -> np.ndarray:
        return m

    def scalar(self, x: Any) -> float:
        return float(x)

    def is_zero(self, x: Any, scale: Any) -> bool:
        return abs(float(x)) <= self.tol * abs(float(scale))

    def to_float(self, x: Any) -> float:
        return float(x)

    def sqrt(self, x: Any) -> float:
        return math.sqrt(max(float(x), 0.0))

    def entry_text(self, x: Any) -> str:
        return format_float(float(x), 6)

    def entry_mathml(self, x: Any) -> str:
        return mathml(float(x))

    def _shown_entries(self, m: Any, values: tuple[tuple[float, ...], ...],
                       scale: float = 0.0) -> list[list[Any]]:
        big = max(max((abs(v) for row in values for v in row), default=0.0), abs(scale))
        return [[0.0 if abs(v) <= ROUND_OFF * big else v for v in row] for row in values]

    def _clean(self, m: Any) -> Any:
        return np.array(self._shown_entries(m, self.floats(m)), dtype=float)

    def show_scalar(self, key: str, symbol: str, x: Any, equation: str = "",
                    scale: float = 0.0) -> Quantity:
        value = float(x)
        return super().show_scalar(key, symbol, 0.0 if abs(value) <= ROUND_OFF * abs(scale)
                                   else value, equation)


# ----------------------------------------------------------------------------- symbols

# key → (plain text, MathML fragment)
def _b(letter: str) -> str:
    """A bold upright letter, as the book prints vectors and matrices (the Unicode
    mathematical bold letters: MathML Core has no ``mathvariant="bold"``)."""
    base = 0x1D400 if letter.isupper() else 0x1D41A
    return f"<mi>{chr(base + ord(letter.lower()) - ord('a'))}</mi>"


def _dot(inner: str, marks: int = 1) -> str:
    return f'<mover accent="true">{inner}<mo>{"˙" if marks == 1 else "¨"}</mo></mover>'


def _sup(base: str, sup: str) -> str:
    """``base`` raised to ``sup``: a number, or an upright letter (the transpose's T)."""
    if sup.isalpha():
        return f'<msup>{base}<mi mathvariant="normal">{sup}</mi></msup>'
    return f"<msup>{base}<mn>{sup}</mn></msup>"


def _vect_of(inner: str) -> str:
    return f"<mrow><mi>vect</mi><mo>(</mo>{inner}<mo>)</mo></mrow>"


_P, _PD, _PDD = _b("P"), _dot(_b("P")), _dot(_b("P"), 2)
_PT = _sup(_b("P"), "T")
_OM = "<mi>Ω</mi>"
_OM2 = _sup(_OM, "2")
_W = _b("W")
_M = _b("M")
_J = _b("J")
_R = _b("R")
_D = _b("D")
_OMEGA = "<mi>ω</mi>"
_OMEGA_DOT = _dot("<mi>ω</mi>")
_F = _b("f")
_TR = "<mi>tr</mi><mo>&#x2061;</mo>"


def _row(*parts: str) -> str:
    return "<mrow>" + "".join(parts) + "</mrow>"


SYMBOLS: Mapping[str, tuple[str, str]] = MappingProxyType({
    "c": ("c", _b("c")),
    "c_dot": ("ċ", _dot(_b("c"))),
    "c_ddot": ("c̈", _dot(_b("c"), 2)),
    "P": ("P", _P),
    "P_dot": ("Ṗ", _PD),
    "P_ddot": ("P̈", _PDD),
    "PtPd": ("PᵀṖ", _row(_PT, _PD)),
    "trP": ("tr P", _row(_TR, _P)),
    "trP2": ("tr(P²)", _row(_TR, "<mo>(</mo>", _sup(_P, "2"), "<mo>)</mo>")),
    "tr2P": ("tr²(P)", _row("<msup><mi>tr</mi><mn>2</mn></msup>", "<mo>(</mo>", _P,
                             "<mo>)</mo>")),
    "D": ("D", _D),
    "vect_Pd": ("vect(Ṗ)", _vect_of(_PD)),
    "omega_trace": ("ω", _OMEGA),
    "R": ("R", _R),
    "trR": ("tr R", _row(_TR, _R)),
    "J": ("J", _J),
    "J_inv": ("J⁻¹", "<msup>" + _J + "<mrow><mo>−</mo><mn>1</mn></mrow></msup>"),
    "PdPt": ("ṖPᵀ", _row(_PD, _PT)),
    "vect_PdPt": ("vect(ṖPᵀ)", _vect_of(_row(_PD, _PT))),
    "omega": ("ω", _OMEGA),
    "Pdt_omega": ("Ṗᵀω", _row(_sup(_PD, "T"), _OMEGA)),
    "w2": ("‖ω‖²", _row("<msup><mrow><mo>‖</mo>", _OMEGA, "<mo>‖</mo></mrow><mn>2</mn></msup>")),
    "w_cd": ("ω·ċ", _row(_OMEGA, "<mo>·</mo>", _dot(_b("c")))),
    "pitch": ("p", "<mi>p</mi>"),
    "Omega_cd": ("Ωċ", _row(_OM, _dot(_b("c")))),
    "Omega2_c": ("Ω²c", _row(_OM2, _b("c"))),
    "p0": ("p₀", f"<msub>{_b('p')}<mn>0</mn></msub>"),
    "e": ("e", _b("e")),
    "PtPdd": ("PᵀP̈", _row(_PT, _PDD)),
    "PdtPd": ("ṖᵀṖ", _row(_sup(_PD, "T"), _PD)),
    "acc_conditions": ("P̈ᵀP + 2ṖᵀṖ + PᵀP̈", _row(_sup(_PDD, "T"), _P, "<mo>+</mo><mn>2</mn>",
                                                 _sup(_PD, "T"), _PD, "<mo>+</mo>", _PT,
                                                 _PDD)),
    "Omega": ("Ω", _OM),
    "Omega2": ("Ω²", _OM2),
    "Omega2P": ("Ω²P", _row(_OM2, _P)),
    "W": ("W", _W),
    "vect_W": ("vect(W)", _vect_of(_W)),
    "omega_dot_trace": ("ω̇", _OMEGA_DOT),
    "PddPt": ("P̈Pᵀ", _row(_PDD, _PT)),
    "Omega2R": ("Ω²R", _row(_OM2, _R)),
    "WPt": ("P̈Pᵀ − Ω²R", _row(_PDD, _PT, "<mo>−</mo>", _OM2, _R)),
    "vect_WPt": ("vect(P̈Pᵀ − Ω²R)", _vect_of(_row(_PDD, _PT, "<mo>−</mo>", _OM2, _R))),
    "omega_dot": ("ω̇", _OMEGA_DOT),
    "Wt_omega_dot": ("Wᵀω̇", _row(_sup(_W, "T"), _OMEGA_DOT)),
    "n_bar": ("n̄", f'<mover accent="true">{_b("n")}<mo>¯</mo></mover>'),
    "M": ("M", _M),
    "PtM": ("PᵀM", _row(_PT, _M)),
    "minus_vect_M": ("−vect(M)", _row("<mo>−</mo>", _vect_of(_M))),
    "force_trace": ("f", _F),
    "MPt": ("MPᵀ", _row(_M, _PT)),
    "minus_vect_MPt": ("−vect(MPᵀ)", _row("<mo>−</mo>", _vect_of(_row(_M, _PT)))),
    "force": ("f", _F),
    "n0": ("n₀", f"<msub>{_b('n')}<mn>0</mn></msub>"),
    "f2": ("‖f‖²", _row("<msup><mrow><mo>‖</mo>", _F, "<mo>‖</mo></mrow><mn>2</mn></msup>")),
    "n0_f": ("n₀·f", _row(f"<msub>{_b('n')}<mn>0</mn></msub>", "<mo>·</mo>", _F)),
    "x0": ("x₀", f"<msub>{_b('x')}<mn>0</mn></msub>"),
    "min_moment": ("n_min", f"<msub>{_b('n')}<mi>min</mi></msub>"),
})
"""Each quantity key → its name as plain text and as a MathML fragment."""
