"""A straightforward implementation of :func:`kinematics.analyze`: the benchmark's baseline and,
in the tests, an independent cross-check.

Textbook formulas as numpy expressions, one call per step: ``np.linalg.solve`` for every
linear system, ``np.linalg.svd`` for collinearity, ``np.linalg.cond`` for D, ``np.cross``,
Python loops over the pairs, and the round-off model of :mod:`kinematics.precision` written
out again from its formulas (β of the offsets, the floors of 8.15 and 8.28 and of each pair).
It builds the same result types as ``analyze`` (without the warnings and the body's
minimum-speed set), so that the two can be compared field by field. It does no scaling: it is
meant for data of moderate magnitude (1e−100 … 1e100).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from kinematics.compat import Subscripts, acceleration_message, default_labels, velocity_message
from kinematics.results import Analysis, Compatibility, PairCheck, ScrewAxis, TraceForm

EPS = 2.0**-52
DELTA = 16 * EPS  # the data's assumed relative precision (kinematics.precision.DATA_PRECISION)
TINY = 2.0**-1022


def _cpm(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _vect(A: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])


def _sizes(x: np.ndarray) -> np.ndarray:
    """Each row's norm plus √3 × the smallest normal number: what bounds its error / δ."""
    return np.linalg.norm(x, axis=1) + np.sqrt(3) * TINY


def _beta(x: np.ndarray, X: np.ndarray) -> float:
    """Relative precision of the offsets X (columns) of the rows x."""
    nX = np.linalg.norm(X)
    return (DELTA + 1.5 * EPS) * np.linalg.norm(_sizes(x)) / nX if nX > 0 else np.inf


def _compat(S, scale, floor, pairs, trace_value, null, tol, message, exempt=False):
    if exempt or scale <= 0:
        residual, conditions, trace_residual = 0.0, 0 * S, 0.0
    else:
        residual, conditions = np.linalg.norm(S) / scale, S / scale
        trace_residual = abs(trace_value) / scale
    compatible = bool(residual <= max(tol, floor))
    bad = () if compatible else tuple(pc for pc in pairs if not pc.agrees)
    if not compatible and not bad:
        bad = (max(pairs, key=lambda pc: pc.mismatch / max(tol, pc.round_off_floor)),)
    return Compatibility(compatible, float(residual), conditions, trace_residual, null, pairs,
                         bad, tol, tuple(message(pc) for pc in bad), min(float(floor), 1.0))


def naive_analyze(p: np.ndarray, v: np.ndarray, a: np.ndarray | None,
                  tol: float = 1e-9) -> Analysis:
    n = len(p)
    labels = default_labels(n)
    sub = Subscripts(labels)
    c, cd = np.mean(p, axis=0), np.mean(v, axis=0)
    P, Pd = (p - c).T, (v - cd).T
    nP, nPd = np.linalg.norm(P), np.linalg.norm(Pd)
    beta_p, beta_v = _beta(p, P), _beta(v, Pd)
    translation = bool(beta_v >= 1)
    s = np.linalg.svd(P, compute_uv=False)
    collinear = bool(beta_p >= 1 or s[0] == 0 or s[1] < max(1e-6, 2 * beta_p) * s[0])
    S = P.T @ Pd + Pd.T @ P
    floor_v = 1.01 * (beta_p + beta_v + 3 * beta_p * beta_v) + 4 * EPS
    rms = nPd / np.sqrt(n)
    p_size, v_size = _sizes(p), _sizes(v)
    pairs = []
    for i in range(n):
        for j in range(i + 1, n):
            L = np.linalg.norm(p[j] - p[i])
            u = (p[j] - p[i]) / L
            e = v[j] - v[i]
            diff = float(np.dot(u, e))
            floor = (DELTA * (v_size[i] + v_size[j])
                     + np.linalg.norm(e) * (DELTA * (p_size[i] + p_size[j]) / L + 3 * EPS))
            m = 0.0 if translation else abs(diff) / rms
            f = 0.0 if translation else floor / rms
            pairs.append(PairCheck(i, j, float(np.dot(u, v[i])), float(np.dot(u, v[j])), 0.0,
                                   m, translation or m <= max(tol, f), diff, f))
    R = P @ P.T
    J = np.trace(R) * np.eye(3) - R
    omega = None
    if not collinear:
        omega = np.zeros(3) if translation else np.linalg.solve(J, 2 * _vect(Pd @ P.T))
    null = None
    if omega is not None and not translation:
        null = np.linalg.norm(Pd.T @ omega) / (nPd * np.linalg.norm(omega))
    velocity = _compat(S, 2 * nP * nPd, floor_v, tuple(pairs), np.trace(P @ Pd.T), null, tol,
                       lambda pc: velocity_message(pc, labels, sub), exempt=translation)
    omega_zero = omega is not None and translation
    if omega is not None and not velocity.compatible and not translation:
        # the fitted ω counts as 0 when it is below its own round-off
        if (np.linalg.norm(omega)
                <= np.linalg.norm(np.linalg.inv(J)) * nP * nPd * (beta_v + 4 * EPS)):
            omega, omega_zero = np.zeros(3), True
            velocity = dataclasses.replace(velocity, null_space_residual=None)
    axis = None
    if omega is not None and not omega_zero:
        w2 = omega @ omega
        pitch = float(omega @ cd / w2)
        q = c + np.cross(omega, cd) / w2
        axis = ScrewAxis(omega / np.linalg.norm(omega), q - (q @ omega) / w2 * omega, pitch,
                         abs(pitch) * np.sqrt(w2), pitch * omega)
    D = 0.5 * (np.trace(P) * np.eye(3) - P) if n == 3 else None
    rcond = 1 / np.linalg.cond(D) if n == 3 else None
    singular = bool(n == 3 and rcond < max(1e-9, 12 * beta_p))
    omega_t = omega_dot_t = omega_dot = acceleration = None
    if n == 3 and not singular:
        omega_t = np.zeros(3) if translation else np.linalg.solve(D, _vect(Pd))
    if a is not None:
        cdd = np.mean(a, axis=0)
        Pdd = (a - cdd).T
        nPdd = np.linalg.norm(Pdd)
        beta_a = _beta(a, Pdd)
        a_size = _sizes(a)
        S2 = Pdd.T @ P + 2 * Pd.T @ Pd + P.T @ Pdd
        pa, vv = 2 * nP * nPdd, 2 * nPd**2
        floor_a = (1.01 * ((pa * (beta_p + beta_a + 2 * beta_p * beta_a) if pa > 0 else 0.0)
                           + (vv * (2 * beta_v + 2 * beta_v**2) if vv > 0 else 0.0))
                   / (pa + vv) if pa + vv > 0 else 0.0) + 5 * EPS
        scale2 = nPdd / np.sqrt(n) + (nPd / np.sqrt(n))**2 / (nP / np.sqrt(n))
        pairs2 = []
        for i in range(n):
            for j in range(i + 1, n):
                d = p[j] - p[i]
                L = np.linalg.norm(d)
                u = d / L
                e, g = v[j] - v[i], a[j] - a[i]
                need = float(-np.dot(e, e) / L)
                got = float(np.dot(u, g))
                rel = DELTA * (p_size[i] + p_size[j]) / L + 4 * EPS
                dv = DELTA * (v_size[i] + v_size[j])
                le = np.linalg.norm(e)
                floor = (DELTA * (a_size[i] + a_size[j]) + np.linalg.norm(g) * rel
                         + (2 * le * dv + dv * dv + le * le * rel) / L)
                m = abs(got - need) / scale2 if scale2 > 0 else 0.0
                f = floor / scale2 if scale2 > 0 else 0.0
                pairs2.append(PairCheck(i, j, float(np.dot(u, a[i])), float(np.dot(u, a[j])),
                                        need, m, m <= max(tol, f), got, f))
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
            S2, pa + vv, floor_a, tuple(pairs2), np.trace(P @ Pdd.T) + nPd**2, null2, tol,
            lambda pc: acceleration_message(pc, labels, sub))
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
