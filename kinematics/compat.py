"""Compatibility verdicts and their pair-by-pair diagnosis (Thm 8.2.2, eq. 8.28, Example 8.2.1).

Shared by :mod:`kinematics.analysis` and :mod:`kinematics.spherical`; works on the exactly
scaled data of :class:`~kinematics.precision.Centred`. Every verdict compares a dimensionless
residual with max(tol, round-off floor) (:mod:`kinematics.precision`), and every pair's
component difference is computed from the difference of the two rows (ṗ_j − ṗ_i), not by
subtracting two large, nearly equal components.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import numpy as np

from kinematics.errors import InputError
from kinematics.precision import DATA_PRECISION, EPS, POW2, Centred, clamp_floor
from kinematics.results import Compatibility, PairCheck

_D = DATA_PRECISION


def fmt(x: float) -> str:
    """A number for a sentence: 3 decimals, or 4 significant digits when very large/small."""
    return _fmt(x, 3)


def _fmt(x: float, digits: int) -> str:
    if x == 0 or 1e-3 <= abs(x) < 1e5:
        text = f"{x:.{digits}f}"
    else:
        text = f"{x:.{min(digits, 16)}e}"
    if text.lstrip("-").strip("0.") == "":
        text = text.lstrip("-")
    return text.replace("-", "−")


def distinct(x: float, y: float) -> tuple[str, str]:
    """x and y formatted as :func:`fmt` does, with more digits when needed until the two texts
    differ (they are equal only when x == y)."""
    a, b = fmt(x), fmt(y)
    digits = 3
    while a == b and x != y and digits < 20:
        digits += 1
        a, b = _fmt(x, digits), _fmt(y, digits)
    return a, b


@functools.lru_cache(maxsize=64)
def default_labels(n: int) -> tuple[str, ...]:
    """P1 … Pn."""
    return tuple(f"P{k + 1}" for k in range(n))


class Subscripts:
    """ṗ1 for the label P1, ṗ(A) for a label A: built only when a message needs one."""

    def __init__(self, labels: Sequence[str]) -> None:
        self.labels = labels

    def __getitem__(self, k: int) -> str:
        lab = self.labels[k]
        return lab[1:] if lab.startswith("P") and lab[1:].isdigit() else f"({lab})"


def _pow2(E: int) -> float:
    """2^E if it is a normal float, else 0 (callers then use ``math.ldexp``). x·2^E equals
    ``math.ldexp(x, E)`` exactly, or is inf where ldexp overflows (callers check)."""
    return POW2[E + 1022] if -1022 <= E <= 1023 else 0.0


def _check_finite(overflow: bool, total: float, checks: list[PairCheck], what: str,
                  where: str) -> None:
    """InputError naming ``what`` if ldexp overflowed, or if the sum ``total`` of the values
    computed is not finite and one of the checks' numbers is not (a finite sum is the cheap,
    common case)."""
    if overflow or (not math.isfinite(total) and not all(
            map(math.isfinite, (x for pc in checks for x in pc[2:5] + pc[7:])))):
        raise InputError(f"{what} is beyond the float64 range (about 1.8e308)", where)


_new_pair = functools.partial(tuple.__new__, PairCheck)
"""PairCheck from a tuple of its fields, without the Python-level ``__new__`` (hot loops)."""


Geometry = list[tuple[int, int, float, float, float, float, float, float]]
"""Per pair (i < j): i, j, the unit vector u along p_j − p_i, 1/L (L = ‖p_j − p_i‖ in the units
of P's offsets), ‖ṗ_j − ṗ_i‖ (units of Ṗ's offsets) and the relative error of u,
DATA_PRECISION·(‖p_i‖ + ‖p_j‖)/L: what the acceleration checks reuse."""


def velocity_pairs(P: Centred, V: Centred, tol: float,
                   translation: bool) -> tuple[tuple[PairCheck, ...], Geometry]:
    """The components of ṗ_i and ṗ_j along each line P_iP_j, which rigidity needs equal
    (the pairwise form of 8.13–8.15: |p_j − p_i| constant; Example 8.2.1 (a)), and the
    pairs' :data:`Geometry`.

    ``difference`` = u·(ṗ_j − ṗ_i), from the difference of the rows (one rounding, relative to
    the difference, then an exact scaling); its round-off floor is DATA_PRECISION·(‖ṗ_i‖ +
    ‖ṗ_j‖) + ‖ṗ_j − ṗ_i‖·(DATA_PRECISION·(‖p_i‖ + ‖p_j‖)/L + 3ε) (the data's errors moved
    through the difference and u, plus the arithmetic); both are divided by the rms relative
    speed ‖Ṗ‖_F/√n. In a translation (relative velocities at round-off, ``translation``)
    every pair agrees and the mismatches are 0.
    """
    n = P.n
    pr, vr, kp, kv, pn, vn = P.rows, V.rows, P.k, V.k, P.norms, V.norms
    rms = math.sqrt(V.s2 / n)
    inv_rms = 1.0 / rms if rms > 0.0 and not translation else 0.0
    ke, kE, e, E = _pow2(V.e), _pow2(V.E), V.e, V.E
    checks = []
    geometry = []
    total = 0.0
    overflow = False
    try:
        for i in range(n):
            pi0, pi1, pi2 = pr[i]
            vi0, vi1, vi2 = vr[i]
            for j in range(i + 1, n):
                pj, vj = pr[j], vr[j]
                d0, d1, d2 = (pj[0] - pi0) * kp, (pj[1] - pi1) * kp, (pj[2] - pi2) * kp
                length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                inv = 1.0 / length if length > 0.0 else 0.0
                u0, u1, u2 = d0 * inv, d1 * inv, d2 * inv
                e0, e1, e2 = (vj[0] - vi0) * kv, (vj[1] - vi1) * kv, (vj[2] - vi2) * kv
                le = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
                rel_u = _D * (pn[i] + pn[j]) * inv
                geometry.append((i, j, u0, u1, u2, inv, le, rel_u))
                m = u0 * e0 + u1 * e1 + u2 * e2
                mismatch = abs(m) * inv_rms
                pair_floor = (_D * (vn[i] + vn[j]) + le * (rel_u + 3.0 * EPS)) * inv_rms
                along_i = u0 * vi0 + u1 * vi1 + u2 * vi2
                along_j = u0 * vj[0] + u1 * vj[1] + u2 * vj[2]
                along_i, along_j = (along_i * ke, along_j * ke) if ke else \
                    (math.ldexp(along_i, e), math.ldexp(along_j, e))
                diff = m * kE if kE else math.ldexp(m, E)
                total += along_i + along_j + diff
                checks.append(_new_pair((
                    i, j, along_i, along_j, 0.0, mismatch,
                    translation or mismatch <= tol or mismatch <= pair_floor, diff, pair_floor)))
    except OverflowError:
        overflow = True
    _check_finite(overflow, total, checks, "a velocity component or difference", "velocities")
    return tuple(checks), geometry


class AccelerationUnits:
    """A common unit 2^EU for the two kinds of term of (8.28), P̈ and Ṗ²/P.

    EU = max(E_P̈, 2E_Ṗ − E_P); ``k_a`` = 2^(E_P̈ − EU) and ``k_w`` = 2^(2E_Ṗ − E_P − EU)
    (both ≤ 1) turn offsets·offsets products of each kind into that unit, so neither
    overflows. ``scale`` is the pairs' acceleration scale, ‖P̈‖/√n + (‖Ṗ‖²/n)/(‖P‖/√n), in it.
    """

    __slots__ = ("EU", "k_a", "k_w", "scale")

    def __init__(self, P: Centred, V: Centred, A: Centred) -> None:
        EU = max(A.E, 2 * V.E - P.E)
        self.EU = EU
        self.k_a = math.ldexp(1.0, A.E - EU)
        self.k_w = math.ldexp(1.0, 2 * V.E - P.E - EU) if P.s2 > 0.0 else 0.0
        n = P.n
        rms_r = math.sqrt(P.s2 / n)
        self.scale = (math.sqrt(A.s2 / n) * self.k_a
                      + (V.s2 / n / rms_r * self.k_w if rms_r > 0.0 else 0.0))


def acceleration_pairs(geometry: Geometry, V: Centred, A: Centred, units: AccelerationUnits,
                       tol: float) -> tuple[PairCheck, ...]:
    """u·(p̈_j − p̈_i) against ``required`` = −‖ṗ_j − ṗ_i‖² / ‖p_j − p_i‖, the derivative of
    (p_j − p_i)·(ṗ_j − ṗ_i) = 0, for each pair (the pairwise form of 8.28).

    Round-off floor (first order, with the square of the velocity error kept):
    δ(‖p̈_i‖ + ‖p̈_j‖) + ‖Δp̈‖(δ(‖p_i‖ + ‖p_j‖)/L + 4ε) + [2‖Δṗ‖δ(‖ṗ_i‖ + ‖ṗ_j‖)
    + δ²(‖ṗ_i‖ + ‖ṗ_j‖)² + ‖Δṗ‖²(δ(‖p_i‖ + ‖p_j‖)/L + 4ε)]/L, δ = DATA_PRECISION, L the
    pair's distance; divided by the acceleration scale of :class:`AccelerationUnits`.
    """
    vn = V.norms
    ar, ka, an = A.rows, A.k, A.norms
    k_a, k_w = units.k_a, units.k_w
    inv_scale = 1.0 / units.scale if units.scale > 0.0 else 0.0
    ke, kU, e, EU = _pow2(A.e), _pow2(units.EU), A.e, units.EU
    checks = []
    total = 0.0
    overflow = False
    try:
        for i, j, u0, u1, u2, inv, le, rel_u in geometry:
            ai, aj = ar[i], ar[j]
            g0, g1, g2 = (aj[0] - ai[0]) * ka, (aj[1] - ai[1]) * ka, (aj[2] - ai[2]) * ka
            lg = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
            rel = rel_u + 4.0 * EPS
            dv = _D * (vn[i] + vn[j])
            got = (u0 * g0 + u1 * g1 + u2 * g2) * k_a
            need = -le * le * inv * k_w
            floor = (k_a * (_D * (an[i] + an[j]) + lg * rel)
                     + k_w * inv * (2.0 * le * dv + dv * dv + le * le * rel))
            mismatch = abs(got - need) * inv_scale
            pair_floor = floor * inv_scale
            along_i = u0 * ai[0] + u1 * ai[1] + u2 * ai[2]
            along_j = u0 * aj[0] + u1 * aj[1] + u2 * aj[2]
            along_i, along_j = (along_i * ke, along_j * ke) if ke else \
                (math.ldexp(along_i, e), math.ldexp(along_j, e))
            if kU:
                need, got = need * kU, got * kU
            else:
                need, got = math.ldexp(need, EU), math.ldexp(got, EU)
            total += along_i + along_j + need + got
            checks.append(_new_pair((i, j, along_i, along_j, need, mismatch,
                                     mismatch <= tol or mismatch <= pair_floor, got,
                                     pair_floor)))
    except OverflowError:
        overflow = True
    _check_finite(overflow, total, checks, "an acceleration component, or the relative "
                  "acceleration rigidity requires", "accelerations")
    return tuple(checks)


def frobenius(S: list[list[float]]) -> float:
    """‖S‖_F of a matrix given as rows."""
    return math.sqrt(sum([x * x for row in S for x in row]))


def compatibility(
    S: list[list[float]],
    denom: float,
    floor: float,
    pairs: tuple[PairCheck, ...],
    trace_value: float,
    null_space_residual: float | None,
    tol: float,
    message: Callable[[PairCheck], str],
    *,
    exempt: bool = False,
) -> Compatibility:
    """The verdict ‖S‖_F/denom ≤ max(tol, floor) with its diagnosis (``exempt``: compatible
    whatever S is, e.g. a translation, whose relative velocities are round-off).

    The failing pairs are those that do not agree on their own; if none does (the pairs
    and the matrix test weigh the conditions differently), the pair furthest beyond its own
    threshold is named.
    """
    if exempt or denom <= 0.0:
        n = len(S)
        residual, conditions, trace_residual = 0.0, np.zeros((n, n)), 0.0
    else:
        inv = 1.0 / denom
        residual = frobenius(S) * inv
        conditions = np.array([[x * inv for x in row] for row in S])
        trace_residual = abs(trace_value) * inv
    compatible = residual <= max(tol, floor)
    if compatible:
        mismatched: tuple[PairCheck, ...] = ()
    else:
        mismatched = tuple([pc for pc in pairs if not pc.agrees])
        if not mismatched and pairs:
            mismatched = (max(pairs, key=lambda pc: pc.mismatch / max(tol, pc.round_off_floor)),)
    return Compatibility(
        compatible, residual, conditions, trace_residual, null_space_residual, pairs,
        mismatched, tol, tuple([message(pc) for pc in mismatched]), clamp_floor(floor))


def velocity_message(pc: PairCheck, labels: Sequence[str], sub: Subscripts) -> str:
    """Example 8.2.1 (a): the two components, printed so that they visibly differ."""
    a, b = distinct(pc.along_i, pc.along_j)
    line = f"{labels[pc.i]}{labels[pc.j]}"
    if a != b and (pc.along_j - pc.along_i) * pc.difference > 0:
        return f"ṗ{sub[pc.i]} and ṗ{sub[pc.j]} have different components along {line}: {a} vs {b}"
    # The components agree to every printed digit: only their difference says how they differ.
    return (f"ṗ{sub[pc.i]} and ṗ{sub[pc.j]} have different components along {line}: "
            f"u·(ṗ{sub[pc.j]} − ṗ{sub[pc.i]}) = {distinct(pc.difference, 0.0)[0]} ≠ 0")


def acceleration_message(pc: PairCheck, labels: Sequence[str], sub: Subscripts) -> str:
    """The acceleration analogue: the required difference and the one found, visibly apart."""
    need, got = distinct(pc.required, pc.difference)
    line = f"{labels[pc.i]}{labels[pc.j]}"
    return (f"p̈{sub[pc.i]} and p̈{sub[pc.j]} along {line}: {fmt(pc.along_i)} vs "
            f"{fmt(pc.along_j)}; rigidity needs a difference of {need} (−‖ṗ{sub[pc.j]} − "
            f"ṗ{sub[pc.i]}‖²/|{line}|), got {got}")
