"""A straightforward implementation of the same analysis, as the benchmark's baseline.

Textbook formulas, one numpy call per step, ``np.linalg.solve`` for every linear system,
``np.linalg.svd`` / ``np.linalg.cond`` for the degeneracy tests and Python loops over pairs.
It computes what :func:`kinematics.analyze` returns (minus message strings); the benchmark
checks that both agree before timing them.
"""

from __future__ import annotations

import numpy as np


def _cpm(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _vect(A: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])


def naive_analyze(p: np.ndarray, v: np.ndarray, a: np.ndarray | None, tol: float = 1e-9) -> dict:
    n = len(p)
    c, cd = np.mean(p, axis=0), np.mean(v, axis=0)
    P, Pd = (p - c).T, (v - cd).T
    s = np.linalg.svd(P, compute_uv=False)
    collinear = s[1] < 1e-6 * s[0]
    S = P.T @ Pd + Pd.T @ P
    residual = np.linalg.norm(S) / (2 * np.linalg.norm(P) * np.linalg.norm(Pd))
    scale = np.linalg.norm(Pd) / np.sqrt(n)
    pairs = []
    for i in range(n):
        for j in range(i + 1, n):
            u = (p[j] - p[i]) / np.linalg.norm(p[j] - p[i])
            pairs.append(abs(np.dot(u, v[j]) - np.dot(u, v[i])) / scale)
    R = P @ P.T
    J = np.trace(R) * np.eye(3) - R
    omega = np.linalg.solve(J, 2 * _vect(Pd @ P.T))
    null_v = np.linalg.norm(Pd.T @ omega) / (np.linalg.norm(Pd) * np.linalg.norm(omega))
    D = 0.5 * (np.trace(P) * np.eye(3) - P)
    rcond = 1 / np.linalg.cond(D)
    omega_t = np.linalg.solve(D, _vect(Pd)) if rcond > 1e-9 else None
    w2 = omega @ omega
    pitch = omega @ cd / w2
    q = c + np.cross(omega, cd) / w2
    point = q - (q @ omega) / w2 * omega
    out = dict(collinear=collinear, residual=residual, pairs=pairs, omega=omega, null_v=null_v,
               rcond=rcond, omega_trace=omega_t, pitch=pitch, point=point,
               direction=omega / np.linalg.norm(omega), trace_res=np.trace(P @ Pd.T))
    if a is not None:
        cdd = np.mean(a, axis=0)
        Pdd = (a - cdd).T
        S2 = Pdd.T @ P + 2 * Pd.T @ Pd + P.T @ Pdd
        res2 = np.linalg.norm(S2) / (2 * np.linalg.norm(P) * np.linalg.norm(Pdd)
                                     + 2 * np.linalg.norm(Pd) ** 2)
        pairs2 = []
        for i in range(n):
            for j in range(i + 1, n):
                d = p[j] - p[i]
                u = d / np.linalg.norm(d)
                need = -np.dot(v[j] - v[i], v[j] - v[i]) / np.linalg.norm(d)
                pairs2.append(np.dot(u, a[j]) - np.dot(u, a[i]) - need)
        Om = _cpm(omega)
        W = Pdd - Om @ Om @ P
        omega_dot = np.linalg.solve(J, 2 * _vect(Pdd @ P.T - Om @ Om @ R))
        omega_dot_t = np.linalg.solve(D, _vect(W)) if rcond > 1e-9 else None
        null_a = np.linalg.norm(W.T @ omega_dot) / (np.linalg.norm(W) * np.linalg.norm(omega_dot))
        out.update(residual_a=res2, pairs_a=pairs2, omega_dot=omega_dot,
                   omega_dot_trace=omega_dot_t, null_a=null_a)
    return out


def naive_batch_omega(p: np.ndarray, v: np.ndarray) -> np.ndarray:
    """ω = 2 J⁻¹ vect(Ṗ Pᵀ) for a batch (N, n, 3), with the batched ``np.linalg.solve``."""
    P = np.swapaxes(p - p.mean(axis=1, keepdims=True), 1, 2)
    Pd = np.swapaxes(v - v.mean(axis=1, keepdims=True), 1, 2)
    R = P @ np.swapaxes(P, 1, 2)
    J = np.trace(R, axis1=1, axis2=2)[:, None, None] * np.eye(3) - R
    A = Pd @ np.swapaxes(P, 1, 2)
    b = np.stack([A[:, 2, 1] - A[:, 1, 2], A[:, 0, 2] - A[:, 2, 0], A[:, 1, 0] - A[:, 0, 1]], 1)
    return np.linalg.solve(J, b[..., None])[..., 0]
