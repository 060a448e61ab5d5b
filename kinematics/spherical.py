"""Spherical motion: compatibility when one body point O is known to stay fixed (Exercise 8.6).

With O fixed, every point keeps its distance to O as well as to the other points. Writing
Q = [p_1 − o ⋯ p_n − o] (offsets from O, not from the centroid), differentiating QᵀQ = const
gives the velocity condition

    QᵀQ̇ + Q̇ᵀQ = O,          Q̇ = [ṗ_1 ⋯ ṗ_n]           (velocities, since ȯ = 0)

and differentiating again the acceleration condition

    Q̈ᵀQ + 2Q̇ᵀQ̇ + QᵀQ̈ = O,  Q̈ = [p̈_1 ⋯ p̈_n]           (accelerations, since ö = 0).

Their diagonals say ṗ_iᵀ(p_i − o) = 0 (each point moves on a sphere about O); the
off-diagonal terms keep the angles at O. Equivalently: the point set with O added, at rest,
passes the ordinary tests (8.15) and (8.28) — the pair diagnosis below uses that form.
"""

from __future__ import annotations

import math

import numpy as np

from kinematics import vec3 as v3
from kinematics.compat import (
    AccelerationUnits,
    Subscripts,
    acceleration_message,
    acceleration_pairs,
    compatibility,
    frobenius,
    velocity_message,
    velocity_pairs,
)
from kinematics.errors import InputError
from kinematics.precision import (
    BETA_COEFF,
    SATURATION_BITS,
    TINY,
    Centred,
    acceleration_floor,
    velocity_floor,
)
from kinematics.results import Compatibility, PairCheck
from kinematics.velocity import COMPATIBILITY_TOL


def _scaled(rows: list[list[float]]) -> tuple[list[list[float]], int]:
    """rows·2^−e with the largest |entry| in [½, 1) (exact but for subnormal entries), and e."""
    big = max(abs(x) for row in rows for x in row)
    if big == 0.0:
        return rows, 0
    e = math.frexp(big)[1]
    return [[math.ldexp(x, -e) for x in row] for row in rows], e


def _norm(rows: list[list[float]]) -> float:
    return math.sqrt(v3.sumsq(rows))


def _err(norm_rows: float, n: int, e: int) -> float:
    """β‖X‖ of the module docs of :mod:`kinematics.precision`: the absolute error bound of
    offsets built from rows of norm ``norm_rows`` (in units of 2^e)."""
    return BETA_COEFF * (norm_rows + math.sqrt(3 * n) * math.ldexp(TINY, -e))


def _beta(err: float, norm_X: float) -> float:
    """β = error bound / ‖X‖ (∞ when X = O)."""
    return err / norm_X if norm_X > 0.0 else math.inf


def spherical_compatibility(
    points: np.ndarray,
    velocities: np.ndarray,
    accelerations: np.ndarray | None,
    fixed_point: np.ndarray,
    *,
    labels: list[str] | tuple[str, ...] | None = None,
    tol: float = COMPATIBILITY_TOL,
) -> Compatibility:
    """Velocity (and, if given, acceleration) compatibility of a spherical motion about O.

    The tests are QᵀQ̇ + Q̇ᵀQ = O and Q̈ᵀQ + 2Q̇ᵀQ̇ + QᵀQ̈ = O (Exercise 8.6), each residual made
    dimensionless as in (8.15) and (8.28) and judged against max(tol, its round-off floor)
    (:mod:`kinematics.precision`: Q's precision is that of p_i and o, relative to ‖Q‖). The one
    :class:`Compatibility` returned carries the residual and floor of the test furthest from
    passing, and the pair diagnosis of the point set augmented by O at rest (label "O").
    """
    o = np.asarray(fixed_point, dtype=float)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise InputError("expected a finite point [x, y, z]", "fixed_point")
    n = points.shape[0]
    labels = list(labels) if labels is not None else [f"P{k + 1}" for k in range(n)]
    pl, vl, ol = points.tolist(), velocities.tolist(), o.tolist()
    # Q = [p_i − o], scaled exactly: positions and O share one scale, then Q its own.
    rows, e = _scaled([*pl, ol])
    o_s = rows[-1]
    Q = [[x - y for x, y in zip(row, o_s)] for row in rows[:-1]]
    big_q = max(abs(x) for row in Q for x in row)
    f = max(math.frexp(big_q)[1], -SATURATION_BITS) if big_q > 0 else 0
    Q = [[math.ldexp(x, -f) for x in row] for row in Q]
    nQ = _norm(Q)
    err_q = _err(math.ldexp(_norm(rows[:-1]) + math.sqrt(n) * v3.norm(o_s), -f), n, e + f)
    beta_q = _beta(err_q, nQ)
    Qd, ev = _scaled(vl)  # Q̇ = [ṗ_i] (ȯ = 0)
    nQd = _norm(Qd)
    err_v = _err(nQd, n, ev)
    beta_v = _beta(err_v, nQd)
    K = v3.gram(Q, Qd)
    S = [[K[i][j] + K[j][i] for j in range(n)] for i in range(n)]
    floor = velocity_floor(beta_q, beta_v)
    denom = 2.0 * nQ * nQd
    res = frobenius(S) / denom if denom > 0 else 0.0
    parts = [(res, floor, S, denom, sum([K[i][i] for i in range(n)]))]
    if accelerations is not None:
        Qdd, ea = _scaled(accelerations.tolist())
        nQdd = _norm(Qdd)
        EU = max(e + f + ea, 2 * ev)
        k_a, k_v = math.ldexp(1.0, e + f + ea - EU), math.ldexp(1.0, 2 * ev - EU)
        Ka, Kv = v3.gram(Q, Qdd), v3.gram(Qd, Qd)
        S_a = [[(Ka[i][j] + Ka[j][i]) * k_a + 2.0 * Kv[i][j] * k_v for j in range(n)]
               for i in range(n)]
        pa, vv = 2.0 * nQ * nQdd * k_a, 2.0 * nQd * nQd * k_v
        floor_a = acceleration_floor(nQ, err_q, nQdd, _err(nQdd, n, ea), nQd, err_v, k_a, k_v)
        res_a = frobenius(S_a) / (pa + vv) if pa + vv > 0 else 0.0
        parts.append((res_a, floor_a, S_a, pa + vv,
                      sum([Ka[i][i] for i in range(n)]) * k_a + nQd * nQd * k_v))
    worst = max(parts, key=lambda part: part[0] / max(tol, part[1]))
    _, floor_w, S_w, denom_w, trace_w = worst

    # Pair diagnosis: the points and O (at rest) must pass the ordinary pair tests.
    zero = [0.0, 0.0, 0.0]
    Pa, Va = Centred([*pl, ol]), Centred([*vl, zero])
    aug = [*labels, "O"]
    sub = Subscripts(aug)
    v_pairs, geometry = velocity_pairs(Pa, Va, tol, Va.beta >= 1.0)
    pairs: tuple[PairCheck, ...] = v_pairs
    if accelerations is not None:
        Aa = Centred([*accelerations.tolist(), zero])
        pairs += acceleration_pairs(geometry, Va, Aa, AccelerationUnits(Pa, Va, Aa), tol)
    of_velocities = {id(pc) for pc in v_pairs}

    def message(pc: PairCheck) -> str:
        write = velocity_message if id(pc) in of_velocities else acceleration_message
        return write(pc, aug, sub)

    # The part with the largest residual / threshold passes iff every part does.
    return compatibility(S_w, denom_w, floor_w, pairs, trace_w, None, tol, message)
