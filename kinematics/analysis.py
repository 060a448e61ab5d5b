"""One entry point for the chapter: :func:`analyze` (the app and the command line both use it).

It runs every test and computation of chapter 8 that applies to the data given — velocity
compatibility with its pair-by-pair diagnosis (Thm 8.2.1–8.2.3), ω by the trace form (8.9) and
the robust form (8.20), the screw axis (3.70), the minimum-speed set of a body, acceleration
compatibility (8.28–8.29) and ω̇ by both forms (8.27, 8.33), spherical motion (Exercise 8.6) —
and returns one frozen :class:`Analysis`.

Tolerance model (:mod:`kinematics.precision`): every verdict compares a dimensionless
residual with max(``tol``, round-off floor). ``tol`` is the user's allowance for measurement
noise; the floor is computed from the magnitudes that enter the test (the inputs' own sizes
against the offsets from the centroid), so exactly rigid float data stay rigid however fast
the body translates or however far it lies from the origin. A translation (ω = 0) is called
only when the relative velocities vanish to within their round-off, and points coincide or are
collinear only to within theirs. All arithmetic is done on centred data scaled exactly by
powers of two, so any finite input is analysed without overflow or underflow; a result that
float64 cannot hold (e.g. ω beyond 1.8e308) is refused with an :class:`InputError`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Protocol

import numpy as np

from kinematics import vec3 as v3
from kinematics.bodyset import min_speed_set
from kinematics.compat import (
    AccelerationUnits,
    Subscripts,
    acceleration_message,
    acceleration_pairs,
    compatibility,
    default_labels,
    fmt,
    velocity_message,
    velocity_pairs,
)
from kinematics.errors import InputError
from kinematics.matrices import as_point_array
from kinematics.precision import (
    EPS,
    Centred,
    acceleration_floor,
    from_scaled,
    magnitude,
    scalar_from_scaled,
    velocity_floor,
)
from kinematics.results import (
    Analysis,
    Compatibility,
    Note,
    NoteCode,
    ScrewAxis,
    TraceForm,
)
from kinematics.spherical import spherical_compatibility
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

__all__ = ["Mesh", "analyze", "default_labels", "fmt"]


class Mesh(Protocol):
    """A closed triangle mesh (e.g. ``trimesh.Trimesh``): (V, 3) vertices, (F, 3) faces."""

    @property
    def vertices(self) -> np.ndarray: ...

    @property
    def faces(self) -> np.ndarray: ...


def _points(values: object, name: str, min_points: int) -> tuple[np.ndarray, list[list[float]]]:
    """:func:`~kinematics.matrices.as_point_array` (cheaper for float arrays), and its rows."""
    if (type(values) is np.ndarray and values.dtype == np.float64 and values.ndim == 2
            and values.shape[1] == 3 and values.shape[0] >= min_points):
        rows = values.tolist()
        if math.isfinite(sum(map(sum, rows))):  # NaN or inf anywhere makes the sum so
            return values, rows
    array = as_point_array(values, name, min_points)
    return array, array.tolist()


def _floor_note(code: NoteCode, what: str, floor: float, tol: float) -> Note:
    return Note(code, f"The {what}' own precision limits the rigidity test: residuals up to "
                f"{fmt(floor)} are round-off here (the data move fast, or lie far from the "
                f"origin, compared with their relative motion), above the tolerance {tol:g}.")


def _omega(omega_s: v3.Vec, e: int, what: str, where: str) -> np.ndarray:
    """ω = ω_s·2^e in true units; refused when float64 cannot hold it (beyond 1.8e308, or a
    nonzero value below the normal range, 2.2e-308: ω = 0 would be a wrong verdict)."""
    # ‖ω_s‖ ≥ 2^-100 unless ω is a fit below its round-off (then it is zeroed): only a unit
    # 2^e below 2^-900 can take ω under the normal range.
    nw = v3.norm(omega_s) if e < -900 else 0.0
    if nw > 0.0 and math.frexp(nw)[1] + e < -1021:
        raise InputError(f"{what} would be about {magnitude(omega_s, e)}, below the float64 "
                         "range (about 2.2e-308): the data's magnitudes are too far apart",
                         where)
    return from_scaled(omega_s, e, what, where)


def analyze(
    points: object,
    velocities: object,
    accelerations: object | None = None,
    *,
    body: Mesh | None = None,
    fixed_point: object | None = None,
    labels: list[str] | tuple[str, ...] | None = None,
    tol: float = COMPATIBILITY_TOL,
) -> Analysis:
    """Analyse the velocities (and accelerations) of n ≥ 3 points of a supposedly rigid body.

    ``points``, ``velocities`` and ``accelerations`` are (n, 3) arrays (rows are points).
    ``body`` is a mesh with ``vertices`` and ``faces`` (e.g. a ``trimesh.Trimesh``): its
    minimum-speed set is computed. ``fixed_point`` adds the spherical-motion test of
    Exercise 8.6. ``tol`` is the dimensionless tolerance for measurement noise: each test
    (8.15), (8.28), Exercise 8.6 passes when its residual is at most max(tol, its round-off
    floor), the floor (``Compatibility.round_off_floor``) being what the data's own precision
    cannot resolve (:mod:`kinematics.precision`); a ``*_ROUND_OFF`` note says when the floor
    is the larger.

    ω is 0 (``omega_zero``, a translation) only when the relative velocities vanish to within
    their round-off, or when the best fit of incompatible data is below its own round-off.

    Malformed input raises :class:`~kinematics.errors.InputError` naming the offending
    value, and so does a result float64 cannot hold (e.g. ω beyond 1.8e308 for velocities of
    1e300 over distances of 1e-300); collinear points are legitimate data: ``collinear`` is
    set (also for points collinear to within their round-off), ω is ``None`` and a warning
    says why.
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
    sub = Subscripts(labels)

    warnings: list[Note] = []
    # Centroid (8.1), ċ (8.2) and the columns of P (8.4), Ṗ (8.5), scaled exactly to size ~1:
    # true offsets are r·2^P.E and ṙ·2^V.E.
    P, V = Centred(pl), Centred(vl)
    r, rd = P.r, V.r
    nP, nPd = math.sqrt(P.s2), math.sqrt(V.s2)
    # Offsets at the round-off level of the data themselves: the points coincide, or the
    # body translates, to within the data's precision.
    coincident = P.beta >= 1.0
    translation = V.beta >= 1.0

    # --- Velocity compatibility (Thm 8.2.2, 8.2.3) and the pair diagnosis (Example 8.2.1) ---
    K = v3.gram(r, rd)  # PᵀṖ
    S_v = [[K[i][j] + K[j][i] for j in range(n)] for i in range(n)]  # (8.15)
    v_pairs, geometry = velocity_pairs(P, V, tol, translation)
    floor_v = velocity_floor(P.beta, V.beta)

    # --- ω, robust form (8.18–8.20): J ω = Σ r_i × ṙ_i = 2 vect(Ṗ Pᵀ) ---
    J = v3.inertia(r)  # (8.19b)
    half_tr_J = P.s2
    J_inv = v3.Inverse(J)
    spread = math.sqrt(max(J_inv.det / half_tr_J**3, 0.0)) if half_tr_J > 0 else 0.0
    # Points spread across their line by less than their own round-off are collinear too.
    collinear = coincident or spread < max(COLLINEAR_TOL, 2.0 * P.beta)
    omega_s: v3.Vec | None = None
    if collinear:
        what = "coincide" if coincident else "are collinear"
        warnings.append(Note(NoteCode.COINCIDENT if coincident else NoteCode.COLLINEAR,
                             f"The points {what}: J = tr(R)1 − R is singular, so ω is not "
                             "determined (its component along their line is free)."))
    else:
        if spread < NEARLY_COLLINEAR:
            warnings.append(Note(NoteCode.NEARLY_COLLINEAR,
                                 f"The points are nearly collinear (spread ratio {fmt(spread)}): "
                                 "ω is poorly determined by these data."))
        omega_s = (0.0, 0.0, 0.0) if translation else J_inv @ v3.sum_cross(r, rd)
    omega_zero = translation and omega_s is not None
    null_v = None
    if omega_s is not None and not translation:  # Theorem 8.2.1: Ṗᵀω = 0
        null_v = v3.null_residual(rd, nPd, omega_s)

    velocity = compatibility(
        S_v, 2.0 * nP * nPd, floor_v, v_pairs, sum([K[i][i] for i in range(n)]), null_v, tol,
        lambda pc: velocity_message(pc, labels, sub), exempt=translation,
    )
    if omega_s is not None and not velocity.compatible and not omega_zero:
        # The best rigid fit is ω = 0 when it is below its own round-off: ‖δω‖ ≤ ‖J⁻¹‖‖P‖‖η‖
        # with ‖η‖ ≤ β_Ṗ‖Ṗ‖ the velocities' error (8.20).
        if v3.norm(omega_s) <= J_inv.norm_inv * nP * nPd * (V.beta + 4.0 * EPS):
            omega_s, omega_zero = (0.0, 0.0, 0.0), True
            velocity = dataclasses.replace(velocity, null_space_residual=None)
    omega_is_fit = omega_s is not None and not velocity.compatible
    if omega_zero:
        if not any(map(any, vl)):
            warnings.append(Note(NoteCode.AT_REST, "The body is at rest: every velocity is "
                                 "zero, so there is no screw axis."))
        elif velocity.compatible:
            warnings.append(Note(NoteCode.TRANSLATION,
                                 "ω = 0: a pure translation (every point has the same "
                                 "velocity, to within the data's round-off), so there is no "
                                 "screw axis."))
        else:
            warnings.append(Note(NoteCode.FIT_TRANSLATION,
                                 "The best rigid fit has ω = 0 (a translation), so there is no "
                                 "screw axis to show."))
    if not velocity.compatible:
        warnings.append(Note(
            NoteCode.VELOCITY_INCOMPATIBLE,
            f"The velocities are not compatible with a rigid motion (residual "
            f"{fmt(velocity.residual)}, tolerance {_threshold(tol, floor_v)})"
            + (": ω shown is the best rigid fit (least squares)." if omega_s is not None else ".")
        ))
    elif n > 3 and omega_s is not None:
        warnings.append(Note(NoteCode.LEAST_SQUARES,
                             f"With {n} points ω is the least-squares estimate (8.20 with J of "
                             "all points); the data fit it exactly."))
    if floor_v > tol and not translation and not coincident:
        warnings.append(_floor_note(NoteCode.VELOCITY_ROUND_OFF, "velocities", floor_v, tol))
    EW = V.E - P.E  # ω = ω_s·2^EW
    omega = None if omega_s is None else _omega(omega_s, EW, "ω", "velocities")

    # --- Screw axis (3.70) and the body's minimum-speed set ---
    axis: ScrewAxis | None = None
    min_set = None
    if omega_s is not None and not omega_zero:
        nw = v3.norm(omega_s)
        e_dir = v3.scale(1.0 / nw, omega_s)
        cv = V.c  # ċ in units of 2^V.e
        pitch_s = v3.dot(e_dir, cv) / nw  # ω·ċ/‖ω‖², without squaring ω
        E_off = V.e - EW  # pitch and the offset ω × ċ / ‖ω‖² are lengths: units 2^E_off
        offset = v3.scale(1.0 / nw, v3.cross(e_dir, cv))
        cp = P.c
        c_perp = v3.sub(cp, v3.scale(v3.dot(cp, e_dir), e_dir))  # units 2^P.e
        Em = max(E_off, P.e)
        k_c, k_o = math.ldexp(1.0, P.e - Em), math.ldexp(1.0, E_off - Em)
        point0 = v3.add(v3.scale(k_c, c_perp), v3.scale(k_o, offset))
        axis = ScrewAxis(
            direction=np.array(e_dir),
            point=from_scaled(point0, Em, "the screw axis's point nearest the origin",
                              "velocities"),
            pitch=scalar_from_scaled(pitch_s, E_off, "the pitch", "velocities"),
            min_speed=scalar_from_scaled(abs(pitch_s) * nw, V.e, "the minimum speed",
                                         "velocities"),
            axis_velocity=from_scaled(v3.scale(pitch_s, omega_s), V.e, "the axis velocity",
                                      "velocities"),
        )
        if body is not None:
            min_set = min_speed_set(np.asarray(body.vertices), np.asarray(body.faces),
                                    axis.point, axis.direction)

    # --- Accelerations (8.21–8.33) ---
    omega_dot = None
    acceleration = None
    w_cols = None
    A = None
    EU: int | None = None
    if a is not None:
        A = Centred(al)  # c̈ (8.21c) and the columns of P̈ (8.22), scaled
        units = AccelerationUnits(P, V, A)  # P̈ and Ṗ²/P terms in one unit, 2^EU
        k_a, k_w, EU = units.k_a, units.k_w, units.EU
        rdd = A.r
        Ka, Kv = v3.gram(r, rdd), v3.gram(rd, rd)  # PᵀP̈, ṖᵀṖ
        S_a = [[(Ka[i][j] + Ka[j][i]) * k_a + 2.0 * Kv[i][j] * k_w for j in range(n)]
               for i in range(n)]  # (8.28)
        pa, vv = 2.0 * nP * math.sqrt(A.s2) * k_a, 2.0 * V.s2 * k_w
        floor_a = acceleration_floor(nP, P.err, math.sqrt(A.s2), A.err, math.sqrt(V.s2), V.err,
                                     k_a, k_w)
        a_pairs = acceleration_pairs(geometry, V, A, units, tol)
        null_a = None
        if omega_s is not None:
            # columns of W = P̈ − Ω²P (8.24b), Ω²x = ω × (ω × x) = (ω·x)ω − ‖ω‖²x, in 2^EU
            w0, w1, w2 = omega_s
            ww = w0 * w0 + w1 * w1 + w2 * w2
            w_cols = []
            for (x0, x1, x2), (r0, r1, r2) in zip(rdd, r):
                wr = w0 * r0 + w1 * r1 + w2 * r2
                w_cols.append((x0 * k_a - (wr * w0 - ww * r0) * k_w,
                               x1 * k_a - (wr * w1 - ww * r1) * k_w,
                               x2 * k_a - (wr * w2 - ww * r2) * k_w))
            if not collinear:
                # 2 vect(P̈Pᵀ − Ω²R) = Σ r_i × w_i (8.32)
                omega_dot_s = J_inv @ v3.sum_cross(r, w_cols)
                # Theorem 8.3.1: Wᵀω̇ = 0
                null_a = v3.null_residual(w_cols, math.sqrt(v3.sumsq(w_cols)), omega_dot_s)
                omega_dot = from_scaled(omega_dot_s, EU - P.E, "ω̇", "accelerations")
        acceleration = compatibility(
            S_a, pa + vv, floor_a, a_pairs,
            sum([Ka[i][i] for i in range(n)]) * k_a + V.s2 * k_w, null_a, tol,
            lambda pc: acceleration_message(pc, labels, sub),
        )
        if not acceleration.compatible:
            warnings.append(Note(NoteCode.ACCELERATION_INCOMPATIBLE,
                                 f"The accelerations are not compatible with a rigid motion "
                                 f"(residual {fmt(acceleration.residual)}, tolerance "
                                 f"{_threshold(tol, floor_a)})"
                                 + (": ω̇ shown is the best rigid fit (least squares)."
                                    if omega_dot is not None else ".")))
        if floor_a > tol and not coincident:
            warnings.append(_floor_note(NoteCode.ACCELERATION_ROUND_OFF, "accelerations",
                                        floor_a, tol))

    # --- Trace form (8.9–8.12, 8.26–8.27), three points only ---
    if n == 3:
        trace_form = _trace_form(P, V, EU, w_cols, translation, collinear, warnings)
    else:
        trace_form = TraceForm(False, False, None, "the trace form needs exactly 3 points",
                               None, None)

    # --- Spherical motion (Exercise 8.6) ---
    fixed = None
    spherical: Compatibility | None = None
    if fixed_point is not None:
        fixed = np.asarray(fixed_point, dtype=float)
        spherical = spherical_compatibility(p, v, a, fixed, labels=labels, tol=tol)
        if not spherical.compatible:
            warnings.append(Note(NoteCode.SPHERICAL_INCOMPATIBLE,
                                 "The data are not compatible with a spherical motion about the "
                                 "fixed point: " + "; ".join(spherical.messages)))
        elif spherical.round_off_floor > tol and spherical.round_off_floor < 1.0:
            warnings.append(_floor_note(NoteCode.SPHERICAL_ROUND_OFF, "data",
                                        spherical.round_off_floor, tol))

    return Analysis(
        n_points=n,
        points=p,
        velocities=v,
        accelerations=a,
        centroid=P.centroid(),
        centroid_velocity=V.centroid(),
        centroid_acceleration=None if A is None else A.centroid(),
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


def _threshold(tol: float, floor: float) -> str:
    """'1e-09', or '1e-09; round-off floor 3.2e-08' when the floor is the larger."""
    return f"{tol:g}" if floor <= tol else f"{tol:g}; round-off floor {min(floor, 1.0):.2g}"


def _trace_form(P: Centred, V: Centred, EU: int | None, w_cols: list[v3.Vec] | None,
                translation: bool, collinear: bool, warnings: list[Note]) -> TraceForm:
    """D ω = vect(Ṗ) (8.9–8.10) and D ω̇ = vect(W) (8.26–8.27) for three points, on the scaled
    offsets. D is singular when its reciprocal condition number is below TRACE_SINGULAR_TOL or
    below its round-off floor 12·β_P (‖ΔD‖_F ≤ 2‖ΔP‖_F and ‖D‖_F ≥ ‖P‖_F/2). ``EU``: the
    exponent of W's unit (:class:`~kinematics.compat.AccelerationUnits`)."""
    r, rd = P.r, V.r
    tr_P = r[0][0] + r[1][1] + r[2][2]
    # D = ½[tr(P)1 − P], P's columns being r_i, so P[a][i] = r[i][a]  (8.10)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r
    D = ((0.5 * (tr_P - r00), -0.5 * r10, -0.5 * r20),
         (-0.5 * r01, 0.5 * (tr_P - r11), -0.5 * r21),
         (-0.5 * r02, -0.5 * r12, 0.5 * (tr_P - r22)))
    D_inv = v3.Inverse(D)
    rcond = D_inv.rcond
    rcond_floor = 12.0 * P.beta
    singular = rcond < TRACE_SINGULAR_TOL or rcond < rcond_floor
    reason = None
    if singular:
        if rcond >= TRACE_SINGULAR_TOL and not collinear:
            reason = (f"D is singular to within the precision of the positions (reciprocal "
                      f"condition {fmt(rcond)}, round-off floor {min(rcond_floor, 1.0):.2g}); "
                      "the robust form still answers")
        else:
            reason = trace_singularity_reason(np.array(r).T)
    w_trace = wd_trace = None
    if not singular:
        if rcond < NEARLY_SINGULAR_D:
            warnings.append(Note(NoteCode.TRACE_NEARLY_SINGULAR,
                                 f"D is nearly singular (reciprocal condition {fmt(rcond)}): "
                                 "the trace form loses accuracy here; the robust form does "
                                 "not."))
        if translation:
            w_trace = np.zeros(3)
        else:
            vect_Pd = (0.5 * (rd[1][2] - rd[2][1]), 0.5 * (rd[2][0] - rd[0][2]),
                       0.5 * (rd[0][1] - rd[1][0]))
            w_trace = _omega(D_inv @ vect_Pd, V.E - P.E, "ω (trace form)", "velocities")
        if w_cols is not None and EU is not None:
            vect_W = (0.5 * (w_cols[1][2] - w_cols[2][1]), 0.5 * (w_cols[2][0] - w_cols[0][2]),
                      0.5 * (w_cols[0][1] - w_cols[1][0]))
            wd_trace = from_scaled(D_inv @ vect_W, EU - P.E, "ω̇ (trace form)",
                                   "accelerations")
    elif not collinear and reason is not None:
        warnings.append(Note(NoteCode.TRACE_SINGULAR, reason))
    return TraceForm(True, singular, rcond, reason, w_trace, wd_trace)
