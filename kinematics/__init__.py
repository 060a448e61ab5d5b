"""Rigid-body kinematics from point data: chapter 8 of Angeles, *Fundamentals of Robotic
Mechanical Systems*, as pure functions on numpy arrays (no UI).

Start with :func:`analyze`; its tolerance model (round-off floors beside ``tol``, exact
power-of-two scaling) is :mod:`kinematics.precision`, its verdicts and pair diagnosis
:mod:`kinematics.compat`; the building blocks are in :mod:`kinematics.matrices`,
:mod:`kinematics.velocity`, :mod:`kinematics.acceleration`, :mod:`kinematics.screw`,
:mod:`kinematics.bodyset`, :mod:`kinematics.wrench` and :mod:`kinematics.spherical`; exact
input in :mod:`kinematics.expressions` (over the grammar of :mod:`kinematics.grammar`), exact
algebra in :mod:`kinematics.radicals` and :mod:`kinematics.symbolic`, exact display in
:mod:`kinematics.display`; the JSON and text reports in :mod:`kinematics.report`.
"""

from kinematics.acceleration import (
    acceleration_compatibility_residual,
    acceleration_round_off_floor,
    omega_dot_robust,
    omega_dot_trace,
)
from kinematics.analysis import analyze
from kinematics.errors import (
    CollinearPointsError,
    ExpressionError,
    FormulationSingularError,
    InputError,
    KinematicsError,
    ResultError,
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
from kinematics.screw import screw_axis
from kinematics.velocity import (
    omega_robust,
    omega_trace,
    velocity_compatibility_residual,
    velocity_round_off_floor,
)
from kinematics.wrench import WrenchAnalysis, analyze_wrench

__all__ = [
    "Analysis",
    "CollinearPointsError",
    "Compatibility",
    "ExpressionError",
    "FormulationSingularError",
    "InputError",
    "KinematicsError",
    "Note",
    "NoteCode",
    "PairCheck",
    "ResultError",
    "ScrewAxis",
    "TraceForm",
    "WrenchAnalysis",
    "acceleration_compatibility_residual",
    "acceleration_round_off_floor",
    "analyze",
    "analyze_wrench",
    "omega_dot_robust",
    "omega_dot_trace",
    "omega_robust",
    "omega_trace",
    "screw_axis",
    "velocity_compatibility_residual",
    "velocity_round_off_floor",
]
