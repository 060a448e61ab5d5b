"""Command line: ``python -m kinematics analyze PROBLEM.json`` and ``python -m kinematics presets``.

A problem file is a JSON object::

    {"points": [[x, y, z], ...], "velocities": [...], "accelerations": [...]}

(``accelerations`` optional; ``moments`` in place of ``velocities`` for a wrench,
Exercises 8.10–8.11; ``fixed_point`` optional, Exercise 8.6). Each number is a JSON number
or an exact-expression string such as ``"sqrt(2)/4"``. Bad input exits with status 2 and one
line ``error: …`` on stderr naming the offending value. ``--preset ID`` reads the problem
from the app's preset files (``scenes/presets``) instead.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from kinematics.analysis import analyze, fmt
from kinematics.display import vector_text
from kinematics.errors import InputError, KinematicsError
from kinematics.expressions import parse_value, parse_vectors
from kinematics.report import analysis_to_json, wrench_to_json
from kinematics.velocity import COMPATIBILITY_TOL
from kinematics.wrench import analyze_wrench

KNOWN_KEYS = {"points", "velocities", "accelerations", "moments", "fixed_point", "labels",
              "title", "units"}


class Problem:
    """A problem as read from JSON or a preset: float arrays plus exact forms where known."""

    def __init__(self, data: dict[str, Any], source: str) -> None:
        if not isinstance(data, dict):
            raise InputError("expected a JSON object with keys 'points' and 'velocities'", source)
        unknown = sorted(set(data) - KNOWN_KEYS)
        if unknown:
            raise InputError(f"unknown key {unknown[0]!r}; expected some of "
                             + ", ".join(sorted(KNOWN_KEYS)), source)
        if "points" not in data:
            raise InputError("missing key 'points'", source)
        if "velocities" not in data and "moments" not in data:
            raise InputError("missing key 'velocities' (or 'moments' for a wrench)", source)
        self.points, self.points_exact = parse_vectors(data["points"], "points")
        self.kind = "wrench" if "moments" in data and "velocities" not in data else "motion"
        key = "velocities" if self.kind == "motion" else "moments"
        self.velocities, self.velocities_exact = parse_vectors(data[key], key)
        self._check_count(key, self.velocities)
        self.accelerations = self.accelerations_exact = None
        if data.get("accelerations") is not None:
            self.accelerations, self.accelerations_exact = parse_vectors(
                data["accelerations"], "accelerations")
            self._check_count("accelerations", self.accelerations)
        self.fixed_point = None
        if data.get("fixed_point") is not None:
            fp = data["fixed_point"]
            if not isinstance(fp, list) or len(fp) != 3:
                raise InputError("expected [x, y, z]", "fixed_point")
            self.fixed_point = np.array([parse_value(x, f"fixed_point[{k}]")[0]
                                         for k, x in enumerate(fp)])
        n = len(self.points)
        labels = data.get("labels")
        if labels is not None and (not isinstance(labels, list) or len(labels) != n
                                   or not all(isinstance(s, str) for s in labels)):
            raise InputError(f"expected a list of {n} strings", "labels")
        self.labels = labels or [f"P{k + 1}" for k in range(n)]
        self.units = data.get("units") or {}

    def _check_count(self, key: str, values: np.ndarray) -> None:
        if len(values) != len(self.points):
            raise InputError(f"expected {len(self.points)} entries (one per point), "
                             f"got {len(values)}", key)


def _load_problem(path: str) -> Problem:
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
    return Problem(data, path)


def _refuse_constant(name: str, path: str) -> None:
    raise InputError(f"expected a finite number, got {name}", path)


def _rows(rows: Any) -> list[list[str]]:
    return [list(row) for row in rows]


def _preset_problem(preset_id: str) -> tuple[Problem, Any]:
    from scenes.presets import PresetError, load_presets  # the app's data; read only here

    try:
        presets = load_presets()
    except PresetError as exc:
        raise InputError(str(exc)) from None
    if preset_id not in presets:
        raise InputError(f"unknown preset {preset_id!r}; `python -m kinematics presets` lists them",
                         "--preset")
    pr = presets[preset_id]
    data: dict[str, Any] = {"points": _rows(pr.points_text), "labels": list(pr.labels)}
    for key in ("velocities", "accelerations", "moments"):
        if getattr(pr, key) is not None:
            data[key] = _rows(getattr(pr, f"{key}_text"))
    if pr.fixed_point is not None:
        data["fixed_point"] = list(pr.fixed_point_text)
    if pr.units:
        data["units"] = dict(pr.units)
    return Problem(data, f"preset {preset_id}"), pr


def _exact_lines(problem: Problem, result: Any) -> dict[str, str]:
    """Exact forms of ω, ω̇ and the axis point, when every input is exact."""
    from kinematics import symbolic

    out: dict[str, str] = {}
    if problem.points_exact is None or problem.velocities_exact is None or result.omega is None:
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


def _verdict_lines(what: str, comp: Any) -> list[str]:
    """"✔ velocities compatible (residual …)" or "✖ … NOT compatible", then the failing pairs."""
    head = f"✔ {what} compatible" if comp.compatible else f"✖ {what} NOT compatible"
    return [f"{head} (residual {fmt(comp.residual)}, tolerance {comp.tolerance:g})",
            *(f"  {m}" for m in comp.messages)]


def text_report(problem: Problem, result: Any, title: str = "") -> str:
    """A short readable report, with exact forms where the inputs are exact."""
    u = problem.units
    lines = [title] if title else []
    if problem.kind == "wrench":
        lines.append(f"{len(problem.points)} points, moments given (a wrench, Exercises 8.10–8.11)")
        lines.extend(_verdict_lines("moments", result.compatibility))
        lines.append(f"force f = {_v(result.force)}")
        if result.line_point is not None:
            size = float(np.max(np.abs(problem.points)))
            lines.append(f"line of action through {_v(result.line_point, size)}, "
                         f"direction {_v(result.line_direction)}")
            lines.append(f"minimum moment = {_v(result.min_moment)}")
    else:
        exact = _exact_lines(problem, result)
        a = result
        size = float(np.max(np.abs(a.points - a.centroid)))
        speeds = float(np.max(np.abs(a.velocities)))
        lines.append(f"{a.n_points} points" + (" (collinear)" if a.collinear else ""))
        lines.extend(_verdict_lines("velocities", a.velocity))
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
    lines.extend(f"⚠ {w.text}" for w in result.warnings)
    return "\n".join(lines)


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m kinematics",
                                     description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    an = sub.add_parser("analyze", help="analyse a problem file or a preset")
    an.add_argument("problem", nargs="?", help="JSON problem file")
    an.add_argument("--preset", help="analyse a preset by id instead of a file")
    an.add_argument("--json", action="store_true", help="print one JSON object")
    an.add_argument("--tol", type=float, default=COMPATIBILITY_TOL,
                    help=f"dimensionless compatibility tolerance (default {COMPATIBILITY_TOL:g})")
    sub.add_parser("presets", help="list the presets")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input)."""
    args = _build_parser().parse_args(argv)
    try:
        if args.command == "presets":
            from scenes.presets import load_presets

            for pid, pr in load_presets().items():
                print(f"{pid:28s} {pr.kind:8s} {pr.number:12s} {pr.title}")
            return 0
        if (args.problem is None) == (args.preset is None):
            raise InputError("give either a PROBLEM.json file or --preset ID (not both)")
        if args.preset is not None:
            problem, preset = _preset_problem(args.preset)
            from scenes.bodies import build_body

            body = None if problem.kind == "wrench" else build_body(preset.body)
            title = f"{preset.kind.capitalize()} {preset.number}: {preset.title}"
        else:
            problem, body, title = _load_problem(args.problem), None, ""
        if problem.kind == "wrench":
            result = analyze_wrench(problem.points, problem.velocities, labels=problem.labels,
                                    tol=args.tol)
            out = wrench_to_json(result, len(problem.points), problem.labels)
        else:
            result = analyze(problem.points, problem.velocities, problem.accelerations,
                             body=body, fixed_point=problem.fixed_point,
                             labels=problem.labels, tol=args.tol)
            out = analysis_to_json(result, problem.labels)
    except (KinematicsError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    try:
        if args.json:
            print(json.dumps(out, indent=2, ensure_ascii=False))
        else:
            print(text_report(problem, result, title))
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. piped into `head`: not an error of ours
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the interpreter's flush
    return 0
