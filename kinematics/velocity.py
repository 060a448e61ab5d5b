"""Angular velocity from point velocities, and velocity compatibility (eqs. 8.6–8.20).

Two formulations:

* the trace form D ω = vect(Ṗ) with D = ½[tr(P)1 − P] (8.9–8.12), exactly three points;
  it has *formulation singularities* (tr P = 0, tr P² = tr² P) even for non-collinear points;
* the robust form ½ J ω = vect(Ṗ Pᵀ) with J = tr(R)1 − R, R = P Pᵀ (8.18–8.20), any n ≥ 3;
  J is singular only for collinear points. For n > 3 (or data that are not exactly rigid)
  it is the least-squares estimate: it minimises Σ‖ṗ_i − ċ − ω × (p_i − c)‖², whose normal
  equations are J ω = Σ (p_i − c) × (ṗ_i − ċ) = 2 vect(Ṗ Pᵀ).

All tolerances are dimensionless (scale-free): the same verdict in millimetres and metres.
Each verdict made here (collinear points, a singular D, a translation) is also judged against
the round-off floor of the data (:mod:`kinematics.precision`), and sets whose magnitudes would
overflow or underflow the products (det J ~ ‖P‖⁶) are computed on offsets scaled exactly by
powers of two; a result float64 cannot hold (ω beyond 1.8e308) raises :class:`InputError`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from kinematics.errors import CollinearPointsError, FormulationSingularError, InputError
from kinematics.matrices import (
    D_matrix,
    J_matrix,
    R_matrix,
    as_point_array,
    cross,
    solve3,
    vect,
)
from kinematics.precision import (
    DATA_PRECISION,
    EPS,
    beta_batched,
    centred_normalised,
    velocity_floor,
)

COLLINEAR_TOL = 1e-6
"""Points count as collinear when their spread across the best line is below this fraction of
their spread along it (√(det J / (tr J / 2)³) < COLLINEAR_TOL); ω is then not determined."""

TRACE_SINGULAR_TOL = 1e-9
"""D counts as singular when its reciprocal (Frobenius) condition number is below this."""

COMPATIBILITY_TOL = 1e-9
"""Default tolerance of every dimensionless compatibility residual."""


def collinearity(P: np.ndarray) -> np.ndarray:
    """√(det J / (tr J / 2)³): 0 for collinear or coincident points, ~1 for a well-spread set.

    Scale-free and frame-invariant; approximately the ratio of the points' spread across
    their best-fit line to their spread along it (J is singular iff the points are collinear,
    Exercise 8.12).
    """
    P = np.asarray(P, dtype=float)
    big = np.abs(P).max(axis=(-2, -1), keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):  # scale-free: P / max|P| (exact 2^k)
        P = P * np.where(big > 0, np.ldexp(1.0, -np.frexp(big)[1]), 1.0)
    J = J_matrix(R_matrix(P))
    half_trace = 0.5 * np.trace(J, axis1=-2, axis2=-1)
    cube = half_trace**3
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.linalg.det(J) / cube
    return np.sqrt(np.clip(np.where(cube > 0, ratio, 0.0), 0.0, None))


def rcond_frobenius(A: np.ndarray) -> np.ndarray:
    """3 / (‖A‖_F ‖A⁻¹‖_F) = 3|det A| / (‖A‖_F ‖adj A‖_F): 1 for a multiple of 1, 0 if singular."""
    r0, r1, r2 = A[..., 0, :], A[..., 1, :], A[..., 2, :]
    adj = np.stack([cross(r1, r2), cross(r2, r0), cross(r0, r1)], axis=-2)
    det = np.sum(r0 * adj[..., 0, :], axis=-1)
    n_a = np.linalg.norm(A, axis=(-2, -1))
    n_adj = np.linalg.norm(adj, axis=(-2, -1))
    # ‖adj A‖ ≈ σ₁σ₂: when it is at round-off level A has rank ≤ 1 and det/adj means nothing.
    rank_le_1 = n_adj <= 1e-12 * n_a**2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(rank_le_1 | (n_a == 0), 0.0, 3.0 * np.abs(det) / (n_a * n_adj))


def _check_pair(points: object, velocities: object,
                names: tuple[str, str]) -> tuple[np.ndarray, np.ndarray]:
    p = as_point_array(points, names[0])
    v = as_point_array(velocities, names[1])
    if p.shape != v.shape:
        raise InputError(f"expected the shape of {names[0]}, {p.shape}, got {v.shape}", names[1])
    return p, v


def _robust_solve(r: np.ndarray,
                  rhs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve J x = rhs with J = tr(R)1 − R, R = Σ r_i r_iᵀ, for batches of offsets r (..., n, 3).

    Written out component by component (J is symmetric: six entries, adjugate by hand): on
    large batches this is several times faster than forming J and calling ``np.linalg.solve``.
    Returns ``(x, spread, half_tr)`` with ``spread`` = √(det J / (tr J / 2)³), see
    :func:`collinearity`, and ``half_tr`` = tr J / 2 = ‖P‖_F². The offsets should be of
    moderate size (:func:`_in_range`): the products reach ‖r‖⁶.
    """
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    xx, yy, zz = _dot_n(x, x), _dot_n(y, y), _dot_n(z, z)
    xy, xz, yz = _dot_n(x, y), _dot_n(x, z), _dot_n(y, z)
    j00, j11, j22 = yy + zz, xx + zz, xx + yy
    j01, j02, j12 = -xy, -xz, -yz
    a00 = j11 * j22 - j12 * j12  # adjugate of the symmetric J
    a01 = j02 * j12 - j01 * j22
    a02 = j01 * j12 - j02 * j11
    a11 = j00 * j22 - j02 * j02
    a12 = j01 * j02 - j00 * j12
    a22 = j00 * j11 - j01 * j01
    det = j00 * a00 + j01 * a01 + j02 * a02
    half_tr = xx + yy + zz
    b0, b1, b2 = rhs[..., 0], rhs[..., 1], rhs[..., 2]
    # A det J so small that 1/det overflows belongs to collinear points (spread ~0): those
    # results are discarded by the callers.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv_det = 1.0 / det
        out = np.stack([(a00 * b0 + a01 * b1 + a02 * b2) * inv_det,
                        (a01 * b0 + a11 * b1 + a12 * b2) * inv_det,
                        (a02 * b0 + a12 * b1 + a22 * b2) * inv_det], axis=-1)
        # (tr J / 2)³ underflows only for offsets saturated far below the positions' round-off
        # (centred_normalised): coincident to round-off, spread 0 — not 0/0.
        cube = half_tr**3
        spread = np.sqrt(np.clip(np.where(cube > 0, det / cube, 0.0), 0.0, None))
    return out, spread, half_tr


_HALF_TR_RANGE = (2.0**-200, 2.0**200)
_RHS_RANGE = (2.0**-500, 2.0**500)


def _in_range(half_tr: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Sets whose unscaled arithmetic in :func:`_robust_solve` neither overflows nor underflows:
    ‖P‖² in [2⁻²⁰⁰, 2²⁰⁰] (so det J and adj J are within 2^±700) and the right-hand side zero
    or of 1-norm within [2⁻⁵⁰⁰, 2⁵⁰⁰] (so adj J · rhs / det J stays in the normal range)."""
    big = np.abs(rhs[..., 0]) + np.abs(rhs[..., 1]) + np.abs(rhs[..., 2])
    return ((half_tr >= _HALF_TR_RANGE[0]) & (half_tr <= _HALF_TR_RANGE[1])
            & (((big >= _RHS_RANGE[0]) & (big <= _RHS_RANGE[1])) | (big == 0.0)))


def _spread_ratio(spread: np.ndarray, beta_p: np.ndarray) -> np.ndarray:
    """spread / max(COLLINEAR_TOL, 2β_P): below 1 the points are collinear, or collinear to
    within their round-off (a perturbation ‖ΔP‖ ≤ β_P‖P‖ moves the spread by up to 2β_P)."""
    return spread / np.maximum(COLLINEAR_TOL, 2.0 * beta_p)


def _beta_unscaled(c: np.ndarray, half_tr: np.ndarray, n: int) -> np.ndarray:
    """β_P of :mod:`kinematics.precision` from the centroid c and ‖P‖² (in range)."""
    coeff = DATA_PRECISION + (n + 2) * EPS / 2
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return coeff * np.sqrt(1.0 + n * _dot_n(c, c) / half_tr)


def _raise_if_collinear(ratio: np.ndarray, what: str) -> None:
    bad = ratio < 1.0
    if np.any(bad):
        where = "" if bad.ndim == 0 else f" (set {tuple(int(k) for k in np.argwhere(bad)[0])})"
        raise CollinearPointsError(
            f"the points are collinear or coincident{where}: J = tr(R)1 − R is singular and "
            f"{what} is not determined"
        )


def _dot_n(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Σ_i x_i y_i over the last (points) axis: ``einsum`` is several times faster than
    ``(x * y).sum(-1)`` on a short last axis."""
    return np.einsum("...i,...i->...", x, y)


def centroid_n(x: np.ndarray) -> np.ndarray:
    """The mean over the points axis (-2), keeping it (..., 1, 3): a loop over the n points of
    whole-batch additions, several times faster than ``mean(axis=-2)`` on a short axis."""
    n = x.shape[-2]
    c = x[..., 0, :].copy()
    for k in range(1, n):
        c += x[..., k, :]
    c /= n
    return c[..., None, :]


def sum_cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Σ_i a_i × b_i over the points axis (-2): equals 2 vect(B Aᵀ) for matrices of columns."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([_dot_n(a1, b2) - _dot_n(a2, b1), _dot_n(a2, b0) - _dot_n(a0, b2),
                     _dot_n(a0, b1) - _dot_n(a1, b0)], axis=-1)


CHUNK = 1 << 14
"""Batches are processed in blocks of this many point sets, so that the intermediate arrays stay
in the processor's cache (the arithmetic is vectorised within each block)."""


def _solve_or_rescale(c: np.ndarray, r: np.ndarray, rhs: np.ndarray, rescale: Callable[
        ..., tuple[np.ndarray, np.ndarray]], *arrays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J x = rhs for the offsets r = p − c of a block, with the collinearity ratio; the sets
    whose magnitudes leave :func:`_in_range` are redone by ``rescale(*arrays[sets])``."""
    with np.errstate(over="ignore", invalid="ignore"):
        out, spread, half_tr = _robust_solve(r, rhs)
        ratio = np.asarray(_spread_ratio(spread, _beta_unscaled(c[..., 0, :], half_tr,
                                                                r.shape[-2])))
        ok = _in_range(half_tr, rhs)
    if not ok.all():
        bad = ~ok
        out[bad], ratio[bad] = rescale(*(x[bad] for x in arrays))
    return out, ratio


def _omega_robust_block(p: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ω and the collinearity ratio (:func:`_spread_ratio`) of a block of sets."""
    with np.errstate(over="ignore", invalid="ignore"):  # out-of-range sets are redone
        c = centroid_n(p)
        r = p - c
        rhs = sum_cross(r, v - centroid_n(v))
    return _solve_or_rescale(c, r, rhs, _omega_robust_scaled, p, v)


def _omega_robust_scaled(p: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_omega_robust_block` for any magnitudes: offsets scaled exactly to size ~1."""
    r, EP, nx, nr = centred_normalised(p)
    rd, EV, _, _ = centred_normalised(v)
    return _solve_scaled(r, sum_cross(r, rd), EP, nx, nr, EV - EP, "ω", "velocities")


def _solve_scaled(r: np.ndarray, rhs: np.ndarray, EP: np.ndarray, nx: np.ndarray,
                  nr: np.ndarray, E: np.ndarray, what: str,
                  where: str) -> tuple[np.ndarray, np.ndarray]:
    """J x = rhs on scaled offsets r (:func:`~kinematics.precision.centred_normalised` gave
    EP, nx, nr), the result times 2^E, and the collinearity ratio."""
    out, spread, _ = _robust_solve(r, rhs)
    ratio = _spread_ratio(spread, beta_batched(nx, nr, EP, r.shape[-2]))
    with np.errstate(over="ignore"):
        x = np.ldexp(out, E[..., None])
    _raise_if_unrepresentable(x, ratio, what, where)
    return x, ratio


def _raise_if_unrepresentable(x: np.ndarray, ratio: np.ndarray, what: str, where: str) -> None:
    """InputError for sets (not collinear) whose result overflows float64."""
    bad = ~np.isfinite(x).all(axis=-1) & (ratio >= 1.0)
    if np.any(bad):
        raise InputError(f"{what} is beyond the float64 range (about 1.8e308) for at least one "
                         "set: the data's magnitudes are too far apart", where)


def blockwise(kernel, *arrays: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Apply ``kernel(*arrays) -> (x (..., 3), ratio (...))`` block by block over the batch.

    The batch shape is that of ``arrays[0]`` without its last two axes; every array must
    start with it.
    """
    batch = arrays[0].shape[:-2]
    size = int(np.prod(batch)) if batch else 1
    if size <= CHUNK:
        return kernel(*arrays)
    flat = [a.reshape((size,) + a.shape[len(batch):]) for a in arrays]
    x = np.empty((size, 3))
    ratio = np.empty(size)
    for start in range(0, size, CHUNK):
        block = slice(start, start + CHUNK)
        x[block], ratio[block] = kernel(*(a[block] for a in flat))
    return x.reshape(batch + (3,)), ratio.reshape(batch)


def omega_robust(points: object, velocities: object) -> np.ndarray:
    """ω = 2 J⁻¹ vect(Ṗ Pᵀ) (8.18–8.20); least squares for n > 3. Batches (..., n, 3) allowed.

    Uses 2 vect(Ṗ Pᵀ) = Σ (p_i − c) × (ṗ_i − ċ). Raises :class:`CollinearPointsError` if the
    points (any set of the batch) are collinear or coincident, also to within their round-off
    (spread below max(COLLINEAR_TOL, 2β_P)); :class:`InputError` if ω overflows float64.
    """
    p, v = _check_pair(points, velocities, ("points", "velocities"))
    omega, ratio = blockwise(_omega_robust_block, p, v)
    _raise_if_collinear(ratio, "the component of ω along their line")
    return omega


def omega_trace(points: object, velocities: object) -> np.ndarray:
    """ω from D ω = vect(Ṗ), D = ½[tr(P)1 − P] (8.9–8.10), for exactly three points.

    Raises :class:`FormulationSingularError` when D is singular (reciprocal condition number
    below ``TRACE_SINGULAR_TOL``, or below its round-off floor 12β_P), e.g. tr P = 0 or
    tr P² = tr² P (8.12), which can happen for non-collinear points (Exercise 8.2); the robust
    form still answers there. Computed on offsets scaled exactly to size ~1.
    """
    p, v = _check_pair(points, velocities, ("points", "velocities"))
    if p.shape[-2] != 3:
        raise InputError(f"the trace form takes exactly 3 points, got {p.shape[-2]}", "points")
    r, EP, nx, nr = centred_normalised(p)
    rd, EV, _, _ = centred_normalised(v)
    P, P_dot = np.swapaxes(r, -1, -2), np.swapaxes(rd, -1, -2)
    D = D_matrix(P)
    _raise_if_singular_D(D, P, beta_batched(nx, nr, EP, 3))
    omega_s, _ = solve3(D, vect(P_dot))
    with np.errstate(over="ignore"):
        omega = np.ldexp(omega_s, (EV - EP)[..., None])
    _raise_if_unrepresentable(omega, np.ones(omega.shape[:-1]), "ω", "velocities")
    return omega


def _raise_if_singular_D(D: np.ndarray, P: np.ndarray, beta_p: np.ndarray) -> None:
    """FormulationSingularError naming the first set whose D is singular, also to within the
    positions' round-off: ‖ΔD‖_F ≤ 2‖ΔP‖_F and ‖D‖_F ≥ ‖P‖_F/2 move rcond by up to 12β_P."""
    bad = rcond_frobenius(D) < np.maximum(TRACE_SINGULAR_TOL, 12.0 * beta_p)
    if np.any(bad):
        k = tuple(int(t) for t in np.argwhere(bad)[0]) if bad.ndim else ()
        raise FormulationSingularError(trace_singularity_reason(P[k]))


def trace_singularity_reason(P: np.ndarray) -> str:
    """Plain-words reason why D = ½[tr(P)1 − P] is singular for this (3, 3) P (8.11–8.12)."""
    scale = float(np.sum(P * P))
    tr = float(np.trace(P))
    if scale == 0.0:
        return "D is singular: the points coincide"
    if float(collinearity(P)) < COLLINEAR_TOL:
        return "D is singular because the points are collinear (tr P² = tr² P, Exercise 8.3)"
    if tr * tr <= TRACE_SINGULAR_TOL * scale:
        return ("D is singular here although the points are not collinear: tr P = 0, so "
                "D = −P/2 and P is singular (8.10); the robust form still answers")
    return ("D is singular here although the points are not collinear: tr P² = tr² P in this "
            "frame (8.12); the robust form still answers")


def _velocity_parts(points: object, velocities: object) -> tuple[np.ndarray, ...]:
    p, v = _check_pair(points, velocities, ("points", "velocities"))
    n = p.shape[-2]
    r, EP, nx, nr = centred_normalised(p)
    rd, EV, nxd, nrd = centred_normalised(v)
    return r, rd, nr, nrd, beta_batched(nx, nr, EP, n), beta_batched(nxd, nrd, EV, n)


def velocity_compatibility_residual(points: object, velocities: object) -> np.ndarray:
    """‖PᵀṖ + ṖᵀP‖_F / (2‖P‖_F‖Ṗ‖_F) (Theorem 8.2.2, eq. 8.15), in [0, 1]. Batches allowed.

    Relative velocities at the round-off level of the velocities themselves (β_Ṗ ≥ 1,
    :mod:`kinematics.precision`) are a translation, which is compatible: residual 0. Compare
    the residual with max(tol, :func:`velocity_round_off_floor`).
    """
    r, rd, nr, nrd, _, beta_v = _velocity_parts(points, velocities)
    K = r @ np.swapaxes(rd, -1, -2)  # PᵀṖ, P's columns being the rows of r
    S = K + np.swapaxes(K, -1, -2)
    denom = 2.0 * nr * nrd
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((beta_v < 1.0) & (denom > 0),
                        np.linalg.norm(S, axis=(-2, -1)) / denom, 0.0)


def velocity_round_off_floor(points: object, velocities: object) -> np.ndarray:
    """The round-off floor of :func:`velocity_compatibility_residual` (8.15), in [0, 1]:
    1.01(β_P + β_Ṗ + 3β_Pβ_Ṗ) + 4ε (:func:`kinematics.precision.velocity_floor`). Batches
    allowed."""
    _, _, _, _, beta_p, beta_v = _velocity_parts(points, velocities)
    return np.minimum(velocity_floor(beta_p, beta_v), 1.0)
