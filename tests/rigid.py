"""Random rigid motions for property tests (seeded, reproducible)."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np


@dataclass(frozen=True)
class RigidMotion:
    points: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray
    scale: float


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random proper orthogonal matrix (QR of a Gaussian matrix)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def well_spread_points(rng: np.random.Generator, n: int, scale: float) -> np.ndarray:
    """n points of size ~scale, far from collinear (their second spread ≥ 10% of the first)."""
    while True:
        p = scale * rng.normal(size=(n, 3)) + scale * rng.normal(size=3)
        s = np.linalg.svd(p - p.mean(axis=0), compute_uv=False)
        if s[1] >= 0.1 * s[0]:
            return p


def random_rigid_motion(seed: int, n: int, scale: float) -> RigidMotion:
    """Velocities and accelerations of n points of one rigid body: ȧ + ω×r, ä + ω̇×r + ω×(ω×r)."""
    rng = np.random.default_rng(seed)
    p = well_spread_points(rng, n, scale)
    omega = rng.normal(size=3)
    omega_dot = rng.normal(size=3)
    origin = p[0]
    v0 = scale * rng.normal(size=3)
    a0 = scale * rng.normal(size=3)
    r = p - origin
    v = v0 + np.cross(omega, r)
    a = a0 + np.cross(omega_dot, r) + np.cross(omega, np.cross(omega, r))
    return RigidMotion(p, v, a, omega, omega_dot, scale)


@dataclass(frozen=True)
class ExactRigidMotion:
    """A rigid motion computed exactly (``fractions.Fraction``) and rounded once to float64.

    ``omega`` and ``omega_dot`` are the exact values (floats are exact rationals, so the
    motion's ω and ω̇ are exactly the floats given); ``points``, ``velocities`` and
    ``accelerations`` are the exact values rounded to the nearest float (``float(Fraction)``
    rounds correctly). ``exact_points`` etc. keep the exact values.
    """

    points: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray
    fixed_point: np.ndarray
    """o (times 10^k, rounded): the point about which the body turns; it is at rest when the
    motion was made with ``translation=0``."""
    exact_points: list[list[Fraction]]
    exact_velocities: list[list[Fraction]]
    exact_accelerations: list[list[Fraction]]


def _rational_rotation(rng: np.random.Generator) -> list[list[Fraction]]:
    """An exactly orthogonal rotation: the matrix of an integer quaternion, divided by |q|²."""
    while True:
        a, b, c, d = (int(x) for x in rng.integers(-60, 61, size=4))
        q2 = a * a + b * b + c * c + d * d
        if q2:
            break
    R = [[a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
         [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
         [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d]]
    return [[Fraction(x, q2) for x in row] for row in R]


def _fr(x: np.ndarray) -> list[Fraction]:
    return [Fraction(float(t)) for t in x]


def _cross(a: list[Fraction], b: list[Fraction]) -> list[Fraction]:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _to_float(rows: list[list[Fraction]]) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in rows])


def exact_rigid_motion(seed: int, n: int, *, translation: float = 1.0, distance: float = 1.0,
                       scale_exponent: int = 0, accel_translation: float = 1.0,
                       ) -> ExactRigidMotion:
    """n well-spread points of a body of size ~1 at ``distance`` body sizes from the origin,
    turning at ‖ω‖ ~ 1 and translating at ``translation`` × the relative speeds (with an
    acceleration of the same kind ``accel_translation`` × the relative accelerations); then
    every position, velocity and acceleration multiplied by 10^``scale_exponent`` (exactly)
    and rounded once.

    p_i = o + R b_i, ṗ_i = v₀ + ω × (p_i − o), p̈_i = a₀ + ω̇ × (p_i − o) + ω × (ω × (p_i − o)).
    """
    rng = np.random.default_rng(seed)
    body = well_spread_points(rng, n, 1.0)
    R = _rational_rotation(rng)
    direction = rng.normal(size=3)
    o = _fr(distance * direction / np.linalg.norm(direction))
    omega, omega_dot = rng.normal(size=3), rng.normal(size=3)
    v0 = _fr(translation * np.linalg.norm(omega) * rng.normal(size=3) / np.sqrt(3))
    a0 = _fr(accel_translation * (np.linalg.norm(omega_dot) + omega @ omega)
             * rng.normal(size=3) / np.sqrt(3))
    w, wd = _fr(omega), _fr(omega_dot)
    k = Fraction(10) ** scale_exponent
    P, V, A = [], [], []
    for b in body:
        bf = _fr(b)
        r = [sum(R[i][j] * bf[j] for j in range(3)) for i in range(3)]
        wr = _cross(w, r)
        P.append([k * (o[i] + r[i]) for i in range(3)])
        V.append([k * (v0[i] + wr[i]) for i in range(3)])
        A.append([k * (a0[i] + x + y) for i, (x, y) in enumerate(zip(_cross(wd, r),
                                                                   _cross(w, wr)))])
    return ExactRigidMotion(_to_float(P), _to_float(V), _to_float(A), omega, omega_dot,
                            np.array([float(k * x) for x in o]), P, V, A)
