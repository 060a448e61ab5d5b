"""The round-off model of the analysis: exact power-of-two scaling and the floors of the tests.

**Data model.** Float data are never exactly rigid: a rigid motion evaluated exactly and
rounded to float64 is off by up to ε/2·|x| in every coordinate x (ε = 2⁻⁵² is the spacing of
the floats at 1). The analysis takes every input coordinate to lie within
``DATA_PRECISION`` = 16ε times its own size (plus as many subnormal steps, 16·2⁻¹⁰⁷⁴, for
data below the normal range) of an exactly rigid motion: correctly rounded data, data computed
with a few float operations (v = v₀ + ω × r in float64) and data printed with 15 significant
digits (%.15g, 2.3ε) all qualify.

**Relative precision of the offsets.** The tests of chapter 8 work with the offsets from the
centroid, P = [p_i − c] (8.4), Ṗ, P̈. A coordinate's error is relative to the coordinate
itself, not to the offset, so it is large relative to the offsets when the points lie far
from the origin compared with their spread, or move fast compared with their relative motion:
for X = P, Ṗ or P̈ computed from rows x_i,

    ‖ΔX‖_F ≤ β_X ‖X‖_F,   β_X = (DATA_PRECISION + 1.5ε)(‖x‖_F + √(3n)·2⁻¹⁰²²) / ‖X‖_F

(the data's own error; 1.5ε for the centroid, correctly rounded by ``math.fsum``, and the
subtraction). β_X ≥ 1 means the offsets are round-off: the points coincide (X = P) or share
one velocity (X = Ṗ: a translation) to within the data's precision.

**Floors.** For data within that model, the dimensionless residuals of the compatibility
tests are at most (first order in β, with the second-order terms kept; derivation in
``velocity_floor`` and ``acceleration_floor``)

    (8.15)  ‖PᵀṖ + ṖᵀP‖/(2‖P‖‖Ṗ‖) ≤ β_P + β_Ṗ + 3β_Pβ_Ṗ  (+ 4ε of arithmetic)
    (8.28)  ‖P̈ᵀP + 2ṖᵀṖ + PᵀP̈‖/(2‖P‖‖P̈‖ + 2‖Ṗ‖²)
            ≤ [2‖P‖‖P̈‖(β_P + β_P̈ + 2β_Pβ_P̈) + 2‖Ṗ‖²(2β_Ṗ + 2β_Ṗ²)] / (2‖P‖‖P̈‖ + 2‖Ṗ‖²)  (+ 5ε)

A verdict compares the residual with max(tol, floor): ``tol`` stays the user's allowance for
measurement noise; the floor is what the data's own precision cannot resolve. A floor of 1 or
more (residuals never exceed 1) means the data permit no verdict; the floors are reported
clamped to 1.

**Scaling.** Every array is split into an exactly representable centroid and offsets scaled
by a power of two (exact: no rounding) to size ~1 (:class:`Centred`), so that no product in
the analysis (det J ~ ‖P‖⁶, ‖ω‖², ṖᵀṖ) overflows or underflows whatever the input's magnitude;
results are scaled back by their exponents at the end (:func:`from_scaled`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypeVar

import numpy as np

from kinematics.errors import InputError

EPS = 2.0**-52
"""Machine epsilon of float64: the spacing of the floats at 1."""

DATA_PRECISION = 16 * EPS
"""Relative precision assumed of every input coordinate (see the module docs)."""

TINY = 2.0**-1022
"""The smallest normal float64."""

BETA_COEFF = DATA_PRECISION + 1.5 * EPS
"""β_X = BETA_COEFF · (‖x‖_F + √(3n)·TINY) / ‖X‖_F (module docs)."""

_LOW_FAST, _HIGH_FAST, _SATURATED = 2.0**-200, 2.0**200, 2.0**120
"""Offsets with Σ‖offset‖² in [_LOW_FAST, _HIGH_FAST], and rows no larger than 2^60 × the
offsets, need no scaling at all: every product the analysis forms (up to ‖r‖⁶) stays within
2^±600."""

_T3 = math.sqrt(3.0) * 2.0**-1022

_LOW2, _HIGH2 = 2.0**-1000, 2.0**1000
"""Rows are used as they are when Σ‖offset‖² ≥ _LOW2 and Σ‖row‖² ≤ _HIGH2 (no square
overflowed, none that matters underflowed); others are first scaled by a power of two."""

ZERO_E = -(1 << 20)
"""The exponent E of an array of zeros: every product with its unit, 2^E, is 0 (and no other
exponent is ever this small)."""

SATURATION_BITS = 60
"""Offsets are never scaled up beyond 2^60 × the rows' own size: smaller offsets are round-off
(β ≥ 1 long before), and keeping every scaled number below 2^61 keeps the products finite."""


POW2 = [math.ldexp(1.0, e) for e in range(-1022, 1024)]
"""POW2[e + 1022] = 2^e for the normal exponents −1022 … 1023 (a lookup beats ``ldexp``)."""


def _exponent(x: float) -> int:
    """e with 2^(e−1) ≤ |x| < 2^e (x ≠ 0)."""
    return math.frexp(x)[1]


class Centred:
    """Rows x_i (points, velocities or accelerations) as an exact power-of-two scale, a
    centroid and scaled offsets, with the relative precision β of the offsets.

    * ``rows``: the input rows times 2^−``e`` (``e`` = 0 unless the largest |coordinate| is
      outside [2⁻⁵⁰⁰, 2⁵⁰⁰]); ``c``: their centroid (8.1), correctly rounded (``math.fsum``);
    * ``r``: the offsets (rows − c) times ``k`` = 2^−f, the largest of size ~1; ``E`` = e + f,
      so the true offsets are r · 2^E; ``s2`` = Σ‖r_i‖² (‖X‖_F² in these units);
    * ``norms``: ‖x_i‖ + √3·tiny in the units of ``r``, ``tiny`` being the smallest normal
      number in those units: the rows' own sizes, which bound their errors (pair floors);
    * ``beta``: β_X of the module docs, BETA_COEFF·√(Σ norms_i²)/‖X‖_F (``inf`` when every
      offset is exactly zero);
    * ``err``: β_X‖X‖_F, the absolute error bound of the offsets in the units of ``r`` (finite
      even when every offset is zero: the floors are built from it, so that a zero ‖X‖ never
      meets an infinite β).
    """

    __slots__ = ("rows", "e", "c", "r", "k", "E", "s2", "norms", "tiny", "err", "beta", "n")

    def __init__(self, rows: list[list[float]]) -> None:
        n = len(rows)
        self.n = n
        c0, c1, c2 = zip(*rows)
        try:
            m0, m1, m2 = math.fsum(c0) / n, math.fsum(c1) / n, math.fsum(c2) / n
        except OverflowError:  # sums beyond 1.8e308: scale first
            self._extreme(rows)
            return
        r0 = []
        norms = []
        s2 = nn = 0.0
        t3 = _T3
        for x, y, z in rows:  # one pass: offsets, Σ offsets², the rows' sizes
            a, b, d = x - m0, y - m1, z - m2
            r0.append((a, b, d))
            s2 += a * a + b * b + d * d
            t = math.sqrt(x * x + y * y + z * z) + t3
            norms.append(t)
            nn += t * t
        if _LOW_FAST <= s2 <= _HIGH_FAST and nn <= _SATURATED * s2:
            # Offsets of moderate size, not round-off: used as they are (2^0 units).
            self.rows, self.e, self.c, self.r, self.k, self.E = rows, 0, (m0, m1, m2), r0, 1.0, 0
            self.s2, self.norms, self.tiny = s2, norms, TINY
            self.err = BETA_COEFF * math.sqrt(nn)
            self.beta = self.err / math.sqrt(s2)
            return
        if not (_LOW2 <= s2 and nn <= _HIGH2):  # squares over- or underflowed, or all zero
            self._extreme(rows)
            return
        self._finish(rows, 0, 0, (m0, m1, m2), r0, s2, [t * t for t in norms], nn)

    def _finish(self, rows: list[list[float]], e: int, g: int, c: tuple[float, float, float],
                r0: list[tuple[float, float, float]], s2: float, sizes: list[float],
                nn: float) -> None:
        """Scale the offsets r0 of ``rows`` (units 2^e; r0 in units 2^(e+g), Σ‖r0_i‖² = s2,
        the rows' squared sizes ``sizes`` in the same units, their sum nn) by 2^−f so that
        ‖r‖_F ~ 1, with f ≥ the rows' own exponent − SATURATION_BITS."""
        f = max(_exponent(math.sqrt(s2)) if s2 > 0.0 else -1074,
                _exponent(math.sqrt(nn)) - SATURATION_BITS)
        k = POW2[1022 - f]  # |f| ≤ 560: representable, and scaling by it is exact
        E = e + g + f
        tiny = math.ldexp(1.0, -1022 - E)
        t3 = 1.7320508075688772 * tiny
        self.rows, self.e, self.c, self.k, self.E = rows, e, c, POW2[1022 - g - f], E
        self.r = [(a * k, b * k, d * k) for a, b, d in r0]
        self.s2 = s2 * k * k
        norms = [math.sqrt(t) * k + t3 for t in sizes]
        self.norms, self.tiny = norms, tiny
        self.err = BETA_COEFF * math.sqrt(sum([t * t for t in norms]))
        self.beta = self.err / math.sqrt(self.s2) if self.s2 > 0.0 else math.inf

    def _extreme(self, rows: list[list[float]]) -> None:
        """Rows whose squares leave the moderate range, or identical rows: scaled by 2^−e
        first (largest entry in [½, 1)), then as usual. All zero: ``E`` = ZERO_E. Identical
        rows have zero offsets (``beta`` inf) and E = the rows' exponent − SATURATION_BITS."""
        n = self.n
        big = max(abs(x) for row in rows for x in row)
        if big == 0.0:
            self.rows, self.e, self.c, self.k, self.E = rows, 0, (0.0, 0.0, 0.0), 1.0, ZERO_E
            self.r = [(0.0, 0.0, 0.0)] * n
            self.s2, self.norms, self.tiny, self.beta = 0.0, [TINY] * n, TINY, math.inf
            self.err = BETA_COEFF * math.sqrt(n) * TINY
            return
        e = _exponent(big)
        rows = [[math.ldexp(x, -e) for x in row] for row in rows]
        c0, c1, c2 = zip(*rows)
        m0, m1, m2 = math.fsum(c0) / n, math.fsum(c1) / n, math.fsum(c2) / n
        r0 = [(x - m0, y - m1, z - m2) for x, y, z in rows]
        big_r = max(abs(x) for row in r0 for x in row)
        # offsets to size ~1 before squaring (identical rows: offsets 0, g = 0)
        g = max(_exponent(big_r), -SATURATION_BITS) if big_r > 0.0 else 0
        kg = math.ldexp(1.0, -g)
        r1 = [(a * kg, b * kg, d * kg) for a, b, d in r0]
        sizes = [(x * x + y * y + z * z) * kg * kg for x, y, z in rows]
        s2 = sum([a * a + b * b + d * d for a, b, d in r1])
        self._finish(rows, e, g, (m0, m1, m2), r1, s2, sizes, sum(sizes))

    def centroid(self) -> np.ndarray:
        """The centroid in true units (it cannot overflow: it is a mean of the inputs)."""
        if self.e == 0:
            return np.array(self.c)
        return np.array([math.ldexp(t, self.e) for t in self.c])


def clamp_floor(x: float) -> float:
    """A floor as reported: at most 1 (residuals never exceed 1)."""
    return x if x < 1.0 else 1.0


_F = TypeVar("_F", float, np.ndarray)


def velocity_floor(beta_p: _F, beta_v: _F) -> _F:
    """Round-off floor of the residual of (8.15), ‖PᵀṖ + ṖᵀP‖_F / (2‖P‖_F‖Ṗ‖_F).

    With P = P* + E_P, Ṗ = Ṗ* + E_Ṗ and P*ᵀṖ* + Ṗ*ᵀP* = O (exactly rigid), the symmetric part
    of E_PᵀṖ* + P*ᵀE_Ṗ + E_PᵀE_Ṗ is at most 2‖P‖‖Ṗ‖(β_P + β_Ṗ + β_Pβ_Ṗ) (plus 2β_Pβ_Ṗ for
    ‖P*‖ vs ‖P‖); the dot products and norms add 4ε. 1 % on top covers the rounding of the
    bound itself.
    """
    return 1.01 * (beta_p + beta_v + 3.0 * beta_p * beta_v) + 4.0 * EPS


def _acceleration_floor_terms(n_p: _F, d_p: _F, n_a: _F, d_a: _F, n_v: _F, d_v: _F,
                              k_a: _F, k_w: _F) -> tuple[_F, _F]:
    """The bound's numerator and the residual's scale of :func:`acceleration_floor`."""
    denom = 2.0 * n_p * n_a * k_a + 2.0 * n_v * n_v * k_w
    num = (2.0 * k_a * (n_a * d_p + d_a * (n_p + 2.0 * d_p))
           + 4.0 * k_w * d_v * (n_v + d_v))
    return num, denom


def acceleration_floor(n_p: float, d_p: float, n_a: float, d_a: float, n_v: float, d_v: float,
                       k_a: float, k_w: float) -> float:
    """Round-off floor of the residual of (8.28), ‖P̈ᵀP + 2ṖᵀṖ + PᵀP̈‖/(2‖P‖‖P̈‖ + 2‖Ṗ‖²).

    ``n_x`` = ‖X‖_F and ``d_x`` = β_X‖X‖_F, its absolute error bound, for X = P, P̈, Ṗ, each in
    its own units; ``k_a`` brings products of P and P̈ and ``k_w`` products of Ṗ and Ṗ into one
    unit. The perturbation of P̈ᵀP + PᵀP̈ is at most 2(‖P̈‖d_P + ‖P‖d_P̈ + d_Pd_P̈), that of
    2ṖᵀṖ at most 2(2‖Ṗ‖d_Ṗ + d_Ṗ²); doubled second-order terms cover ‖X*‖ vs ‖X‖; 5ε of
    arithmetic. In absolute form, so that an X whose offsets are all zero (equal accelerations,
    P̈ = O) still contributes its error, and no 0·∞ arises. A zero scale means a zero residual
    (a translation with equal accelerations): the floor is then 5ε.
    """
    num, denom = _acceleration_floor_terms(n_p, d_p, n_a, d_a, n_v, d_v, k_a, k_w)
    return 1.01 * num / denom + 5.0 * EPS if denom > 0.0 else 5.0 * EPS


def acceleration_floor_batched(n_p: np.ndarray, d_p: np.ndarray, n_a: np.ndarray,
                               d_a: np.ndarray, n_v: np.ndarray, d_v: np.ndarray,
                               k_a: np.ndarray, k_w: np.ndarray) -> np.ndarray:
    """:func:`acceleration_floor` for batches. A set whose offsets are all zero may have a huge
    error bound in its scaled units: its floor is then large (clamped by the caller) or its
    scale zero."""
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        num, denom = _acceleration_floor_terms(n_p, d_p, n_a, d_a, n_v, d_v, k_a, k_w)
        floor = np.where(denom > 0, 1.01 * num / denom, 0.0) + 5.0 * EPS
    # 0·∞ in the terms (coincident points, P = O, with an unbounded scaled error): the data
    # permit no verdict, which is a floor of 1, not NaN.
    return np.where(np.isnan(floor), 1.0, floor)


def from_scaled(x: Sequence[float], e: int, what: str, where: str) -> np.ndarray:
    """The 3-vector x · 2^e in true units; :class:`InputError` naming ``what`` if it
    overflows float64 (below the normal range it rounds, as float arithmetic does)."""
    if e == 0:  # the common case: offsets of moderate size are not scaled at all
        return np.array(x)
    if -1022 <= e <= 1023:  # 2^e is a normal float: x·2^e is ldexp(x, e), or inf
        k = POW2[e + 1022]
        a, b, c = x[0] * k, x[1] * k, x[2] * k
        if a - a == 0.0 and b - b == 0.0 and c - c == 0.0:  # all finite (inf − inf is NaN)
            return np.array((a, b, c))
    else:
        try:
            return np.array([math.ldexp(t, e) for t in x])
        except OverflowError:
            pass
    raise InputError(f"{what} would be about {magnitude(x, e)}, beyond the float64 range "
                     "(about 1.8e308): the data's magnitudes are too far apart", where)


def scalar_from_scaled(x: float, e: int, what: str, where: str) -> float:
    """x · 2^e; :class:`InputError` naming ``what`` if it overflows."""
    try:
        return math.ldexp(x, e)
    except OverflowError:
        raise InputError(f"{what} would be about {magnitude((x,), e)}, beyond the float64 range "
                         "(about 1.8e308): the data's magnitudes are too far apart",
                         where) from None


def magnitude(x: Sequence[float], e: int) -> str:
    """The order of magnitude of ‖x‖·2^e, e.g. '1e+400', for messages about values float64
    cannot hold."""
    big = max(abs(t) for t in x)
    if big == 0.0:
        return "0"
    return f"1e{math.floor(math.log10(big) + e * math.log10(2.0)):+d}"


# --------------------------------------------------------------------------- batched (numpy)


def normalise(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x (..., n, 3) times 2^−e per set, e (...) integers with the largest |entry| in [½, 1).

    Exact except for entries that fall below the normal range (an error below 2⁻¹⁰⁷⁴ relative
    to the largest entry). Sets of zeros get e = 0.
    """
    big = np.abs(x).max(axis=(-2, -1))
    e = np.frexp(big)[1]
    return np.ldexp(x, -e[..., None, None]), e


def centred_normalised(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Offsets from the centroid, scaled exactly to size ~1, for batches (..., n, 3).

    Returns ``(r, E, nx, nr)``: r = (x − c)·2^−E with the largest |entry| in [½, 1) (never
    scaled beyond 2^60 × the rows' own size), the exponents E (``ZERO_E`` for sets of zeros),
    and ‖x‖_F and ‖r‖_F in the units of r.
    """
    xs, e = normalise(x)
    d = xs - xs.mean(axis=-2, keepdims=True)
    f = np.maximum(np.frexp(np.abs(d).max(axis=(-2, -1)))[1], -SATURATION_BITS)
    r = np.ldexp(d, -f[..., None, None])
    nx = np.ldexp(np.sqrt(np.sum(xs * xs, axis=(-2, -1))), -f)
    nr = np.sqrt(np.sum(r * r, axis=(-2, -1)))
    return r, np.where(nx > 0, e + f, ZERO_E), nx, nr


def error_batched(nx: np.ndarray, E: np.ndarray, n: int) -> np.ndarray:
    """β_X‖X‖_F, the absolute error bound of the offsets (in their scaled units), for batches
    (see :func:`beta_batched`)."""
    tiny = np.ldexp(1.0, np.clip(-1022 - E, -1100, 1000))
    return (DATA_PRECISION + (n + 2) * EPS / 2) * (nx + math.sqrt(3 * n) * tiny)


def beta_batched(nx: np.ndarray, nr: np.ndarray, E: np.ndarray, n: int) -> np.ndarray:
    """β_X (module docs) for batches, from :func:`centred_normalised`'s ‖x‖, ‖X‖ and E.

    numpy's centroid is a plain sum, not ``math.fsum``: its error, (n − 1)ε/2 of the rows'
    size, replaces the 1.5ε of the single-problem β.
    """
    tiny = np.ldexp(1.0, np.clip(-1022 - E, -1100, 1000))
    coeff = DATA_PRECISION + (n + 2) * EPS / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(nr > 0, coeff * (nx + math.sqrt(3 * n) * tiny) / nr, np.inf)
