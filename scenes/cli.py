"""Command line: ``python -m kinematics analyze PROBLEM.json``, ``presets`` and ``check``.

``analyze`` reads a JSON problem file (the format is :mod:`kinematics.problem`'s) or, with
``--preset ID``, one of the app's presets (``scenes/presets``, with the preset's body for the
minimum-speed set), and prints a short readable report or, with ``--json``, one JSON object
(:mod:`kinematics.report`). ``presets`` lists the presets. Bad input exits with status 2 and
one line ``error: …`` on stderr naming the offending value; a result that JSON cannot hold
(not a finite number) is refused the same way, never printed as ``NaN``.

``check ANSWERS.json [--json]`` grades one student's answer sheet (the format is
:mod:`scenes.answer_sheet`'s): one line per part (correct / wrong and the feedback the app
gives / unanswered / not graded), then the score; ``--json`` prints ``{"preset", "parts":
[{"label", "verdict", "feedback"}], "score", "out_of"}``. ``check DIR [--csv]`` grades every
``*.json`` of a folder, one row per file (a JSON list with ``--json``). Exit status 0 when
every graded part is correct, 1 when some are wrong or unanswered, 2 on bad input (one line
``error: FILE: FIELD: …`` per bad file; the other files are still graded).

The program lives here, in the app's package, because it reads the app's presets and bodies;
the math it calls knows nothing of them (``kinematics/__main__.py`` only starts :func:`main`).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from kinematics.errors import InputError, KinematicsError
from kinematics.problem import Problem, analyze_problem, load_problem
from kinematics.report import json_text, result_to_json, text_report
from kinematics.velocity import COMPATIBILITY_TOL

# scenes.presets and scenes.bodies are imported where a preset is used: they load trimesh,
# which would double the start-up time of `analyze FILE`.
if TYPE_CHECKING:
    from scenes.presets import Preset

__all__ = ["main"]


def _preset_problem(preset_id: str) -> tuple[Problem, Preset]:
    """The preset ``preset_id`` as a problem (its numbers as the preset file parsed them)."""
    presets = _load_presets()
    if preset_id not in presets:
        raise InputError(f"unknown preset {preset_id!r}; `python -m kinematics presets` lists them",
                         "--preset")
    pr = presets[preset_id]
    if pr.velocities is not None:
        kind: Literal["motion", "wrench"] = "motion"
        field, field_exact = pr.velocities, pr.velocities_exact
    elif pr.moments is not None:
        kind, field, field_exact = "wrench", pr.moments, pr.moments_exact
    else:  # the preset loader refuses such a file; kept as a clear message, not a crash
        raise InputError("the preset gives neither velocities nor moments", "--preset")
    problem = Problem(kind=kind, points=pr.points, velocities=field, labels=pr.labels,
                      points_exact=pr.points_exact, velocities_exact=field_exact,
                      accelerations=pr.accelerations, accelerations_exact=pr.accelerations_exact,
                      fixed_point=pr.fixed_point, units=dict(pr.units))
    return problem, pr


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m kinematics",
                                     description="Rigid-body kinematics from point data "
                                                 "(Angeles, chapter 8).")
    sub = parser.add_subparsers(dest="command", required=True)
    an = sub.add_parser("analyze", help="analyse a problem file or a preset")
    an.add_argument("problem", nargs="?", help="JSON problem file")
    an.add_argument("--preset", help="analyse a preset by id instead of a file")
    an.add_argument("--json", action="store_true", help="print one JSON object")
    an.add_argument("--tol", type=float, default=COMPATIBILITY_TOL,
                    help=f"dimensionless compatibility tolerance (default {COMPATIBILITY_TOL:g})")
    sub.add_parser("presets", help="list the presets")
    ch = sub.add_parser("check", help="grade a student's answer file, or a folder of them")
    ch.add_argument("path", help="ANSWERS.json, or a folder of such files")
    out = ch.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print JSON")
    out.add_argument("--csv", action="store_true", help="print CSV (one row per file)")
    return parser


def _analyze(args: argparse.Namespace) -> str:
    """The text to print for ``analyze``; raises a KinematicsError on bad input."""
    if (args.problem is None) == (args.preset is None):
        raise InputError("give either a PROBLEM.json file or --preset ID (not both)")
    title = ""
    body = None
    if args.preset is not None:
        problem, preset = _preset_problem(args.preset)
        if problem.kind == "motion":
            from scenes.bodies import build_body

            body = build_body(preset.body)
        title = f"{preset.kind.capitalize()} {preset.number}: {preset.title}"
    else:
        problem = load_problem(args.problem)
    result = analyze_problem(problem, body=body, tol=args.tol)
    encoded = json_text(result_to_json(problem, result))  # refuses a non-finite result
    return encoded if args.json else text_report(problem, result, title)


def _load_presets() -> dict[str, Preset]:
    from scenes.presets import PresetError, load_presets

    try:
        return load_presets()
    except PresetError as exc:
        raise InputError(str(exc)) from None


def _presets() -> str:
    return "\n".join(f"{pid:28s} {pr.kind:8s} {pr.number:12s} {pr.title}"
                     for pid, pr in _load_presets().items())


def _check(args: argparse.Namespace) -> tuple[str, int]:
    """The text to print for ``check`` and the exit status (bad files reported on stderr)."""
    from scenes.answer_sheet import (
        SheetError,
        csv_text,
        grade_sheet,
        read_sheet,
        report_lines,
    )

    path = Path(args.path)
    presets = _load_presets()
    if path.is_dir():
        files = sorted(p for p in path.glob("*.json") if p.is_file())
        if not files:
            raise InputError(f"no *.json answer files in the folder {args.path}")
    elif path.exists():
        files = [path]
    else:
        raise InputError("no such file or folder", args.path)
    reports, bad = [], False
    for file in files:
        try:
            reports.append(grade_sheet(read_sheet(file), presets))
        except SheetError as exc:
            print(f"error: {exc}", file=sys.stderr)
            bad = True
    status = 2 if bad else (0 if all(r.all_correct for r in reports) else 1)
    if args.csv:
        return csv_text(reports).rstrip("\n"), status
    if args.json:
        if not path.is_dir():
            return (json_text(reports[0].to_json()) if reports else ""), status
        return json_text([{"file": r.source, **r.to_json()} for r in reports]), status
    if not path.is_dir():
        if not reports:
            return "", status
        pr = presets[reports[0].preset]
        title = f"{pr.kind.capitalize()} {pr.number}: {pr.title}"
        return "\n".join(report_lines(reports[0], title)), status
    rows = [f"{r.source}  {r.preset}  {r.score}/{r.out_of}  "
            + " ".join(f"{p.label}:{p.verdict}" for p in r.parts) for r in reports]
    return "\n".join(rows), status


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 answers not all correct, 2 bad
    input)."""
    args = _build_parser().parse_args(argv)
    status = 0
    try:
        if args.command == "check":
            out, status = _check(args)
        else:
            out = _presets() if args.command == "presets" else _analyze(args)
    except (KinematicsError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ArithmeticError as exc:  # last line of defence: a refusal, never a traceback
        print(f"error: the data's magnitudes are beyond what the analysis can represent "
              f"({type(exc).__name__}: {exc}); rescale them, e.g. other units", file=sys.stderr)
        return 2
    try:
        if out:
            print(out)
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. piped into `head`: not an error of ours
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the interpreter's flush
    return status
