"""Centroid, the matrices P, Ṗ, P̈, vect and the cross-product matrix (eqs. 8.1–8.5, 8.22).

Points are stored as rows: an array of shape ``(..., n, 3)``. The book's P is 3×n with the
points' offsets from the centroid as *columns*, so ``P_matrix`` returns ``(..., 3, n)``.
All functions broadcast over leading batch dimensions.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import InputError


def as_point_array(values: object, name: str = "points", min_points: int = 3) -> np.ndarray:
    """Validate and convert ``values`` to a float array ``(..., n, 3)``, n ≥ ``min_points``.

    Raises :class:`InputError` naming ``name`` for wrong shapes, too few points and
    non-finite numbers (the first offending entry is named, e.g. ``velocities[0][2]``).
    """
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"expected an array of [x, y, z] rows of numbers ({exc})", name) from None
    if array.ndim < 2 or array.shape[-1] != 3:
        raise InputError(f"expected shape (n, 3), got {array.shape}", name)
    if array.shape[-2] < min_points:
        raise InputError(
            f"at least {min_points} points are needed, got {array.shape[-2]}", name
        )
    if not np.all(np.isfinite(array)):
        bad = tuple(int(k) for k in np.argwhere(~np.isfinite(array))[0])
        index = "".join(f"[{k}]" for k in bad)
        raise InputError(f"expected a finite number, got {array[bad]}", f"{name}{index}")
    return array


def centroid(points: np.ndarray) -> np.ndarray:
    """Centroid c = (1/n) Σ p_i (8.1); also ċ (8.2) and c̈ (8.21c) of velocities/accelerations."""
    return np.mean(points, axis=-2)


def P_matrix(points: np.ndarray) -> np.ndarray:
    """P = [p_1 − c ⋯ p_n − c] (8.4); Ṗ (8.5) and P̈ (8.22) from velocities/accelerations.

    Returns shape ``(..., 3, n)``.
    """
    return np.swapaxes(points - centroid(points)[..., None, :], -1, -2)


def vect(A: np.ndarray) -> np.ndarray:
    """vect(A) = ½[a₃₂ − a₂₃, a₁₃ − a₃₁, a₂₁ − a₁₂]ᵀ, the axial vector of A's skew part."""
    return 0.5 * np.stack(
        [A[..., 2, 1] - A[..., 1, 2], A[..., 0, 2] - A[..., 2, 0], A[..., 1, 0] - A[..., 0, 1]],
        axis=-1,
    )


def cross_product_matrix(v: np.ndarray) -> np.ndarray:
    """CPM(v): the skew-symmetric Ω with Ω x = v × x (so vect(Ω) = v)."""
    v = np.asarray(v, dtype=float)
    zero = np.zeros_like(v[..., 0])
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [
            np.stack([zero, -z, y], axis=-1),
            np.stack([z, zero, -x], axis=-1),
            np.stack([-y, x, zero], axis=-1),
        ],
        axis=-2,
    )


def D_matrix(P: np.ndarray) -> np.ndarray:
    """D = ½[tr(P)1 − P] (8.10), for a square (..., 3, 3) P."""
    tr = np.trace(P, axis1=-2, axis2=-1)
    return 0.5 * (tr[..., None, None] * np.eye(3) - P)


def R_matrix(P: np.ndarray) -> np.ndarray:
    """R = P Pᵀ (8.18)."""
    return P @ np.swapaxes(P, -1, -2)


def J_matrix(R: np.ndarray) -> np.ndarray:
    """J = tr(R)1 − R (8.19b): the centroidal inertia tensor of unit masses at the points."""
    tr = np.trace(R, axis1=-2, axis2=-1)
    return tr[..., None, None] * np.eye(3) - R


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis (like ``np.cross``, without its axis juggling: several times
    faster on small and on batched arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def solve3(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve A x = b for batches of 3×3 systems by the adjugate (Cramer's rule).

    Returns ``(x, det)``; where ``det == 0`` the solution is ``nan``. The caller judges
    conditioning; this is only the vectorised arithmetic (several times faster than
    ``np.linalg.solve`` on many small systems).
    """
    r0, r1, r2 = A[..., 0, :], A[..., 1, :], A[..., 2, :]
    c0 = cross(r1, r2)
    c1 = cross(r2, r0)
    c2 = cross(r0, r1)
    det = np.sum(r0 * c0, axis=-1)
    num = c0 * b[..., 0, None] + c1 * b[..., 1, None] + c2 * b[..., 2, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = num / det[..., None]
    return x, det
