"""The chapter's computation, step by step, as data: what Examples 8.2.1–8.3.2 print.

:func:`derive` takes the data — points and velocities (or moments, for a wrench), and
accelerations — and returns a :class:`Derivation`: a tuple of :class:`Step`, each with the
quantities the chapter shows (matrices, vectors, numbers: floats, text and MathML), a typed
status (compatible, solved, singular …) with its reason, the linear system written row by row,
and a sentence. Exact (sympy) when every input is exact — Example 8.3.1's √2, √3, √6 entries
as the book prints them — decimals otherwise (or when the exact computation exceeds its time
budget: ``fallback`` says so).

The steps, by key (:data:`STEP_KEYS`), for a motion:

* ``centroid`` — c and ċ (8.1–8.2); ``matrices`` — P and Ṗ (8.4–8.5);
* ``compatibility`` — PᵀṖ, skew-symmetric or not, the offending entries marked (8.15);
* ``trace_form`` — tr P, D = ½[tr(P)1 − P], vect(Ṗ), D ω = vect(Ṗ) and ω, or why D is
  singular (8.9–8.12); ``robust`` — R = PPᵀ, J = tr(R)1 − R, J⁻¹, ṖPᵀ, vect(ṖPᵀ),
  ½J ω = vect(ṖPᵀ) and ω = 2J⁻¹vect(ṖPᵀ), checked by Ṗᵀω (8.18–8.20, Theorem 8.2.1);
* ``screw_axis`` — ‖ω‖², the pitch ω·ċ/‖ω‖² and the axis point p₀ = (Ωċ − Ω²c)/‖ω‖² (3.70);
* with accelerations: ``acc_matrices`` — c̈, P̈ (8.21c–8.22); ``acc_compatibility`` —
  P̈ᵀP + 2ṖᵀṖ + PᵀP̈, nonzero entries marked (8.28); ``acc_trace_form`` — Ω, Ω², W =
  P̈ − Ω²P, vect(W), D ω̇ = vect(W) (8.24–8.27); ``acc_robust`` — P̈Pᵀ, Ω²R, vect(P̈Pᵀ −
  Ω²R), ½J ω̇ = vect(P̈Pᵀ − Ω²R) (8.30–8.33), checked by Wᵀω̇ (Theorem 8.3.1).

For a wrench (Exercises 8.10–8.11) the same steps with the moments: n̄ and M = [n_k − n̄],
PᵀM skew (MᵀP + PᵀM = O), D f = −vect(M), ½J f = −vect(MPᵀ), and in ``screw_axis`` the line
of action: n₀ = n̄ − c × f, its point x₀ = n₀ × f/‖f‖² nearest the origin and the least moment
(n₀·f/‖f‖²) f.

:func:`derive` is a plain function of plain inputs (rows of numbers or expression strings)
returning plain frozen data, so that it can run in a worker process (sympy never runs in the
server's threads); the float derivation is cheap enough to redo while a point is dragged.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Literal

from kinematics.derivation_ops import (
    COMPUTE_ERRORS,
    SYMBOLS,
    ExactOps,
    FloatOps,
    Ops,
    Quantity,
    System,
    Timeout,
)
from kinematics.errors import InputError
from kinematics.expressions import parse_value
from kinematics.radicals import is_exact
from kinematics.symbolic import _Clock
from kinematics.velocity import COMPATIBILITY_TOL

__all__ = ["DEFAULT_BUDGET", "STEP_KEYS", "SYMBOLS", "Derivation", "Quantity", "Reason",
           "Status", "Step", "System", "derive"]

STEP_KEYS = ("centroid", "matrices", "compatibility", "trace_form", "robust", "screw_axis",
             "acc_matrices", "acc_compatibility", "acc_trace_form", "acc_robust")
DEFAULT_BUDGET = 20.0
"""Seconds the exact derivation may take (checked between steps) before the decimals are
shown instead."""


class Status(StrEnum):
    """The outcome of a step."""

    SHOWN = "shown"
    """Quantities only (no test, nothing solved)."""
    COMPATIBLE = "compatible"
    INCOMPATIBLE = "incompatible"
    SOLVED = "solved"
    SINGULAR = "singular"
    """The system's matrix is singular (``reason`` says why)."""
    UNDETERMINED = "undetermined"
    """Nothing to solve: ω (or f) is not determined, or zero (``reason``)."""


class Reason(StrEnum):
    TRACE_ZERO = "trace_zero"
    """tr P = 0: D = −½P, and P is singular (8.10)."""
    TRACE_BRACKET = "trace_bracket"
    """tr P² = tr²P: the bracket in β of (8.12) vanishes, the points not being collinear."""
    COLLINEAR = "collinear"
    """The points are collinear (or coincide): J (and D) singular."""
    NOT_THREE_POINTS = "not_three_points"
    """The trace form takes exactly three points."""
    ZERO = "zero"
    """ω = 0 (or f = 0): no screw axis (no line of action)."""
    FIT = "fit"
    """The data are not compatible: what is solved is the best rigid fit (least squares)."""



@dataclass(frozen=True)
class Step:
    """One step of the derivation (see the module for the keys)."""

    key: str
    title: str
    equations: str
    """The chapter's equations this step applies, e.g. ``"(8.9)–(8.12)"``."""
    quantities: tuple[Quantity, ...]
    status: Status
    reason: Reason | None = None
    note: str = ""
    """One sentence of ours saying what the step found."""
    system: System | None = None

    def quantity(self, key: str) -> Quantity:
        """The quantity ``key`` of this step (KeyError if it shows none)."""
        for q in self.quantities:
            if q.key == key:
                return q
        raise KeyError(key)

    @property
    def rows(self) -> tuple[str, ...]:
        """The system's equations as text (empty without a system)."""
        return () if self.system is None else self.system.rows_text


@dataclass(frozen=True)
class Derivation:
    kind: Literal["motion", "wrench"]
    exact: bool
    steps: tuple[Step, ...]
    fallback: str = ""
    """Why the decimals are shown although every input is exact (a timeout), else ""."""

    def step(self, key: str) -> Step:
        """The step ``key`` (KeyError if this derivation has none: no accelerations)."""
        for step in self.steps:
            if step.key == key:
                return step
        raise KeyError(key)

    def has(self, key: str) -> bool:
        return any(step.key == key for step in self.steps)


# ----------------------------------------------------------------------------- inputs


def _read(rows: Any, name: str, count: int | None
          ) -> tuple[list[list[float]], list[list[Any]] | None]:
    """Rows of numbers or expression strings → floats, and the exact entries (or None)."""
    if not isinstance(rows, Sequence) or isinstance(rows, str):
        raise InputError("expected a list of [x, y, z] rows", name)
    if count is None and len(rows) < 3:
        raise InputError(f"at least 3 points are needed, got {len(rows)}", name)
    if count is not None and len(rows) != count:
        raise InputError(f"expected {count} rows (one per point), got {len(rows)}", name)
    floats: list[list[float]] = []
    exact: list[list[Any]] = []
    all_exact = True
    for i, row in enumerate(rows):
        if not isinstance(row, Sequence) or isinstance(row, str) or len(row) != 3:
            raise InputError("expected [x, y, z] (3 components)", f"{name}[{i}]")
        frow, erow = [], []
        for j, x in enumerate(row):
            where = f"{name}[{i}][{j}]"
            if is_exact(x) and not isinstance(x, (str, int)):
                value, e = float(x), x
            else:
                value, e = parse_value(x, where)
            if not math.isfinite(value):
                raise InputError(f"expected a finite number, got {value}", where)
            frow.append(value)
            erow.append(e)
        floats.append(frow)
        exact.append(erow)
        all_exact = all_exact and all(e is not None for e in erow)
    return floats, (exact if all_exact else None)


def derive(points: Any, field: Any, accelerations: Any = None, *,
           kind: Literal["motion", "wrench"] = "motion", exact: bool = True,
           tol: float = COMPATIBILITY_TOL, budget: float = DEFAULT_BUDGET) -> Derivation:
    """The steps of the chapter's computation for these data.

    ``points`` are n ≥ 3 rows ``[x, y, z]``; ``field`` the velocities (``kind="motion"``) or
    the moments (``kind="wrench"``), one row per point; ``accelerations`` optional (motion
    only). Entries are numbers or expression strings (:func:`~kinematics.expressions.
    parse_value`). Exact arithmetic when ``exact`` and every entry is exact; else floats,
    with the verdicts of :func:`kinematics.analyze` (tolerance ``tol``). Bad input raises
    :class:`~kinematics.errors.InputError` naming the entry.
    """
    if kind not in ("motion", "wrench"):
        raise InputError(f"expected 'motion' or 'wrench', got {kind!r}", "kind")
    p_f, p_e = _read(points, "points", None)
    n = len(p_f)
    f_name = "velocities" if kind == "motion" else "moments"
    v_f, v_e = _read(field, f_name, n)
    a_f = a_e = None
    if accelerations is not None:
        if kind == "wrench":
            raise InputError("a wrench takes no accelerations", "accelerations")
        a_f, a_e = _read(accelerations, "accelerations", n)
    fallback = ""
    if exact and p_e is not None and v_e is not None and (a_f is None or a_e is not None):
        try:
            return _build(ExactOps(_Clock(budget)), p_e, v_e, a_e, kind, None)
        except (Timeout, *COMPUTE_ERRORS):
            fallback = ("the exact computation took longer than its budget: decimals are "
                        "shown")
    return _build(FloatOps(tol), p_f, v_f, a_f, kind, _core(p_f, v_f, a_f, kind, tol),
                  fallback)


def _core(p: list[list[float]], v: list[list[float]], a: list[list[float]] | None,
          kind: str, tol: float) -> Any:
    """The core's float analysis, whose verdicts the float derivation shows."""
    from kinematics.analysis import analyze
    from kinematics.wrench import analyze_wrench

    if kind == "wrench":
        return analyze_wrench(p, v, tol=tol)
    return analyze(p, v, a, tol=tol)


# ----------------------------------------------------------------------------- the steps

_NOTES = {
    Reason.TRACE_ZERO: ("tr P = 0, so D = −½P, which is singular (the columns of P add up to "
                        "zero): D {x} = {rhs} has no unique solution. The robust form below "
                        "still answers."),
    Reason.TRACE_BRACKET: ("tr P² = tr²P: the bracket in β of (8.12) vanishes, so D is "
                           "singular although the points are not collinear. The robust form "
                           "below still answers."),
    Reason.COLLINEAR: ("The points are collinear (or coincide): D and J are singular, and the "
                       "component of {x} along their line is not determined."),
    Reason.NOT_THREE_POINTS: "The trace form takes exactly three points.",
}


def _entries(marked: Sequence[tuple[int, int]]) -> str:
    return ", ".join(f"({i + 1}, {j + 1})" for i, j in marked)


class _Builder:
    """The steps of one derivation, in order; the float backend takes its verdicts from the
    core's analysis (``core``), the exact one decides them exactly."""

    def __init__(self, ops: Ops, p: Any, v: Any, a: Any, kind: str, core: Any) -> None:
        self.ops = ops
        self.core = core
        self.wrench = kind == "wrench"
        self.n = len(p)
        self.c, self.P = ops.centered(ops.matrix(p))
        self.cd, self.Pd = ops.centered(ops.matrix(v))
        self.acc = None if a is None else ops.centered(ops.matrix(a))
        self.size_P = ops.norm_fro(self.P)
        self.size_Pd = ops.norm_fro(self.Pd)
        self.R = ops.simp(self.P @ self.P.T)
        self.J = ops.simp(ops.eye() * ops.trace(self.R) - self.R)
        self.collinear = self._collinear()
        self.J_inv = None if self.collinear else ops.inverse(self.J, 0.0)
        self.D = ops.simp((ops.eye() * ops.trace(self.P) - self.P) / 2) if self.n == 3 else None
        self.trace_singular = self.n == 3 and self._trace_singular()
        self.compatible = True
        self.solution: Any = None  # ω, or f for a wrench
        self.x = "f" if self.wrench else "ω"

    # ---- verdicts

    def _collinear(self) -> bool:
        if not self.ops.exact:
            return bool(self.core.force is None) if self.wrench else bool(self.core.collinear)
        det = self.ops.det3(self.J)
        return self.ops.is_zero(det, (self.ops.to_float(self.ops.trace(self.J)) / 3) ** 3)

    def _trace_singular(self) -> bool:
        if not self.ops.exact:
            tf = self.core.force_trace if self.wrench else self.core.trace_form
            return bool(tf.singular)
        return self.ops.is_zero(self.ops.det3(self.D), max(self.size_P, 1e-300) ** 3)

    def _off(self, conditions: Any, comp: Any, scale: float) -> list[tuple[int, int]]:
        """The entries of a compatibility matrix that are not zero."""
        n = self.n
        if self.ops.exact:
            return [(i, j) for i in range(n) for j in range(n)
                    if not self.ops.is_zero(conditions[i, j], scale)]
        if comp.compatible:
            return []
        floor = max(comp.tolerance, float(getattr(comp, "round_off_floor", 0.0) or 0.0))
        m = comp.conditions
        return [(i, j) for i in range(n) for j in range(n) if abs(float(m[i][j])) > floor]

    def _trace_reason(self) -> Reason:
        if self.collinear:
            return Reason.COLLINEAR
        tr = self.ops.trace(self.P)
        if self.ops.exact:
            zero = self.ops.is_zero(tr, self.size_P)
        else:
            from kinematics.velocity import TRACE_SINGULAR_TOL

            zero = self.ops.to_float(tr) ** 2 <= TRACE_SINGULAR_TOL * self.size_P ** 2
        return Reason.TRACE_ZERO if zero else Reason.TRACE_BRACKET

    # ---- shown forms

    def q(self, key: str, m: Any, equation: str = "",
          marked: Sequence[tuple[int, int]] = (), scale: float = 0.0) -> Quantity:
        """``scale``: the size of the terms ``m`` is made of (see :meth:`Ops.show`)."""
        return self.ops.show(key, SYMBOLS[key][0], m, equation, marked, scale)

    def size(self, *ms: Any) -> float:
        """The product of the Frobenius norms of ``ms``."""
        return math.prod(self.ops.norm_fro(m) for m in ms)

    def s(self, key: str, x: Any, equation: str = "", scale: float = 0.0) -> Quantity:
        return self.ops.show_scalar(key, SYMBOLS[key][0], x, equation, scale)

    # ---- the steps

    def steps(self) -> list[Step]:
        out = [self.centroid(), self.matrices(), self.compatibility(), self.trace_form(),
               self.robust(), self.screw_axis()]
        if self.acc is not None:
            out += self.accelerations()
        return out

    def centroid(self) -> Step:
        field = (self.q("n_bar", self.cd, "Exr 8.10") if self.wrench
                 else self.q("c_dot", self.cd, "8.2"))
        what = "mean moment" if self.wrench else "its velocity"
        return Step("centroid", f"Centroid and {what}", "(8.1)–(8.2)",
                    (self.q("c", self.c, "8.1"), field), Status.SHOWN)

    def matrices(self) -> Step:
        field = self.q("M", self.Pd, "Exr 8.10") if self.wrench else self.q("P_dot", self.Pd, "8.5")
        return Step("matrices", "The matrices of the points", "(8.4)–(8.5)",
                    (self.q("P", self.P, "8.4"), field), Status.SHOWN)

    def compatibility(self) -> Step:
        ops = self.ops
        k = ops.simp(self.P.T @ self.Pd)
        conditions = ops.simp(k + k.T)
        comp = None if ops.exact else (self.core.compatibility if self.wrench
                                       else self.core.velocity)
        off = self._off(conditions, comp, 2 * self.size_P * self.size_Pd)
        self.compatible = not off
        key = "PtM" if self.wrench else "PtPd"
        data = "moments" if self.wrench else "velocities"
        quantities = [self.q(key, k, "8.15", off, self.size_P * self.size_Pd)]
        if off:
            note = (f"{SYMBOLS[key][0]} is not skew-symmetric: the marked entries "
                    f"{_entries(off)} of {SYMBOLS[key][0]} and its transpose do not cancel, so "
                    f"the {data} are not compatible (Theorem 8.2.2); what follows is the best "
                    "rigid fit.")
        else:
            note = (f"{SYMBOLS[key][0]} is skew-symmetric, so the {data} are compatible "
                    "(Theorem 8.2.2).")
        return Step("compatibility", "Compatibility", "(8.15)", tuple(quantities),
                    Status.COMPATIBLE if self.compatible else Status.INCOMPATIBLE, None, note)

    def _rhs_trace(self) -> Any:
        rhs = self.ops.vect(self.Pd)
        return self.ops.simp(-rhs) if self.wrench else rhs

    def trace_form(self) -> Step:
        title, eqs = "Trace form", "(8.9)–(8.12)"
        if self.n != 3:
            return Step("trace_form", title, eqs, (), Status.UNDETERMINED,
                        Reason.NOT_THREE_POINTS, _NOTES[Reason.NOT_THREE_POINTS])
        ops = self.ops
        rhs = self._rhs_trace()
        rhs_key = "minus_vect_M" if self.wrench else "vect_Pd"
        quantities = [self.s("trP", ops.trace(self.P), scale=self.size_P),
                      self.q("D", self.D, "8.10"),
                      self.q(rhs_key, rhs, "8.9")]
        if self.trace_singular:
            reason = self._trace_reason()
            quantities += [self.s("trP2", ops.trace(ops.simp(self.P @ self.P))),
                           self.s("tr2P", ops.scalar(ops.trace(self.P) ** 2))]
            note = _NOTES[reason].format(x=self.x, rhs=SYMBOLS[rhs_key][0])
            return Step("trace_form", title, eqs, tuple(quantities), Status.SINGULAR, reason,
                        note)
        d_inv = ops.inverse(self.D, 0.0)
        x = ops.simp(d_inv @ rhs)
        quantities.append(self.q("force_trace" if self.wrench else "omega_trace", x, "8.9"))
        note = f"D is invertible: {self.x} = D⁻¹{SYMBOLS[rhs_key][0]}."
        return Step("trace_form", title, eqs, tuple(quantities), Status.SOLVED,
                    None if self.compatible else Reason.FIT, note,
                    ops.system(self.D, rhs, self.x))

    def robust(self) -> Step:
        ops = self.ops
        title, eqs = "Robust form", "(8.18)–(8.20)"
        num = ops.simp(self.Pd @ self.P.T)
        rhs = ops.vect(num)
        if self.wrench:
            rhs = ops.simp(-rhs)
        quantities = [self.q("R", self.R, "8.18"), self.s("trR", ops.trace(self.R)),
                      self.q("J", self.J, "8.19b")]
        if self.collinear or self.J_inv is None:
            return Step("robust", title, eqs, tuple(quantities), Status.UNDETERMINED,
                        Reason.COLLINEAR, _NOTES[Reason.COLLINEAR].format(x=self.x))
        x = ops.simp(self.J_inv @ rhs * 2)
        self.solution = x
        num_key, rhs_key = ("MPt", "minus_vect_MPt") if self.wrench else ("PdPt", "vect_PdPt")
        quantities += [self.q("J_inv", self.J_inv), self.q(num_key, num),
                       self.q(rhs_key, rhs, "8.19a"),
                       self.q("force" if self.wrench else "omega", x, "8.20")]
        if not self.wrench and self.compatible:
            quantities.append(self.q("Pdt_omega", ops.simp(self.Pd.T @ x), "8.7b",
                                     scale=self.size(self.Pd, x)))
        note = (f"J is invertible (the points are not collinear): {self.x} = "
                f"2J⁻¹{SYMBOLS[rhs_key][0]}.")
        if not self.compatible:
            note += " The data are not compatible: this is the least-squares fit."
        return Step("robust", title, eqs, tuple(quantities), Status.SOLVED,
                    None if self.compatible else Reason.FIT, note,
                    ops.system(ops.simp(self.J / 2), rhs, self.x))

    def _is_zero_solution(self, norm2: Any) -> bool:
        if self.ops.exact:
            return self.ops.is_zero(norm2, 1e-300)
        if self.wrench:
            return bool(self.core.line_point is None)
        return bool(self.core.omega_zero)

    def screw_axis(self) -> Step:
        ops = self.ops
        key = "screw_axis"
        title, eqs = ("Line of action", "(Exr 8.11)") if self.wrench else ("Screw axis", "(3.70)")
        x = self.solution
        if x is None:
            return Step(key, title, eqs, (), Status.UNDETERMINED, Reason.COLLINEAR,
                        _NOTES[Reason.COLLINEAR].format(x=self.x))
        norm2 = ops.dot(x, x)
        if self._is_zero_solution(norm2):
            note = ("f = 0: a pure couple, with no line of action." if self.wrench else
                    "ω = 0: a translation (or rest), with no screw axis.")
            return Step(key, title, eqs, (), Status.UNDETERMINED, Reason.ZERO, note)
        if self.wrench:
            n0 = ops.simp(self.cd - ops.cpm(self.c) @ x)
            n0_f = ops.dot(n0, x)
            pitch = ops.scalar(n0_f / norm2)
            moments = self.size(self.cd) + self.size(self.c, x)
            length = self.size(self.c) + self.size_P
            quantities: tuple[Quantity, ...] = (
                          self.q("n0", n0, scale=moments), self.s("f2", norm2),
                          self.s("n0_f", n0_f, scale=self.size(n0, x)),
                          self.q("x0", ops.simp(ops.cpm(n0) @ x / norm2), scale=length),
                          self.s("pitch", pitch, scale=length),
                          self.q("min_moment", ops.simp(x * pitch), scale=moments))
            note = ("The moment is least on the line through x₀ along f, and equal there to "
                    "its component along f.")
        else:
            omega = ops.cpm(x)
            w_cd = ops.dot(x, self.cd)
            omega_cd = ops.simp(omega @ self.cd)
            omega2_c = ops.simp(omega @ omega @ self.c)
            length = self.size(self.c) + self.size_P
            terms = self.size(x) * (self.size(self.cd) + self.size(x) * length)
            quantities = (self.s("w2", norm2),
                          self.s("w_cd", w_cd, scale=self.size(x, self.cd)),
                          self.s("pitch", ops.scalar(w_cd / norm2), scale=length),
                          self.q("Omega_cd", omega_cd, scale=terms),
                          self.q("Omega2_c", omega2_c, scale=terms),
                          self.q("p0", ops.simp((omega_cd - omega2_c) / norm2), "3.70",
                                 scale=length),
                          self.q("e", ops.simp(x / ops.sqrt(norm2))))
            note = "The axis passes through p₀ along e; every point of it moves at pitch·ω."
        return Step(key, title, eqs, quantities, Status.SOLVED,
                    None if self.compatible else Reason.FIT, note)

    def accelerations(self) -> list[Step]:
        ops = self.ops
        assert self.acc is not None
        cdd, Pdd = self.acc
        first = Step("acc_matrices", "Accelerations", "(8.21c)–(8.22)",
                     (self.q("c_ddot", cdd, "8.21c"), self.q("P_ddot", Pdd, "8.22")),
                     Status.SHOWN)
        pt_pdd = ops.simp(self.P.T @ Pdd)
        pdt_pd = ops.simp(self.Pd.T @ self.Pd)
        conditions = ops.simp(pt_pdd.T + pdt_pd * 2 + pt_pdd)
        scale = 2 * self.size_P * ops.norm_fro(Pdd) + 2 * self.size_Pd ** 2
        off = self._off(conditions, None if ops.exact else self.core.acceleration, scale)
        acc_ok = not off
        note = ("P̈ᵀP + 2ṖᵀṖ + PᵀP̈ = O: the accelerations are compatible (8.28)." if acc_ok else
                f"P̈ᵀP + 2ṖᵀṖ + PᵀP̈ ≠ O at the marked entries {_entries(off)}: the "
                "accelerations are not compatible (8.28).")
        second = Step("acc_compatibility", "Acceleration compatibility", "(8.28)",
                      (self.q("PtPdd", pt_pdd), self.q("PdtPd", pdt_pd),
                       self.q("acc_conditions", conditions, "8.28", off, scale)),
                      Status.COMPATIBLE if acc_ok else Status.INCOMPATIBLE, None, note)
        w = self.solution
        if w is None:
            undetermined = [Step(k, t, e, (), Status.UNDETERMINED, Reason.COLLINEAR,
                                 _NOTES[Reason.COLLINEAR].format(x="ω"))
                            for k, t, e in (("acc_trace_form", "Trace form", "(8.24)–(8.27)"),
                                            ("acc_robust", "Robust form", "(8.30)–(8.33)"))]
            return [first, second, *undetermined]
        fit = None if acc_ok and self.compatible else Reason.FIT
        omega = ops.cpm(w)
        omega2 = ops.simp(omega @ omega)
        omega2_p = ops.simp(omega2 @ self.P)
        big_w = ops.simp(Pdd - omega2_p)
        return [first, second, self._acc_trace(omega, omega2, omega2_p, big_w, fit),
                self._acc_robust(Pdd, omega2, big_w, acc_ok, fit)]

    def _acc_trace(self, omega: Any, omega2: Any, omega2_p: Any, big_w: Any,
                   fit: Reason | None) -> Step:
        ops = self.ops
        title, eqs = "Trace form", "(8.24)–(8.27)"
        if self.n != 3:
            return Step("acc_trace_form", title, eqs, (), Status.UNDETERMINED,
                        Reason.NOT_THREE_POINTS, _NOTES[Reason.NOT_THREE_POINTS])
        v_w = ops.vect(big_w)
        quantities = [self.q("Omega", omega), self.q("Omega2", omega2),
                      self.q("Omega2P", omega2_p), self.q("W", big_w, "8.24b"),
                      self.q("vect_W", v_w, "8.26")]
        if self.trace_singular:
            reason = self._trace_reason()
            return Step("acc_trace_form", title, eqs, tuple(quantities), Status.SINGULAR,
                        reason, _NOTES[reason].format(x="ω̇", rhs="vect(W)"))
        x = ops.simp(ops.inverse(self.D, 0.0) @ v_w)
        quantities.append(self.q("omega_dot_trace", x, "8.27"))
        return Step("acc_trace_form", title, eqs, tuple(quantities), Status.SOLVED, fit,
                    "D is invertible: ω̇ = D⁻¹vect(W).", ops.system(self.D, v_w, "ω̇"))

    def _acc_robust(self, p_ddot: Any, omega2: Any, big_w: Any, acc_ok: bool,
                    fit: Reason | None) -> Step:
        ops = self.ops
        assert self.J_inv is not None
        pdd_pt = ops.simp(p_ddot @ self.P.T)
        omega2_r = ops.simp(omega2 @ self.R)
        w_pt = ops.simp(pdd_pt - omega2_r)
        rhs = ops.vect(w_pt)
        x = ops.simp(self.J_inv @ rhs * 2)
        quantities = [] if self.n == 3 else [self.q("Omega2", omega2)]
        quantities += [self.q("PddPt", pdd_pt), self.q("Omega2R", omega2_r),
                       self.q("WPt", w_pt, "8.31"), self.q("vect_WPt", rhs, "8.32"),
                       self.q("omega_dot", x, "8.33")]
        if acc_ok and self.compatible:
            quantities.append(self.q("Wt_omega_dot", ops.simp(big_w.T @ x), "8.25b",
                                     scale=self.size(big_w, x)))
        note = "ω̇ = 2J⁻¹vect(P̈Pᵀ − Ω²R)."
        if fit is not None:
            note += " The data are not compatible: this is the least-squares fit."
        return Step("acc_robust", "Robust form", "(8.30)–(8.33)", tuple(quantities),
                    Status.SOLVED, fit, note, ops.system(ops.simp(self.J / 2), rhs, "ω̇"))


def _build(ops: Ops, p: Any, v: Any, a: Any, kind: Literal["motion", "wrench"], core: Any,
           fallback: str = "") -> Derivation:
    steps = _Builder(ops, p, v, a, kind, core).steps()
    return Derivation(kind, ops.exact, tuple(steps), fallback)
