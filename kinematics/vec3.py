"""Pure-Python arithmetic on 3-vectors (tuples of floats) for single problems.

For one problem of a few points numpy's per-call overhead dominates: :func:`kinematics.analyze`
does its arithmetic on Python floats with these helpers (several times faster than the same
steps as numpy calls) and builds numpy arrays only for its results. The batched numpy
functions in :mod:`kinematics.velocity` and :mod:`kinematics.acceleration` compute the same
quantities; the tests hold the two to each other.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Vec = tuple[float, float, float]
Mat = tuple[Vec, Vec, Vec]  # rows


def add(a: Sequence[float], b: Sequence[float]) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Sequence[float], b: Sequence[float]) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(k: float, a: Sequence[float]) -> Vec:
    return (k * a[0], k * a[1], k * a[2])


def dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Sequence[float], b: Sequence[float]) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a: Sequence[float]) -> float:
    """‖a‖ without overflow or underflow in the squares (``math.hypot``)."""
    return math.hypot(a[0], a[1], a[2])


def null_residual(rows: Sequence[Sequence[float]], norm_rows: float,
                  w: Sequence[float]) -> float | None:
    """‖Aᵀw‖ / (‖A‖‖w‖) for the matrix A with these columns (Theorems 8.2.1 and 8.3.1), with
    w normalised first (no underflow for tiny w); None when w or A is zero."""
    nw = norm(w)
    if nw == 0.0 or norm_rows == 0.0:
        return None
    return math.sqrt(sum_dot_sq(rows, scale(1.0 / nw, w))) / norm_rows


class Inverse:
    """M⁻¹ by the adjugate, kept to solve several right-hand sides (``M_inv @ b``).

    ``det`` is det M; ``rcond = 3|det M| / (‖M‖_F ‖adj M‖_F)`` ∈ [0, 1] is the Frobenius
    reciprocal condition number (1 for a multiple of the identity) and ``norm_inv`` =
    ‖M⁻¹‖_F = ‖adj M‖_F / |det M|; when M has rank ≤ 1 to round-off, ``rcond`` is 0,
    ``norm_inv`` is inf and ``M_inv @ b`` is NaN. Entries of M should be of size ~1 (the
    products reach ‖M‖³).
    """

    __slots__ = ("cols", "det", "rcond", "norm_inv")

    def __init__(self, M: Mat) -> None:
        r0, r1, r2 = M
        c0, c1, c2 = cross(r1, r2), cross(r2, r0), cross(r0, r1)  # columns of adj M
        det = dot(r0, c0)
        n_m = math.sqrt(dot(r0, r0) + dot(r1, r1) + dot(r2, r2))
        n_adj = math.sqrt(dot(c0, c0) + dot(c1, c1) + dot(c2, c2))
        self.det = det
        if n_m == 0.0 or n_adj <= 1e-12 * n_m * n_m or det == 0.0:
            self.cols = None
            self.rcond = 0.0
            self.norm_inv = math.inf
        else:
            k = 1.0 / det
            self.cols = (scale(k, c0), scale(k, c1), scale(k, c2))
            self.rcond = 3.0 * abs(det) / (n_m * n_adj)
            self.norm_inv = n_adj / abs(det)

    def __matmul__(self, b: Sequence[float]) -> Vec:
        if self.cols is None:
            return (math.nan, math.nan, math.nan)
        c0, c1, c2 = self.cols
        b0, b1, b2 = b
        return (c0[0] * b0 + c1[0] * b1 + c2[0] * b2,
                c0[1] * b0 + c1[1] * b1 + c2[1] * b2,
                c0[2] * b0 + c1[2] * b1 + c2[2] * b2)


def sumsq(rows: Sequence[Sequence[float]]) -> float:
    """Σ ‖row‖² (the squared Frobenius norm of the matrix whose rows/columns these are)."""
    s = 0.0
    for x, y, z in rows:
        s += x * x + y * y + z * z
    return s


def gram(rows_a: Sequence[Sequence[float]], rows_b: Sequence[Sequence[float]]) -> list[list[float]]:
    """The matrix of dot products [a_i · b_j] (e.g. PᵀṖ from the columns of P and Ṗ)."""
    return [[a0 * b0 + a1 * b1 + a2 * b2 for b0, b1, b2 in rows_b] for a0, a1, a2 in rows_a]


def sum_cross(rows_a: Sequence[Sequence[float]], rows_b: Sequence[Sequence[float]]) -> Vec:
    """Σ a_i × b_i (= 2 vect(B Aᵀ) for matrices with columns a_i, b_i)."""
    sx = sy = sz = 0.0
    for (a0, a1, a2), (b0, b1, b2) in zip(rows_a, rows_b):
        sx += a1 * b2 - a2 * b1
        sy += a2 * b0 - a0 * b2
        sz += a0 * b1 - a1 * b0
    return (sx, sy, sz)


def inertia(rows: Sequence[Sequence[float]]) -> Mat:
    """J = tr(R)1 − R with R = Σ r_i r_iᵀ (8.18–8.19b): the inertia of unit masses at r_i."""
    xx = yy = zz = xy = xz = yz = 0.0
    for x, y, z in rows:
        xx += x * x
        yy += y * y
        zz += z * z
        xy += x * y
        xz += x * z
        yz += y * z
    return ((yy + zz, -xy, -xz), (-xy, xx + zz, -yz), (-xz, -yz, xx + yy))


def sum_dot_sq(rows: Sequence[Sequence[float]], w: Sequence[float]) -> float:
    """Σ (row · w)² (= ‖Aᵀw‖² for the matrix A with these columns)."""
    w0, w1, w2 = w
    s = 0.0
    for x, y, z in rows:
        d = x * w0 + y * w1 + z * w2
        s += d * d
    return s
