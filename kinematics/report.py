"""Turn an :class:`~kinematics.results.Analysis` into JSON-ready data or a readable report."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from kinematics.results import Analysis, Compatibility, PairCheck

if TYPE_CHECKING:
    from kinematics.wrench import WrenchAnalysis


def _vec(x: np.ndarray | None) -> list[float] | None:
    return None if x is None else [float(t) + 0.0 for t in x]  # + 0.0 turns −0.0 into 0.0


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _pair_json(pc: PairCheck, labels: list[str], message: str | None) -> dict[str, Any]:
    return {
        "points": [pc.i + 1, pc.j + 1],
        "labels": [labels[pc.i], labels[pc.j]],
        "along_i": pc.along_i,
        "along_j": pc.along_j,
        "required_difference": pc.required,
        "mismatch": pc.mismatch,
        "message": message,
    }


def compatibility_json(comp: Compatibility | None, labels: list[str]) -> dict[str, Any] | None:
    """The JSON form of a compatibility verdict (residuals are dimensionless)."""
    if comp is None:
        return None
    return {
        "compatible": comp.compatible,
        "residual": comp.residual,
        "tolerance": comp.tolerance,
        "trace_residual": comp.trace_residual,
        "null_space_residual": _num(comp.null_space_residual),
        "mismatched_pairs": [
            _pair_json(pc, labels, msg) for pc, msg in zip(comp.mismatched_pairs, comp.messages)
        ],
    }


def analysis_to_json(a: Analysis, labels: list[str] | None = None) -> dict[str, Any]:
    """Everything of an Analysis as plain JSON types (the ``--json`` output)."""
    labels = labels or [f"P{k + 1}" for k in range(a.n_points)]
    tf = a.trace_form
    axis = a.screw_axis
    ms = a.min_speed_set
    return {
        "n_points": a.n_points,
        "collinear": a.collinear,
        "omega": _vec(a.omega),
        "omega_is_fit": a.omega_is_fit,
        "omega_zero": a.omega_zero,
        "centroid": _vec(a.centroid),
        "centroid_velocity": _vec(a.centroid_velocity),
        "velocity": compatibility_json(a.velocity, labels),
        "trace_formulation": None if not tf.applicable else {
            "singular": tf.singular,
            "reason": tf.reason,
            "rcond": tf.rcond,
            "omega": _vec(tf.omega),
            "omega_dot": _vec(tf.omega_dot),
        },
        "screw_axis": None if axis is None else {
            "direction": _vec(axis.direction),
            "point": _vec(axis.point),
            "pitch": axis.pitch,
            "min_speed": axis.min_speed,
            "axis_velocity": _vec(axis.axis_velocity),
        },
        "min_speed_set": None if ms is None else {
            "kind": ms.kind,
            "points": [_vec(x) for x in ms.points],
            "distance": ms.distance,
        },
        "omega_dot": _vec(a.omega_dot),
        "acceleration": compatibility_json(a.acceleration, labels),
        "spherical": None if a.spherical is None else {
            "fixed_point": _vec(a.fixed_point),
            **compatibility_json(a.spherical, [*labels, "O"]),
        },
        "tolerance": a.tolerance,
        "warnings": [w.text for w in a.warnings],
        "warning_codes": [w.code.value for w in a.warnings],
    }


def wrench_to_json(w: WrenchAnalysis, n_points: int,
                   labels: list[str] | None = None) -> dict[str, Any]:
    """JSON form of a :class:`~kinematics.wrench.WrenchAnalysis`."""
    labels = labels or [f"P{k + 1}" for k in range(n_points)]
    tf = w.force_trace
    return {
        "kind": "wrench",
        "n_points": n_points,
        "force": _vec(w.force),
        "trace_formulation": None if not tf.applicable else {
            "singular": tf.singular, "reason": tf.reason, "force": _vec(tf.omega)},
        "compatible": w.compatible,
        "moments": compatibility_json(w.compatibility, labels),
        "line_of_action": None if w.line_point is None else {
            "point": _vec(w.line_point), "direction": _vec(w.line_direction)},
        "min_moment": _vec(w.min_moment),
        "pitch": _num(w.pitch),
        "warnings": [x.text for x in w.warnings],
        "warning_codes": [x.code.value for x in w.warnings],
    }
