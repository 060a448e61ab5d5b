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

from kinematics.analysis import analyze
from kinematics.results import Compatibility, TraceForm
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
    warnings: tuple[str, ...]


def analyze_wrench(points: object, moments: object, *, labels: list[str] | None = None,
                   tol: float = COMPATIBILITY_TOL) -> WrenchAnalysis:
    """Force and line of action from moments n_k measured with the force at P_k (Exr 8.10–8.11).

    Computed through :func:`analyze` with the moments in the place of velocities: the
    moment field n(x) = n_O + x × f = n_O − f × x is a velocity field with ω = −f, so
    ω = 2J⁻¹vect(ṖPᵀ) gives −f (½ J f = −vect(M Pᵀ)), Dω = vect(Ṗ) gives D f = −vect(M),
    and the screw axis of that field is the line of action of least moment.
    """
    result = analyze(points, moments, labels=labels, tol=tol)
    warnings = [w.replace("velocities", "moments").replace("velocity", "moment")
                .replace("a rigid motion", "a single wrench")
                .replace("best rigid fit", "best-fitting wrench").replace("ω shown", "f shown")
                for w in result.warnings
                if "screw axis" not in w and "least-squares" not in w]
    trace = result.trace_form
    force_trace = TraceForm(
        trace.applicable, trace.singular, trace.rcond, trace.reason,
        None if trace.omega is None else -trace.omega, None,
    )
    force = None if result.omega is None else -result.omega
    line_point = line_direction = min_moment = None
    pitch = None
    if result.omega_zero and result.velocity.compatible:
        warnings.append("f = 0: all the moments are equal — a pure couple, with no line of action.")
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
