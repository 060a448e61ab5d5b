"""Spherical motion: compatibility when one body point O is known to stay fixed (Exercise 8.6).

With O fixed, every point keeps its distance to O as well as to the other points. Writing
Q = [p_1 − o ⋯ p_n − o] (offsets from O, not from the centroid), differentiating QᵀQ = const
gives the velocity condition

    QᵀQ̇ + Q̇ᵀQ = O,          Q̇ = [ṗ_1 ⋯ ṗ_n]           (velocities, since ȯ = 0)

and differentiating again the acceleration condition

    Q̈ᵀQ + 2Q̇ᵀQ̇ + QᵀQ̈ = O,  Q̈ = [p̈_1 ⋯ p̈_n]           (accelerations, since ö = 0).

Their diagonals say ṗ_iᵀ(p_i − o) = 0 (each point moves on a sphere about O); the
off-diagonal terms keep the angles at O. Equivalently: the point set with O added, at rest,
passes the ordinary tests (8.15) and (8.28) — the pair diagnosis below uses that form.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import InputError
from kinematics.results import Compatibility
from kinematics.velocity import COMPATIBILITY_TOL


def spherical_compatibility(
    points: np.ndarray,
    velocities: np.ndarray,
    accelerations: np.ndarray | None,
    fixed_point: np.ndarray,
    *,
    labels: list[str] | tuple[str, ...] | None = None,
    tol: float = COMPATIBILITY_TOL,
) -> Compatibility:
    """Velocity (and, if given, acceleration) compatibility of a spherical motion about O.

    Returns one :class:`Compatibility` whose residual is the larger of the two dimensionless
    residuals QᵀQ̇ + Q̇ᵀQ and Q̈ᵀQ + 2Q̇ᵀQ̇ + QᵀQ̈ (Exercise 8.6), with the pair diagnosis of the
    point set augmented by O (label "O").
    """
    from kinematics.analysis import analyze

    o = np.asarray(fixed_point, dtype=float)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise InputError("expected a finite point [x, y, z]", "fixed_point")
    n = points.shape[0]
    labels = list(labels) if labels is not None else [f"P{k + 1}" for k in range(n)]
    Q = (points - o).T
    Q_dot = velocities.T
    S = Q.T @ Q_dot
    S = S + S.T
    nQ, nQd = float(np.linalg.norm(Q)), float(np.linalg.norm(Q_dot))
    res_v = float(np.linalg.norm(S)) / (2 * nQ * nQd) if nQ * nQd > 0 else 0.0
    residual, conditions = res_v, S / (2 * nQ * nQd) if nQ * nQd > 0 else S * 0
    if accelerations is not None:
        Q_ddot = accelerations.T
        QtA = Q.T @ Q_ddot
        S_a = QtA + QtA.T + 2 * Q_dot.T @ Q_dot
        scale = 2 * nQ * float(np.linalg.norm(Q_ddot)) + 2 * nQd**2
        res_a = float(np.linalg.norm(S_a)) / scale if scale > 0 else 0.0
        if res_a > residual:
            residual, conditions = res_a, S_a / scale
    zeros = np.zeros((1, 3))
    augmented = analyze(
        np.vstack([points, o[None]]),
        np.vstack([velocities, zeros]),
        None if accelerations is None else np.vstack([accelerations, zeros]),
        labels=[*labels, "O"],
        tol=tol,
    )
    parts = [augmented.velocity] + ([augmented.acceleration] if augmented.acceleration else [])
    pairs = tuple(pc for part in parts for pc in part.pairs)
    compatible = residual <= tol
    mismatched = () if compatible else tuple(pc for part in parts for pc in part.mismatched_pairs)
    messages = () if compatible else tuple(m for part in parts for m in part.messages)
    return Compatibility(
        compatible=compatible,
        residual=residual,
        conditions=conditions,
        trace_residual=abs(float(np.sum(Q * Q_dot))) / (nQ * nQd) if nQ * nQd > 0 else 0.0,
        null_space_residual=None,
        pairs=pairs,
        mismatched_pairs=mismatched,
        tolerance=tol,
        messages=messages,
    )
