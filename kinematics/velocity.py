"""Angular velocity from point velocities, and velocity compatibility (eqs. 8.6–8.20).

Two formulations:

* the trace form D ω = vect(Ṗ) with D = ½[tr(P)1 − P] (8.9–8.12), exactly three points;
  it has *formulation singularities* (tr P = 0, tr P² = tr² P) even for non-collinear points;
* the robust form ½ J ω = vect(Ṗ Pᵀ) with J = tr(R)1 − R, R = P Pᵀ (8.18–8.20), any n ≥ 3;
  J is singular only for collinear points. For n > 3 (or data that are not exactly rigid)
  it is the least-squares estimate: it minimises Σ‖ṗ_i − ċ − ω × (p_i − c)‖², whose normal
  equations are J ω = Σ (p_i − c) × (ṗ_i − ċ) = 2 vect(Ṗ Pᵀ).

All tolerances are dimensionless (scale-free): the same verdict in millimetres and metres.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import CollinearPointsError, FormulationSingularError, InputError
from kinematics.matrices import D_matrix, J_matrix, P_matrix, R_matrix, as_point_array, solve3, vect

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
    J = J_matrix(R_matrix(P))
    half_trace = 0.5 * np.trace(J, axis1=-2, axis2=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.linalg.det(J) / half_trace**3
    return np.sqrt(np.clip(np.where(half_trace > 0, ratio, 0.0), 0.0, None))


def rcond_frobenius(A: np.ndarray) -> np.ndarray:
    """3 / (‖A‖_F ‖A⁻¹‖_F) = 3|det A| / (‖A‖_F ‖adj A‖_F): 1 for a multiple of 1, 0 if singular."""
    r0, r1, r2 = A[..., 0, :], A[..., 1, :], A[..., 2, :]
    adj = np.stack([np.cross(r1, r2), np.cross(r2, r0), np.cross(r0, r1)], axis=-2)
    det = np.sum(r0 * adj[..., 0, :], axis=-1)
    n_a = np.linalg.norm(A, axis=(-2, -1))
    n_adj = np.linalg.norm(adj, axis=(-2, -1))
    # ‖adj A‖ ≈ σ₁σ₂: when it is at round-off level A has rank ≤ 1 and det/adj means nothing.
    rank_le_1 = n_adj <= 1e-12 * n_a**2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(rank_le_1 | (n_a == 0), 0.0, 3.0 * np.abs(det) / (n_a * n_adj))


def _check_pair(points: object, velocities: object, names: tuple[str, str]) -> tuple[np.ndarray, np.ndarray]:
    p = as_point_array(points, names[0])
    v = as_point_array(velocities, names[1])
    if p.shape != v.shape:
        raise InputError(f"expected the shape of {names[0]}, {p.shape}, got {v.shape}", names[1])
    return p, v


def omega_robust(points: object, velocities: object) -> np.ndarray:
    """ω = 2 J⁻¹ vect(Ṗ Pᵀ) (8.18–8.20); least squares for n > 3. Batches (..., n, 3) allowed.

    Raises :class:`CollinearPointsError` if the points (any set of the batch) are collinear
    or coincident.
    """
    p, v = _check_pair(points, velocities, ("points", "velocities"))
    P, P_dot = P_matrix(p), P_matrix(v)
    J = J_matrix(R_matrix(P))
    bad = collinearity(P) < COLLINEAR_TOL
    if np.any(bad):
        where = "" if bad.ndim == 0 else f" (set {tuple(int(k) for k in np.argwhere(bad)[0])})"
        raise CollinearPointsError(
            f"the points are collinear or coincident{where}: J = tr(R)1 − R is singular and the "
            "component of ω along their line is not determined"
        )
    omega, _ = solve3(J, 2.0 * vect(P_dot @ np.swapaxes(P, -1, -2)))
    return omega


def omega_trace(points: object, velocities: object) -> np.ndarray:
    """ω from D ω = vect(Ṗ), D = ½[tr(P)1 − P] (8.9–8.10), for exactly three points.

    Raises :class:`FormulationSingularError` when D is singular (reciprocal condition number
    below ``TRACE_SINGULAR_TOL``), e.g. tr P = 0 or tr P² = tr² P (8.12), which can happen for
    non-collinear points (Exercise 8.2); the robust form still answers there.
    """
    p, v = _check_pair(points, velocities, ("points", "velocities"))
    if p.shape[-2] != 3:
        raise InputError(f"the trace form takes exactly 3 points, got {p.shape[-2]}", "points")
    P, P_dot = P_matrix(p), P_matrix(v)
    D = D_matrix(P)
    if np.any(rcond_frobenius(D) < TRACE_SINGULAR_TOL):
        raise FormulationSingularError(trace_singularity_reason(P))
    omega, _ = solve3(D, vect(P_dot))
    return omega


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


def velocity_compatibility_residual(points: object, velocities: object) -> np.ndarray:
    """‖PᵀṖ + ṖᵀP‖_F / (2‖P‖_F‖Ṗ‖_F) (Theorem 8.2.2, eq. 8.15), in [0, 1]. Batches allowed.

    Relative velocities below ``COMPATIBILITY_TOL`` × the speeds themselves count as zero
    (a translation), which is compatible: residual 0.
    """
    p, v = _check_pair(points, velocities, ("points", "velocities"))
    P, P_dot = P_matrix(p), P_matrix(v)
    S = np.swapaxes(P, -1, -2) @ P_dot
    S = S + np.swapaxes(S, -1, -2)
    nP = np.linalg.norm(P, axis=(-2, -1))
    nPd = np.linalg.norm(P_dot, axis=(-2, -1))
    floor = COMPATIBILITY_TOL * np.linalg.norm(v, axis=(-2, -1))
    denom = 2.0 * nP * nPd
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((nPd > floor) & (denom > 0), np.linalg.norm(S, axis=(-2, -1)) / denom, 0.0)
