"""The exact results of one key, in a worker process: sympy, then strings.

:func:`compute_forms` is what a worker of :mod:`scenes.exact_jobs` runs: it rebuilds the exact
inputs from the key (:func:`scenes.state.exact_key`: the canonical texts, read with the exact
parser), computes ω, ω̇ and the screw axis (or the wrench) with :mod:`kinematics.symbolic`,
and lays every quantity out with :mod:`kinematics.display` — MathML, plain text, decimals
(:class:`~scenes.state.ExactValue`) — so that the serving process only pastes strings. This is
the only module of ``scenes`` that imports sympy, and only worker processes (and tests) import
it.

In a worker each step has a budget of CPU time, enforced with ``SIGPROF`` (a worker is a
single-threaded process of its own, so the signal really interrupts sympy, unlike the checks
between steps of :mod:`kinematics.symbolic`; CPU time, not wall time, so that a loaded machine
shows the same forms): a quantity over budget keeps its decimals and the others still come.
ω and ω̇ are sent first (``partial``); the screw axis follows.

Two more kinds of key come the same way (:func:`compute_forms` dispatches on the key's first
entry): ``("derivation", exact key)`` — the chapter's derivation step by step, exact
(:func:`kinematics.derivation.derive`, its matrices laid out as MathML here), for "Show the
steps" — and ``("typeset", preset id, file)`` — an exercise's answers, worked solutions and
given data typeset (:func:`typeset_preset`), which the serving process keeps and sends a
browser only for the parts it has earned.
"""

from __future__ import annotations

import functools
import logging
import math
import signal
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import replace
from typing import Any, TypeVar

import sympy

from kinematics import symbolic
from kinematics.derivation import derive
from kinematics.display import exact_text, mathml, mathml_row_vector, vector_text
from kinematics.errors import ExpressionError, KinematicsError
from kinematics.expressions import parse_expression
from scenes.presets import PresetError, preset_from_source
from scenes.solve_html import answer_html, given_rows, solution_html
from scenes.state import (
    DerivationKey,
    ExactDerivation,
    ExactForms,
    ExactKey,
    ExactResult,
    ExactValue,
    PresetTypeset,
    TypesetKey,
)

__all__ = ["STEP_BUDGET", "compute_derivation", "compute_forms", "exact_forms",
           "scalar_value", "typeset_preset", "vector_value"]

log = logging.getLogger(__name__)

STEP_BUDGET = 0.5
"""CPU seconds laying out one quantity may take in a worker. Every preset's steps take under
0.1 s; random typed data give exact forms with 13-digit coefficients whose layout can take
seconds (nested radicals in e = ω/‖ω‖)."""
COMPUTE_FACTOR = 6.0
"""Computing a quantity (ω, ω̇, the screw axis, the wrench) may take this many layout budgets
(3 CPU s): the screw axis of a velocity sin(π/5) in Example 8.2.1 (c) takes 0.7–0.9 CPU s
on an idle machine and more on a busy one (shared caches), its layout but for e and the axis
point's velocity (2–3 CPU s each) well under the layout budget. The pool's wall-clock limit
(:data:`scenes.exact_jobs.TIME_LIMIT`) ends a job whose steps add up to more."""

T = TypeVar("T")


class _OverBudget(BaseException):
    """A step ran out of time (a BaseException: sympy's own ``except Exception`` must not
    swallow it)."""


@contextmanager
def _cpu_alarm(seconds: float) -> Iterator[None]:
    def on_alarm(signum: int, frame: object) -> None:
        raise _OverBudget

    previous = signal.signal(signal.SIGPROF, on_alarm)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, previous)


def _within(budget: float | None, step: Callable[..., T], *args: Any) -> T | None:
    """``step(*args)``, or None when it takes more than ``budget`` seconds of CPU (no budget
    outside the main thread of a process, or when ``budget`` is None)."""
    if budget is None or threading.current_thread() is not threading.main_thread():
        return step(*args)
    try:
        with _cpu_alarm(budget):
            return step(*args)
    except _OverBudget:
        log.info("exact step %s over its %.1f s budget", getattr(step, "__name__", step),
                 budget)
        return None


def vector_value(exprs: Sequence[Any]) -> ExactValue | None:
    """An exact vector laid out for the panel, or None when the layout fails (the panel then
    shows the floats, as it always did)."""
    try:
        values = list(exprs)
        return ExactValue(mathml_row_vector(values), vector_text(values),
                          tuple(float(e) for e in values))
    except Exception:  # noqa: BLE001 - an odd expression: the floats stay on screen
        return None


def scalar_value(expr: Any) -> ExactValue | None:
    """An exact number laid out for the panel, or None when the layout fails."""
    try:
        return ExactValue(mathml(expr), exact_text(expr), (float(expr),))
    except Exception:  # noqa: BLE001
        return None


def _computing(budget: float | None) -> float | None:
    """The budget of one computing step (see :data:`COMPUTE_FACTOR`)."""
    return None if budget is None else COMPUTE_FACTOR * budget


def partial_fn(fn: Callable[..., T], clock: float) -> Callable[..., T]:
    """``fn`` (a :mod:`kinematics.symbolic` function) with its own clock set to ``clock``."""
    step = functools.partial(fn, time_budget=clock)
    functools.update_wrapper(step, fn)
    return step


def _layout(x: Any, budget: float | None) -> ExactValue | None:
    """A sympy matrix (a vector) or number laid out within ``budget``; None for None."""
    if x is None:
        return None
    if isinstance(x, sympy.MatrixBase):
        return _within(budget, vector_value, tuple(x))
    return _within(budget, scalar_value, x)


def _laid_out(form: Mapping[str, Any] | None, budget: float | None
              ) -> dict[str, ExactValue | None] | None:
    """The quantities of a screw axis or a wrench, laid out one by one."""
    if form is None:
        return None
    return {name: _layout(x, budget) for name, x in form.items()}


def _inputs(key: ExactKey) -> dict[str, list[list[sympy.Expr]]]:
    """The exact rows of every input of ``key`` (its texts read by the exact parser)."""
    return {kind: [[parse_expression(text, f"{kind}[{i}]") for text in row]
                   for i, row in enumerate(rows)] for kind, rows in key[1]}


def compute_derivation(key: DerivationKey, budget: float | None = None) -> ExactDerivation:
    """The exact derivation of the inputs ``key[1]``, its quantities laid out (MathML, text,
    floats: plain strings and numbers, nothing of sympy crosses the pipe). Within
    :data:`COMPUTE_FACTOR` budgets of CPU (every preset's takes under 0.4 s); over it, or on
    data the exact path refuses, an empty result: the decimals stay on screen."""
    clock = math.inf  # the CPU budget bounds it (see compute_forms)
    try:
        data = _inputs(key[1])
        p = data["points"]
        if key[1][0] == "wrench":
            d = _within(_computing(budget), functools.partial(
                derive, p, data["moments"], kind="wrench", budget=clock))
        else:
            d = _within(_computing(budget), functools.partial(
                derive, p, data["velocities"], data.get("accelerations"), budget=clock))
        if d is None:
            return ExactDerivation(key, timed_out=True)
        return ExactDerivation(key, d)
    except (ExpressionError, KinematicsError):
        log.exception("exact derivation refused: %r", key)
        return ExactDerivation(key)
    except Exception:  # noqa: BLE001 - sympy may raise anything; the decimals remain
        log.exception("exact derivation failed for %r", key)
        return ExactDerivation(key)


def _typeset(key: TypesetKey) -> PresetTypeset:
    preset = preset_from_source(key[2], (key[3], key[4]) if len(key) == 5 else None)
    if preset.id != key[1]:
        raise PresetError(f"{key[2]} holds {preset.id}, not {key[1]}")
    rows = given_rows(preset)
    return PresetTypeset(
        key, {part.label: answer_html(part) + solution_html(part) for part in preset.parts},
        {k: v for k, v in rows.items() if k[0] != "fixed_point"},
        rows.get(("fixed_point", 0)))


def typeset_preset(key: TypesetKey, budget: float | None = None) -> PresetTypeset:
    """Preset ``key[1]`` (read again from its file ``key[2]``): every part's answer and
    worked solution as HTML (exact forms in sympy's MathML) and every exact datum as a row
    vector. An empty result (decimals in the panel) when it fails or runs out of budget."""
    try:
        out = _within(_computing(budget), _typeset, key)
        return PresetTypeset(key, timed_out=True) if out is None else out
    except Exception:  # noqa: BLE001 - a bad file or an odd expression: decimals remain
        log.exception("typesetting preset failed: %r", key)
        return PresetTypeset(key)


def compute_forms(key: ExactKey | DerivationKey | TypesetKey, budget: float | None = None,
                  partial: Callable[[ExactForms], None] | None = None) -> ExactResult:
    """The job of ``key``: a derivation (:func:`compute_derivation`), a preset's typeset
    answers (:func:`typeset_preset`), else the exact results (:func:`exact_forms`)."""
    if key[0] == "derivation":
        return compute_derivation(key, budget)  # type: ignore[arg-type]
    if key[0] == "typeset":
        return typeset_preset(key, budget)  # type: ignore[arg-type]
    return exact_forms(key, budget, partial)  # type: ignore[arg-type]


def exact_forms(key: ExactKey, budget: float | None = None,
                partial: Callable[[ExactForms], None] | None = None) -> ExactForms:
    """Exact ω, ω̇ and screw axis (or the wrench) of the inputs ``key``, laid out.

    ``budget``: CPU seconds per step (see :data:`STEP_BUDGET`; None: no limit, as in the
    tests' own process). ``partial`` receives ω and ω̇ (``complete=False``) before the screw axis is
    computed. A failure gives empty :class:`ExactForms` (the floats stay on screen) and is
    logged.
    """
    # kinematics.symbolic's own wall clock is off: this module's CPU-time budgets bound the
    # steps (none in the tests' own process), and on a busy machine a wall clock would give
    # up on data an idle one shows exactly.
    clock = math.inf
    try:
        data = _inputs(key)
        p = data["points"]
        if key[0] == "wrench":
            wrench = _within(_computing(budget), partial_fn(symbolic.exact_wrench, clock),
                             p, data["moments"])
            return ExactForms(key, wrench=_laid_out(wrench, budget))
        v = data.get("velocities")
        omega = None if v is None else _within(
            _computing(budget), partial_fn(symbolic.exact_omega, clock), p, v)
        if omega is None:
            return ExactForms(key)
        a = data.get("accelerations")
        omega_dot = None if a is None else _within(
            _computing(budget), partial_fn(symbolic.exact_omega_dot, clock), p, v, a, omega)
        first = ExactForms(key, _layout(omega, budget), _layout(omega_dot, budget),
                           complete=False)
        if partial is not None:
            partial(first)
        screw = _within(_computing(budget), partial_fn(symbolic.exact_screw, clock), p, v,
                        omega)
        speeds = _within(_computing(budget), partial_fn(symbolic.exact_slowest_speeds, clock),
                         v)
        return replace(first, screw=_laid_out(screw, budget), complete=True,
                       speeds=None if speeds is None else {
                           k: _layout(x, budget) for k, x in speeds.items()})
    except ExpressionError:
        log.exception("exact input refused by the exact parser: %r", key)
        return ExactForms(key)
    except Exception:  # noqa: BLE001 - sympy may raise anything; floats remain correct
        log.exception("exact computation failed for %r", key)
        return ExactForms(key)
