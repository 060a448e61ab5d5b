"""One entry point for the chapter: :func:`analyze` (the app and the command line both use it).

It runs every test and computation of chapter 8 that applies to the data given — velocity
compatibility with its pair-by-pair diagnosis (Thm 8.2.1–8.2.3), ω by the trace form (8.9) and
the robust form (8.20), the screw axis (3.70), the minimum-speed set of a body, acceleration
compatibility (8.28–8.29) and ω̇ by both forms (8.27, 8.33), spherical motion (Exercise 8.6) —
and returns one frozen :class:`Analysis`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from kinematics import vec3 as v3
from kinematics.errors import InputError
from kinematics.matrices import (
    P_matrix,
    as_point_array,
)
from kinematics.results import (
    Analysis,
    Compatibility,
    Note,
    NoteCode,
    PairCheck,
    ScrewAxis,
    TraceForm,
)
from kinematics.velocity import (
    COLLINEAR_TOL,
    COMPATIBILITY_TOL,
    TRACE_SINGULAR_TOL,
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


def _points(values: object, name: str, min_points: int) -> tuple[np.ndarray, list[list[float]]]:
    """:func:`~kinematics.matrices.as_point_array` (cheaper for float arrays), and its rows."""
    if (type(values) is np.ndarray and values.dtype == np.float64 and values.ndim == 2
            and values.shape[1] == 3 and values.shape[0] >= min_points):
        rows = values.tolist()
        if math.isfinite(sum(map(sum, rows))):  # NaN or inf anywhere makes the sum so
            return values, rows
    array = as_point_array(values, name, min_points)
    return array, array.tolist()


@functools.lru_cache(maxsize=64)
def default_labels(n: int) -> tuple[str, ...]:
    """P1 … Pn."""
    return tuple(f"P{k + 1}" for k in range(n))


class _Subscripts:
    """ṗ1 for the label P1, ṗ(A) for a label A: built only when a message needs one."""

    def __init__(self, labels: tuple[str, ...] | list[str]) -> None:
        self.labels = labels

    def __getitem__(self, k: int) -> str:
        lab = self.labels[k]
        return lab[1:] if lab.startswith("P") and lab[1:].isdigit() else f"({lab})"


def _pair_checks(
    p: list[list[float]],
    values: list[list[float]],
    velocities: list[list[float]] | None,
    scale: float,
    tol: float,
) -> tuple[PairCheck, ...]:
    """Components of ``values`` along each line P_iP_j against the difference rigidity requires.

    For velocities (``velocities`` None) the two components must be equal; for accelerations
    ``u·(p̈_j − p̈_i) = −‖ṗ_j − ṗ_i‖² / ‖p_j − p_i‖`` (the derivative of (p_j − p_i)·(ṗ_j − ṗ_i) = 0).
    """
    checks = []
    n = len(p)
    inv_scale = 1.0 / scale if scale > 0 else 0.0
    for i in range(n):
        pi0, pi1, pi2 = p[i]
        vi0, vi1, vi2 = values[i]
        for j in range(i + 1, n):
            pj = p[j]
            d0, d1, d2 = pj[0] - pi0, pj[1] - pi1, pj[2] - pi2
            length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            inv = 1.0 / length if length > 0 else 0.0
            vj0, vj1, vj2 = values[j]
            along_i = (d0 * vi0 + d1 * vi1 + d2 * vi2) * inv
            along_j = (d0 * vj0 + d1 * vj1 + d2 * vj2) * inv
            need = 0.0
            if velocities is not None:
                a, b = velocities[i], velocities[j]
                e0, e1, e2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
                need = -(e0 * e0 + e1 * e1 + e2 * e2) * inv
            mismatch = abs(along_j - along_i - need) * inv_scale
            checks.append(PairCheck(i, j, along_i, along_j, need, mismatch, mismatch <= tol))
    return tuple(checks)


def _compatibility(
    S: list[list[float]],
    scale: float,
    pairs: tuple[PairCheck, ...],
    trace_value: float,
    null_space_residual: float | None,
    tol: float,
    message: Callable[[PairCheck], str],
) -> Compatibility:
    norm_S = math.sqrt(sum([x * x for row in S for x in row]))
    residual = norm_S / scale if scale > 0 else 0.0
    compatible = residual <= tol
    if compatible:
        mismatched: tuple[PairCheck, ...] = ()
    else:
        mismatched = tuple([pc for pc in pairs if not pc.agrees])
        if not mismatched and pairs:
            mismatched = (max(pairs, key=lambda pc: pc.mismatch),)
    return Compatibility(
        compatible,
        residual,
        np.array([[x * (1.0 / scale) for x in row] for row in S]) if scale > 0
        else np.zeros((len(S), len(S))),
        abs(trace_value) / scale if scale > 0 else 0.0,
        null_space_residual,
        pairs,
        mismatched,
        tol,
        tuple([message(pc) for pc in mismatched]),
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
    if not isinstance(tol, (int, float)) or not math.isfinite(tol) or not 0 < tol < 1:
        raise InputError(f"expected a tolerance between 0 and 1, got {tol!r}", "tol")
    p, pl = _points(points, "points", 3)
    v, vl = _points(velocities, "velocities", 1)
    if p.ndim != 2:
        raise InputError(f"expected shape (n, 3), got {p.shape}", "points")
    n = p.shape[0]
    if v.shape != p.shape:
        raise InputError(f"expected {n} velocities (one per point), got {v.shape[0]}"
                         if v.ndim == 2 else f"expected shape {p.shape}, got {v.shape}",
                         "velocities")
    a = None
    if accelerations is not None:
        a, al = _points(accelerations, "accelerations", 1)
        if a.shape != p.shape:
            raise InputError(f"expected {n} accelerations (one per point), got {a.shape[0]}"
                             if a.ndim == 2 else f"expected shape {p.shape}, got {a.shape}",
                             "accelerations")
    if labels is None:
        labels = default_labels(n)
    elif len(labels) != n:
        raise InputError(f"expected {n} labels, got {len(labels)}", "labels")
    sub = _Subscripts(labels)

    warnings: list[Note] = []
    c, r, nP2 = v3.center(pl)  # centroid (8.1) and the columns of P (8.4)
    c_dot, rd, nPd2 = v3.center(vl)  # ċ (8.2) and the columns of Ṗ (8.5)
    nV2 = v3.sumsq(vl)
    nP, nPd, nV = math.sqrt(nP2), math.sqrt(nPd2), math.sqrt(nV2)
    # Relative velocities at round-off level of the speeds themselves: a translation.
    nPd_eff = 0.0 if nPd <= tol * nV else nPd

    # --- Velocity compatibility (Thm 8.2.2, 8.2.3) and the pair diagnosis (Example 8.2.1) ---
    K = v3.gram(r, rd)  # PᵀṖ
    S_v = [[K[i][j] + K[j][i] for j in range(n)] for i in range(n)]  # (8.15)
    rel_speed_rms = nPd_eff / math.sqrt(n)
    v_pairs = _pair_checks(pl, vl, None, rel_speed_rms, tol)

    # --- ω, robust form (8.18–8.20): J ω = Σ r_i × ṙ_i = 2 vect(Ṗ Pᵀ) ---
    J = v3.inertia(r)  # (8.19b)
    half_tr_J = nP2
    J_inv = v3.Inverse(J)
    det_J = J_inv.det
    spread = math.sqrt(max(det_J / half_tr_J**3, 0.0)) if half_tr_J > 0 else 0.0
    collinear = spread < COLLINEAR_TOL
    omega_t: tuple[float, float, float] | None = None
    omega_zero = False
    if collinear:
        what = "coincide" if nP == 0 else "are collinear"
        warnings.append(Note(NoteCode.COINCIDENT if nP == 0 else NoteCode.COLLINEAR,
                             f"The points {what}: J = tr(R)1 − R is singular, so ω is not "
                             "determined (its component along their line is free)."))
    else:
        if spread < NEARLY_COLLINEAR:
            warnings.append(Note(NoteCode.NEARLY_COLLINEAR,
                                 f"The points are nearly collinear (spread ratio {fmt(spread)}): "
                                 "ω is poorly determined by these data."))
        if nPd_eff == 0.0:
            omega_t = (0.0, 0.0, 0.0)
        else:
            omega_t = J_inv @ v3.sum_cross(r, rd)
        if v3.norm(omega_t) * nP <= tol * nV or nV == 0.0:
            omega_t = (0.0, 0.0, 0.0)
            omega_zero = True
    null_v = None
    if omega_t is not None and not omega_zero and nPd_eff > 0:  # Theorem 8.2.1: Ṗᵀω = 0
        null_v = math.sqrt(v3.sum_dot_sq(rd, omega_t)) / (nPd * v3.norm(omega_t))

    velocity = _compatibility(
        S_v, 2.0 * nP * nPd_eff, v_pairs, sum([K[i][i] for i in range(n)]), null_v, tol,
        lambda pc: (f"ṗ{sub[pc.i]} and ṗ{sub[pc.j]} have different components along "
                    f"{labels[pc.i]}{labels[pc.j]}: {fmt(pc.along_i)} vs {fmt(pc.along_j)}"),
    )
    omega_is_fit = omega_t is not None and not velocity.compatible
    if omega_zero:
        if nV == 0.0:
            warnings.append(Note(NoteCode.AT_REST, "The body is at rest: every velocity is "
                                 "zero, so there is no screw axis."))
        elif velocity.compatible:
            warnings.append(Note(NoteCode.TRANSLATION,
                                 "ω = 0: a pure translation (every point has the same "
                                 "velocity), so there is no screw axis."))
        else:
            warnings.append(Note(NoteCode.FIT_TRANSLATION,
                                 "The best rigid fit has ω = 0 (a translation), so there is no "
                                 "screw axis to show."))
    if not velocity.compatible:
        warnings.append(Note(
            NoteCode.VELOCITY_INCOMPATIBLE,
            f"The velocities are not compatible with a rigid motion (residual "
            f"{fmt(velocity.residual)}, tolerance {tol:g})"
            + (": ω shown is the best rigid fit (least squares)." if omega_t is not None else ".")
        ))
    elif n > 3 and omega_t is not None:
        warnings.append(Note(NoteCode.LEAST_SQUARES,
                             f"With {n} points ω is the least-squares estimate (8.20 with J of "
                             "all points); the data fit it exactly."))

    # --- Screw axis (3.70) and the body's minimum-speed set ---
    axis: ScrewAxis | None = None
    min_set = None
    if omega_t is not None and not omega_zero:
        w2 = v3.dot(omega_t, omega_t)
        pitch = v3.dot(omega_t, c_dot) / w2
        q = v3.add(c, v3.scale(1.0 / w2, v3.cross(omega_t, c_dot)))
        point0 = v3.sub(q, v3.scale(v3.dot(q, omega_t) / w2, omega_t))
        axis = ScrewAxis(
            direction=np.array(omega_t) / math.sqrt(w2),
            point=np.array(point0),
            pitch=pitch,
            min_speed=abs(pitch) * math.sqrt(w2),
            axis_velocity=pitch * np.array(omega_t),
        )
        if body is not None:
            from kinematics.bodyset import min_speed_set

            min_set = min_speed_set(np.asarray(body.vertices), np.asarray(body.faces),
                                    axis.point, axis.direction)

    # --- Accelerations (8.21–8.33) ---
    omega_dot_t = None
    acceleration = None
    w_cols = None
    if a is not None:
        c_ddot, rdd, nPdd2 = v3.center(al)  # c̈ (8.21c) and the columns of P̈ (8.22)
        nPdd, nA = math.sqrt(nPdd2), math.sqrt(v3.sumsq(al))
        nPdd_eff = nPdd if nPdd > tol * nA else 0.0
        Ka, Kv = v3.gram(r, rdd), v3.gram(rd, rd)  # PᵀP̈, ṖᵀṖ
        S_a = [[Ka[i][j] + Ka[j][i] + 2.0 * Kv[i][j] for j in range(n)] for i in range(n)]
        rms_r = nP / math.sqrt(n)
        acc_scale = nPdd_eff / math.sqrt(n) + (rel_speed_rms**2 / rms_r if rms_r > 0 else 0.0)
        a_pairs = _pair_checks(pl, al, vl, acc_scale, tol)
        null_a = None
        if omega_t is not None:
            # columns of W = P̈ − Ω²P (8.24b); Ω²x = ω × (ω × x)
            # Ω²x = ω × (ω × x) = (ω·x)ω − ‖ω‖²x
            w0, w1, w2 = omega_t
            ww = w0 * w0 + w1 * w1 + w2 * w2
            w_cols = []
            for (x0, x1, x2), (r0, r1, r2) in zip(rdd, r):
                wr = w0 * r0 + w1 * r1 + w2 * r2
                w_cols.append((x0 - wr * w0 + ww * r0, x1 - wr * w1 + ww * r1,
                               x2 - wr * w2 + ww * r2))
            if not collinear:
                # 2 vect(P̈Pᵀ − Ω²R) = Σ r_i × w_i (8.32)
                omega_dot_t = J_inv @ v3.sum_cross(r, w_cols)
                nw = math.sqrt(v3.sumsq(w_cols))
                nwd = v3.norm(omega_dot_t)
                if nw > 0 and nwd > 0:  # Theorem 8.3.1: Wᵀω̇ = 0
                    null_a = math.sqrt(v3.sum_dot_sq(w_cols, omega_dot_t)) / (nw * nwd)
        acceleration = _compatibility(
            S_a, 2.0 * nP * nPdd_eff + 2.0 * nPd_eff**2, a_pairs,
            sum([Ka[i][i] for i in range(n)]) + nPd_eff**2, null_a, tol,
            lambda pc: (f"p̈{sub[pc.i]} and p̈{sub[pc.j]} along {labels[pc.i]}{labels[pc.j]}: "
                        f"{fmt(pc.along_i)} vs {fmt(pc.along_j)}; rigidity needs a difference of "
                        f"{fmt(pc.required)} (−‖ṗ{sub[pc.j]} − ṗ{sub[pc.i]}‖²/|{labels[pc.i]}"
                        f"{labels[pc.j]}|), got {fmt(pc.along_j - pc.along_i)}"),
        )
        if not acceleration.compatible:
            warnings.append(Note(NoteCode.ACCELERATION_INCOMPATIBLE,
                                 f"The accelerations are not compatible with a rigid motion "
                                 f"(residual {fmt(acceleration.residual)}, tolerance {tol:g})"
                                 + (": ω̇ shown is the best rigid fit (least squares)."
                                    if omega_dot_t is not None else ".")))

    # --- Trace form (8.9–8.12, 8.26–8.27), three points only ---
    if n == 3:
        tr_P = r[0][0] + r[1][1] + r[2][2]
        # D = ½[tr(P)1 − P], P's columns being r_i, so P[a][i] = r[i][a]  (8.10)
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r
        D = ((0.5 * (tr_P - r00), -0.5 * r10, -0.5 * r20),
             (-0.5 * r01, 0.5 * (tr_P - r11), -0.5 * r21),
             (-0.5 * r02, -0.5 * r12, 0.5 * (tr_P - r22)))
        vect_Pd = (0.5 * (rd[1][2] - rd[2][1]), 0.5 * (rd[2][0] - rd[0][2]),
                   0.5 * (rd[0][1] - rd[1][0]))
        D_inv = v3.Inverse(D)
        rcond = D_inv.rcond
        w_trace_t = D_inv @ vect_Pd
        singular = rcond < TRACE_SINGULAR_TOL
        reason = trace_singularity_reason(P_matrix(p)) if singular else None
        w_trace = wd_trace = None
        if not singular:
            if rcond < NEARLY_SINGULAR_D:
                warnings.append(Note(NoteCode.TRACE_NEARLY_SINGULAR,
                                     f"D is nearly singular (reciprocal condition {fmt(rcond)}): "
                                     "the trace form loses accuracy here; the robust form does "
                                     "not."))
            w_trace = np.zeros(3) if nPd_eff == 0.0 else np.array(w_trace_t)
            if w_cols is not None:
                vect_W = (0.5 * (w_cols[1][2] - w_cols[2][1]), 0.5 * (w_cols[2][0] - w_cols[0][2]),
                          0.5 * (w_cols[0][1] - w_cols[1][0]))
                wd_trace = np.array(D_inv @ vect_W)
        elif not collinear and reason is not None:
            warnings.append(Note(NoteCode.TRACE_SINGULAR, reason))
        trace_form = TraceForm(True, singular, rcond, reason, w_trace, wd_trace)
    else:
        trace_form = TraceForm(False, False, float("nan"), "the trace form needs exactly 3 points",
                               None, None)
    omega = None if omega_t is None else np.array(omega_t)
    omega_dot = None if omega_dot_t is None else np.array(omega_dot_t)

    # --- Spherical motion (Exercise 8.6) ---
    fixed = None
    spherical = None
    if fixed_point is not None:
        from kinematics.spherical import spherical_compatibility

        fixed = np.asarray(fixed_point, dtype=float)
        spherical = spherical_compatibility(p, v, a, fixed, labels=labels, tol=tol)
        if not spherical.compatible:
            warnings.append(Note(NoteCode.SPHERICAL_INCOMPATIBLE,
                                 "The data are not compatible with a spherical motion about the "
                                 "fixed point: " + "; ".join(spherical.messages)))

    return Analysis(
        n_points=n,
        points=p,
        velocities=v,
        accelerations=a,
        centroid=np.array(c),
        centroid_velocity=np.array(c_dot),
        centroid_acceleration=None if a is None else np.array(c_ddot),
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
