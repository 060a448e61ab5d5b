"""A preset's parts as answer keys: what Solve mode and ``python -m kinematics check`` grade.

:func:`answer_key` turns one part of a :class:`~scenes.presets.Preset` into a key of
:mod:`kinematics.answer_keys`: the expected value, the problem's own scale of that quantity
(so that the tolerance is relative to it), the named *alternatives* a student may confuse it
with — computed from the data by the core (the velocity of another point, vect(ṖPᵀ) without
the factor 2J⁻¹, ω̇ without the Ω²R term, the trace form's answer where it differs, the point of
the screw axis nearest the origin, …), plus those the file adds — and, for a point of the
minimum-speed set, whether a point belongs to the body. :func:`grade_part` grades a text
against it.

``earned`` (the labels of the parts already answered or revealed) keeps the feedback from
giving away another part: an alternative that *is* the answer of a part not yet earned is
left out ("this is the velocity of P3" would answer Exercise 8.1 (c) while grading (a)).

Pure (no viser): the computation is the core's (:func:`kinematics.analyze`), cached per preset.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

import numpy as np

from kinematics import Analysis, WrenchAnalysis, analyze, analyze_wrench
from kinematics.answer_keys import (
    REL_TOL,
    AnswerKey,
    ChoiceKey,
    Grade,
    LineKey,
    NumberKey,
    PointSetKey,
    TextKey,
    VectorKey,
    YesNoKey,
)
from kinematics.bodyset import distance_to_body
from kinematics.grading import grade
from kinematics.matrices import P_matrix, cross_product_matrix, vect
from scenes.bodies import build_body
from scenes.presets import Part, Preset

__all__ = ["Alternative", "Facts", "answer_key", "facts", "grade_part"]

_HINTS = {
    "velocities": "Check all six conditions PᵀṖ + ṖᵀP = O (8.15), not only the three on the "
                  "diagonal.",
    "accelerations": "Check the six conditions P̈ᵀP + 2ṖᵀṖ + PᵀP̈ = O (8.28).",
    "moments": "Check MᵀP + PᵀM = O, as for velocities (8.15).",
    "trace_singular": "Compute tr P and tr P² − tr²P: D is singular when either vanishes "
                      "(8.12).",
}
"""The hint after a wrong reply; for velocities and accelerations, about data that are not
compatible (the student found no failing condition)."""
_HINTS_COMPATIBLE = {
    "velocities": "Compute the six entries of PᵀṖ + ṖᵀP (8.15) again, with the points and "
                  "velocities taken relative to the centroid: one slip is enough to make an "
                  "entry look nonzero.",
    "accelerations": "Compute the six entries of P̈ᵀP + 2ṖᵀṖ + PᵀP̈ (8.28) again, with "
                     "every vector taken relative to the centroid, and the 2ṖᵀṖ term in.",
}
"""After a wrong reply about data that ARE compatible (the student found a condition that
seemed to fail)."""


@dataclass(frozen=True)
class Alternative:
    """A named wrong value; ``part`` is the label of the part whose answer it is, if any."""

    name: str
    value: Any
    part: str | None = None


@dataclass(frozen=True, eq=False)
class Facts:
    """What the core computes once per preset, for every key of it."""

    analysis: Analysis | None
    wrench: WrenchAnalysis | None
    length: float
    """The points' spread about their centroid (positions are judged against it)."""
    speed: float
    """The largest speed (or moment) of the data."""
    rel_speed: float
    """The largest ‖ṗₖ − ċ‖ (or ‖nₖ − n̄‖)."""
    accel: float
    """The largest ‖p̈ₖ − c̈‖, 0 without accelerations."""
    contains: Callable[[np.ndarray], bool] | None
    """Whether a point belongs to the body (within the grader's positional tolerance)."""


@functools.lru_cache(maxsize=64)
def facts(preset: Preset) -> Facts:
    """The core's analysis of ``preset`` and the scales of its quantities (cached)."""
    p = np.asarray(preset.points, dtype=float)
    c = p.mean(axis=0)
    length = float(np.max(np.linalg.norm(p - c, axis=1))) or float(np.max(np.abs(p))) or 1.0
    field = preset.velocities if preset.moments is None else preset.moments
    assert field is not None  # the loader refuses a preset without either
    v = np.asarray(field, dtype=float)
    rel = float(np.max(np.linalg.norm(v - v.mean(axis=0), axis=1)))
    accel = 0.0
    if preset.accelerations is not None:
        a = np.asarray(preset.accelerations, dtype=float)
        accel = float(np.max(np.linalg.norm(a - a.mean(axis=0), axis=1)))
    if preset.moments is not None:
        return Facts(None, analyze_wrench(p, v, labels=list(preset.labels)), length,
                     float(np.max(np.linalg.norm(v, axis=1))), rel, 0.0, None)
    mesh = build_body(preset.body)
    analysis = analyze(p, v, preset.accelerations, body=mesh, fixed_point=preset.fixed_point,
                       labels=list(preset.labels))
    vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    size = float(np.linalg.norm(np.ptp(vertices, axis=0)))

    def contains(x: np.ndarray) -> bool:
        tol = 2 * REL_TOL * max(float(np.max(np.abs(x))), size)
        return bool(distance_to_body(vertices, faces, np.atleast_2d(x))[0] <= tol)

    return Facts(analysis, None, length, float(np.max(np.linalg.norm(v, axis=1))), rel, accel,
                 contains)


def _part_answering(preset: Preset, answer: str, **match: Any) -> str | None:
    """The label of the first part asking for ``answer`` (with the given fields)."""
    for part in preset.parts:
        if part.answer == answer and all(getattr(part, k) == v for k, v in match.items()):
            return part.label
    return None


def _keep(alternatives: list[Alternative], earned: Collection[str], label: str
          ) -> list[Alternative]:
    return [a for a in alternatives if a.part is None or a.part == label or a.part in earned]


def _named(alternatives: list[Alternative]) -> tuple[tuple[str, Any], ...]:
    return tuple((a.name, a.value) for a in alternatives)


def answer_key(preset: Preset, label: str, earned: Collection[str] = ()) -> AnswerKey:
    """The answer key of part ``label`` (KeyError for an unknown label; ValueError for a part
    without an expected value, which cannot be graded: a proof)."""
    part = preset.part(label)
    if part.answer == "text":
        return TextKey()
    if part.expected is None:
        raise ValueError(f"part {label!r} has no expected value")
    f = facts(preset)
    file_alts = [Alternative(name, value) for name, value in part.alternatives]
    if part.input_kind == "yes_no":
        return _yes_no(preset, part, f, earned)
    if part.answer == "choice":
        return ChoiceKey(part.options, part.expected_value, dict(part.hints))
    if part.answer == "min_speed_set":
        alts = _keep(_set_alternatives(preset, part, f) + file_alts, earned, label)
        return PointSetKey(np.atleast_2d(part.expected_value), f.length,
                           "the set of the slowest points", _named(alts), f.contains)
    if part.answer == "line_of_action":
        alts = _keep(_line_alternatives(preset, f) + file_alts, earned, label)
        expected = part.expected_value
        return LineKey(expected["point"], expected["direction"], f.length, "the line of action",
                       False, tuple((a.name, *a.value) for a in alts))
    if part.input_kind == "number":
        alts = _keep(_number_alternatives(preset, part, f) + file_alts, earned, label)
        scale = f.length if part.answer == "pitch" else f.speed
        what = "the pitch" if part.answer == "pitch" else "the least speed"
        return NumberKey(float(part.expected_value), scale, what, _named(alts))
    alts = _keep(_vector_alternatives(preset, part, f) + file_alts, earned, label)
    scale, what = _vector_scale(preset, part, f)
    return VectorKey(np.asarray(part.expected_value, dtype=float), scale, what, _named(alts))


def grade_part(preset: Preset, label: str, response: str | list[str],
               earned: Collection[str] = ()) -> Grade:
    """Grade the student's ``response`` to part ``label`` (see :func:`answer_key`)."""
    return grade(answer_key(preset, label, earned), response)


# ----------------------------------------------------------------------------- yes / no


def _yes_no(preset: Preset, part: Part, f: Facts, earned: Collection[str]) -> YesNoKey:
    reply = part.expected_reply
    assert reply is not None
    if part.answer == "trace_singular":
        return YesNoKey(reply, "D", (), _HINTS["trace_singular"])
    of = part.of or "velocities"
    verdicts: dict[str, bool] = {}
    if f.analysis is not None:
        verdicts["velocities"] = f.analysis.velocity.compatible
        if f.analysis.acceleration is not None:
            verdicts["accelerations"] = f.analysis.acceleration.compatible
    alternatives = []
    for other, compatible in verdicts.items():
        if other == of:
            continue
        other_reply = compatible if part.yes_means == "compatible" else not compatible
        source = next((p.label for p in preset.parts if p.of == other
                       and p.answer in ("compatible", "incompatible")), None)
        if other_reply != reply and (source is None or source in earned):
            alternatives.append((f"the {other}", other_reply))
    hints = _HINTS_COMPATIBLE if verdicts.get(of) else _HINTS
    return YesNoKey(reply, f"the {of}", tuple(alternatives), hints[of])


# ----------------------------------------------------------------------------- vectors


def _vector_scale(preset: Preset, part: Part, f: Facts) -> tuple[float, str]:
    if part.answer == "velocity":
        return f.speed, f"the velocity of {part.point}"
    if part.answer == "omega":
        return f.rel_speed / f.length, "ω"
    if part.answer == "omega_dot":
        return f.accel / f.length + (f.rel_speed / f.length) ** 2, "ω̇"
    if part.answer == "force":
        return f.rel_speed / f.length, "the force f"
    return f.speed, "the least moment"  # min_moment


def _vector_alternatives(preset: Preset, part: Part, f: Facts) -> list[Alternative]:
    p = np.asarray(preset.points, dtype=float)
    if f.wrench is not None:
        return _wrench_alternatives(preset, part, f)
    a = f.analysis
    assert a is not None and preset.velocities is not None
    v = np.asarray(preset.velocities, dtype=float)
    P, P_dot = P_matrix(p), P_matrix(v)
    omega_part = _part_answering(preset, "omega")
    out: list[Alternative] = []
    if part.answer == "velocity":
        k = preset.labels.index(part.point or "")
        for j, name in enumerate(preset.labels):
            if j != k:
                out.append(Alternative(f"the velocity of {name}", v[j],
                                       _part_answering(preset, "velocity", point=name)))
        out.append(Alternative("the velocity of the centroid C", a.centroid_velocity))
        if a.omega is not None:
            out.append(Alternative(f"ω × (p − c) at {part.point}, without the velocity ċ of "
                                   "the centroid", np.cross(a.omega, p[k] - a.centroid),
                                   omega_part))
    elif part.answer == "omega":
        rhs = vect(P_dot @ P.T)
        out += [Alternative("vect(ṖPᵀ), before multiplying by 2J⁻¹ (8.20)", rhs),
                Alternative("vect(Ṗ), the right-hand side of D ω = vect(Ṗ)", vect(P_dot)),
                Alternative("the velocity ċ of the centroid", a.centroid_velocity)]
        if a.omega is not None:
            out.append(Alternative("J⁻¹vect(ṖPᵀ): the factor 2 of (8.20) is missing",
                                   a.omega / 2))
        tf = a.trace_form
        if a.omega_is_fit and tf.applicable and not tf.singular and tf.omega is not None:
            out.append(Alternative("the trace form's D⁻¹vect(Ṗ), which does not hold for these "
                                   "data", tf.omega))
    elif part.answer == "omega_dot" and a.omega is not None and preset.accelerations is not None:
        acc = np.asarray(preset.accelerations, dtype=float)
        P_ddot = P_matrix(acc)
        R = P @ P.T
        J = np.trace(R) * np.eye(3) - R
        omega2 = cross_product_matrix(a.omega) @ cross_product_matrix(a.omega)
        out += [Alternative("2J⁻¹vect(P̈Pᵀ), without the term Ω²R of (8.32)",
                            2 * np.linalg.solve(J, vect(P_ddot @ P.T))),
                Alternative("vect(P̈Pᵀ − Ω²R), before multiplying by 2J⁻¹ (8.33)",
                            vect(P_ddot @ P.T - omega2 @ R)),
                Alternative("ω, the angular velocity", a.omega, omega_part)]
        tf = a.trace_form
        rigid = a.acceleration is not None and a.acceleration.compatible and not a.omega_is_fit
        if not rigid and tf.applicable and not tf.singular and tf.omega_dot is not None:
            out.append(Alternative("the trace form's D⁻¹vect(W): with these data the two forms "
                                   "disagree", tf.omega_dot))
    return out


def _wrench_alternatives(preset: Preset, part: Part, f: Facts) -> list[Alternative]:
    w = f.wrench
    assert w is not None and preset.moments is not None
    p = np.asarray(preset.points, dtype=float)
    n = np.asarray(preset.moments, dtype=float)
    M = P_matrix(n)
    force_part = _part_answering(preset, "force")
    n_bar = n.mean(axis=0)
    out = [Alternative("the mean moment n̄", n_bar)]
    if part.answer == "force":
        out.append(Alternative("−vect(M), the right-hand side of D f = −vect(M)", -vect(M)))
        out.append(Alternative("−vect(MPᵀ), before multiplying by 2J⁻¹",
                               -vect(M @ P_matrix(p).T)))
    else:  # min_moment
        out += [Alternative(f"the moment measured with the force at {name}", n[k])
                for k, name in enumerate(preset.labels)]
        if w.force is not None:
            n0 = n_bar - np.cross(p.mean(axis=0), w.force)
            out.append(Alternative("the moment n₀ about the origin", n0))
            out.append(Alternative("the force f", w.force, force_part))
    return out


# ----------------------------------------------------------------------------- numbers, sets


def _number_alternatives(preset: Preset, part: Part, f: Facts) -> list[Alternative]:
    a = f.analysis
    if a is None or a.omega is None or a.screw_axis is None:
        return []
    axis = a.screw_axis
    if part.answer == "pitch":
        return [Alternative("ω·ċ, not yet divided by ‖ω‖²",
                            float(a.omega @ a.centroid_velocity)),
                Alternative("the speed pitch·‖ω‖ along the axis", axis.min_speed)]
    out = [Alternative("the speed of the centroid C", float(np.linalg.norm(a.centroid_velocity)))]
    on_axis = a.min_speed_set is not None and a.min_speed_set.kind == "segment_on_axis"
    if not on_axis:
        out.append(Alternative("the speed on the screw axis, which misses the body",
                               axis.min_speed))
    v = np.asarray(preset.velocities, dtype=float)
    out += [Alternative(f"the speed of {name}", float(np.linalg.norm(v[k])),
                        _part_answering(preset, "velocity", point=name))
            for k, name in enumerate(preset.labels)]
    return out


def _set_alternatives(preset: Preset, part: Part, f: Facts) -> list[Alternative]:
    a = f.analysis
    out: list[Alternative] = []
    if a is not None and a.screw_axis is not None:
        out.append(Alternative("the point of the screw axis nearest the origin",
                               a.screw_axis.point[None]))
    p = np.asarray(preset.points, dtype=float)
    out.append(Alternative("the centroid C of the points", p.mean(axis=0)[None]))
    out += [Alternative(f"the point {name}", p[k][None]) for k, name in enumerate(preset.labels)]
    return out


def _line_alternatives(preset: Preset, f: Facts) -> list[Alternative]:
    w = f.wrench
    if w is None or w.force is None:
        return []
    c = np.asarray(preset.points, dtype=float).mean(axis=0)
    return [Alternative("the line through the centroid along f", (c, w.force)),
            Alternative("the line through the origin along f", (np.zeros(3), w.force))]
