"""Random rigid motions for property tests (seeded, reproducible)."""

from __future__ import annotations

from dataclasses import dataclass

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
