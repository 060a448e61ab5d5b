"""A problem as data: read and validate the JSON problem of the command line, and analyse it.

A problem is a JSON object::

    {"points": [[x, y, z], ...], "velocities": [...], "accelerations": [...]}

``accelerations`` is optional; ``moments`` in place of ``velocities`` makes it a wrench
(Exercises 8.10–8.11); ``fixed_point`` adds the spherical-motion test (Exercise 8.6);
``labels`` (one string per point), ``units`` and ``title`` are optional. Each number is a JSON
number or an exact-expression string such as ``"sqrt(2)/4"``; a row may also be one string of
three components, ``"sqrt(2)/2, 0, -1/2"`` (:func:`kinematics.expressions.parse_vector_text`).
Everything refused raises a :class:`~kinematics.errors.KinematicsError` whose message names
the offending value (``velocities[0][2]: …``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import sympy

from kinematics.analysis import Mesh, analyze
from kinematics.errors import InputError
from kinematics.expressions import parse_row, parse_vectors
from kinematics.results import Analysis
from kinematics.velocity import COMPATIBILITY_TOL
from kinematics.wrench import WrenchAnalysis, analyze_wrench

__all__ = ["KNOWN_KEYS", "Problem", "analyze_problem", "load_problem", "problem_from_data"]

KNOWN_KEYS = ("accelerations", "fixed_point", "labels", "moments", "points", "title", "units",
              "velocities")

ExactRows = Sequence[Sequence[sympy.Expr]]
"""Rows of exact numbers (lists from a file, tuples from a preset)."""


@dataclass(frozen=True)
class Problem:
    """A validated problem: float arrays, and the exact rows where every entry is exact."""

    kind: Literal["motion", "wrench"]
    points: np.ndarray
    velocities: np.ndarray
    """n×3; the moments for a wrench."""
    labels: tuple[str, ...]
    points_exact: ExactRows | None = None
    velocities_exact: ExactRows | None = None
    accelerations: np.ndarray | None = None
    accelerations_exact: ExactRows | None = None
    fixed_point: np.ndarray | None = None
    units: dict[str, str] = field(default_factory=dict)


def problem_from_data(data: Any, source: str) -> Problem:
    """Validate ``data`` (the decoded JSON object) into a :class:`Problem`.

    ``source`` names the whole problem in messages about it (the file, ``preset ID``).
    """
    if not isinstance(data, dict):
        raise InputError("expected a JSON object with keys 'points' and 'velocities'", source)
    unknown = sorted(set(data) - set(KNOWN_KEYS))
    if unknown:
        raise InputError(f"unknown key {unknown[0]!r}; expected some of "
                         + ", ".join(KNOWN_KEYS), source)
    if "points" not in data:
        raise InputError("missing key 'points'", source)
    if "velocities" not in data and "moments" not in data:
        raise InputError("missing key 'velocities' (or 'moments' for a wrench)", source)
    points, points_exact = parse_vectors(data["points"], "points")
    n = len(points)
    kind: Literal["motion", "wrench"] = "motion" if "velocities" in data else "wrench"
    key = "velocities" if kind == "motion" else "moments"
    velocities, velocities_exact = _rows_per_point(data[key], key, n)
    accelerations = accelerations_exact = None
    if data.get("accelerations") is not None:
        accelerations, accelerations_exact = _rows_per_point(data["accelerations"],
                                                             "accelerations", n)
    fixed_point = None
    if data.get("fixed_point") is not None:
        fixed_point = parse_row(data["fixed_point"], "fixed_point")[0]
    labels = data.get("labels")
    if labels is not None and (not isinstance(labels, list) or len(labels) != n
                               or not all(isinstance(s, str) for s in labels)):
        raise InputError(f"expected a list of {n} strings", "labels")
    units = data.get("units") or {}
    if not isinstance(units, dict) or not all(isinstance(v, str) for v in units.values()):
        raise InputError("expected an object of unit names, e.g. {\"length\": \"m\"}", "units")
    return Problem(kind=kind, points=points, velocities=velocities,
                   labels=tuple(labels or (f"P{k + 1}" for k in range(n))),
                   points_exact=points_exact, velocities_exact=velocities_exact,
                   accelerations=accelerations, accelerations_exact=accelerations_exact,
                   fixed_point=fixed_point, units=dict(units))


def _rows_per_point(rows: Any, key: str, n: int) -> tuple[np.ndarray, ExactRows | None]:
    values, exact = parse_vectors(rows, key)
    if len(values) != n:
        raise InputError(f"expected {n} entries (one per point), got {len(values)}", key)
    return values, exact


def load_problem(path: str) -> Problem:
    """Read the JSON problem file at ``path``; errors name the file or the value."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read the file ({exc.strerror or exc})", path) from None
    except UnicodeDecodeError:
        raise InputError("the file is not UTF-8 text", path) from None
    try:
        data = json.loads(text, parse_constant=lambda name: _refuse_constant(name, path))
    except json.JSONDecodeError as exc:
        raise InputError(f"invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}",
                         path) from None
    return problem_from_data(data, path)


def _refuse_constant(name: str, path: str) -> None:
    raise InputError(f"expected a finite number, got {name}", path)


def analyze_problem(problem: Problem, *, body: Mesh | None = None,
                    tol: float = COMPATIBILITY_TOL) -> Analysis | WrenchAnalysis:
    """:func:`~kinematics.analysis.analyze` (or :func:`~kinematics.wrench.analyze_wrench` for
    moments) on the problem's data; ``body`` is the mesh the points belong to, if any."""
    if problem.kind == "wrench":
        return analyze_wrench(problem.points, problem.velocities, labels=list(problem.labels),
                              tol=tol)
    return analyze(problem.points, problem.velocities, problem.accelerations, body=body,
                   fixed_point=problem.fixed_point, labels=list(problem.labels), tol=tol)
