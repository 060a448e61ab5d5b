"""The proof exercises as live identities: both sides for the data at hand (Exercises 8.4,
8.5, 8.9, 8.10).

Each check returns an :class:`IdentityCheck`: the two sides, their difference and a
*scale-free* verdict — the difference divided by a size of the same dimension built from the
data (‖P‖‖Ṗ‖ for tr(PṖᵀ), ‖ω‖²‖P‖ for vect(Ω²P), …), compared with :data:`IDENTITY_TOL` or
with the round-off floor of the data (16ε relative per coordinate, as in
:mod:`kinematics.precision`), whichever is larger. Millimetres and metres give the same
verdict.

* Exercise 8.4 (Theorem 8.2.3, eq. 8.16): tr(PṖᵀ) = 0 — :func:`orthogonality_check`; it is
  *necessary* for rigidity, not sufficient: :func:`orthogonal_strain` adds to any velocities
  a non-rigid strain field that keeps tr(PṖᵀ) as it was.
* Exercise 8.5: vect(Ω²P) = Ḋω, Ḋ = ½[tr(Ṗ)1 − Ṗ] (8.10 differentiated) —
  :func:`omega_squared_check`.
* Exercise 8.9: J = Σ(‖rᵢ‖²1 − rᵢrᵢᵀ) = tr(R)1 − R (a), J̇ = RΩ − ΩR (b),
  J̈ = RΩ̇ − Ω̇R − Ω²R − RΩ² + 2ΩRΩ (c) — :func:`inertia_check`,
  :func:`inertia_rate_check`, :func:`inertia_acceleration_check` (the formulas against the
  derivatives of J computed from the data, Ṙ = ṖPᵀ + PṖᵀ, R̈ = P̈Pᵀ + 2ṖṖᵀ + PP̈ᵀ), and
  :func:`inertia_along` (the formulas against central finite differences of J along the
  integrated motion of :mod:`kinematics.motion`); :func:`inertia_ellipsoid` for drawing J.
* Exercise 8.10: D f = −vect(M) — :func:`wrench_trace_check`, and
  :func:`trace_form_diagnosis`, which says whether D is singular and why (tr P = 0,
  tr P² = tr²P, collinear points).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from kinematics.errors import CollinearPointsError, InputError
from kinematics.forward import as_vector
from kinematics.matrices import (
    D_matrix,
    J_matrix,
    P_matrix,
    R_matrix,
    as_point_array,
    cross_product_matrix,
    vect,
)
from kinematics.motion import Motion, poses
from kinematics.precision import DATA_PRECISION, EPS
from kinematics.velocity import COLLINEAR_TOL, TRACE_SINGULAR_TOL, collinearity, rcond_frobenius

__all__ = [
    "FD_TOL", "IDENTITY_TOL", "IdentityCheck", "InertiaEllipsoid", "InertiaTrack",
    "LiveIdentities", "live_identities",
    "TraceDiagnosis", "TraceKind", "inertia_acceleration", "inertia_acceleration_check",
    "inertia_along", "inertia_check", "inertia_ellipsoid", "inertia_rate",
    "inertia_rate_check", "inertia_tensor", "omega_squared_check", "orthogonal_strain",
    "orthogonality_check", "trace_form_diagnosis", "wrench_trace_check",
]

IDENTITY_TOL = 1e-9
"""Relative difference up to which an identity holds (above the data's round-off floor)."""

FD_TOL = 1e-5
"""Relative difference up to which a formula agrees with the finite differences of
:func:`inertia_along` (their truncation error is about 10⁻⁷ at the step used)."""

FD_TURN = 1e-3
"""The finite-difference step of :func:`inertia_along`, as the angle the body turns in it."""


@dataclass(frozen=True)
class IdentityCheck:
    """Both sides of one identity for the data at hand, and the verdict."""

    equation: str
    """The book's label: ``"8.16"``, ``"Exercise 8.5"``, ``"Exercise 8.9 (b)"``, …"""
    lhs: np.ndarray
    """The left side (a 0-d array for a scalar, (3,) or (3, 3))."""
    rhs: np.ndarray
    difference: np.ndarray
    """lhs − rhs."""
    scale: float
    """The size of the same dimension the difference is measured against."""
    relative: float
    """‖lhs − rhs‖ / scale (0 when the scale is 0: both sides are then 0)."""
    tolerance: float
    """max(:data:`IDENTITY_TOL` or the caller's, the round-off floor of the data)."""

    @property
    def holds(self) -> bool:
        return self.relative <= self.tolerance


def _check(equation: str, lhs: np.ndarray, rhs: np.ndarray, scale: float,
           floor: float = 0.0, tol: float = IDENTITY_TOL) -> IdentityCheck:
    lhs, rhs = np.asarray(lhs, float), np.asarray(rhs, float)
    diff = lhs - rhs
    size = float(np.sqrt(np.sum(diff * diff)))
    relative = size / scale if scale > 0.0 else (0.0 if size == 0.0 else math.inf)
    return IdentityCheck(equation, lhs, rhs, diff, float(scale), float(relative),
                         max(tol, floor))


def _fro(x: np.ndarray) -> float:
    return float(np.sqrt(np.sum(np.asarray(x, float) ** 2)))


def _beta(rows: np.ndarray, offsets: np.ndarray) -> float:
    """Relative precision of the offsets from the centroid (:mod:`kinematics.precision`)."""
    size = _fro(offsets)
    if size == 0.0:
        return 0.0
    return min(1.0, (DATA_PRECISION + 1.5 * EPS) * _fro(rows) / size)


def _three(points: object, name: str = "points") -> np.ndarray:
    p = as_point_array(points, name)
    if p.ndim != 2 or p.shape[0] != 3:
        raise InputError(f"the trace form takes exactly 3 points, got shape {p.shape}", name)
    return p


def _same_shape(points: np.ndarray, other: object, name: str) -> np.ndarray:
    v = as_point_array(other, name, 1)
    if v.shape != points.shape:
        raise InputError(f"expected shape {points.shape} (one row per point), got {v.shape}",
                         name)
    return v


# ----------------------------------------------------------------------------- Exercise 8.4


def orthogonality_check(points: object, velocities: object) -> IdentityCheck:
    """tr(PṖᵀ) = 0 (Theorem 8.2.3, eq. 8.16; Exercise 8.4): P and Ṗ are orthogonal in the
    inner product (A, B) = tr(ABᵀ) (8.17). Measured against ‖P‖_F‖Ṗ‖_F, so ``relative`` is the
    cosine of the angle between P and Ṗ. Any n ≥ 3 points."""
    p = as_point_array(points, "points")
    v = _same_shape(p, velocities, "velocities")
    P, Pd = P_matrix(p), P_matrix(v)
    lhs = np.asarray(np.trace(P @ Pd.T))
    floor = 4.0 * (_beta(p, P) + _beta(v, Pd)) + 8.0 * EPS
    return _check("8.16", lhs, np.asarray(0.0), _fro(P) * _fro(Pd), floor)


def orthogonal_strain(points: object, velocities: object, amount: float = 1.0) -> np.ndarray:
    """Velocities ṗᵢ + S(pᵢ − c) with S symmetric, S ≠ O and tr(SR) = 0 (R = PPᵀ, 8.18): a
    pure strain that changes the lengths (not rigid: PᵀSP is symmetric, not skew) yet keeps
    tr(PṖᵀ) unchanged, since tr(P(SP)ᵀ) = tr(SR) = 0. So tr(PṖᵀ) = 0 (Exercise 8.4) is
    necessary for rigidity, not sufficient. With R's eigenvalues r₁ ≥ r₂ and unit
    eigenvectors u₁, u₂, S = s (r₂u₁u₁ᵀ − r₁u₂u₂ᵀ)/(r₁ + r₂), s = ``amount`` × (the data's
    rate, ‖Ṗ‖_F/‖P‖_F, or 1 when Ṗ = O). Raises :class:`CollinearPointsError` for collinear
    points (then r₂ = 0 and S would stretch only along their line, which is rigid-incompatible
    but changes tr(PṖᵀ))."""
    p = as_point_array(points, "points")
    v = _same_shape(p, velocities, "velocities")
    if not (isinstance(amount, (int, float)) and math.isfinite(amount) and amount != 0):
        raise InputError(f"expected a nonzero finite number, got {amount!r}", "amount")
    P, Pd = P_matrix(p), P_matrix(v)
    if _fro(P) == 0.0 or float(collinearity(P)) < COLLINEAR_TOL:
        raise CollinearPointsError("the points are collinear: no strain keeps tr(PṖᵀ) and "
                                   "changes the lengths across their line")
    lam, vecs = np.linalg.eigh(R_matrix(P))
    r1, r2 = float(lam[2]), float(lam[1])
    u1, u2 = vecs[:, 2], vecs[:, 1]
    rate = _fro(Pd) / _fro(P) or 1.0
    S = amount * rate * (r2 * np.outer(u1, u1) - r1 * np.outer(u2, u2)) / (r1 + r2)
    return v + (p - p.mean(axis=0)) @ S.T


# ----------------------------------------------------------------------------- Exercise 8.5


def omega_squared_check(points: object, velocities: object, omega: object) -> IdentityCheck:
    """vect(Ω²P) = Ḋω (Exercise 8.5), Ḋ = ½[tr(Ṗ)1 − Ṗ] the rate of D (8.10): with Ṗ = ΩP
    (8.6), Theorem A.1 (8.8) with S = Ω, A = ΩP gives vect(Ω(ΩP)) = ½[tr(ΩP)1 − ΩP]ω. The left
    side uses the positions and ω, the right side the velocities: they agree when Ṗ = ΩP, i.e.
    for rigid data with their ω. Measured against ‖ω‖²‖P‖_F; exactly 3 points."""
    p = _three(points)
    v = _same_shape(p, velocities, "velocities")
    w = as_vector(omega, "omega")
    P, Pd = P_matrix(p), P_matrix(v)
    W = cross_product_matrix(w)
    lhs = vect(W @ W @ P)
    rhs = D_matrix(Pd) @ w
    floor = 8.0 * (_beta(p, P) + _beta(v, Pd)) + 16.0 * EPS
    return _check("Exercise 8.5", lhs, rhs, float(w @ w) * _fro(P), floor)


# ----------------------------------------------------------------------------- Exercise 8.9


def inertia_tensor(points: object) -> np.ndarray:
    """The inertia tensor of unit masses at the points about their centroid C, from its
    definition: Σᵢ (‖rᵢ‖²1 − rᵢrᵢᵀ), rᵢ = pᵢ − c (Exercise 8.9 (a), left side)."""
    p = as_point_array(points, "points")
    r = p - p.mean(axis=0)
    return np.einsum("ni,ni->", r, r) * np.eye(3) - np.einsum("ni,nj->ij", r, r)


def inertia_check(points: object) -> IdentityCheck:
    """Σᵢ(‖rᵢ‖²1 − rᵢrᵢᵀ) = tr(R)1 − R (Exercise 8.9 (a), 8.19b), against tr R."""
    p = as_point_array(points, "points")
    P = P_matrix(p)
    R = R_matrix(P)
    return _check("Exercise 8.9 (a)", inertia_tensor(p), J_matrix(R), float(np.trace(R)),
                  32.0 * EPS)


def inertia_rate(points: object, omega: object) -> np.ndarray:
    """J̇ = RΩ − ΩR (Exercise 8.9 (b)): R = PPᵀ turns with the body, Ṙ = ΩR − RΩ, and
    tr R is constant."""
    p = as_point_array(points, "points")
    R = R_matrix(P_matrix(p))
    W = cross_product_matrix(as_vector(omega, "omega"))
    return R @ W - W @ R


def inertia_acceleration(points: object, omega: object, omega_dot: object) -> np.ndarray:
    """J̈ = RΩ̇ − Ω̇R − Ω²R − RΩ² + 2ΩRΩ (Exercise 8.9 (c)), the derivative of (b) with
    Ṙ = ΩR − RΩ."""
    p = as_point_array(points, "points")
    R = R_matrix(P_matrix(p))
    W = cross_product_matrix(as_vector(omega, "omega"))
    Wd = cross_product_matrix(as_vector(omega_dot, "omega_dot"))
    return R @ Wd - Wd @ R - W @ W @ R - R @ W @ W + 2.0 * W @ R @ W


def _j_of_r(Rd: np.ndarray) -> np.ndarray:
    return J_matrix(Rd)  # J is linear in R: J̇ = tr(Ṙ)1 − Ṙ, J̈ = tr(R̈)1 − R̈


def inertia_rate_check(points: object, velocities: object, omega: object) -> IdentityCheck:
    """J̇ = RΩ − ΩR (Exercise 8.9 (b)) against the rate of J the data give, tr(Ṙ)1 − Ṙ with
    Ṙ = ṖPᵀ + PṖᵀ: equal for rigid data (Ṗ = ΩP). Measured against 2‖R‖_F‖ω‖."""
    p = as_point_array(points, "points")
    v = _same_shape(p, velocities, "velocities")
    w = as_vector(omega, "omega")
    P, Pd = P_matrix(p), P_matrix(v)
    R = R_matrix(P)
    from_data = _j_of_r(Pd @ P.T + P @ Pd.T)
    floor = 8.0 * (_beta(p, P) + _beta(v, Pd)) + 16.0 * EPS
    return _check("Exercise 8.9 (b)", inertia_rate(p, w), from_data,
                  2.0 * _fro(R) * float(np.linalg.norm(w)), floor)


def inertia_acceleration_check(points: object, velocities: object, accelerations: object,
                               omega: object, omega_dot: object) -> IdentityCheck:
    """J̈ (Exercise 8.9 (c)) against the second rate of J the data give, tr(R̈)1 − R̈ with
    R̈ = P̈Pᵀ + 2ṖṖᵀ + PP̈ᵀ: equal for rigid data with their ω and ω̇. Measured against
    ‖R‖_F(6‖ω‖² + 2‖ω̇‖)."""
    p = as_point_array(points, "points")
    v = _same_shape(p, velocities, "velocities")
    a = _same_shape(p, accelerations, "accelerations")
    w, wd = as_vector(omega, "omega"), as_vector(omega_dot, "omega_dot")
    P, Pd, Pdd = P_matrix(p), P_matrix(v), P_matrix(a)
    R = R_matrix(P)
    from_data = _j_of_r(Pdd @ P.T + 2.0 * Pd @ Pd.T + P @ Pdd.T)
    floor = 16.0 * (_beta(p, P) + _beta(v, Pd) + _beta(a, Pdd)) + 32.0 * EPS
    return _check("Exercise 8.9 (c)", inertia_acceleration(p, w, wd), from_data,
                  _fro(R) * (6.0 * float(w @ w) + 2.0 * float(np.linalg.norm(wd))), floor)


@dataclass(frozen=True)
class InertiaEllipsoid:
    """J drawn: the ellipsoid xᵀJx = ρ² tr(R)/2 about the centroid (ρ² = tr(R)/n, the points'
    mean squared distance from C), whose semi-axes ρ√(tr R/(2λᵢ)) are long where the moment
    of inertia λᵢ is small. For three points at equal distance ρ from C in a plane, its
    section by that plane is the circle through them."""

    center: np.ndarray
    """(3,) the centroid C."""
    rotation: np.ndarray
    """(3, 3) proper orthogonal: its columns are J's principal axes, in the order of
    ``moments``."""
    moments: np.ndarray
    """(3,) J's eigenvalues, ascending: the principal moments of inertia."""
    semi_axes: np.ndarray
    """(3,) lengths along the columns of ``rotation``."""

    def moved(self, rotation: object, translation: object) -> InertiaEllipsoid:
        """The ellipsoid of the points moved rigidly by x ↦ Qx + d (J → QJQᵀ)."""
        Q = np.asarray(rotation, float)
        d = as_vector(translation, "translation")
        if Q.shape != (3, 3):
            raise InputError(f"expected a 3×3 rotation, got shape {Q.shape}", "rotation")
        return InertiaEllipsoid(Q @ self.center + d, Q @ self.rotation, self.moments,
                                self.semi_axes)


def inertia_ellipsoid(points: object) -> InertiaEllipsoid:
    """The ellipsoid of J = tr(R)1 − R (8.19b) of :class:`InertiaEllipsoid`. Raises
    :class:`CollinearPointsError` for collinear (or coincident) points: a principal moment is
    then 0 and its semi-axis infinite."""
    p = as_point_array(points, "points")
    P = P_matrix(p)
    if _fro(P) == 0.0 or float(collinearity(P)) < COLLINEAR_TOL:
        raise CollinearPointsError("the points are collinear: J is singular, its ellipsoid "
                                   "is unbounded along their line")
    R = R_matrix(P)
    J = J_matrix(R)
    lam, vecs = np.linalg.eigh(0.5 * (J + J.T))
    if np.linalg.det(vecs) < 0:
        vecs[:, 2] = -vecs[:, 2]
    tr = float(np.trace(R))
    rho = math.sqrt(tr / p.shape[0])
    semi = rho * np.sqrt(tr / (2.0 * np.maximum(lam, tr * 1e-300)))
    return InertiaEllipsoid(p.mean(axis=0), vecs, lam, semi)


@dataclass(frozen=True)
class InertiaTrack:
    """J along an integrated motion, and the formulas of Exercise 8.9 (b), (c) against central
    finite differences of it, at each of ``times``."""

    times: np.ndarray
    """(T,)"""
    step: float
    """The finite-difference step h (the body turns :data:`FD_TURN` in it)."""
    J: np.ndarray
    """(T, 3, 3) J(t) from the moved points."""
    J_dot: np.ndarray
    """(T, 3, 3) RΩ − ΩR at t (ω(t) = ω + ω̇t of the motion)."""
    J_dot_fd: np.ndarray
    """(T, 3, 3) [J(t + h) − J(t − h)] / 2h."""
    J_ddot: np.ndarray
    """(T, 3, 3) the formula of (c) at t."""
    J_ddot_fd: np.ndarray
    """(T, 3, 3) [J(t + h) − 2J(t) + J(t − h)] / h²."""
    relative_dot: np.ndarray
    """(T,) ‖J̇ − J̇_fd‖ / (2‖R‖‖ω(t)‖) (0 where that scale is 0)."""
    relative_ddot: np.ndarray
    """(T,) ‖J̈ − J̈_fd‖ / (‖R‖(6‖ω(t)‖² + 2‖ω̇‖))."""

    def agrees(self, k: int) -> bool:
        """Both formulas agree with the finite differences at instant ``k``."""
        return bool(self.relative_dot[k] <= FD_TOL and self.relative_ddot[k] <= FD_TOL)


def inertia_along(m: Motion, points: object, times: object) -> InertiaTrack:
    """J(t) of the body points ``points`` (given at t = 0) moved by the motion ``m``
    (:func:`kinematics.motion.poses`, fourth-order Magnus steps), with J̇ = RΩ − ΩR and J̈
    (Exercise 8.9 (b), (c)) at each time against central differences of J (step h such that
    the body turns :data:`FD_TURN` in it: truncation ≈ (FD_TURN)²/6 relative, round-off
    ≈ ε/FD_TURN²)."""
    p = as_point_array(points, "points")
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise InputError("expected a 1-D array of finite times", "times")
    reach = float(np.max(np.abs(t))) if t.size else 0.0
    nwd = float(np.linalg.norm(m.omega_dot))
    rate = float(np.linalg.norm(m.omega)) + nwd * reach + math.sqrt(nwd)
    h = FD_TURN / rate if rate > 0.0 else 1.0
    all_t = np.concatenate([t - h, t, t + h])
    moved = poses(m, all_t).apply(p)  # (3T, n, 3)
    offsets = moved - moved.mean(axis=1, keepdims=True)
    R = np.einsum("tni,tnj->tij", offsets, offsets)
    J = np.trace(R, axis1=1, axis2=2)[:, None, None] * np.eye(3) - R
    T = t.size
    Jm, J0, Jp = J[:T], J[T:2 * T], J[2 * T:]
    R0 = R[T:2 * T]
    w = m.omega + np.outer(t, m.omega_dot)
    W = cross_product_matrix(w)
    Wd = cross_product_matrix(m.omega_dot)
    J_dot = R0 @ W - W @ R0
    J_ddot = R0 @ Wd - Wd @ R0 - W @ W @ R0 - R0 @ W @ W + 2.0 * W @ R0 @ W
    J_dot_fd = (Jp - Jm) / (2.0 * h)
    J_ddot_fd = (Jp - 2.0 * J0 + Jm) / (h * h)
    size_r = np.sqrt(np.einsum("tij,tij->t", R0, R0))
    nw = np.linalg.norm(w, axis=1)
    scale_dot = 2.0 * size_r * nw
    scale_ddot = size_r * (6.0 * nw * nw + 2.0 * nwd)

    def rel(a: np.ndarray, b: np.ndarray, scale: np.ndarray) -> np.ndarray:
        size = np.sqrt(np.einsum("tij,tij->t", a - b, a - b))
        return np.where(scale > 0.0, size / np.where(scale > 0.0, scale, 1.0), 0.0)

    return InertiaTrack(t, h, J0, J_dot, J_dot_fd, J_ddot, J_ddot_fd,
                        rel(J_dot, J_dot_fd, scale_dot), rel(J_ddot, J_ddot_fd, scale_ddot))


# ----------------------------------------------------------------------------- Exercise 8.10


class TraceKind(StrEnum):
    """Whether D = ½[tr(P)1 − P] (8.10) can be inverted, and if not why (8.11–8.12)."""

    REGULAR = "regular"
    TRACE_ZERO = "tr P = 0"
    TRACE_SQUARES = "tr P² = tr² P"
    COLLINEAR = "collinear"


@dataclass(frozen=True)
class TraceDiagnosis:
    """D's condition for three points (scale-free numbers: divided by ‖P‖_F, ‖P‖_F²)."""

    trace: float
    """tr P."""
    trace_squares_gap: float
    """tr P² − tr² P."""
    relative_trace: float
    """tr P / ‖P‖_F."""
    relative_gap: float
    """(tr P² − tr² P) / ‖P‖_F²."""
    rcond: float
    """D's reciprocal (Frobenius) condition number, 0 when singular."""
    kind: TraceKind

    @property
    def singular(self) -> bool:
        return self.kind is not TraceKind.REGULAR


def trace_form_diagnosis(points: object) -> TraceDiagnosis:
    """Is D (8.10) singular for these three points, and why: det D = tr P (tr²P − tr P²)/16
    (P is singular) vanishes with tr P (8.12's α) or with tr P² − tr² P (8.12's β: collinear
    points, or this frame). Singular when 1/cond D < :data:`~kinematics.velocity.TRACE_SINGULAR_TOL`
    (or its round-off floor); the kind is the factor that is nearer zero."""
    p = _three(points)
    P = P_matrix(p)
    size = _fro(P)
    tr = float(np.trace(P))
    gap = float(np.trace(P @ P)) - tr * tr
    if size == 0.0:
        return TraceDiagnosis(tr, gap, 0.0, 0.0, 0.0, TraceKind.COLLINEAR)
    rcond = float(rcond_frobenius(D_matrix(P)))
    rel_tr, rel_gap = tr / size, gap / (size * size)
    beta = _beta(p, P)
    if float(collinearity(P)) < COLLINEAR_TOL:
        kind = TraceKind.COLLINEAR
    elif rcond < max(TRACE_SINGULAR_TOL, 12.0 * beta):
        kind = TraceKind.TRACE_ZERO if abs(rel_tr) ** 2 <= abs(rel_gap) else \
            TraceKind.TRACE_SQUARES
    else:
        kind = TraceKind.REGULAR
    return TraceDiagnosis(tr, gap, rel_tr, rel_gap, rcond, kind)


def wrench_trace_check(points: object, moments: object, force: object) -> IdentityCheck:
    """D f = −vect(M) (Exercise 8.10), M = [nₖ − n̄]: with nₖ = n_O + pₖ × f, M = −FP (F the
    cross-product matrix of f) and Theorem A.1 gives vect(FP) = Df. Checked with the force
    found by the robust form: the equation holds even where D is singular (it then has other
    solutions too). Measured against ‖P‖_F‖f‖; exactly 3 points."""
    p = _three(points)
    n = _same_shape(p, moments, "moments")
    f = as_vector(force, "force")
    P, M = P_matrix(p), P_matrix(n)
    floor = 8.0 * (_beta(p, P) + _beta(n, M)) + 16.0 * EPS
    return _check("Exercise 8.10", D_matrix(P) @ f, -vect(M),
                  _fro(P) * float(np.linalg.norm(f)), floor)


# ----------------------------------------------------------------------------- all at once


@dataclass(frozen=True)
class LiveIdentities:
    """Every identity of Exercises 8.4, 8.5 and 8.9 for one set of data (None where it cannot
    be evaluated: ``reasons`` says why, by the same key)."""

    orthogonality: IdentityCheck | None
    omega_squared: IdentityCheck | None
    inertia: IdentityCheck | None
    inertia_rate: IdentityCheck | None
    inertia_acceleration: IdentityCheck | None
    reasons: dict[str, str]
    """Key (``"omega_squared"``, ``"inertia_rate"``, …) → why it is missing."""


def _cpm3(w: np.ndarray) -> np.ndarray:
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _vect3(A: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])


def _j3(R: np.ndarray) -> np.ndarray:
    return (R[0, 0] + R[1, 1] + R[2, 2]) * np.eye(3) - R


def live_identities(points: object, velocities: object, accelerations: object | None,
                    omega: object | None, omega_dot: object | None) -> LiveIdentities:
    """:func:`orthogonality_check` (8.16), :func:`omega_squared_check` (Exercise 8.5, three
    points), :func:`inertia_check`, :func:`inertia_rate_check` and
    :func:`inertia_acceleration_check` (Exercise 8.9) for the data and their ω, ω̇ (None when
    not determined or not given), the same numbers as those functions give, with P, Ṗ, P̈, R
    and Ω formed once: computed on every drag of a demo (about 0.3 ms)."""
    p = as_point_array(points, "points")
    v = _same_shape(p, velocities, "velocities")
    a = None if accelerations is None else _same_shape(p, accelerations, "accelerations")
    w = None if omega is None else as_vector(omega, "omega")
    wd = None if omega_dot is None else as_vector(omega_dot, "omega_dot")
    n = p.shape[0]
    P = (p - p.mean(axis=0)).T
    Pd = (v - v.mean(axis=0)).T
    nP, nPd = _fro(P), _fro(Pd)
    bP, bPd = _beta(p, P), _beta(v, Pd)
    R = P @ P.T
    reasons: dict[str, str] = {}
    orth = _check("8.16", np.asarray(float(np.sum(P * Pd))), np.asarray(0.0), nP * nPd,
                  4.0 * (bP + bPd) + 8.0 * EPS)
    definition = np.zeros((3, 3))
    for r in P.T:
        definition += float(r @ r) * np.eye(3) - np.outer(r, r)
    inertia = _check("Exercise 8.9 (a)", definition, _j3(R), float(np.trace(R)), 32.0 * EPS)
    omega_sq = rate = acc = None
    no_omega = "ω is not determined (collinear points)"
    if w is None:
        reasons["omega_squared"] = reasons["inertia_rate"] = no_omega
    else:
        W = _cpm3(w)
        nw = float(np.sqrt(w @ w))
        if n != 3:
            reasons["omega_squared"] = (f"D, and so Ḋ, is defined for exactly three points; "
                                        f"these data have {n}")
        else:
            rhs = 0.5 * (float(np.trace(Pd)) * w - Pd @ w)
            omega_sq = _check("Exercise 8.5", _vect3(W @ (W @ P)), rhs, nw * nw * nP,
                              8.0 * (bP + bPd) + 16.0 * EPS)
        Rd = Pd @ P.T
        rate = _check("Exercise 8.9 (b)", R @ W - W @ R, _j3(Rd + Rd.T), 2.0 * _fro(R) * nw,
                      8.0 * (bP + bPd) + 16.0 * EPS)
    if a is None:
        reasons["inertia_acceleration"] = ("no accelerations shown: show them (or give them in "
                                           "the preset) to check J̈")
    elif w is None or wd is None:
        reasons["inertia_acceleration"] = "ω or ω̇ is not determined (collinear points)"
    else:
        Pdd = (a - a.mean(axis=0)).T
        W, Wd = _cpm3(w), _cpm3(wd)
        W2 = W @ W
        formula = R @ Wd - Wd @ R - W2 @ R - R @ W2 + 2.0 * W @ R @ W
        Rdd = Pdd @ P.T
        from_data = _j3(Rdd + Rdd.T + 2.0 * Pd @ Pd.T)
        acc = _check("Exercise 8.9 (c)", formula, from_data,
                     _fro(R) * (6.0 * float(w @ w) + 2.0 * float(np.sqrt(wd @ wd))),
                     16.0 * (bP + bPd + _beta(a, Pdd)) + 32.0 * EPS)
    return LiveIdentities(orth, omega_sq, inertia, rate, acc, reasons)
