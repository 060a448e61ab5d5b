"""A straightforward implementation of :func:`kinematics.analyze`: the benchmark's baseline and,
in the tests, an independent cross-check.

Textbook formulas as numpy expressions, one call per step: ``np.linalg.solve`` for every
linear system, ``np.linalg.svd`` for collinearity, ``np.linalg.cond`` for D, ``np.cross``,
Python loops over the pairs. It builds the same result types as ``analyze`` (without the
warnings and the body's minimum-speed set), so that the two can be compared field by field.
"""

from __future__ import annotations

import numpy as np

from kinematics.analysis import fmt
from kinematics.results import Analysis, Compatibility, PairCheck, ScrewAxis, TraceForm


def _cpm(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _vect(A: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])


def _compat(S, scale, pairs, trace_value, null, tol, message) -> Compatibility:
    residual = np.linalg.norm(S) / scale if scale > 0 else 0.0
    compatible = bool(residual <= tol)
    bad = () if compatible else tuple(pc for pc in pairs if not pc.agrees)
    if not compatible and not bad:
        bad = (max(pairs, key=lambda pc: pc.mismatch),)
    return Compatibility(compatible, float(residual), S / scale if scale > 0 else 0 * S,
                         abs(trace_value) / scale if scale > 0 else 0.0, null, pairs, bad, tol,
                         tuple(message(pc) for pc in bad))


def naive_analyze(p: np.ndarray, v: np.ndarray, a: np.ndarray | None,
                  tol: float = 1e-9) -> Analysis:
    n = len(p)
    c, cd = np.mean(p, axis=0), np.mean(v, axis=0)
    P, Pd = (p - c).T, (v - cd).T
    nPd = np.linalg.norm(Pd)
    nPd = nPd if nPd > tol * np.linalg.norm(v) else 0.0
    s = np.linalg.svd(P, compute_uv=False)
    collinear = bool(s[0] == 0 or s[1] < 1e-6 * s[0])
    S = P.T @ Pd + Pd.T @ P
    scale = nPd / np.sqrt(n)
    pairs = []
    for i in range(n):
        for j in range(i + 1, n):
            u = (p[j] - p[i]) / np.linalg.norm(p[j] - p[i])
            ai, aj = float(np.dot(u, v[i])), float(np.dot(u, v[j]))
            m = abs(aj - ai) / scale if scale > 0 else 0.0
            pairs.append(PairCheck(i, j, ai, aj, 0.0, m, m <= tol))
    R = P @ P.T
    J = np.trace(R) * np.eye(3) - R
    omega = None if collinear else np.linalg.solve(J, 2 * _vect(Pd @ P.T))
    omega_zero = omega is not None and (nPd == 0 or np.linalg.norm(omega) * np.linalg.norm(P)
                                        <= tol * np.linalg.norm(v))
    if omega_zero:
        omega = np.zeros(3)
    null = None
    if omega is not None and not omega_zero:
        null = np.linalg.norm(Pd.T @ omega) / (np.linalg.norm(Pd) * np.linalg.norm(omega))
    velocity = _compat(S, 2 * np.linalg.norm(P) * nPd, tuple(pairs), np.trace(P @ Pd.T), null,
                       tol, lambda pc: f"ṗ{pc.i + 1} and ṗ{pc.j + 1} have different components "
                       f"along P{pc.i + 1}P{pc.j + 1}: {fmt(pc.along_i)} vs {fmt(pc.along_j)}")
    axis = None
    if omega is not None and not omega_zero:
        w2 = omega @ omega
        pitch = float(omega @ cd / w2)
        q = c + np.cross(omega, cd) / w2
        axis = ScrewAxis(omega / np.linalg.norm(omega), q - (q @ omega) / w2 * omega, pitch,
                         abs(pitch) * np.sqrt(w2), pitch * omega)
    D = 0.5 * (np.trace(P) * np.eye(3) - P) if n == 3 else None
    rcond = 1 / np.linalg.cond(D) if n == 3 else float("nan")
    singular = bool(rcond < 1e-9)
    omega_t = omega_dot_t = omega_dot = acceleration = None
    if n == 3 and not singular:
        omega_t = np.linalg.solve(D, _vect(Pd))
    if a is not None:
        cdd = np.mean(a, axis=0)
        Pdd = (a - cdd).T
        nPdd = np.linalg.norm(Pdd)
        nPdd = nPdd if nPdd > tol * np.linalg.norm(a) else 0.0
        S2 = Pdd.T @ P + 2 * Pd.T @ Pd + P.T @ Pdd
        scale2 = nPdd / np.sqrt(n) + scale**2 / (np.linalg.norm(P) / np.sqrt(n))
        pairs2 = []
        for i in range(n):
            for j in range(i + 1, n):
                d = p[j] - p[i]
                u = d / np.linalg.norm(d)
                need = float(-np.dot(v[j] - v[i], v[j] - v[i]) / np.linalg.norm(d))
                ai, aj = float(np.dot(u, a[i])), float(np.dot(u, a[j]))
                m = abs(aj - ai - need) / scale2 if scale2 > 0 else 0.0
                pairs2.append(PairCheck(i, j, ai, aj, need, m, m <= tol))
        null2 = None
        if omega is not None:
            Om = _cpm(omega)
            W = Pdd - Om @ Om @ P
            if not collinear:
                omega_dot = np.linalg.solve(J, 2 * _vect(Pdd @ P.T - Om @ Om @ R))
                null2 = (np.linalg.norm(W.T @ omega_dot)
                         / (np.linalg.norm(W) * np.linalg.norm(omega_dot)))
            if n == 3 and not singular:
                omega_dot_t = np.linalg.solve(D, _vect(W))
        acceleration = _compat(
            S2, 2 * np.linalg.norm(P) * nPdd + 2 * nPd**2, tuple(pairs2),
            np.trace(P @ Pdd.T) + nPd**2, null2, tol,
            lambda pc: f"p̈{pc.i + 1} and p̈{pc.j + 1} along P{pc.i + 1}P{pc.j + 1}: "
                       f"{fmt(pc.along_i)} vs {fmt(pc.along_j)}")
    trace_form = TraceForm(n == 3, singular, rcond, "singular" if singular else None,
                           omega_t, omega_dot_t)
    return Analysis(n, p, v, a, c, cd, None if a is None else np.mean(a, axis=0), collinear,
                    omega, omega is not None and not velocity.compatible, bool(omega_zero),
                    velocity, trace_form, axis, None, omega_dot, acceleration, None, None, tol, ())


def naive_batch_omega(p: np.ndarray, v: np.ndarray) -> np.ndarray:
    """ω = 2 J⁻¹ vect(Ṗ Pᵀ) for a batch (N, n, 3), with the batched ``np.linalg.solve``."""
    P = np.swapaxes(p - p.mean(axis=1, keepdims=True), 1, 2)
    Pd = np.swapaxes(v - v.mean(axis=1, keepdims=True), 1, 2)
    R = P @ np.swapaxes(P, 1, 2)
    J = np.trace(R, axis1=1, axis2=2)[:, None, None] * np.eye(3) - R
    A = Pd @ np.swapaxes(P, 1, 2)
    b = np.stack([A[:, 2, 1] - A[:, 1, 2], A[:, 0, 2] - A[:, 2, 0], A[:, 1, 0] - A[:, 0, 1]], 1)
    return np.linalg.solve(J, b[..., None])[..., 0]
