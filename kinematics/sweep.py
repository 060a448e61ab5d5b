"""Exercise 8.12: the trace form's D depends on the frame, the robust form's J does not.

The reference frame is turned about an axis u through angles θ: a vector's coordinates become
Q(θ)ᵀx (Q by Rodrigues, :func:`kinematics.motion.rotation_matrix`), so P becomes
P(θ) = Q(θ)ᵀP and R = PPᵀ becomes QᵀRQ. For every θ:

* D(θ) = ½[tr P(θ) 1 − P(θ)] (8.10) and its reciprocal condition number; it is singular where
  tr P(θ) = 0 or tr P(θ)² = tr² P(θ) (8.11–8.12): with P's eigenvalues 0, λ₁, λ₂ (P1 = 0,
  the vector of ones), det D = ⅛ λ₁λ₂(λ₁ + λ₂) = −(1/16) tr P (tr P² − tr² P);
* J(θ) = tr(R)1 − R (8.19b) = QᵀJQ: its eigenvalues (the principal moments of the points)
  do not change — J is frame-invariant (Sect. 2.7) and singular only for collinear points;
* ω by the trace form (8.9), NaN where D is singular, and by the robust form (8.20): the
  robust ω(θ) is Q(θ)ᵀω, the same vector in the turned frame.

The singular angles are roots of closed-form trigonometric functions of θ, found exactly:
tr P(θ) = a + b cos θ + c sin θ (roots θ = φ ± arccos(−a/ρ), ρ = √(b² + c²), φ = atan2(c, b)),
and tr P(θ)² − tr² P(θ), a trigonometric polynomial of degree 2 (its five coefficients from
eight equally spaced samples, exact; roots from the quartic in z = e^{iθ}, polished by
Newton's method on the real function).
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
    R_matrix,
    as_point_array,
    cross_product_matrix,
    solve3,
    vect,
)
from kinematics.motion import _finite_array, rotation_matrix
from kinematics.velocity import TRACE_SINGULAR_TOL, omega_robust, rcond_frobenius

ROOT_TOL = 1e-10
"""A root of the singularity functions is kept when the function there is at most this times
its scale (the sum of its coefficients' magnitudes)."""


class SingularKind(StrEnum):
    """Why D is singular at an angle (8.12)."""

    TRACE_ZERO = "trace_zero"
    """tr P = 0: D = −P/2, and P is singular."""
    TRACE_SQUARES = "trace_squares"
    """tr P² = tr² P (for three non-collinear points, a frame-dependent accident)."""


@dataclass(frozen=True, slots=True)
class SingularAngle:
    angle: float
    """Radians, in [0, 2π)."""
    kind: SingularKind


@dataclass(frozen=True, slots=True)
class TrigSeries:
    """f(θ) = constant + Σ_m cos_m cos(mθ) + sin_m sin(mθ), m = 1 … len(cos)."""

    constant: float
    cos: tuple[float, ...]
    sin: tuple[float, ...]

    def __call__(self, theta: np.ndarray | float) -> np.ndarray:
        t = np.asarray(theta, dtype=float)
        out = np.full(t.shape, self.constant)
        for m, (a, b) in enumerate(zip(self.cos, self.sin), start=1):
            out = out + a * np.cos(m * t) + b * np.sin(m * t)
        return out

    def derivative(self, theta: np.ndarray | float) -> np.ndarray:
        t = np.asarray(theta, dtype=float)
        out = np.zeros(t.shape)
        for m, (a, b) in enumerate(zip(self.cos, self.sin), start=1):
            out = out + m * (b * np.cos(m * t) - a * np.sin(m * t))
        return out

    @property
    def scale(self) -> float:
        return abs(self.constant) + sum(map(abs, self.cos)) + sum(map(abs, self.sin))


@dataclass(frozen=True, slots=True)
class FrameSweep:
    """Exercise 8.12 over a grid of frame angles (module docs); arrays indexed by angle."""

    axis: np.ndarray
    """The unit axis u the frame turns about."""
    angles: np.ndarray
    """(T,) radians."""
    trace_P: np.ndarray
    """(T,) tr P(θ)."""
    trace_gap: np.ndarray
    """(T,) tr P(θ)² − tr² P(θ)."""
    rcond_D: np.ndarray
    """(T,) reciprocal (Frobenius) condition number of D(θ): 1 for a multiple of 1, 0 singular."""
    trace_singular: np.ndarray
    """(T,) D singular (rcond below ``TRACE_SINGULAR_TOL``): ``omega_trace`` is NaN there."""
    J_eigenvalues: np.ndarray
    """(T, 3) ascending: the same at every angle (frame invariance)."""
    omega_trace: np.ndarray
    """(T, 3) ω by the trace form (8.9), in the turned frame."""
    omega_robust: np.ndarray
    """(T, 3) ω by the robust form (8.20), in the turned frame: Q(θ)ᵀω."""
    trace_series: TrigSeries
    """tr P(θ) in closed form."""
    gap_series: TrigSeries
    """tr P(θ)² − tr² P(θ) in closed form."""
    singular_angles: tuple[SingularAngle, ...]
    """Every angle in [0, 2π) where D is singular, ascending."""
    always_singular: SingularKind | None
    """Set when tr P(θ) vanishes for every θ (then D is singular in every frame turned
    about this axis)."""


def _series_trace(P: np.ndarray, u: np.ndarray) -> TrigSeries:
    """tr(Q(θ)ᵀP) = uᵀPu + (tr P − uᵀPu) cos θ − tr(UP) sin θ, Qᵀ = uuᵀ + cos θ(1 − uuᵀ)
    − sin θ U."""
    upu = float(u @ P @ u)
    return TrigSeries(upu, (float(np.trace(P)) - upu,),
                      (-float(np.trace(cross_product_matrix(u) @ P)),))


def _series_gap(P: np.ndarray, u: np.ndarray) -> TrigSeries:
    """tr P(θ)² − tr² P(θ), degree 2 in θ: coefficients from 8 equally spaced samples (the
    discrete Fourier sums are exact for degree ≤ 3)."""
    theta = 2.0 * np.pi * np.arange(8) / 8
    Pt = np.swapaxes(rotation_matrix(u, theta), -1, -2) @ P
    tr = np.trace(Pt, axis1=-2, axis2=-1)
    g = np.trace(Pt @ Pt, axis1=-2, axis2=-1) - tr * tr
    return TrigSeries(float(g.mean()),
                      tuple(float(2 * np.mean(g * np.cos(m * theta))) for m in (1, 2)),
                      tuple(float(2 * np.mean(g * np.sin(m * theta))) for m in (1, 2)))


def _wrap(theta: float) -> float:
    t = math.fmod(theta, 2.0 * math.pi)
    t = t + 2.0 * math.pi if t < 0 else t
    return 0.0 if t >= 2.0 * math.pi - 1e-12 else t  # 2π − round-off is the angle 0


def _polish(f: TrigSeries, theta: float) -> float:
    """Newton's method on f from θ (a few steps; stops where f' vanishes: a double root)."""
    for _ in range(8):
        d = float(f.derivative(theta))
        v = float(f(theta))
        if d == 0.0 or abs(v) <= 1e-16 * f.scale:
            break
        step = v / d
        if abs(step) > 0.1:
            break
        theta -= step
    return theta


def _dedupe(roots: list[float]) -> list[float]:
    out: list[float] = []
    for r in sorted(roots):
        if not out or r - out[-1] > 1e-9:
            out.append(r)
    if len(out) > 1 and out[0] + 2 * math.pi - out[-1] <= 1e-9:
        out.pop()
    return out


def roots_degree1(f: TrigSeries) -> list[float]:
    """Roots in [0, 2π) of a + b cos θ + c sin θ: θ = φ ± arccos(−a/ρ) (none if |a| > ρ)."""
    a, (b,), (c,) = f.constant, f.cos, f.sin
    rho = math.hypot(b, c)
    if rho == 0.0 or abs(a) > rho * (1.0 + 1e-12):
        return []
    phi = math.atan2(c, b)
    delta = math.acos(max(-1.0, min(1.0, -a / rho)))
    return _dedupe([_wrap(_polish(f, phi + delta)), _wrap(_polish(f, phi - delta))])


def roots_degree2(f: TrigSeries) -> list[float]:
    """Roots in [0, 2π) of a₀ + a₁cos θ + b₁sin θ + a₂cos 2θ + b₂sin 2θ: z²f as a quartic in
    z = e^{iθ}, (a₂ − ib₂)/2 z⁴ + (a₁ − ib₁)/2 z³ + a₀z² + (a₁ + ib₁)/2 z + (a₂ + ib₂)/2, its
    roots on the unit circle (to 10⁻⁶: double roots split by √ε) polished on the real f and
    kept where |f| ≤ ROOT_TOL·scale."""
    a0, (a1, a2), (b1, b2) = f.constant, f.cos, f.sin
    coeffs = np.array([(a2 - 1j * b2) / 2, (a1 - 1j * b1) / 2, a0, (a1 + 1j * b1) / 2,
                       (a2 + 1j * b2) / 2])
    big = np.abs(coeffs).max()
    if big == 0.0:
        return []
    coeffs = np.where(np.abs(coeffs) <= 1e-14 * big, 0.0, coeffs)
    lead = int(np.argmax(coeffs != 0))
    tail = len(coeffs) - 1 - int(np.argmax(coeffs[::-1] != 0))
    # leading (trailing) zeros: fewer roots, or roots at z = 0 (not on the circle)
    z = np.roots(coeffs[lead:tail + 1]) if tail > lead else np.array([])
    roots = []
    for zk in z:
        if abs(abs(zk) - 1.0) < 1e-6:
            t = _wrap(_polish(f, float(np.angle(zk))))
            if abs(float(f(t))) <= ROOT_TOL * f.scale:
                roots.append(t)
    return _dedupe(roots)


def frame_sweep(points: object, velocities: object, axis: object,
                angles: object) -> FrameSweep:
    """Exercise 8.12 for three points: turn the frame about ``axis`` through each of
    ``angles`` (radians, 1-D) and compute D's conditioning, J's eigenvalues and ω by both
    forms, all angles at once (the robust ω by the batched
    :func:`~kinematics.velocity.omega_robust`); and the exact singular angles in [0, 2π).

    Raises :class:`InputError` for malformed input (not three points, a zero axis, non-finite
    angles) and :class:`CollinearPointsError` for collinear points (J is singular in every
    frame: there is nothing to compare)."""
    p = as_point_array(points, "points")
    v = as_point_array(velocities, "velocities", 1)
    if p.shape != (3, 3):
        raise InputError(f"the trace form takes exactly 3 points, got shape {p.shape}", "points")
    if v.shape != p.shape:
        raise InputError(f"expected 3 velocities (one per point), got shape {v.shape}",
                         "velocities")
    d = as_vector(axis, "axis")
    nd = float(np.linalg.norm(d))
    if nd == 0.0:
        raise InputError("expected a nonzero axis to turn the frame about", "axis")
    u = d / nd
    theta = _finite_array(angles, "angles")
    if theta.ndim != 1:
        raise InputError(f"expected a 1-D array of angles, got shape {theta.shape}", "angles")
    Q = rotation_matrix(u, theta)  # (T, 3, 3)
    # coordinates in the turned frame: Qᵀx, i.e. the rows x @ Q
    p_t = np.einsum("ni,tij->tnj", p, Q)
    v_t = np.einsum("ni,tij->tnj", v, Q)
    omega_r = omega_robust(p_t, v_t)  # raises CollinearPointsError
    P0 = np.swapaxes(p - p.mean(axis=0), -1, -2)
    P = np.swapaxes(p_t - p_t.mean(axis=-2, keepdims=True), -1, -2)
    Pd = np.swapaxes(v_t - v_t.mean(axis=-2, keepdims=True), -1, -2)
    tr = np.trace(P, axis1=-2, axis2=-1)
    gap = np.trace(P @ P, axis1=-2, axis2=-1) - tr * tr
    D = D_matrix(P)
    rcond = rcond_frobenius(D)
    singular = rcond < TRACE_SINGULAR_TOL
    w_trace, _ = solve3(D, vect(Pd))
    w_trace[singular] = np.nan
    J_eig = np.linalg.eigvalsh(J_matrix(R_matrix(P)))
    s_tr, s_gap = _series_trace(P0, u), _series_gap(P0, u)
    if s_gap.scale <= 1e-12 * float(np.sum(P0 * P0)):
        raise CollinearPointsError("the points are collinear: tr P² = tr² P in every frame "
                                   "(Exercise 8.3) and J is singular")
    always = None
    norm2 = float(np.sum(P0 * P0))
    if s_tr.scale <= 1e-12 * math.sqrt(norm2):
        always = SingularKind.TRACE_ZERO
        found = [SingularAngle(t, SingularKind.TRACE_SQUARES) for t in roots_degree2(s_gap)]
    else:
        found = ([SingularAngle(t, SingularKind.TRACE_ZERO) for t in roots_degree1(s_tr)]
                 + [SingularAngle(t, SingularKind.TRACE_SQUARES) for t in roots_degree2(s_gap)])
    found.sort(key=lambda s: s.angle)
    return FrameSweep(axis=u, angles=theta, trace_P=tr, trace_gap=gap, rcond_D=rcond,
                      trace_singular=singular, J_eigenvalues=J_eig, omega_trace=w_trace,
                      omega_robust=omega_r, trace_series=s_tr, gap_series=s_gap,
                      singular_angles=tuple(found), always_singular=always)


__all__ = ["FrameSweep", "SingularAngle", "SingularKind", "TrigSeries", "frame_sweep",
           "roots_degree1", "roots_degree2"]
