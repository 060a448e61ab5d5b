"""A wrench from measured moments (Exercises 8.10 and 8.11).

A wrench of force f and moment n_O about the origin gives, when the force acts at a point
P_k, the moment n_k = n_O + p_k × f. The moments then form a field of the same kind as a
rigid body's velocities (with −f in the role of ω):

    M ≡ [n_1 − n̄ ⋯ n_n − n̄] = −F P,   F = CPM(f),  n̄ = (1/n) Σ n_k

so that, by Theorem A.1 (8.8), D f = −vect(M) (trace form, Exercise 8.10) and, multiplying
by Pᵀ first, ½ J f = −vect(M Pᵀ) (robust form, cf. 8.19a). The moments must pass the same
compatibility test as velocities, MᵀP + PᵀM = O (cf. 8.15). The line of action of least
moment is the wrench's central axis (the counterpart of the screw axis), and the moment is
least there: n_min = (n·f / ‖f‖²) f, the same for every point of that line.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinematics.analysis import analyze, fmt
from kinematics.results import Analysis, Compatibility, Note, NoteCode, TraceForm
from kinematics.velocity import COMPATIBILITY_TOL


@dataclass(frozen=True)
class WrenchAnalysis:
    """Force, line of action of least moment and that moment, from moments at n ≥ 3 points."""

    force: np.ndarray | None
    """Robust form: f = −2 J⁻¹ vect(M Pᵀ); None for collinear points."""
    force_trace: TraceForm
    """Trace form D f = −vect(M) (Exercise 8.10); ``omega`` holds f there."""
    compatible: bool
    compatibility: Compatibility
    line_point: np.ndarray | None
    """Point of the line of action (central axis) nearest the origin."""
    line_direction: np.ndarray | None
    """Unit vector along f."""
    min_moment: np.ndarray | None
    """The least moment, (n·f/‖f‖²) f, attained on the line of action."""
    pitch: float | None
    """n·f / ‖f‖² (a length)."""
    warnings: tuple[Note, ...]


def analyze_wrench(points: object, moments: object, *, labels: list[str] | None = None,
                   tol: float = COMPATIBILITY_TOL) -> WrenchAnalysis:
    """Force and line of action from moments n_k measured with the force at P_k (Exr 8.10–8.11).

    Computed through :func:`analyze` with the moments in the place of velocities: the
    moment field n(x) = n_O + x × f = n_O − f × x is a velocity field with ω = −f, so
    ω = 2J⁻¹vect(ṖPᵀ) gives −f (½ J f = −vect(M Pᵀ)), Dω = vect(Ṗ) gives D f = −vect(M),
    and the screw axis of that field is the line of action of least moment. The tolerance
    model is the velocities' (:mod:`kinematics.precision`): the verdict is residual ≤
    max(tol, round-off floor), the floor growing as the moments are large compared with their
    variation across the points, or the points far from the origin compared with their spread.
    """
    result = analyze(points, moments, labels=labels, tol=tol)
    warnings = _wrench_notes(result)
    trace = result.trace_form
    force_trace = TraceForm(
        trace.applicable, trace.singular, trace.rcond, trace.reason,
        None if trace.omega is None else -trace.omega, None,
    )
    force = None if result.omega is None else -result.omega
    line_point = line_direction = min_moment = None
    pitch = None
    if result.screw_axis is not None:
        axis = result.screw_axis
        line_point = axis.point
        line_direction = -axis.direction
        min_moment = axis.axis_velocity
        pitch = -axis.pitch
    return WrenchAnalysis(
        force=force,
        force_trace=force_trace,
        compatible=result.velocity.compatible,
        compatibility=result.velocity,
        line_point=line_point,
        line_direction=line_direction,
        min_moment=min_moment,
        pitch=pitch,
        warnings=tuple(warnings),
    )


def _wrench_notes(result: Analysis) -> list[Note]:
    """The analysis' notes about the moment field, said of a wrench (f = −ω)."""
    notes: list[Note] = []
    for note in result.warnings:
        code = note.code
        if code in (NoteCode.COINCIDENT, NoteCode.COLLINEAR):
            what = "coincide" if code == NoteCode.COINCIDENT else "are collinear"
            notes.append(Note(code, f"The points {what}: J = tr(R)1 − R is singular, so the "
                              "force f is not determined (its component along their line is "
                              "free)."))
        elif code == NoteCode.NEARLY_COLLINEAR:
            notes.append(Note(code, "The points are nearly collinear: the force is poorly "
                              "determined by these moments."))
        elif code in (NoteCode.AT_REST, NoteCode.TRANSLATION):
            notes.append(Note(NoteCode.PURE_COUPLE, "f = 0: all the moments are equal — a pure "
                              "couple, with no line of action."))
        elif code == NoteCode.FIT_TRANSLATION:
            notes.append(Note(NoteCode.FIT_COUPLE, "The best-fitting wrench has f = 0 (a pure "
                              "couple), so there is no line of action to show."))
        elif code == NoteCode.VELOCITY_INCOMPATIBLE:
            comp = result.velocity
            notes.append(Note(NoteCode.MOMENTS_INCOMPATIBLE,
                              f"The moments are not compatible with a single wrench (residual "
                              f"{fmt(comp.residual)}, tolerance {comp.tolerance:g})"
                              + (": f shown is the best-fitting wrench (least squares)."
                                 if result.omega is not None else ".")))
        elif code == NoteCode.VELOCITY_ROUND_OFF:
            notes.append(Note(NoteCode.MOMENTS_ROUND_OFF,
                              "The moments' own precision limits the compatibility test: "
                              f"residuals up to {fmt(result.velocity.round_off_floor)} are "
                              "round-off here (large moments, or points far from the origin, "
                              "compared with how the moments vary), above the tolerance "
                              f"{result.velocity.tolerance:g}."))
        elif code in (NoteCode.TRACE_SINGULAR, NoteCode.TRACE_NEARLY_SINGULAR):
            notes.append(note)
        # LEAST_SQUARES and the motion-only notes say nothing about a wrench.
    return notes
