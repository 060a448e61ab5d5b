"""Angular acceleration from point accelerations, and acceleration compatibility (8.21–8.33).

* trace form: D ω̇ = vect(W), W = P̈ − Ω² P (8.24b, 8.26–8.27), exactly three points;
* robust form: ½ J ω̇ = vect(P̈ Pᵀ − Ω² R) (8.30–8.33), any n ≥ 3 (least squares for n > 3:
  it minimises Σ‖p̈_i − c̈ − Ω²(p_i − c) − ω̇ × (p_i − c)‖² for the given ω).

As in :mod:`kinematics.velocity`, every verdict is also judged against the data's round-off
floor (:mod:`kinematics.precision`) and extreme magnitudes are handled on offsets scaled
exactly by powers of two, the two kinds of term of W (P̈ and Ω²P) brought to one unit.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import InputError
from kinematics.matrices import (
    D_matrix,
    as_point_array,
    cross,
    cross_product_matrix,
    solve3,
    vect,
)
from kinematics.precision import (
    ZERO_E,
    acceleration_floor_batched,
    beta_batched,
    centred_normalised,
    error_batched,
    normalise,
)
from kinematics.velocity import (
    _raise_if_collinear,
    _raise_if_singular_D,
    _raise_if_unrepresentable,
    _solve_or_rescale,
    _solve_scaled,
    blockwise,
    centroid_n,
    sum_cross,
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
    with np.errstate(over="ignore", invalid="ignore"):  # out-of-range sets are redone
        c = centroid_n(p)
        r = p - c
        w_b = np.broadcast_to(w[..., None, :], r.shape)
        w_cols = (a - centroid_n(a)) - cross(w_b, cross(w_b, r))
        rhs = sum_cross(r, w_cols)
    return _solve_or_rescale(c, r, rhs, _omega_dot_scaled, p, a, w)


def _scaled_W(p: np.ndarray, a: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """Offsets r (unit 2^EP) and the columns of W (unit 2^EU), both scaled exactly to size ~1:
    EU = max(E_P̈, 2E_ω + EP) puts P̈ and Ω²P in one unit without overflow."""
    r, EP, nx, nr = centred_normalised(p)
    rdd, EA, _, _ = centred_normalised(a)
    ws, Ew = normalise(w[..., None, :])
    ws = ws[..., 0, :]
    Ew = np.where(np.any(ws != 0, axis=-1), Ew, ZERO_E)
    EU = np.maximum(EA, 2 * Ew + EP)
    k_a = np.ldexp(1.0, EA - EU)[..., None, None]
    k_w = np.ldexp(1.0, 2 * Ew + EP - EU)[..., None, None]
    w_b = np.broadcast_to(ws[..., None, :], r.shape)
    w_cols = rdd * k_a - cross(w_b, cross(w_b, r)) * k_w
    return r, EP, nx, nr, w_cols, EU


def _omega_dot_scaled(p: np.ndarray, a: np.ndarray,
                      w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r, EP, nx, nr, w_cols, EU = _scaled_W(p, a, w)
    return _solve_scaled(r, sum_cross(r, w_cols), EP, nx, nr, EU - EP, "ω̇", "accelerations")


def omega_dot_robust(points: object, accelerations: object, omega: object) -> np.ndarray:
    """ω̇ = 2 J⁻¹ vect(P̈ Pᵀ − Ω² R) (8.31–8.33); least squares for n > 3. Batches allowed.

    Uses 2 vect(P̈Pᵀ − Ω²R) = 2 vect(W Pᵀ) = Σ (p_i − c) × w_i, w_i the columns of W (8.24b).
    Collinear points (also to within their round-off) raise :class:`CollinearPointsError`.
    """
    p, a, w = _inputs(points, accelerations, omega)
    w = np.broadcast_to(w, p.shape[:-2] + (3,))
    omega_dot, ratio = blockwise(_omega_dot_block, p, a, w)
    _raise_if_collinear(ratio, "ω̇")
    return omega_dot


def omega_dot_trace(points: object, accelerations: object, omega: object) -> np.ndarray:
    """ω̇ = D⁻¹ vect(P̈ − Ω² P) (8.26–8.27), exactly three points.

    Raises :class:`FormulationSingularError` where D is singular (same D and the same
    round-off floor as in :func:`~kinematics.velocity.omega_trace`).
    """
    p, a, w = _inputs(points, accelerations, omega)
    if p.shape[-2] != 3:
        raise InputError(f"the trace form takes exactly 3 points, got {p.shape[-2]}", "points")
    w = np.broadcast_to(w, p.shape[:-2] + (3,))
    r, EP, nx, nr, w_cols, EU = _scaled_W(p, a, w)
    P = np.swapaxes(r, -1, -2)
    D = D_matrix(P)
    _raise_if_singular_D(D, P, beta_batched(nx, nr, EP, 3))
    omega_dot_s, _ = solve3(D, vect(np.swapaxes(w_cols, -1, -2)))
    with np.errstate(over="ignore"):
        omega_dot = np.ldexp(omega_dot_s, (EU - EP)[..., None])
    _raise_if_unrepresentable(omega_dot, np.ones(omega_dot.shape[:-1]), "ω̇", "accelerations")
    return omega_dot


def _acceleration_parts(
    points: object, velocities: object, accelerations: object,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The scaled matrix of (8.28), its scale 2‖P‖‖P̈‖ + 2‖Ṗ‖² split as (pa, vv), and its
    round-off floor (at most 1)."""
    p = as_point_array(points, "points")
    v = as_point_array(velocities, "velocities")
    a = as_point_array(accelerations, "accelerations")
    for name, x in (("velocities", v), ("accelerations", a)):
        if x.shape != p.shape:
            raise InputError(f"expected the shape of points, {p.shape}, got {x.shape}", name)
    n = p.shape[-2]
    r, EP, nx, nr = centred_normalised(p)
    rd, EV, nxd, nrd = centred_normalised(v)
    rdd, EA, nxdd, nrdd = centred_normalised(a)
    EU = np.maximum(EA, 2 * EV - EP)  # one unit for PᵀP̈ and ṖᵀṖ (8.28)
    k_a, k_v = np.ldexp(1.0, EA - EU), np.ldexp(1.0, 2 * EV - EP - EU)
    PtA = r @ np.swapaxes(rdd, -1, -2)
    S = (PtA + np.swapaxes(PtA, -1, -2)) * k_a[..., None, None] \
        + 2.0 * (rd @ np.swapaxes(rd, -1, -2)) * k_v[..., None, None]
    pa, vv = 2.0 * nr * nrdd * k_a, 2.0 * nrd * nrd * k_v
    floor = acceleration_floor_batched(nr, error_batched(nx, EP, n),
                                       nrdd, error_batched(nxdd, EA, n),
                                       nrd, error_batched(nxd, EV, n), k_a, k_v)
    return S, pa, vv, np.minimum(floor, 1.0)


def acceleration_compatibility_residual(points: object, velocities: object,
                                        accelerations: object) -> np.ndarray:
    """‖P̈ᵀP + 2ṖᵀṖ + PᵀP̈‖_F / (2‖P‖_F‖P̈‖_F + 2‖Ṗ‖_F²) (eq. 8.28), in [0, 1]. Batches
    allowed; compare it with max(tol, :func:`acceleration_round_off_floor`)."""
    S, pa, vv, _ = _acceleration_parts(points, velocities, accelerations)
    denom = pa + vv
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(denom > 0, np.linalg.norm(S, axis=(-2, -1)) / denom, 0.0)


def acceleration_round_off_floor(points: object, velocities: object,
                                 accelerations: object) -> np.ndarray:
    """The round-off floor of :func:`acceleration_compatibility_residual` (8.28), in [0, 1]
    (:func:`kinematics.precision.acceleration_floor`, batched). Batches allowed."""
    return _acceleration_parts(points, velocities, accelerations)[3]
