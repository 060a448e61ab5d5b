"""The body's motion over time from its instantaneous motion: poses and point trails.

The instantaneous data are ω, a reference point a and its velocity ȧ, optionally ω̇ and the
reference point's acceleration ä. The motion they define is the one whose *spatial twist*
varies linearly in time: the velocity field at time t is

    ẋ = s(t) + ω(t) × x,   ω(t) = ω + ω̇ t,   s(t) = s + ṡ t,

with s = ȧ − ω × a (the velocity of the body point at the origin) and ṡ = ä − ω̇ × a − ω × ȧ,
so that at t = 0 every point has the velocity (3.49) and the acceleration (3.85) the data
give. (The choice is frame-invariant: moving the origin keeps s(t) linear.) Without ω̇ and
with ä = ω × ȧ (the default) the twist is constant and the motion is a screw motion.

* :func:`screw_motion`: constant twist in closed form — a rotation through θ = ‖ω‖t about the
  instantaneous screw axis (3.70) plus a slide of pitch·θ along it, the rotation by Rodrigues'
  formula Q = eeᵀ + cos θ(1 − eeᵀ) + sin θ E (Sect. 2.3); ω = 0 is a translation ȧt;
* :func:`poses`: any of these motions, by the fourth-order Magnus method on SE(3) — each step
  is the exact exponential of a twist (a screw displacement, closed form), so the rotations
  stay exactly orthogonal; a constant twist is integrated exactly;
* :func:`trails`: the positions of body points at the poses' times.

A pose maps the body point at x (at t = 0) to Q x + d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kinematics.errors import InputError
from kinematics.forward import as_vector
from kinematics.matrices import as_point_array, cross, cross_product_matrix

MAX_STEP = 0.02
"""Default largest turn per step of :func:`poses` (radians): the fourth-order Magnus step's
error is about (h‖ω‖)⁵ of the motion's size per step."""

MAX_STEPS = 1_000_000
"""More Magnus steps than this in one call is refused (a time span or step out of scale)."""


@dataclass(frozen=True, slots=True)
class Motion:
    """The instantaneous motion being integrated (see the module docs). ``acceleration`` is ä;
    ``spatial_velocity`` s and ``spatial_acceleration`` ṡ are derived from the data."""

    omega: np.ndarray
    point: np.ndarray
    velocity: np.ndarray
    omega_dot: np.ndarray
    acceleration: np.ndarray
    spatial_velocity: np.ndarray
    spatial_acceleration: np.ndarray

    @property
    def constant_twist(self) -> bool:
        """ω̇ = 0 and ṡ = 0: a screw motion (:func:`screw_motion` is exact)."""
        return not (np.any(self.omega_dot) or np.any(self.spatial_acceleration))


def motion(omega: object, point: object, velocity: object, omega_dot: object | None = None,
           acceleration: object | None = None) -> Motion:
    """Validate the instantaneous data and derive the spatial twist s, ṡ (module docs).

    ``omega_dot`` defaults to 0 and ``acceleration`` to ω × ȧ, the reference point's
    acceleration under a constant twist (3.85 with ω̇ = 0 read at the screw axis)."""
    w = as_vector(omega, "omega")
    a = as_vector(point, "point")
    v = as_vector(velocity, "velocity")
    wd = np.zeros(3) if omega_dot is None else as_vector(omega_dot, "omega_dot")
    acc = cross(w, v) if acceleration is None else as_vector(acceleration, "acceleration")
    s = v - cross(w, a)
    s_dot = acc - cross(wd, a) - cross(w, v)
    if acceleration is None and omega_dot is None:
        s_dot = np.zeros(3)  # exactly: ω × ȧ − ω × ȧ
    return Motion(w, a, v, wd, acc, s, s_dot)


def rotation_matrix(axis: object, angles: object) -> np.ndarray:
    """Q = eeᵀ + cos θ (1 − eeᵀ) + sin θ E (Rodrigues, Sect. 2.3) for each angle θ (radians),
    e = axis/‖axis‖; shape ``angles.shape + (3, 3)``. Rotates vectors counterclockwise about e."""
    d = as_vector(axis, "axis")
    nd = float(np.linalg.norm(d))
    if nd == 0.0:
        raise InputError("expected a nonzero axis", "axis")
    e = d / nd
    theta = _finite_array(angles, "angles")
    c, s = np.cos(theta)[..., None, None], np.sin(theta)[..., None, None]
    eet = np.outer(e, e)
    return eet + c * (np.eye(3) - eet) + s * cross_product_matrix(e)


def _finite_array(x: object, name: str) -> np.ndarray:
    try:
        t = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected numbers ({exc})", name) from None
    if not np.all(np.isfinite(t)):
        k = tuple(int(i) for i in np.argwhere(~np.isfinite(t))[0])
        raise InputError(f"expected a finite number, got {t[k]}",
                         name + "".join(f"[{i}]" for i in k))
    return t


@dataclass(frozen=True, slots=True)
class Poses:
    """The body's pose at each time: the body point at x (t = 0) is at Q x + d."""

    times: np.ndarray
    """(T,)"""
    rotations: np.ndarray
    """(T, 3, 3) proper orthogonal Q(t)."""
    translations: np.ndarray
    """(T, 3) d(t)."""

    def apply(self, points: object) -> np.ndarray:
        """Positions (T, n, 3) of the body points given at t = 0 (n, 3)."""
        p = as_point_array(points, "points", 1)
        return np.einsum("tij,nj->tni", self.rotations, p) + self.translations[:, None, :]


def screw_motion(omega: object, point: object, velocity: object, times: object) -> Poses:
    """Poses of the constant twist (ω, ȧ at a) at ``times``, in closed form.

    With ω ≠ 0: the screw axis (3.70) through b = a + ω × ȧ/‖ω‖², direction e = ω/‖ω‖, pitch
    h = ω·ȧ/‖ω‖²; at time t the body has turned through θ = ‖ω‖t about it and slid hθ along
    it: x ↦ b + Q(θ)(x − b) + hθe. With ω = 0 it translates: x ↦ x + ȧt.
    """
    w = as_vector(omega, "omega")
    a = as_vector(point, "point")
    v = as_vector(velocity, "velocity")
    t = _times(times)
    w2 = float(w @ w)
    if w2 == 0.0:
        return Poses(t, np.broadcast_to(np.eye(3), (t.size, 3, 3)).copy(), t[:, None] * v)
    nw = math.sqrt(w2)
    e = w / nw
    b = a + cross(w, v) / w2
    pitch = float(w @ v) / w2
    theta = nw * t
    Q = rotation_matrix(e, theta)
    d = b - Q @ b + (pitch * theta)[:, None] * e
    return Poses(t, Q, d)


def _times(times: object) -> np.ndarray:
    t = _finite_array(times, "times")
    if t.ndim > 1:
        raise InputError(f"expected a 1-D array of times, got shape {t.shape}", "times")
    return np.atleast_1d(t)


def exp_twist(phi: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The SE(3) exponential of the twist matrix [Φ u; 0 0] (Φ = CPM(φ)): (Q, d) with
    Q = 1 + AΦ + BΦ² (Rodrigues) and d = (1 + BΦ + CΦ²)u, A = sin θ/θ, B = (1 − cos θ)/θ²,
    C = (θ − sin θ)/θ³, θ = ‖φ‖ (Taylor series below θ = 10⁻²: no cancellation). This is the
    screw displacement of the constant twist (φ, u) over unit time."""
    t2 = float(phi @ phi)
    th = math.sqrt(t2)
    if th < 1e-2:
        A = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0))
        B = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0))
        C = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0))
    else:
        A = math.sin(th) / th
        B = (1.0 - math.cos(th)) / t2
        C = (th - math.sin(th)) / (t2 * th)
    F = cross_product_matrix(phi)
    F2 = F @ F
    Q = np.eye(3) + A * F + B * F2
    d = u + B * (F @ u) + C * (F2 @ u)
    return Q, d


_C1, _C2 = 0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0
_K = math.sqrt(3.0) / 12.0

_Vec = tuple[float, float, float]
_Mat = tuple[_Vec, _Vec, _Vec]


def _exp_floats(phi: _Vec, u: _Vec) -> tuple[_Mat, _Vec]:
    """:func:`exp_twist` on Python floats (a Magnus step is a few dozen float operations:
    numpy's per-call overhead would dominate)."""
    p0, p1, p2 = phi
    t2 = p0 * p0 + p1 * p1 + p2 * p2
    if t2 < 1e-4:
        A = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0))
        B = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0))
        C = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0))
    else:
        th = math.sqrt(t2)
        sn = math.sin(th)
        A, B, C = sn / th, (1.0 - math.cos(th)) / t2, (th - sn) / (t2 * th)
    # Φ² = φφᵀ − θ²1
    q00 = 1.0 + B * (p0 * p0 - t2)
    q11 = 1.0 + B * (p1 * p1 - t2)
    q22 = 1.0 + B * (p2 * p2 - t2)
    b01, b02, b12 = B * p0 * p1, B * p0 * p2, B * p1 * p2
    a0, a1, a2 = A * p0, A * p1, A * p2
    Q = ((q00, b01 - a2, b02 + a1), (b01 + a2, q11, b12 - a0), (b02 - a1, b12 + a0, q22))
    u0, u1, u2 = u
    c0, c1, c2 = p1 * u2 - p2 * u1, p2 * u0 - p0 * u2, p0 * u1 - p1 * u0  # Φu
    pu = p0 * u0 + p1 * u1 + p2 * u2
    d = (u0 + B * c0 + C * (pu * p0 - t2 * u0), u1 + B * c1 + C * (pu * p1 - t2 * u1),
         u2 + B * c2 + C * (pu * p2 - t2 * u2))
    return Q, d


def _floats(x: np.ndarray) -> _Vec:
    return (float(x[0]), float(x[1]), float(x[2]))


def _cross(a: _Vec, b: _Vec) -> _Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _magnus_step(w0: _Vec, wd: _Vec, s0: _Vec, sd: _Vec, t: float,
                 h: float) -> tuple[_Mat, _Vec]:
    """exp of the fourth-order Magnus twist over [t, t + h] (two Gauss–Legendre points):
    Φ = h/2 (ξ₁ + ξ₂) + (√3/12) h² [ξ₂, ξ₁], [ξ_a, ξ_b] = (ω_a × ω_b, ω_a × s_b − ω_b × s_a)."""
    t1, t2 = t + _C1 * h, t + _C2 * h
    w1 = (w0[0] + wd[0] * t1, w0[1] + wd[1] * t1, w0[2] + wd[2] * t1)
    w2 = (w0[0] + wd[0] * t2, w0[1] + wd[1] * t2, w0[2] + wd[2] * t2)
    s1 = (s0[0] + sd[0] * t1, s0[1] + sd[1] * t1, s0[2] + sd[2] * t1)
    s2 = (s0[0] + sd[0] * t2, s0[1] + sd[1] * t2, s0[2] + sd[2] * t2)
    k, hh = _K * h * h, 0.5 * h
    c = _cross(w2, w1)
    x, y = _cross(w2, s1), _cross(w1, s2)
    phi = (hh * (w1[0] + w2[0]) + k * c[0], hh * (w1[1] + w2[1]) + k * c[1],
           hh * (w1[2] + w2[2]) + k * c[2])
    u = (hh * (s1[0] + s2[0]) + k * (x[0] - y[0]), hh * (s1[1] + s2[1]) + k * (x[1] - y[1]),
         hh * (s1[2] + s2[2]) + k * (x[2] - y[2]))
    return _exp_floats(phi, u)


def _compose(E: _Mat, e: _Vec, Q: _Mat, d: _Vec) -> tuple[_Mat, _Vec]:
    """(E, e) ∘ (Q, d) = (EQ, Ed + e)."""
    (e00, e01, e02), (e10, e11, e12), (e20, e21, e22) = E
    (q00, q01, q02), (q10, q11, q12), (q20, q21, q22) = Q
    d0, d1, d2 = d
    return (((e00 * q00 + e01 * q10 + e02 * q20, e00 * q01 + e01 * q11 + e02 * q21,
              e00 * q02 + e01 * q12 + e02 * q22),
             (e10 * q00 + e11 * q10 + e12 * q20, e10 * q01 + e11 * q11 + e12 * q21,
              e10 * q02 + e11 * q12 + e12 * q22),
             (e20 * q00 + e21 * q10 + e22 * q20, e20 * q01 + e21 * q11 + e22 * q21,
              e20 * q02 + e21 * q12 + e22 * q22)),
            (e00 * d0 + e01 * d1 + e02 * d2 + e[0], e10 * d0 + e11 * d1 + e12 * d2 + e[1],
             e20 * d0 + e21 * d1 + e22 * d2 + e[2]))


def poses(m: Motion, times: object, *, max_step: float | None = None) -> Poses:
    """The poses at ``times`` (any order, negative allowed) of the motion ``m``
    (:func:`motion`), by fourth-order Magnus steps on SE(3) from t = 0, each of length at most
    ``max_step`` (default :data:`MAX_STEP` over the fastest turning rate of the span,
    ‖ω‖ + ‖ω̇‖ max|t| + ‖ω̇‖^½; a translation, exact in one step, takes one). A constant
    twist is done in one exact step per time.

    Raises :class:`InputError` when more than :data:`MAX_STEPS` steps would be needed."""
    t = _times(times)
    if max_step is None:
        # the fastest turning rate over the span: ‖ω(t)‖ ≤ ‖ω‖ + ‖ω̇‖|t|
        reach = float(np.max(np.abs(t))) if t.size else 0.0
        nwd = float(np.linalg.norm(m.omega_dot))
        rate = float(np.linalg.norm(m.omega)) + nwd * reach + math.sqrt(nwd)
        max_step = MAX_STEP / rate if rate > 0 else max(reach, 1.0)
    if not isinstance(max_step, (int, float)) or not math.isfinite(max_step) or max_step <= 0:
        raise InputError(f"expected a positive step, got {max_step!r}", "max_step")
    if m.constant_twist:
        out = [exp_twist(m.omega * tk, m.spatial_velocity * tk) for tk in t]
        return Poses(t, np.array([q for q, _ in out]).reshape(-1, 3, 3),
                     np.array([d for _, d in out]).reshape(-1, 3))
    total = float(np.max(t) - min(float(np.min(t)), 0.0)) if t.size else 0.0
    if total / max_step + t.size > MAX_STEPS:
        raise InputError(f"about {total / max_step:.3g} steps would be needed (at most "
                         f"{MAX_STEPS:,}): shorten the time span or lengthen the step",
                         "times")
    Qs = np.empty((t.size, 3, 3))
    ds = np.empty((t.size, 3))
    w0, wd, s0, sd = (_floats(y) for y in (m.omega, m.omega_dot, m.spatial_velocity,
                                            m.spatial_acceleration))
    eye: _Mat = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    order = np.argsort(t)
    for sel in (order[t[order] >= 0], order[t[order] < 0][::-1]):
        Q, d, t0 = eye, (0.0, 0.0, 0.0), 0.0
        for k in sel:
            span = float(t[k]) - t0
            steps = math.ceil(abs(span) / max_step) if span else 0
            for j in range(steps):
                h = span / steps
                E, e = _magnus_step(w0, wd, s0, sd, t0 + j * h, h)
                Q, d = _compose(E, e, Q, d)
            t0 = float(t[k])
            Qs[k], ds[k] = Q, d
    return Poses(t, Qs, ds)


def trails(m: Motion, points: object, times: object, *,
           max_step: float | None = None) -> np.ndarray:
    """Positions (T, n, 3) of the body points ``points`` (n, 3, at t = 0) at ``times``."""
    return poses(m, times, max_step=max_step).apply(points)


def velocities_at(m: Motion, positions: np.ndarray, times: object) -> np.ndarray:
    """The velocity field s(t) + ω(t) × x at the positions (T, n, 3) at the times (T,)."""
    t = _times(times)
    w = m.omega + np.outer(t, m.omega_dot)
    s = m.spatial_velocity + np.outer(t, m.spatial_acceleration)
    return s[:, None, :] + cross(np.broadcast_to(w[:, None, :], positions.shape), positions)


def axes_at(m: Motion, times: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The instantaneous screw axis (3.70) of ``m`` at each time: (points (T, 3), unit
    directions (T, 3), turning (T,) bool). At time t the velocity field is s(t) + ω(t) × x
    (module docs), so the axis is the line through b(t) = ω(t) × s(t)/‖ω(t)‖² (its point
    nearest the origin) along ω(t); where ω(t) = 0 the motion is a translation and
    ``turning`` is False (point and direction then 0).

    The axis is that of the *spatial* field at t, in the fixed frame: constant for a constant
    twist, moving when ω̇ or the reference acceleration make the twist vary."""
    t = _times(times)
    w = m.omega + np.outer(t, m.omega_dot)
    s = m.spatial_velocity + np.outer(t, m.spatial_acceleration)
    w2 = np.einsum("ij,ij->i", w, w)
    scale = np.max(np.abs(m.omega)) + np.max(np.abs(m.omega_dot)) * (
        float(np.max(np.abs(t))) if t.size else 0.0)
    turning = w2 > (64.0 * np.finfo(float).eps * scale) ** 2
    safe = np.where(turning, w2, 1.0)
    points = np.where(turning[:, None], cross(w, s) / safe[:, None], 0.0)
    directions = np.where(turning[:, None], w / np.sqrt(safe)[:, None], 0.0)
    return points, directions, turning


def loop_span(m: Motion, size: float) -> float | None:
    """A natural length of time to watch ``m`` for (for an animation that loops): one full
    turn, 2π/‖ω‖, when the body turns; the time to slide ``size`` (the body's size) twice
    when it only translates; None when it is at rest (nothing moves). With ω̇ the span is at
    most ‖ω‖/‖ω̇‖, the time in which ω changes by its own size; a motion that starts at rest
    and accelerates: the time to turn once from rest, √(4π/‖ω̇‖), or to cover twice ``size``,
    2√(size/‖ä‖)."""
    if not (isinstance(size, (int, float)) and math.isfinite(size) and size > 0):
        raise InputError(f"expected a positive body size, got {size!r}", "size")
    nw = float(np.linalg.norm(m.omega))
    nwd = float(np.linalg.norm(m.omega_dot))
    if nw > 0.0:
        # One turn; with ω̇, no longer than ω takes to change by its own size (beyond that
        # the motion is no longer the one the instant describes: it spins up or reverses).
        return min(2.0 * math.pi / nw, nw / nwd) if nwd > 0.0 else 2.0 * math.pi / nw
    nv = float(np.linalg.norm(m.velocity))
    if nv > 0.0:
        return 2.0 * size / nv
    if nwd > 0.0:
        return math.sqrt(4.0 * math.pi / nwd)  # ½‖ω̇‖t² = 2π: one turn from rest
    na = float(np.linalg.norm(m.acceleration))
    if na > 0.0:
        return 2.0 * math.sqrt(size / na)  # ½‖ä‖t² = 2 size
    return None


__all__ = ["MAX_STEP", "Motion", "Poses", "axes_at", "exp_twist", "loop_span", "motion", "poses",
           "rotation_matrix", "screw_motion", "trails", "velocities_at"]
