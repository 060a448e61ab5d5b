"""The control panel of one session: preset picker, editable data, results.

The panel does no kinematics. It shows what the :class:`~kinematics.results.Analysis` (or the
wrench analysis) says, and the exact forms from :mod:`kinematics.symbolic` when every input is
exact. Results are one ``add_html`` block with MathML for the vectors; ``add_html`` injects raw
HTML into the page, so every piece of text that comes from a preset file or from the user goes
through :func:`html.escape` (see :func:`esc`).

Feedback loop: assigning ``handle.value`` from the server runs that handle's ``on_update``
callbacks at once, in the same thread, with ``event.client = None``; those are ignored here
(``_quiet`` and the ``client is None`` checks), so the server can keep the fields in step
with the drag handles without re-entering the session.
"""

from __future__ import annotations

import html
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import numpy as np

from kinematics.display import format_float, mathml, mathml_vector
from kinematics.results import NoteCode

if TYPE_CHECKING:
    import viser

    from scenes.session import FieldError, Results, Session, State

KIND_TITLES = {
    "example": "Example",
    "exercise": "Exercise",
    "demo": "Demo",
}
FIELD_SYMBOLS = {
    "points": ("p", "position"),
    "velocities": ("ṗ", "velocity"),
    "accelerations": ("p̈", "acceleration"),
    "moments": ("n", "moment"),
}
MATH_FONTS = ("'STIX Two Math', 'Cambria Math', 'Latin Modern Math', "
              "'DejaVu Math TeX Gyre', math")


def _swatch(rgb: str) -> str:
    return f'<span class="swatch" style="background:{rgb}" aria-hidden="true"></span>'


LEGEND_HTML = (
    '<details class="k8-legend"><summary>What the scene shows</summary><ul>'
    f"<li>{_swatch('#0072B2')}<b>thick dark-blue arrows</b>: the velocities ṗᵢ (moments nᵢ "
    "for a wrench); drag the handle at a tip to change it</li>"
    f"<li>{_swatch('#56B4E9')}<b>thin light-blue arrows</b>: the accelerations p̈ᵢ; the "
    "light-blue arrow at C is ω̇</li>"
    f"<li>{_swatch('#E69F00')}<b>orange arrow at C</b>: ω; <b>solid orange line</b>: the "
    "instantaneous screw axis (ISA) with its direction arrow; P₀′ its point nearest O</li>"
    f"<li>{_swatch('#009E73')}<b>green</b>: the velocity pω of the axis points, and the "
    "body's points of minimum speed (a thick segment, or a ball at one point)</li>"
    f"<li>{_swatch('#D55E00')}<b>✖ dashed line between two points</b>: their velocities "
    "disagree (different components along the line); their arrows turn vermillion</li>"
    f"<li>{_swatch('#CC79A7')}<b>dashed line, labelled “best rigid fit (least "
    "squares)”</b>: ω and the ISA when the data are not rigid</li>"
    "</ul></details>")


def esc(text: object) -> str:
    """HTML-escape anything that is not our own markup (preset text, user text, messages)."""
    return html.escape(str(text), quote=True)


def preset_option(preset: Any) -> str:
    """The dropdown text of a preset: "Example 8.2.1 (c) — Cube: the compatible motion"."""
    return f"{KIND_TITLES.get(preset.kind, preset.kind.title())} {preset.number} — {preset.title}"


def subscript(label: str) -> str:
    """"P1" -> "1"; any other label -> "(A)" (as the analysis messages write them)."""
    return label[1:] if label.startswith("P") and label[1:].isdigit() else f"({label})"


def field_label(kind: str, label: str) -> str:
    """"ṗ1" for P1; "ṗ C0 (contact)" for any other label (not "ṗ(C0 (contact))")."""
    symbol = FIELD_SYMBOLS[kind][0]
    if label.startswith("P") and label[1:].isdigit():
        return f"{symbol}{label[1:]}"
    return f"{symbol} {label}"


# ----------------------------------------------------------------------------- HTML pieces


def _math(fragment: str, plain: str) -> str:
    """A MathML fragment wrapped in <math>, with the plain text as its accessible label."""
    return (f'<math display="inline" aria-label="{esc(plain)}" '
            f'style="font-family: {MATH_FONTS}">{fragment}</math>')


def _mn(x: float) -> str:
    text = format_float(float(x))
    if text.startswith(("−", "-")):
        return f"<mo>−</mo><mn>{esc(text[1:])}</mn>"
    return f"<mn>{esc(text)}</mn>"


ROUND_OFF = 1e-12
"""Display only: a component below this fraction of its vector's largest is shown as 0
(round-off such as 2.5×10⁻¹⁶ next to components of order 1)."""


def _display_values(values: Sequence[float] | np.ndarray, scale: float = 0.0) -> list[float]:
    """``scale``: the problem's own size of this quantity (e.g. the points' spread for a
    length), so that a vector that is round-off as a whole (P₀′ ≈ 10⁻¹⁷ on a unit cube)
    shows as 0 too."""
    arr = [float(x) for x in values]
    big = max((abs(x) for x in arr if np.isfinite(x)), default=0.0)
    big = max(big, float(scale) if np.isfinite(scale) else 0.0)
    return [0.0 if abs(x) <= ROUND_OFF * big else x for x in arr]


def float_vector(values: Sequence[float] | np.ndarray, scale: float = 0.0) -> str:
    """MathML row vector "(1, −1, 1)" of floats, with its plain text."""
    values = _display_values(values, scale)
    inner = "<mo>,</mo>".join(f"<mrow>{_mn(x)}</mrow>" for x in values)
    plain = "(" + ", ".join(format_float(float(x)) for x in values) + ")"
    return _math(f"<mrow><mo>(</mo>{inner}<mo>)</mo></mrow>", plain)


def float_matrix(rows: np.ndarray, scale: float = 0.0) -> str:
    flat = _display_values(np.asarray(rows, float).ravel(), scale)
    rows = np.asarray(flat).reshape(np.shape(rows))
    body = "".join("<mtr>" + "".join(f"<mtd>{_mn(x)}</mtd>" for x in row) + "</mtr>"
                   for row in rows)
    plain = "; ".join(", ".join(format_float(float(x)) for x in row) for row in rows)
    return _math(f'<mrow><mo>[</mo><mtable>{body}</mtable><mo>]</mo></mrow>', plain)


def exact_vector(exprs: Sequence[Any]) -> str:
    from kinematics.display import vector_text

    return _math(mathml_vector(list(exprs)), vector_text(list(exprs)))


def exact_scalar(expr: Any) -> str:
    from kinematics.display import exact_text

    return _math(mathml(expr), exact_text(expr))


def number(x: float, scale: float = 0.0) -> str:
    """A float; 0 when it is round-off next to the problem's ``scale`` of that quantity."""
    return esc(format_float(_display_values([x], scale)[0]))


def _unit(text: str) -> str:
    return f' <span class="unit">{esc(text)}</span>' if text else ""


def _residual(x: float) -> str:
    return esc(f"{x:.2e}".replace("-", "−"))


def _verdict(ok: bool, title: str, detail: str = "") -> str:
    cls, icon = ("ok", "✔") if ok else ("bad", "✖")
    return (f'<div class="verdict {cls}" role="status"><span class="icon" aria-hidden="true">'
            f'{icon}</span> <b>{title}</b>{detail}</div>')


def _warn(text: str) -> str:
    return (f'<div class="verdict warn" role="status"><span class="icon" aria-hidden="true">⚠'
            f'</span> {text}</div>')


def _row(name: str, value: str, note: str = "") -> str:
    note_html = f'<div class="note">{note}</div>' if note else ""
    return f"<tr><th>{name}</th><td>{value}{note_html}</td></tr>"


class Units:
    """Units from the preset (Exercise 8.13 is in mm and mm/s: ω in rad/s, lengths in mm)."""

    def __init__(self, preset: Any) -> None:
        units = dict(getattr(preset, "units", {}) or {})
        self.length = units.get("length", "")
        self.velocity = units.get("velocity", "")
        self.acceleration = units.get("acceleration", "")
        time = ""
        if "/" in self.velocity:
            time = self.velocity.split("/", 1)[1].strip()
        self.omega = units.get("angular_velocity", f"rad/{time}" if time else "")
        self.omega_dot = units.get("angular_acceleration", f"rad/{time}²" if time else "")
        self.force = units.get("force", "")
        self.moment = units.get("moment", "")


class Magnitudes:
    """The problem's own size of each kind of quantity, from its data (display only: a
    value below :data:`ROUND_OFF` of it is round-off and is shown as 0)."""

    def __init__(self, state: State) -> None:
        def largest(kind: str) -> float:
            arr = state.array(kind)
            if arr is None or len(arr) == 0:
                return 0.0
            norms = np.linalg.norm(np.asarray(arr, float), axis=1)
            norms = norms[np.isfinite(norms)]
            return float(norms.max()) if len(norms) else 0.0

        pts = state.array("points")
        spread = 0.0
        if pts is not None and len(pts):
            pts = np.asarray(pts, float)
            spread = float(np.max(np.linalg.norm(pts - pts.mean(axis=0), axis=1)))
            spread = max(spread, float(np.max(np.abs(pts))))
        self.length = spread
        self.speed = largest("velocities")
        self.acceleration = largest("accelerations")
        self.moment = largest("moments")
        per_length = (lambda x: x / spread) if spread > 0 else (lambda x: 0.0)
        self.omega = per_length(self.speed)
        self.omega_dot = per_length(self.acceleration)
        self.force = per_length(self.moment)


def _exact_get(exact: dict[str, Any] | None, key: str) -> Any:
    if not exact:
        return None
    return exact.get(key)


def _trace_cell(tf: Any, value: np.ndarray | None, exact: Any, unit: str,
                scale: float = 0.0) -> str:
    """The trace-form cell: its value, or why it has none (n ≠ 3, D singular)."""
    if not tf.applicable:
        return esc(tf.reason or "needs exactly 3 points")
    if tf.singular:
        return f'<span class="singular">singular: {esc(tf.reason or "D is singular")}</span>'
    if value is None:
        return "—"
    return vector_html(value, exact, scale) + unit


def _screw_field(screw: Any, name: str) -> Any:
    if screw is None:
        return None
    if isinstance(screw, dict):
        return screw.get(name)
    return getattr(screw, name, None)


def vector_html(values: np.ndarray | None, exact: Sequence[Any] | None = None,
                scale: float = 0.0) -> str:
    """Exact MathML when available (with the floats as a note), else the floats."""
    if values is None:
        return "—"
    if exact is not None:
        try:
            from kinematics.display import vector_text

            shown = exact_vector(exact)
            approx = [float(e) for e in exact]  # the exact value's decimals, not round-off
            plain = "(" + ", ".join(format_float(x) for x in _display_values(approx)) + ")"
            if vector_text(list(exact)) == plain:
                return shown  # integers: the decimals would say the same
            return shown + f' <span class="approx">≈ {float_vector(approx)}</span>'
        except Exception:  # noqa: BLE001 - display of an odd expression: fall back to floats
            pass
    return float_vector(values, scale)


def scalar_html(value: float | None, exact: Any = None, scale: float = 0.0) -> str:
    if value is None:
        return "—"
    if exact is not None:
        try:
            from kinematics.display import exact_text

            approx = float(exact)
            if exact_text(exact) == format_float(approx):
                return exact_scalar(exact)
            return exact_scalar(exact) + f' <span class="approx">≈ {number(approx)}</span>'
        except Exception:  # noqa: BLE001
            pass
    return number(value, scale)


def compatibility_html(comp: Any, what: str, symbol: str) -> str:
    """Verdict, the failing conditions in plain words, the residual."""
    if comp is None:
        return ""
    res = (f' <span class="residual">residual {_residual(comp.residual)} '
           f'(tolerance {esc(f"{comp.tolerance:g}")})</span>')
    if comp.compatible:
        return _verdict(True, f"{what} compatible", f" — {symbol} = O holds.{res}")
    items = "".join(f"<li>{esc(m)}</li>" for m in comp.messages)
    detail = f" — {symbol} ≠ O.{res}"
    if items:
        detail += f'<ul class="pairs">{items}</ul>'
    return _verdict(False, f"{what} incompatible", detail)


def motion_html(results: Results, units: Units, exact: dict[str, Any] | None,
                exact_pending: bool) -> str:
    """The results block for point velocities (and accelerations)."""
    a = results.analysis
    mag = Magnitudes(results.state)
    out: list[str] = []
    out.append(compatibility_html(a.velocity, "Velocities", "PᵀṖ + ṖᵀP"))
    # The flags below say in words what the analysis warns about; those warnings are not
    # repeated under "Notes".
    flagged: set[NoteCode] = set()

    def warning_about(*codes: NoteCode) -> str | None:
        note = a.note(*codes)
        if note is None:
            return None
        flagged.add(note.code)
        return note.text

    if a.collinear:
        said = warning_about(NoteCode.COLLINEAR, NoteCode.COINCIDENT)
        out.append(_warn("<b>ω not determined:</b> " + esc(
            said or "the points are collinear: J is singular, ω is not determined.")))
    tf = a.trace_form
    if tf.applicable and tf.singular and not a.collinear:
        flagged.add(NoteCode.TRACE_SINGULAR)
        out.append(_warn(f"<b>Trace form singular:</b> {esc(tf.reason or 'D is singular')}"))
    if a.omega_zero:
        said = warning_about(NoteCode.TRANSLATION, NoteCode.AT_REST, NoteCode.FIT_TRANSLATION)
        out.append(_warn("<b>ω = 0:</b> " + esc(
            said or "a pure translation (or rest): there is no screw axis.")))

    fit = bool(a.omega_is_fit)
    # The robust form's exact value is exact whatever the data (a least-squares fit when
    # they are incompatible); the trace form agrees with it only for compatible data.
    ex_omega = _exact_get(exact, "omega")
    ex_omega_trace = None if fit else ex_omega
    rows: list[str] = []
    caption = "angular velocity"
    omega_unit = _unit(units.omega)
    rows.append(_row("ω, robust form<br><small>½Jω = vect(ṖPᵀ) (8.20)</small>",
                     (vector_html(a.omega, ex_omega, mag.omega) + omega_unit) if a.omega is not None
                     else "not determined (collinear points)"))
    trace_note = ""
    if fit and tf.applicable and not tf.singular and tf.omega is not None:
        trace_note = ("the trace form applied to non-rigid data: it differs from the best "
                      "rigid fit above")
    rows.append(_row("ω, trace form<br><small>Dω = vect(Ṗ) (8.9)</small>",
                     _trace_cell(tf, tf.omega, ex_omega_trace, omega_unit, mag.omega),
                     trace_note))

    if a.accelerations is not None:
        ex_wd = _exact_get(exact, "omega_dot")
        acc_ok = a.acceleration is not None and a.acceleration.compatible and not fit
        ex_wd_trace = ex_wd if acc_ok else None
        wd_unit = _unit(units.omega_dot)
        rows.append(_row("ω̇, robust form<br><small>(8.33)</small>",
                         (vector_html(a.omega_dot, ex_wd, mag.omega_dot) + wd_unit)
                         if a.omega_dot is not None else "not determined"))
        rows.append(_row("ω̇, trace form<br><small>Dω̇ = vect(W) (8.27)</small>",
                         _trace_cell(tf, tf.omega_dot, ex_wd_trace, wd_unit, mag.omega_dot)))
    fit_badge = (' <span class="fit-badge">best rigid fit (least squares)</span>' if fit
                 else "")
    out.append(f'<h4>{esc(caption.capitalize())}{fit_badge}</h4>'
               f'<table class="results">{"".join(rows)}</table>')

    axis = a.screw_axis
    if axis is not None:
        screw = _exact_get(exact, "screw")
        rows = [
            _row("direction e = ω/‖ω‖", vector_html(axis.direction,
                                                      _screw_field(screw, "direction"))),
            _row("point P₀′ nearest O", vector_html(axis.point, _screw_field(screw, "point"),
                                                    mag.length)
                 + _unit(units.length)),
            _row("pitch p = ω·ċ/‖ω‖²", scalar_html(axis.pitch, _screw_field(screw, "pitch"),
                                                    mag.length)
                 + _unit(units.length)),
            _row("minimum speed |p|‖ω‖", scalar_html(axis.min_speed,
                                                      _screw_field(screw, "min_speed"),
                                                      mag.speed)
                 + _unit(units.velocity)),
            _row("velocity of the axis points pω",
                 vector_html(axis.axis_velocity, _screw_field(screw, "axis_velocity"),
                             mag.speed)
                 + _unit(units.velocity)),
        ]
        out.append(f'<h4>Instantaneous screw axis{fit_badge}</h4>'
                   f'<table class="results">{"".join(rows)}</table>')
        out.append(min_speed_html(a.min_speed_set, units, mag.length))

    if a.acceleration is not None:
        out.append(compatibility_html(a.acceleration, "Accelerations", "P̈ᵀP + 2ṖᵀṖ + PᵀP̈"))
    if a.spherical is not None:
        out.append(compatibility_html(a.spherical, "Fixed-point (spherical) motion",
                                      "QᵀQ̇ + Q̇ᵀQ"))

    notes = [w for w in a.warnings if w.code not in flagged]
    if notes:
        items = "".join(f"<li>⚠ {esc(w.text)}</li>" for w in notes)
        out.append(f'<h4>Notes</h4><ul class="warnings">{items}</ul>')
    if exact_pending:
        out.append('<p class="pending">computing the exact forms…</p>')
    out.append(conditions_html(a.velocity, "PᵀṖ + ṖᵀP, scaled (every entry must vanish)"))
    return "".join(out)


def min_speed_html(ms: Any, units: Units, length: float = 0.0) -> str:
    if ms is None:
        return ""
    pts = np.asarray(ms.points, float)
    unit = _unit(units.length)
    if ms.kind == "segment_on_axis":
        text = (f"the piece of the ISA inside the body, from {float_vector(pts[0], length)} to "
                f"{float_vector(pts[1], length)}{unit}")
    elif ms.kind == "segment_near_axis":
        text = (f"the body edge/face segment nearest the ISA, from "
                f"{float_vector(pts[0], length)} to {float_vector(pts[1], length)}{unit}, "
                f"at distance {number(ms.distance, length)}{unit}")
    else:
        text = (f"the single body point {float_vector(pts[0], length)}{unit}, at distance "
                f"{number(ms.distance, length)}{unit} from the ISA")
    return f'<p class="minset"><b>Points of minimum speed:</b> {text}</p>'


def conditions_html(comp: Any, title: str) -> str:
    if comp is None or getattr(comp, "conditions", None) is None:
        return ""
    m = np.asarray(comp.conditions, float)
    if m.ndim != 2 or m.shape[0] > 6:
        return ""
    return (f'<details class="conditions"><summary>{esc(title)}</summary>'
            f'{float_matrix(m, 1.0)}</details>')  # dimensionless (scaled by the data)


def wrench_html(results: Results, units: Units, exact: dict[str, Any] | None,
                exact_pending: bool) -> str:
    w = results.wrench
    mag = Magnitudes(results.state)
    out: list[str] = [compatibility_html(w.compatibility, "Moments", "MᵀP + PᵀM")]
    fit = not w.compatible
    ex = None if fit else _exact_get(exact, "wrench")
    fit_badge = (' <span class="fit-badge">best fit (least squares)</span>' if fit else "")
    rows = [
        _row("force f, robust form<br><small>½Jf = −vect(MPᵀ)</small>",
             (vector_html(w.force, _screw_field(ex, "force"), mag.force) + _unit(units.force))
             if w.force is not None else "not determined (collinear points)"),
    ]
    tf = w.force_trace
    if not tf.applicable:
        cell = esc(tf.reason or "needs exactly 3 points")
    elif tf.singular:
        cell = f'<span class="singular">singular: {esc(tf.reason or "D is singular")}</span>'
    elif tf.omega is not None:
        cell = (vector_html(tf.omega, _screw_field(ex, "force"), mag.force)
                + _unit(units.force))
    else:
        cell = "—"
    rows.append(_row("force f, trace form<br><small>Df = −vect(M) (Exr 8.10)</small>", cell))
    if w.line_point is not None:
        rows.append(_row("line of action: point nearest O",
                         vector_html(w.line_point, _screw_field(ex, "line_point"), mag.length)
                         + _unit(units.length)))
        rows.append(_row("line of action: direction",
                         vector_html(w.line_direction, _screw_field(ex, "line_direction"))))
    if w.min_moment is not None:
        rows.append(_row("minimum moment (on the line)",
                         vector_html(w.min_moment, _screw_field(ex, "min_moment"), mag.moment)
                         + _unit(units.moment)))
    out.append(f'<h4>Wrench{fit_badge}</h4><table class="results">{"".join(rows)}</table>')
    if w.warnings:
        items = "".join(f"<li>⚠ {esc(x.text)}</li>" for x in w.warnings)
        out.append(f'<h4>Notes</h4><ul class="warnings">{items}</ul>')
    if exact_pending:
        out.append('<p class="pending">computing the exact forms…</p>')
    return "".join(out)


def results_html(results: Results, units: Units, exact: dict[str, Any] | None = None,
                 exact_pending: bool = False) -> str:
    """The whole results block (pure function of the results: testable without a browser)."""
    if results.error is not None:
        body = _warn(f"<b>Cannot analyse these data:</b> {esc(results.error)}")
    elif results.wrench is not None:
        body = wrench_html(results, units, exact, exact_pending)
    else:
        body = motion_html(results, units, exact, exact_pending)
    return f'<div class="k8-results">{body}</div>'


def about_html(preset: Any) -> str:
    """Title, summary and questions of a preset (all of it escaped: it comes from a file)."""
    parts = "".join(
        f'<li><b>({esc(p.label)})</b> {esc(p.question)}'
        + (f'<details class="solution"><summary>Worked solution</summary>'
           f'<p>{esc(p.explanation.strip())}</p></details>'
           if getattr(p, "explanation", None) else "")
        + "</li>" for p in preset.parts)
    units = getattr(preset, "units", {}) or {}
    unit_note = ""
    if units:
        unit_note = ('<p class="units">Units: '
                     + esc(", ".join(f"{k.replace('_', ' ')} {v}" for k, v in units.items()))
                     + "</p>")
    recon = ""
    if getattr(preset, "reconstructed", None):
        recon = ('<details class="recon"><summary>⚠ Reconstructed data (not printed in the '
                 f'book)</summary>{esc(preset.reconstructed)}</details>')
    return (f'<div class="k8-about"><h3 class="title">{esc(preset_option(preset))}</h3>'
            f'<p class="summary">{esc(preset.summary.strip())}</p>'
            f'<ol class="parts">{parts}</ol>{unit_note}{recon}</div>')


def errors_html(errors: dict[tuple[str, int], FieldError], state: State) -> str:
    """One line per bad entry: which field, what is wrong, pointing at the character."""
    if not errors:
        return ""
    lines = []
    for (kind, i), err in sorted(errors.items()):
        name = field_label(kind, state.labels[i])
        text = err.text
        if err.position is not None and 0 <= err.position <= len(text):
            pos = err.position
            bad = esc(text[pos]) if pos < len(text) else "&nbsp;"
            shown = (esc(text[:pos]) + f'<mark class="bad-char">{bad}</mark>'
                     + esc(text[pos + 1:]))
            where = f" at character {pos + 1}"
        else:
            shown = esc(text)
            where = ""
        lines.append(f'<div class="field-error" role="alert">⚠ <b>{esc(name)}</b>: '
                     f'{esc(err.reason)}{where}: <code>{shown}</code> — the last good value '
                     f"is still used.</div>")
    return "".join(lines)


# ----------------------------------------------------------------------------- the panel


class Panel:
    """GUI handles of one client, created once (preset-independent part) and per preset."""

    def __init__(self, client: viser.ClientHandle, presets: dict[str, Any],
                 session: Session, *, css: str = "") -> None:
        self.client = client
        self.gui = gui = client.gui
        self.session = session
        self.presets = presets
        self._quiet = 0
        self.units = Units(None)
        self.option_to_id = {preset_option(p): pid for pid, p in presets.items()}
        self.id_to_option = {pid: opt for opt, pid in self.option_to_id.items()}
        try:
            gui.configure_theme(control_width="large", show_share_button=False,
                                brand_color=(0, 114, 178))
        except Exception:  # noqa: BLE001 - cosmetic only
            pass
        self.style = gui.add_html(f"<style>{css}</style>" if css else "")
        self.header = gui.add_html(
            '<div class="k8-header"><b>Rigid-body motion from point data</b> — Angeles, '
            "<i>Fundamentals of Robotic Mechanical Systems</i>, ch. 8. Drag the handles at the "
            "arrow tips, or type exact values below (e.g. <code>sqrt(2)/2, 0, -1/2</code>).</div>")
        self.preset = gui.add_dropdown("Preset", options=tuple(self.option_to_id),
                                       initial_value=next(iter(self.option_to_id)))
        self.preset.on_update(self._on_preset)
        self.problem = gui.add_folder("Problem")
        with self.problem:
            self.about = gui.add_html("")
        self.reset = gui.add_button("Reset to preset")
        self.reset.on_click(self._on_reset)
        self.drag = gui.add_dropdown("Drag", options=("velocities", "points"),
                                     initial_value="velocities",
                                     hint="What the handles in the scene move")
        self.drag.on_update(self._on_drag)
        self.show_acc = gui.add_checkbox("Show p̈, ω̇", initial_value=False,
                                         hint="Acceleration arrows and the angular acceleration")
        self.show_acc.on_update(self._on_show_acc)
        self.legend = gui.add_html(LEGEND_HTML)
        self.results = gui.add_html("")
        self.data_folder = gui.add_folder("Data (editable)")
        with self.data_folder:
            self.data_help = gui.add_html(
                '<div class="k8-help">One vector per field: three values separated by commas. '
                "Exact forms work: <code>1/2</code>, <code>sqrt(3)/6</code>, "
                "<code>(4-sqrt(2))/4</code>, <code>pi</code>.</div>")
            self.errors = gui.add_html("")
        self.fields: dict[tuple[str, int], Any] = {}
        self._field_labels: dict[tuple[str, int], str] = {}

    @contextmanager
    def quiet(self) -> Iterator[None]:
        """Server-side assignments inside: their on_update callbacks are ignored."""
        self._quiet += 1
        try:
            yield
        finally:
            self._quiet -= 1

    # ---- callbacks (viser thread pool) -------------------------------------------------

    def _from_user(self, event: Any) -> bool:
        return self._quiet == 0 and getattr(event, "client", None) is not None

    def _on_preset(self, event: Any) -> None:
        if not self._from_user(event):
            return
        pid = self.option_to_id.get(self.preset.value)
        if pid is not None:
            self.session.load_preset(pid)

    def _on_reset(self, event: Any) -> None:
        if event.client is None:
            return
        self.session.reset()

    def _on_drag(self, event: Any) -> None:
        if not self._from_user(event):
            return
        self.session.set_drag_mode(self.drag.value)

    def _on_show_acc(self, event: Any) -> None:
        if not self._from_user(event):
            return
        self.session.set_show_accelerations(self.show_acc.value)

    def _field_callback(self, kind: str, index: int) -> Any:
        def callback(event: Any) -> None:
            if not self._from_user(event):
                return
            self.session.edit_field(kind, index, event.target.value)

        return callback

    # ---- per preset ---------------------------------------------------------------------

    def build(self, preset: Any, state: State, drag_modes: list[str], drag_mode: str) -> None:
        """Show ``preset``: its text, and one text field per vector of its data."""
        gui = self.gui
        self.units = Units(preset)
        with self.quiet():
            self.preset.value = self.id_to_option[preset.id]
            self.drag.options = tuple(drag_modes)
            self.drag.value = drag_mode
            self.show_acc.visible = "accelerations" in state.vectors
            self.show_acc.value = bool(self.session.show_accelerations)
            self.about.content = about_html(preset)
            self.errors.content = ""
            for handle in self.fields.values():
                handle.remove()
            self.fields = {}
            self._field_labels = {}
            with self.data_folder:
                for kind in state.vectors:
                    for i, entry in enumerate(state.vectors[kind]):
                        label = field_label(kind, state.labels[i])
                        handle = gui.add_text(
                            label, initial_value=entry.text,
                            hint=f"{FIELD_SYMBOLS[kind][1]} of {state.labels[i]}: x, y, z")
                        handle.on_update(self._field_callback(kind, i))
                        self.fields[(kind, i)] = handle
                        self._field_labels[(kind, i)] = label

    def set_show_accelerations(self, show: bool) -> None:
        with self.quiet():
            self.show_acc.value = bool(show)

    # ---- per event ----------------------------------------------------------------------

    def show_field_errors(self, errors: dict[tuple[str, int], FieldError],
                          state: State) -> None:
        """Mark the bad fields (label gets "⚠") and say what is wrong; results untouched."""
        with self.quiet():
            for key, handle in self.fields.items():
                base = self._field_labels[key]
                handle.label = f"{base} ⚠" if key in errors else base
            self.errors.content = errors_html(errors, state)

    def update(self, results: Results, exact: dict[str, Any] | None, exact_pending: bool,
               errors: dict[tuple[str, int], FieldError], *, refresh_fields: bool) -> None:
        state = results.state
        with self.quiet():
            if refresh_fields:
                for (kind, i), handle in self.fields.items():
                    if (kind, i) in errors:
                        continue  # keep the student's bad text in place to fix it
                    handle.value = state.vectors[kind][i].text
            self.results.content = results_html(results, self.units, exact, exact_pending)
        self.show_field_errors(errors, state)
