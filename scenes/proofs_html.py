"""The HTML of the proof exercises' live identities (pure functions, no viser, no math).

Each block shows an identity of :mod:`kinematics.proofs` for the data on screen: the two
sides (decimals), and the verdict in words and with an icon (✔ holds / ✖ fails / ⚠), the
difference measured scale-free (relative to a size of the same dimension). What they show
comes in typed (:class:`~kinematics.proofs.IdentityCheck`,
:class:`~kinematics.proofs.TraceDiagnosis`, :class:`~kinematics.proofs.InertiaTrack`); every
text that is not our own markup is escaped.
"""

from __future__ import annotations

import numpy as np

from kinematics.decimals import format_float
from kinematics.proofs import (
    FD_TOL,
    IdentityCheck,
    InertiaTrack,
    TraceDiagnosis,
    TraceKind,
)
from scenes.results_html import esc, float_matrix, float_vector

WRAP = "k8-results k8-identity"


def _side(x: np.ndarray, scale: float) -> str:
    x = np.asarray(x, float)
    if x.ndim == 0:
        text = format_float(0.0 if abs(float(x)) <= 1e-12 * scale else float(x))
        return f"<math><mn>{esc(text)}</mn></math>"
    if x.ndim == 1:
        return float_vector(x, scale)
    return float_matrix(x, scale)


def _relative(x: float) -> str:
    if not np.isfinite(x):
        return "∞"
    if x == 0.0:
        return "0"
    return esc(f"{x:.1e}".replace("-", "−"))


def verdict_html(ok: bool | None, title: str, detail: str = "") -> str:
    """A verdict line: ✔ (ok), ✖ (not ok) or ⚠ (None: a caution), always with words."""
    cls, icon = {True: ("ok", "✔"), False: ("bad", "✖"), None: ("warn", "⚠")}[ok]
    return (f'<div class="verdict {cls}" role="status"><span class="icon" aria-hidden="true">'
            f"{icon}</span> <b>{title}</b>{detail}</div>")


def identity_html(title: str, where: str, lhs_name: str, rhs_name: str,
                  check: IdentityCheck, note: str = "") -> str:
    """One identity: its title and equation, both sides, the verdict."""
    scale = check.scale
    rows = f"<tr><th>{lhs_name}</th><td>{_side(check.lhs, scale)}</td></tr>"
    if rhs_name != "0":  # a side that is the constant 0 needs no row of its own
        rows += f"<tr><th>{rhs_name}</th><td>{_side(check.rhs, scale)}</td></tr>"
    words = "holds" if check.holds else "fails"
    detail = (f' <span class="residual">relative difference {_relative(check.relative)} '
              f"(tolerance {esc(f'{check.tolerance:.0e}'.replace('-', '−'))})</span>")
    return (f'<div class="{WRAP}"><h4>{title} <small>({esc(where)})</small></h4>'
            f'<table class="results">{rows}</table>'
            f"{verdict_html(check.holds, f'{lhs_name} = {rhs_name} {words}', detail)}"
            f"{note}</div>")


def missing_html(title: str, where: str, reason: str) -> str:
    """An identity that cannot be evaluated for these data, and why."""
    return (f'<div class="{WRAP}"><h4>{title} <small>({esc(where)})</small></h4>'
            f'<p class="k8-help">{esc(reason)}</p></div>')


def orthogonality_html(check: IdentityCheck, rigid: bool) -> str:
    """Exercise 8.4: tr(PṖᵀ) = 0, with the rigidity verdict beside it (necessary, not
    sufficient)."""
    if check.holds and not rigid:
        note = verdict_html(None, "tr(PṖᵀ) = 0 although the data are not rigid",
                            " (PᵀṖ + ṖᵀP ≠ O): the condition is necessary, not sufficient.")
    elif check.holds:
        note = ('<p class="k8-help">The data are rigid (PᵀṖ + ṖᵀP = O), and tr(PṖᵀ) is the '
                "sum of the diagonal of PᵀṖ: zero.</p>")
    else:
        note = ('<p class="k8-help">tr(PṖᵀ) ≠ 0: these velocities cannot be those of a rigid '
                "body.</p>")
    return identity_html("P and Ṗ are orthogonal", "Theorem 8.2.3, Exercise 8.4",
                         "tr(PṖᵀ)", "0", check, note)


def omega_squared_html(check: IdentityCheck) -> str:
    """Exercise 8.5: vect(Ω²P) = Ḋω."""
    return identity_html("vect(Ω²P) = Ḋω", "Exercise 8.5", "vect(Ω²P)", "Ḋω", check,
                         '<p class="k8-help">Left: the positions and ω; right: the '
                         "velocities (Ḋ = ½[tr(Ṗ)1 − Ṗ]) and ω.</p>")


def inertia_html(check: IdentityCheck) -> str:
    return identity_html("J is the inertia tensor of unit masses at the points",
                         "Exercise 8.9 (a)", "Σ(‖rᵢ‖²1 − rᵢrᵢᵀ)", "tr(R)1 − R", check)


def inertia_rate_html(check: IdentityCheck) -> str:
    return identity_html("J̇ = RΩ − ΩR", "Exercise 8.9 (b)", "RΩ − ΩR",
                         "tr(Ṙ)1 − Ṙ", check,
                         '<p class="k8-help">Right: the rate of J the data give, '
                         "Ṙ = ṖPᵀ + PṖᵀ.</p>")


def inertia_acceleration_html(check: IdentityCheck) -> str:
    return identity_html("J̈ = RΩ̇ − Ω̇R − Ω²R − RΩ² + 2ΩRΩ", "Exercise 8.9 (c)", "formula",
                         "tr(R̈)1 − R̈", check,
                         '<p class="k8-help">Right: R̈ = P̈Pᵀ + 2ṖṖᵀ + PP̈ᵀ from the '
                         "data.</p>")


def finite_difference_html(track: InertiaTrack, k: int, t: float, unit: str) -> str:
    """The motion playing: J̇ and J̈ by the formulas against central differences of J along
    the integrated motion, at the instant ``k`` shown (time ``t``)."""
    u = f" {esc(unit)}" if unit else ""
    scale = float(np.sqrt(np.sum(track.J[k] ** 2)))
    rows = (f"<tr><th>J(t)</th><td>{float_matrix(track.J[k], scale)}</td></tr>"
            f"<tr><th>J̇: RΩ − ΩR</th><td>{float_matrix(track.J_dot[k], scale)}</td></tr>"
            f"<tr><th>J̇: differences</th><td>{float_matrix(track.J_dot_fd[k], scale)}</td></tr>"
            f"<tr><th>J̈: formula (c)</th><td>{float_matrix(track.J_ddot[k], scale)}</td></tr>"
            f"<tr><th>J̈: differences</th><td>{float_matrix(track.J_ddot_fd[k], scale)}</td>"
            "</tr>")
    ok = track.agrees(k)
    detail = (f' <span class="residual">relative differences J̇ '
              f"{_relative(float(track.relative_dot[k]))}, J̈ "
              f"{_relative(float(track.relative_ddot[k]))} (agree below "
              f"{esc(f'{FD_TOL:.0e}'.replace('-', '−'))}; step h = "
              f"{esc(f'{track.step:.2g}')}{u})</span>")
    title = ("formulas agree with the finite differences" if ok
             else "formulas and finite differences disagree")
    return (f'<div class="{WRAP}"><h4>Along the motion, t = {esc(f"{t:.3f}")}{u} '
            "<small>(Exercise 8.9 (b), (c))</small></h4>"
            f'<table class="results">{rows}</table>{verdict_html(ok, title, detail)}</div>')


TRACE_WORDS = {
    TraceKind.REGULAR: "D is invertible: the trace form gives f too",
    TraceKind.TRACE_ZERO: "D is singular: tr P = 0 (the points are not collinear: this frame "
                          "makes D = −P/2, and P is always singular)",
    TraceKind.TRACE_SQUARES: "D is singular: tr P² = tr² P in this frame (the points are not "
                             "collinear)",
    TraceKind.COLLINEAR: "D is singular: the points are collinear (tr P² = tr² P, Exercise "
                         "8.3), and so is J: f along their line is not determined",
}


def trace_diagnosis_html(d: TraceDiagnosis, check: IdentityCheck | None,
                         force: np.ndarray | None, force_trace: np.ndarray | None) -> str:
    """Exercise 8.10: D's condition for these points in words, the force by both forms, and
    D f = −vect(M) with the robust f."""
    rows = (f"<tr><th>tr P / ‖P‖</th><td>{esc(format_float(d.relative_trace))}</td></tr>"
            f"<tr><th>(tr P² − tr² P) / ‖P‖²</th><td>{esc(format_float(d.relative_gap))}"
            "</td></tr>"
            f"<tr><th>1/cond D</th><td>{esc(format_float(d.rcond))}</td></tr>")
    scale = float(np.linalg.norm(force)) if force is not None else 0.0
    robust = (float_vector(force, scale) if force is not None
              else "not determined (collinear points)")
    trace = (float_vector(force_trace, scale) if force_trace is not None
             else "<b>✖ fails</b>: D is singular")
    rows += (f"<tr><th>f, robust form<br><small>½J f = −vect(MPᵀ)</small></th>"
             f"<td>{robust}</td></tr>"
             f"<tr><th>f, trace form<br><small>D f = −vect(M)</small></th><td>{trace}</td></tr>")
    # ✔ regular; ⚠ singular D while J answers (a formulation singularity); ✖ collinear
    ok = {TraceKind.REGULAR: True, TraceKind.COLLINEAR: False}.get(d.kind)
    verdict = verdict_html(ok, esc(TRACE_WORDS[d.kind]))
    if d.singular and force is not None:
        verdict += ('<p class="k8-help">✔ The robust form still answers: J = tr(R)1 − R is '
                    "singular only for collinear points.</p>")
    body = (f'<div class="{WRAP}"><h4>D for these points <small>(8.10–8.12)</small></h4>'
            f'<table class="results">{rows}</table>{verdict}</div>')
    if check is not None:
        body += identity_html("D f = −vect(M) with the robust f", "Exercise 8.10", "D f",
                              "−vect(M)", check,
                              '<p class="k8-help">It holds even where D is singular: there D '
                              "has other solutions too, so it cannot give f alone.</p>")
    return body
