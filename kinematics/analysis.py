"""One entry point for the chapter: :func:`analyze` (the app and the command line both use it).

It runs every test and computation of chapter 8 that applies to the data given — velocity
compatibility with its pair-by-pair diagnosis (Thm 8.2.1–8.2.3), ω by the trace form (8.9) and
the robust form (8.20), the screw axis (3.70), the minimum-speed set of a body, acceleration
compatibility (8.28–8.29) and ω̇ by both forms (8.27, 8.33), spherical motion (Exercise 8.6) —
and returns one frozen :class:`Analysis`.
"""

from __future__ import annotations

import numpy as np

from kinematics.acceleration import W_matrix
from kinematics.errors import InputError
from kinematics.matrices import (
    D_matrix,
    J_matrix,
    P_matrix,
    R_matrix,
    as_point_array,
    cross_product_matrix,
    solve3,
    vect,
)
from kinematics.results import Analysis, Compatibility, PairCheck, ScrewAxis, TraceForm
from kinematics.screw import screw_axis
from kinematics.velocity import (
    COLLINEAR_TOL,
    COMPATIBILITY_TOL,
    TRACE_SINGULAR_TOL,
    collinearity,
    rcond_frobenius,
    trace_singularity_reason,
)

NEARLY_COLLINEAR = 1e-3
"""Below this collinearity measure ω is still computed, with a warning that it is ill-determined."""

NEARLY_SINGULAR_D = 1e-6
"""Below this reciprocal condition number of D the trace form answers with a warning."""

__all__ = ["analyze"]


def fmt(x: float) -> str:
    """A number for a sentence: 3 decimals, or 4 significant digits when very large/small."""
    if x == 0 or 1e-3 <= abs(x) < 1e5:
        text = f"{x:.3f}"
    else:
        text = f"{x:.3e}"
    if text.lstrip("-").strip("0.") == "":
        text = text.lstrip("-")
    return text.replace("-", "−")


def _norm(A: np.ndarray) -> float:
    return float(np.sqrt(np.sum(A * A)))


def _pair_checks(
    p: np.ndarray,
    values: np.ndarray,
    required: np.ndarray,
    scale: float,
    tol: float,
) -> tuple[PairCheck, ...]:
    """Components of ``values`` along each line P_iP_j against the difference rigidity requires."""
    n = p.shape[0]
    i_idx, j_idx = np.triu_indices(n, 1)
    d = p[j_idx] - p[i_idx]
    length = np.sqrt(np.sum(d * d, axis=1))
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(length[:, None] > 0, d / length[:, None], 0.0)
    along_i = np.sum(u * values[i_idx], axis=1)
    along_j = np.sum(u * values[j_idx], axis=1)
    violation = np.abs(along_j - along_i - required)
    mismatch = violation / scale if scale > 0 else np.zeros_like(violation)
    return tuple(
        PairCheck(int(i), int(j), float(ai), float(aj), float(rq), float(m), bool(m <= tol))
        for i, j, ai, aj, rq, m in zip(i_idx, j_idx, along_i, along_j, required, mismatch)
    )


def _compatibility(
    S: np.ndarray,
    scale: float,
    pairs: tuple[PairCheck, ...],
    trace_value: float,
    null_space_residual: float | None,
    tol: float,
    message: "callable",
) -> Compatibility:
    residual = _norm(S) / scale if scale > 0 else 0.0
    compatible = residual <= tol
    mismatched = tuple(pc for pc in pairs if not pc.agrees)
    if compatible:
        mismatched = ()
    elif not mismatched and pairs:
        mismatched = (max(pairs, key=lambda pc: pc.mismatch),)
    return Compatibility(
        compatible=compatible,
        residual=residual,
        conditions=S / scale if scale > 0 else np.zeros_like(S),
        trace_residual=abs(trace_value) / scale if scale > 0 else 0.0,
        null_space_residual=null_space_residual,
        pairs=pairs,
        mismatched_pairs=mismatched,
        tolerance=tol,
        messages=tuple(message(pc) for pc in mismatched),
    )


def analyze(
    points: object,
    velocities: object,
    accelerations: object | None = None,
    *,
    body: object | None = None,
    fixed_point: object | None = None,
    labels: list[str] | tuple[str, ...] | None = None,
    tol: float = COMPATIBILITY_TOL,
) -> Analysis:
    """Analyse the velocities (and accelerations) of n ≥ 3 points of a supposedly rigid body.

    ``points``, ``velocities`` and ``accelerations`` are (n, 3) arrays (rows are points).
    ``body`` is a mesh with ``vertices`` and ``faces`` (e.g. a ``trimesh.Trimesh``): its
    minimum-speed set is computed. ``fixed_point`` adds the spherical-motion test of
    Exercise 8.6. ``tol`` is the dimensionless tolerance of every compatibility verdict.

    Malformed input raises :class:`~kinematics.errors.InputError` naming the offending
    value; collinear points are legitimate data: ``collinear`` is set, ω is ``None`` and a
    warning says why.
    """
    if not isinstance(tol, (int, float)) or not np.isfinite(tol) or not 0 < tol < 1:
        raise InputError(f"expected a tolerance between 0 and 1, got {tol!r}", "tol")
    p = as_point_array(points, "points")
    v = as_point_array(velocities, "velocities", min_points=1)
    if p.ndim != 2:
        raise InputError(f"expected shape (n, 3), got {p.shape}", "points")
    n = p.shape[0]
    if v.shape != p.shape:
        raise InputError(f"expected {n} velocities (one per point), got {v.shape[0]}"
                         if v.ndim == 2 else f"expected shape {p.shape}, got {v.shape}",
                         "velocities")
    a = None
    if accelerations is not None:
        a = as_point_array(accelerations, "accelerations", min_points=1)
        if a.shape != p.shape:
            raise InputError(f"expected {n} accelerations (one per point), got {a.shape[0]}"
                             if a.ndim == 2 else f"expected shape {p.shape}, got {a.shape}",
                             "accelerations")
    if labels is None:
        labels = [f"P{k + 1}" for k in range(n)]
    elif len(labels) != n:
        raise InputError(f"expected {n} labels, got {len(labels)}", "labels")
    sub = [lab[1:] if lab.startswith("P") and lab[1:].isdigit() else f"({lab})" for lab in labels]

    warnings: list[str] = []
    c, c_dot = p.mean(axis=0), v.mean(axis=0)
    P, P_dot = (p - c).T, (v - c_dot).T
    nP, nPd, nV = _norm(P), _norm(P_dot), _norm(v)
    if nPd <= tol * nV:  # relative velocities at round-off level: a translation
        nPd_eff = 0.0
    else:
        nPd_eff = nPd

    # --- Velocity compatibility (Thm 8.2.2, 8.2.3) and the pair diagnosis (Example 8.2.1) ---
    PtPd = P.T @ P_dot
    S_v = PtPd + PtPd.T
    rel_speed_rms = nPd_eff / np.sqrt(n)
    v_pairs = _pair_checks(p, v, np.zeros(n * (n - 1) // 2), rel_speed_rms, tol)

    # --- ω, robust form (8.18–8.20) ---
    R = P @ P.T
    J = J_matrix(R)
    spread = float(collinearity(P))
    collinear = spread < COLLINEAR_TOL
    omega = None
    omega_zero = False
    if collinear:
        what = "coincide" if nP == 0 else "are collinear"
        warnings.append(f"The points {what}: J = tr(R)1 − R is singular, so ω is not "
                        "determined (its component along their line is free).")
    else:
        if spread < NEARLY_COLLINEAR:
            warnings.append(f"The points are nearly collinear (spread ratio {fmt(spread)}): "
                            "ω is poorly determined by these data.")
        if nPd_eff == 0.0:
            omega = np.zeros(3)
        else:
            omega, _ = solve3(J, 2.0 * vect(P_dot @ P.T))
        if float(np.sqrt(omega @ omega)) * nP <= tol * nV or nV == 0.0:
            omega = np.zeros(3)
            omega_zero = True
            warnings.append("The body is at rest: every velocity is zero, so there is no screw axis."
                            if nV == 0.0 else
                            "ω = 0: a pure translation (every point has the same velocity), "
                            "so there is no screw axis.")
    null_v = None
    if omega is not None and not omega_zero and nPd_eff > 0:
        null_v = _norm(P_dot.T @ omega) / (nPd * float(np.sqrt(omega @ omega)))

    velocity = _compatibility(
        S_v, 2.0 * nP * nPd_eff, v_pairs, float(np.sum(P * P_dot)), null_v, tol,
        lambda pc: (f"ṗ{sub[pc.i]} and ṗ{sub[pc.j]} have different components along "
                    f"{labels[pc.i]}{labels[pc.j]}: {fmt(pc.along_i)} vs {fmt(pc.along_j)}"),
    )
    omega_is_fit = omega is not None and not velocity.compatible
    if not velocity.compatible:
        warnings.append(
            f"The velocities are not compatible with a rigid motion (residual "
            f"{fmt(velocity.residual)}, tolerance {tol:g})"
            + (": ω shown is the best rigid fit (least squares)." if omega is not None else ".")
        )
    elif n > 3 and omega is not None:
        warnings.append(f"With {n} points ω is the least-squares estimate (8.20 with J of all "
                        "points); the data fit it exactly.")

    # --- Screw axis (3.70) and the body's minimum-speed set ---
    axis: ScrewAxis | None = None
    min_set = None
    if omega is not None and not omega_zero:
        axis = screw_axis(omega, c, c_dot)
        if body is not None:
            from kinematics.bodyset import min_speed_set

            min_set = min_speed_set(np.asarray(body.vertices), np.asarray(body.faces),
                                    axis.point, axis.direction)

    # --- Accelerations (8.21–8.33) ---
    omega_dot = None
    acceleration = None
    W = None
    if a is not None:
        c_ddot = a.mean(axis=0)
        P_ddot = (a - c_ddot).T
        nPdd = _norm(P_ddot)
        nPdd_eff = nPdd if nPdd > tol * _norm(a) else 0.0
        PtA = P.T @ P_ddot
        S_a = PtA + PtA.T + 2.0 * P_dot.T @ P_dot
        # pair condition: u·(p̈_j − p̈_i) = −‖ṗ_j − ṗ_i‖² / ‖p_j − p_i‖
        i_idx, j_idx = np.triu_indices(n, 1)
        dv = v[j_idx] - v[i_idx]
        length = np.sqrt(np.sum((p[j_idx] - p[i_idx]) ** 2, axis=1))
        with np.errstate(divide="ignore", invalid="ignore"):
            required = np.where(length > 0, -np.sum(dv * dv, axis=1) / length, 0.0)
        rms_r = nP / np.sqrt(n)
        acc_scale = nPdd_eff / np.sqrt(n) + (rel_speed_rms**2 / rms_r if rms_r > 0 else 0.0)
        a_pairs = _pair_checks(p, a, required, acc_scale, tol)
        null_a = None
        if omega is not None:
            W = W_matrix(P, P_ddot, omega)
            if not collinear:
                Omega = cross_product_matrix(omega)
                omega_dot, _ = solve3(J, 2.0 * vect(P_ddot @ P.T - Omega @ Omega @ R))
                nw, nwd = _norm(W), float(np.sqrt(omega_dot @ omega_dot))
                if nw > 0 and nwd > 0:
                    null_a = _norm(W.T @ omega_dot) / (nw * nwd)
        acceleration = _compatibility(
            S_a, 2.0 * nP * nPdd_eff + 2.0 * nPd_eff**2, a_pairs,
            float(np.sum(P * P_ddot) + nPd_eff**2), null_a, tol,
            lambda pc: (f"p̈{sub[pc.i]} and p̈{sub[pc.j]} along {labels[pc.i]}{labels[pc.j]}: "
                        f"{fmt(pc.along_i)} vs {fmt(pc.along_j)}; rigidity needs a difference of "
                        f"{fmt(pc.required)} (−‖ṗ{sub[pc.j]} − ṗ{sub[pc.i]}‖²/|{labels[pc.i]}"
                        f"{labels[pc.j]}|), got {fmt(pc.along_j - pc.along_i)}"),
        )
        if not acceleration.compatible:
            warnings.append(f"The accelerations are not compatible with a rigid motion "
                            f"(residual {fmt(acceleration.residual)}, tolerance {tol:g}).")

    # --- Trace form (8.9–8.12, 8.26–8.27), three points only ---
    if n == 3:
        D = D_matrix(P)
        rcond = float(rcond_frobenius(D))
        singular = rcond < TRACE_SINGULAR_TOL
        reason = trace_singularity_reason(P) if singular else None
        w_trace = wd_trace = None
        if not singular:
            if rcond < NEARLY_SINGULAR_D:
                warnings.append(f"D is nearly singular (reciprocal condition {fmt(rcond)}): the "
                                "trace form loses accuracy here; the robust form does not.")
            w_trace = np.zeros(3) if nPd_eff == 0.0 else solve3(D, vect(P_dot))[0]
            if W is not None:
                wd_trace = solve3(D, vect(W))[0]
        elif not collinear:
            warnings.append(reason)
        trace_form = TraceForm(True, singular, rcond, reason, w_trace, wd_trace)
    else:
        trace_form = TraceForm(False, False, float("nan"), "the trace form needs exactly 3 points",
                               None, None)

    # --- Spherical motion (Exercise 8.6) ---
    fixed = None
    spherical = None
    if fixed_point is not None:
        from kinematics.spherical import spherical_compatibility

        fixed = np.asarray(fixed_point, dtype=float)
        spherical = spherical_compatibility(p, v, a, fixed, labels=labels, tol=tol)
        if not spherical.compatible:
            warnings.append("The data are not compatible with a spherical motion about the "
                            "fixed point: " + "; ".join(spherical.messages))

    return Analysis(
        n_points=n,
        points=p,
        velocities=v,
        accelerations=a,
        centroid=c,
        centroid_velocity=c_dot,
        centroid_acceleration=None if a is None else a.mean(axis=0),
        collinear=collinear,
        omega=omega,
        omega_is_fit=omega_is_fit,
        omega_zero=omega_zero,
        velocity=velocity,
        trace_form=trace_form,
        screw_axis=axis,
        min_speed_set=min_set,
        omega_dot=omega_dot,
        acceleration=acceleration,
        fixed_point=fixed,
        spherical=spherical,
        tolerance=tol,
        warnings=tuple(warnings),
    )
