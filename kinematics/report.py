"""An analysis as JSON-ready data (the ``--json`` output) or as a short readable report.

The JSON text never holds ``NaN`` or ``Infinity``: :func:`json_text` refuses a non-finite
value with a :class:`~kinematics.errors.ResultError` naming where it is.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from kinematics import symbolic
from kinematics.analysis import fmt
from kinematics.display import vector_text
from kinematics.errors import ResultError
from kinematics.problem import Problem
from kinematics.results import Analysis, Compatibility, PairCheck
from kinematics.wrench import WrenchAnalysis

__all__ = ["analysis_to_json", "compatibility_json", "json_text", "result_to_json",
           "text_report", "wrench_to_json"]


def _vec(x: np.ndarray | None) -> list[float] | None:
    return None if x is None else [float(t) + 0.0 for t in x]  # + 0.0 turns −0.0 into 0.0


def _num(x: float | None) -> float | None:
    return None if x is None else float(x)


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
    return None if comp is None else _verdict_json(comp, labels)


def _verdict_json(comp: Compatibility, labels: list[str]) -> dict[str, Any]:
    return {
        "compatible": comp.compatible,
        "residual": comp.residual,
        "tolerance": comp.tolerance,
        "round_off_floor": comp.round_off_floor,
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
            **_verdict_json(a.spherical, [*labels, "O"]),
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


def result_to_json(problem: Problem, result: Analysis | WrenchAnalysis) -> dict[str, Any]:
    """The ``--json`` object of ``problem``'s analysis (a motion or a wrench)."""
    labels = list(problem.labels)
    if isinstance(result, WrenchAnalysis):
        return wrench_to_json(result, len(problem.points), labels)
    return analysis_to_json(result, labels)


def json_text(data: Any) -> str:
    """``data`` as indented JSON text (``allow_nan=False``).

    Raises :class:`~kinematics.errors.ResultError` naming the first non-finite number (e.g.
    ``omega[1]``), which JSON cannot hold: the data's magnitudes are then beyond what the
    analysis can represent.
    """
    where = _non_finite(data, "")
    if where is not None:
        raise ResultError("the result is not a finite number (the data's magnitudes are beyond "
                          "what the analysis can represent; rescale them, e.g. other units)",
                          where)
    return json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False)


def _non_finite(data: Any, path: str) -> str | None:
    """The path (``screw_axis.point[0]``) of the first non-finite float in ``data``, or None."""
    if isinstance(data, float):
        return None if math.isfinite(data) else (path or "the result")
    if isinstance(data, dict):
        items: Any = ((f"{path}.{k}" if path else str(k), v) for k, v in data.items())
    elif isinstance(data, (list, tuple)):
        items = ((f"{path}[{i}]", v) for i, v in enumerate(data))
    else:
        return None
    return next((w for p, v in items if (w := _non_finite(v, p)) is not None), None)


# ------------------------------------------------------------------------------ text report


def _exact_lines(problem: Problem, a: Analysis) -> dict[str, str]:
    """Exact forms of ω, ω̇ and the axis, when every input is exact (eqs. 8.20, 8.33, 3.70)."""
    out: dict[str, str] = {}
    if problem.points_exact is None or problem.velocities_exact is None or a.omega is None:
        return out
    w = symbolic.exact_omega(problem.points_exact, problem.velocities_exact)
    if w is None:
        return out
    out["omega"] = vector_text(list(w))
    screw = symbolic.exact_screw(problem.points_exact, problem.velocities_exact, w)
    if screw is not None:
        out["point"] = vector_text(list(screw["point"]))
        out["direction"] = vector_text(list(screw["direction"]))
    if problem.accelerations_exact is not None:
        wd = symbolic.exact_omega_dot(problem.points_exact, problem.velocities_exact,
                                      problem.accelerations_exact, w)
        if wd is not None:
            out["omega_dot"] = vector_text(list(wd))
    return out


def _v(x: np.ndarray | None, scale: float = 0.0) -> str:
    """A vector for the report; entries below 1e-12 of ``scale`` (or of the vector) print as 0."""
    if x is None:
        return "—"
    floor = 1e-12 * max(scale, float(np.max(np.abs(x))))
    return "(" + ", ".join(fmt(0.0 if abs(t) <= floor else float(t)) for t in x) + ")"


def _unit(units: dict[str, str], key: str) -> str:
    u = units.get(key, "")
    return f" {u}" if u else ""


def _verdict_lines(what: str, comp: Compatibility) -> list[str]:
    """"✔ velocities compatible (residual …)" or "✖ … NOT compatible", then the failing pairs."""
    head = f"✔ {what} compatible" if comp.compatible else f"✖ {what} NOT compatible"
    floor = (f"; the data's round-off allows {fmt(comp.round_off_floor)}"
             if comp.round_off_floor > comp.tolerance else "")
    return [f"{head} (residual {fmt(comp.residual)}, tolerance {comp.tolerance:g}{floor})",
            *(f"  {m}" for m in comp.messages)]


def _wrench_lines(problem: Problem, w: WrenchAnalysis) -> list[str]:
    lines = [f"{len(problem.points)} points, moments given (a wrench, Exercises 8.10–8.11)",
             *_verdict_lines("moments", w.compatibility),
             f"force f = {_v(w.force)}"]
    if w.line_point is not None:
        size = float(np.max(np.abs(problem.points)))
        lines.append(f"line of action through {_v(w.line_point, size)}, "
                     f"direction {_v(w.line_direction)}")
        lines.append(f"minimum moment = {_v(w.min_moment)}")
    return lines


def _motion_lines(problem: Problem, a: Analysis) -> list[str]:
    u = problem.units
    exact = _exact_lines(problem, a)
    size = float(np.max(np.abs(a.points - a.centroid)))
    speeds = float(np.max(np.abs(a.velocities)))
    lines = [f"{a.n_points} points" + (" (collinear)" if a.collinear else ""),
             *_verdict_lines("velocities", a.velocity)]
    w_unit = " rad/s" if u.get("velocity") else ""
    if a.omega is not None:
        label = "ω (best rigid fit)" if a.omega_is_fit else "ω (robust form, 8.20)"
        lines.append(f"{label} = {_v(a.omega)}{w_unit}"
                     + (f"  = {exact['omega']}" if "omega" in exact else ""))
    tf = a.trace_form
    if tf.applicable:
        lines.append("ω (trace form, 8.9) : " + (f"singular — {tf.reason}" if tf.singular
                                                 else _v(tf.omega) + w_unit))
    if a.screw_axis is not None:
        s = a.screw_axis
        lines.append(f"screw axis: direction {_v(s.direction)}"
                     + (f" = {exact['direction']}" if "direction" in exact else ""))
        lines.append(f"  point nearest the origin {_v(s.point, size)}{_unit(u, 'length')}"
                     + (f" = {exact['point']}" if "point" in exact else ""))
        pitch = 0.0 if abs(s.pitch) <= 1e-12 * size else s.pitch
        speed = 0.0 if s.min_speed <= 1e-12 * speeds else s.min_speed
        lines.append(f"  pitch {fmt(pitch)}{_unit(u, 'length')}, minimum speed "
                     f"{fmt(speed)}{_unit(u, 'velocity')}")
    if a.min_speed_set is not None:
        ms = a.min_speed_set
        lines.append(f"minimum-speed set of the body ({ms.kind}): "
                     + " to ".join(_v(x, size) for x in ms.points))
    if a.acceleration is not None:
        lines.extend(_verdict_lines("accelerations", a.acceleration))
        wd_unit = " rad/s²" if u.get("acceleration") else ""
        if a.omega_dot is not None:
            label = ("ω̇ (best rigid fit)" if not a.acceleration.compatible or a.omega_is_fit
                     else "ω̇ (robust form, 8.33)")
            lines.append(f"{label} = {_v(a.omega_dot)}{wd_unit}"
                         + (f"  = {exact['omega_dot']}" if "omega_dot" in exact else ""))
        if tf.applicable:
            lines.append("ω̇ (trace form, 8.27): " + (
                f"singular — {tf.reason}" if tf.singular else _v(tf.omega_dot) + wd_unit))
    if a.spherical is not None:
        lines.append(("✔ spherical motion compatible" if a.spherical.compatible
                      else "✖ NOT compatible with a spherical motion")
                     + f" about {_v(a.fixed_point)}")
    return lines


def text_report(problem: Problem, result: Analysis | WrenchAnalysis, title: str = "") -> str:
    """A short readable report of ``problem``'s analysis, with exact forms where the inputs
    are exact; every verdict has its word beside its mark (✔ compatible, ✖ NOT compatible)."""
    lines = [title] if title else []
    if isinstance(result, WrenchAnalysis):
        lines += _wrench_lines(problem, result)
    else:
        lines += _motion_lines(problem, result)
    lines.extend(f"⚠ {w.text}" for w in result.warnings)
    return "\n".join(lines)
