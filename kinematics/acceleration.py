"""Angular acceleration from point accelerations, and acceleration compatibility (8.21–8.33).

* trace form: D ω̇ = vect(W), W = P̈ − Ω² P (8.24b, 8.26–8.27), exactly three points;
* robust form: ½ J ω̇ = vect(P̈ Pᵀ − Ω² R) (8.30–8.33), any n ≥ 3 (least squares for n > 3:
  it minimises Σ‖p̈_i − c̈ − Ω²(p_i − c) − ω̇ × (p_i − c)‖² for the given ω).
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import FormulationSingularError, InputError
from kinematics.matrices import (
    D_matrix,
    P_matrix,
    as_point_array,
    cross,
    cross_product_matrix,
    solve3,
    vect,
)
from kinematics.velocity import (
    COMPATIBILITY_TOL,
    TRACE_SINGULAR_TOL,
    _raise_if_collinear,
    _robust_solve,
    blockwise,
    rcond_frobenius,
    sum_cross,
    trace_singularity_reason,
)


def _inputs(points: object, accelerations: object,
            omega: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p = as_point_array(points, "points")
    a = as_point_array(accelerations, "accelerations")
    if a.shape != p.shape:
        raise InputError(f"expected the shape of points, {p.shape}, got {a.shape}", "accelerations")
    w = np.asarray(omega, dtype=float)
    if w.shape[-1:] != (3,) or not np.all(np.isfinite(w)):
        raise InputError("expected a finite 3-vector", "omega")
    return p, a, w


def W_matrix(P: np.ndarray, P_ddot: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """W = P̈ − Ω² P (8.24b), so that Ω̇ P = W (8.24a)."""
    Omega = cross_product_matrix(omega)
    return P_ddot - Omega @ Omega @ P


def _omega_dot_block(p: np.ndarray, a: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r = p - p.mean(axis=-2, keepdims=True)
    w_b = np.broadcast_to(w[..., None, :], r.shape)
    w_cols = (a - a.mean(axis=-2, keepdims=True)) - cross(w_b, cross(w_b, r))
    return _robust_solve(r, sum_cross(r, w_cols))


def omega_dot_robust(points: object, accelerations: object, omega: object) -> np.ndarray:
    """ω̇ = 2 J⁻¹ vect(P̈ Pᵀ − Ω² R) (8.31–8.33); least squares for n > 3. Batches allowed.

    Uses 2 vect(P̈Pᵀ − Ω²R) = 2 vect(W Pᵀ) = Σ (p_i − c) × w_i, w_i the columns of W (8.24b).
    """
    p, a, w = _inputs(points, accelerations, omega)
    w = np.broadcast_to(w, p.shape[:-2] + (3,))
    omega_dot, spread = blockwise(_omega_dot_block, p, a, w)
    _raise_if_collinear(spread, "ω̇")
    return omega_dot


def omega_dot_trace(points: object, accelerations: object, omega: object) -> np.ndarray:
    """ω̇ = D⁻¹ vect(P̈ − Ω² P) (8.26–8.27), exactly three points.

    Raises :class:`FormulationSingularError` where D is singular (same D as in 8.10).
    """
    p, a, w = _inputs(points, accelerations, omega)
    if p.shape[-2] != 3:
        raise InputError(f"the trace form takes exactly 3 points, got {p.shape[-2]}", "points")
    P = P_matrix(p)
    D = D_matrix(P)
    if np.any(rcond_frobenius(D) < TRACE_SINGULAR_TOL):
        raise FormulationSingularError(trace_singularity_reason(P))
    omega_dot, _ = solve3(D, vect(W_matrix(P, P_matrix(a), w)))
    return omega_dot


def acceleration_compatibility_residual(points: object, velocities: object,
                                        accelerations: object) -> np.ndarray:
    """‖P̈ᵀP + 2ṖᵀṖ + PᵀP̈‖_F / (2‖P‖_F‖P̈‖_F + 2‖Ṗ‖_F²) (eq. 8.28). Batches allowed."""
    p = as_point_array(points, "points")
    v = as_point_array(velocities, "velocities")
    a = as_point_array(accelerations, "accelerations")
    P, P_dot, P_ddot = P_matrix(p), P_matrix(v), P_matrix(a)
    PtA = np.swapaxes(P, -1, -2) @ P_ddot
    S = PtA + np.swapaxes(PtA, -1, -2) + 2.0 * np.swapaxes(P_dot, -1, -2) @ P_dot
    nP = np.linalg.norm(P, axis=(-2, -1))
    nPd = np.linalg.norm(P_dot, axis=(-2, -1))
    nPdd = np.linalg.norm(P_ddot, axis=(-2, -1))
    nPd = np.where(nPd > COMPATIBILITY_TOL * np.linalg.norm(v, axis=(-2, -1)), nPd, 0.0)
    nPdd = np.where(nPdd > COMPATIBILITY_TOL * np.linalg.norm(a, axis=(-2, -1)), nPdd, 0.0)
    denom = 2.0 * nP * nPdd + 2.0 * nPd**2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(denom > 0, np.linalg.norm(S, axis=(-2, -1)) / denom, 0.0)
