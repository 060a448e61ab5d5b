"""The panel's HTML: results, the preset's text, field errors (pure functions, no viser).

Everything here is a function of plain data — :class:`~scenes.state.Results`,
:class:`~scenes.state.ExactForms`, a :class:`~scenes.presets.Preset` — returning a string, so
it is tested without a browser. It does no kinematics and no algebra: it shows what the
:class:`~kinematics.results.Analysis` (or the wrench analysis) says, and the exact forms when
every input is exact — MathML, text and decimals laid out by a worker process
(:class:`~scenes.state.ExactValue`), pasted here as they are. The panel puts the strings into
``add_html`` blocks, which inject raw HTML into the page: every piece of text that comes from
a preset file or from the user goes through :func:`html.escape` (see :func:`esc`).

The results are built as named blocks (:func:`results_blocks`: the velocity verdict, the ω
table, the screw axis, the notes, …) so that an update can send only the blocks whose text
changed (:data:`BLOCK_KEYS` orders them); :func:`results_html` joins them into one.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from kinematics import Analysis, Compatibility, Note, NoteCode, TraceForm, WrenchAnalysis, vec3
from kinematics.decimals import format_float, without_round_off

if TYPE_CHECKING:
    from kinematics.bodyset import MinSpeedSet
    from scenes.presets import Preset
    from scenes.state import ExactForms, ExactValue, ExpressionError, FieldKey, Results, State

Block = tuple[str, str]
"""A named piece of the results HTML: (key, html)."""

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
    f"<li>{_swatch('#DD9518')}<b>orange arrow at C</b>: ω; <b>solid orange line</b>: the "
    "instantaneous screw axis (ISA) with its direction arrow; P₀′ its point nearest O</li>"
    f"<li>{_swatch('#009E73')}<b>green</b>: the velocity pω of the axis points, and the "
    "body's points of minimum speed (a thick segment, or a ball at one point)</li>"
    f"<li>{_swatch('#D35E08')}<b>✖ dashed line between two points</b>: their velocities "
    "disagree (different components along the line); their arrows turn vermillion</li>"
    f"<li>{_swatch('#CC79A7')}<b>dashed line, labelled “best rigid fit (least "
    "squares)”</b>: ω and the ISA when the data are not rigid</li>"
    "</ul></details>")


def esc(text: object) -> str:
    """HTML-escape anything that is not our own markup (preset text, user text, messages)."""
    return html.escape(str(text), quote=True)


def preset_option(preset: Preset) -> str:
    """The dropdown text of a preset, short enough for the menu's box: "Example 8.2.1 (c) —
    Cube, compatible" (its ``menu`` title; :func:`preset_heading` is the full one)."""
    return f"{KIND_TITLES.get(preset.kind, preset.kind.title())} {preset.number} — {preset.menu}"


def preset_heading(preset: Preset) -> str:
    """The heading of a preset: "Example 8.2.1 (c) — Cube: the compatible motion"."""
    return f"{KIND_TITLES.get(preset.kind, preset.kind.title())} {preset.number} — {preset.title}"


def field_label(kind: str, label: str) -> str:
    """"ṗ1" for P1; "ṗ C0 (contact)" for any other label (not "ṗ(C0 (contact))")."""
    symbol = FIELD_SYMBOLS[kind][0]
    if label.startswith("P") and label[1:].isdigit():
        return f"{symbol}{label[1:]}"
    return f"{symbol} {label}"


# ----------------------------------------------------------------------------- HTML pieces


def _math(fragment: str, plain: str) -> str:
    """A MathML fragment wrapped in (inline) <math>, with the plain text as its accessible
    label. Its fonts (:data:`MATH_FONTS`) come from the ``.k8-results math`` rule of the
    panel's style sheet: not repeated in every formula of every update."""
    return f'<math aria-label="{esc(plain)}">{fragment}</math>'


def float_vector(values: Sequence[float] | np.ndarray, scale: float = 0.0) -> str:
    """Row vector "(1, −1, 1)" of floats, as text in the formulas' fonts (``.k8-num`` in the
    panel's style sheet). A tuple of decimals needs no MathML layout, and the text is its own
    accessible name: a fifth of the bytes of ``<math aria-label>`` with an ``<mn>`` per
    component, in every drag update."""
    texts = [format_float(x) for x in without_round_off(values, scale)]
    return '<span class="k8-num">(' + ", ".join(texts) + ")</span>"


def float_matrix(rows: np.ndarray, scale: float = 0.0) -> str:
    """Matrix of floats as an HTML table in square brackets (``.k8-mat`` in the panel's style
    sheet): its cells are the decimals' text, read by a screen reader as a table, without
    MathML's ``<mtd><mn>`` per entry and an aria-label repeating every number."""
    m = np.asarray(rows, float)
    flat = [format_float(x) for x in without_round_off(m.ravel(), scale)]
    width = m.shape[1] if m.ndim == 2 else len(flat)
    body = "".join("<tr><td>" + "</td><td>".join(flat[k:k + width]) + "</td></tr>"
                   for k in range(0, len(flat), width)) if width else ""
    return f'<table class="k8-mat">{body}</table>'


LONG_EXACT = 32
"""An exact form whose plain text is longer than this many characters is set smaller in a box
of its own that scrolls sideways (the panel's value column holds about 30 characters)."""


def exact_math(value: ExactValue) -> str:
    """An exact quantity as the worker laid it out, with its plain text as aria-label."""
    math = _math(value.mathml, value.text)
    if len(value.text) > LONG_EXACT:
        return f'<span class="long-exact">{math}</span>'
    return math


def number(x: float, scale: float = 0.0) -> str:
    """A float; 0 when it is round-off next to the problem's ``scale`` of that quantity."""
    return esc(format_float(without_round_off([x], scale)[0]))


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

    def __init__(self, preset: Preset | None) -> None:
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
    value below :data:`~kinematics.decimals.ROUND_OFF` of it is round-off and is shown as 0)."""

    def __init__(self, state: State) -> None:
        # On Python floats: a handful of 3-vectors, at every drag step (numpy's cost per
        # call would be most of it).
        def largest(kind: str) -> float:
            return _largest_norm(state.array(kind))

        pts = state.array("points")
        spread = 0.0
        if pts is not None and len(pts):
            rows = np.asarray(pts, float).tolist()
            n = len(rows)
            mean = tuple(sum(r[k] for r in rows) / n for k in range(3))
            spread = max(vec3.norm(vec3.sub(r, mean)) for r in rows)
            spread = max(spread, max(abs(c) for r in rows for c in r))
        self.length = spread
        self.speed = largest("velocities")
        self.acceleration = largest("accelerations")
        self.moment = largest("moments")
        per_length = (lambda x: x / spread) if spread > 0 else (lambda x: 0.0)
        self.omega = per_length(self.speed)
        self.omega_dot = per_length(self.acceleration)
        self.force = per_length(self.moment)


def _largest_norm(arr: np.ndarray | None) -> float:
    """The largest finite norm of the rows of ``arr`` (0 for none)."""
    best = 0.0
    if arr is not None:
        for row in np.asarray(arr, float).tolist():
            norm = vec3.norm(row)
            if norm > best and math.isfinite(norm):
                best = norm
    return best


def _trace_cell(tf: TraceForm, value: np.ndarray | None, exact: ExactValue | None, unit: str,
                scale: float = 0.0) -> str:
    """The trace-form cell: its value, or why it has none (n ≠ 3, D singular)."""
    if not tf.applicable:
        return esc(tf.reason or "needs exactly 3 points")
    if tf.singular:
        return f'<span class="singular">singular: {esc(tf.reason or "D is singular")}</span>'
    if value is None:
        return "—"
    return vector_html(value, exact, scale) + unit


def _field(form: Mapping[str, ExactValue | None] | None, name: str) -> ExactValue | None:
    """One exact quantity of the screw axis or the wrench (None when there is none)."""
    return None if form is None else form.get(name)


def vector_html(values: np.ndarray | None, exact: ExactValue | None = None,
                scale: float = 0.0) -> str:
    """Exact MathML when available (with the decimals as a note), else the floats."""
    if values is None:
        return "—"
    if exact is None:
        return float_vector(values, scale)
    approx = list(exact.decimals)  # the exact value's decimals, not round-off
    plain = "(" + ", ".join(format_float(x) for x in without_round_off(approx)) + ")"
    if exact.text == plain:
        return exact_math(exact)  # integers: the decimals would say the same
    return exact_math(exact) + f' <span class="approx">≈ {float_vector(approx)}</span>'


def scalar_html(value: float | None, exact: ExactValue | None = None,
                scale: float = 0.0) -> str:
    if value is None:
        return "—"
    if exact is None:
        return number(value, scale)
    approx = exact.decimals[0]
    if exact.text == format_float(approx):
        return exact_math(exact)
    return exact_math(exact) + f' <span class="approx">≈ {number(approx)}</span>'


def compatibility_html(comp: Compatibility | None, what: str, symbol: str) -> str:
    """Verdict, the failing conditions in plain words, the residual."""
    if comp is None:
        return ""
    floor = (f"; the data's round-off allows {_residual(comp.round_off_floor)}"
             if comp.round_off_floor > comp.tolerance else "")
    res = (f' <span class="residual">residual {_residual(comp.residual)} '
           f'(tolerance {esc(f"{comp.tolerance:g}")}{floor})</span>')
    if comp.compatible:
        return _verdict(True, f"{what} compatible", f" — {symbol} = O holds.{res}")
    items = "".join(f"<li>{esc(m)}</li>" for m in comp.messages)
    detail = f" — {symbol} ≠ O.{res}"
    if items:
        detail += f'<ul class="pairs">{items}</ul>'
    return _verdict(False, f"{what} incompatible", detail)


def motion_blocks(a: Analysis, state: State, units: Units, exact: ExactForms | None,
                  exact_pending: bool) -> list[Block]:
    """The results for point velocities (and accelerations), as named blocks."""
    mag = Magnitudes(state)
    out: list[Block] = [("velocity", compatibility_html(a.velocity, "Velocities", "PᵀṖ + ṖᵀP"))]
    # The flags below say in words what the analysis warns about; those warnings are not
    # repeated under "Notes". The velocities' verdict gives their residual and tolerance, and
    # the headings' badge says ω is the best rigid fit: the note saying both is not repeated
    # either (its residual changed at every drag step, and the whole list was sent again).
    flagged: set[NoteCode] = {NoteCode.VELOCITY_INCOMPATIBLE}

    def warning_about(*codes: NoteCode) -> str | None:
        note = a.note(*codes)
        if note is None:
            return None
        flagged.add(note.code)
        return note.text

    if a.collinear:
        said = warning_about(NoteCode.COLLINEAR, NoteCode.COINCIDENT)
        out.append(("collinear", _warn("<b>ω not determined:</b> " + esc(
            said or "the points are collinear: J is singular, ω is not determined."))))
    tf = a.trace_form
    if tf.applicable and tf.singular and not a.collinear:
        flagged.add(NoteCode.TRACE_SINGULAR)
        out.append(("trace_singular", _warn(
            f"<b>Trace form singular:</b> {esc(tf.reason or 'D is singular')}")))
    if a.omega_zero:
        said = warning_about(NoteCode.TRANSLATION, NoteCode.AT_REST, NoteCode.FIT_TRANSLATION)
        out.append(("omega_zero", _warn("<b>ω = 0:</b> " + esc(
            said or "a pure translation (or rest): there is no screw axis."))))

    fit = bool(a.omega_is_fit)
    # The robust form's exact value is exact whatever the data (a least-squares fit when
    # they are incompatible); the trace form agrees with it only for compatible data.
    ex_omega = exact.omega if exact is not None else None
    ex_omega_trace = None if fit else ex_omega
    rows: list[str] = []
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
        ex_wd = exact.omega_dot if exact is not None else None
        acc_ok = a.acceleration is not None and a.acceleration.compatible and not fit
        ex_wd_trace = ex_wd if acc_ok else None
        wd_unit = _unit(units.omega_dot)
        # Incompatible accelerations: ω̇ is their best rigid fit, said here (the verdict
        # gives the residual), so the note saying both is not repeated under Notes.
        acc_fit = (a.acceleration is not None and not a.acceleration.compatible
                   and a.omega_dot is not None)
        if acc_fit:
            flagged.add(NoteCode.ACCELERATION_INCOMPATIBLE)
        rows.append(_row("ω̇, robust form" + (' <span class="fit-badge">best rigid fit</span>'
                                              if acc_fit else "")
                         + "<br><small>ω̇ = 2J⁻¹vect(P̈Pᵀ − Ω²R) (8.33)</small>",
                         (vector_html(a.omega_dot, ex_wd, mag.omega_dot) + wd_unit)
                         if a.omega_dot is not None else "not determined"))
        rows.append(_row("ω̇, trace form<br><small>Dω̇ = vect(W) (8.27)</small>",
                         _trace_cell(tf, tf.omega_dot, ex_wd_trace, wd_unit, mag.omega_dot)))
    fit_badge = (' <span class="fit-badge">best rigid fit (least squares)</span>' if fit
                 else "")
    waiting = exact_pending and exact is None
    out.append(("omega", f'<h4>Angular velocity{fit_badge}{_updating(waiting)}</h4>'
                         f'<table class="results">{"".join(rows)}</table>'))

    axis = a.screw_axis
    if axis is not None:
        screw = exact.screw if exact is not None else None
        rows = [
            _row("direction e = ω/‖ω‖", vector_html(axis.direction,
                                                      _field(screw, "direction"))),
            _row("point P₀′ nearest O", vector_html(axis.point, _field(screw, "point"),
                                                    mag.length)
                 + _unit(units.length)),
            _row("pitch p = ω·ċ/‖ω‖²", scalar_html(axis.pitch, _field(screw, "pitch"),
                                                    mag.length)
                 + _unit(units.length)),
            _row("speed on the axis |p|‖ω‖", scalar_html(axis.min_speed,
                                                      _field(screw, "min_speed"),
                                                      mag.speed)
                 + _unit(units.velocity)),
            _row("velocity of the axis points pω",
                 vector_html(axis.axis_velocity, _field(screw, "axis_velocity"),
                             mag.speed)
                 + _unit(units.velocity)),
        ]
        screw_waiting = exact_pending and (exact is None or exact.screw is None)
        out.append(("screw", f'<h4>Instantaneous screw axis{fit_badge}'
                             f'{_updating(screw_waiting)}</h4>'
                             f'<table class="results">{"".join(rows)}</table>'))
        out.append(("min_speed", min_speed_html(a.min_speed_set, units, mag.length,
                                                state.labels, exact, mag.speed,
                                                screw_waiting, fit=fit)))

    out.append(("acceleration", compatibility_html(a.acceleration, "Accelerations",
                                                   "P̈ᵀP + 2ṖᵀṖ + PᵀP̈")))
    out.append(("spherical", compatibility_html(a.spherical, "Fixed-point (spherical) motion",
                                                "QᵀQ̇ + Q̇ᵀQ")))
    out.append(("notes", _notes_html([w for w in a.warnings if w.code not in flagged])))
    out.append(("pending", _exact_note(exact, exact_pending)))
    out.append(("conditions", conditions_html(a.velocity)))
    return [block for block in out if block[1]]


_PENDING = ('<p class="pending" role="status"><b>Updating…</b> computing the exact forms '
            "(the decimals shown are up to date)</p>")


def _updating(pending: bool) -> str:
    """Beside a heading whose exact forms are still on their way: a word, not a colour."""
    return ' <span class="updating" role="status">Updating…</span>' if pending else ""
_GAVE_UP = ('<p class="pending">no exact forms: they took too long to compute '
            "(the decimals above stand)</p>")


def _exact_note(exact: ExactForms | None, pending: bool) -> str:
    """"computing…" while the exact forms are on their way; a word when they were given up."""
    if pending:
        return _PENDING
    return _GAVE_UP if exact is not None and exact.timed_out else ""


def _notes_html(notes: Sequence[Note]) -> str:
    if not notes:
        return ""
    items = "".join(f"<li>⚠ {esc(w.text)}</li>" for w in notes)
    return f'<h4>Notes</h4><ul class="warnings">{items}</ul>'


def _corner_name(corner: np.ndarray, data_point: int | None, labels: Sequence[str],
                 length: float) -> str:
    """A corner of the body: the label of the data point there ("P2"), else its coordinates."""
    if data_point is not None and 0 <= data_point < len(labels):
        return esc(labels[data_point])
    return float_vector(corner, length)


def _slowest_exact(ms: MinSpeedSet, exact: ExactForms | None) -> ExactValue | None:
    """The exact form of the body's slowest speed, when the worker gave one for this element:
    a data point's speed (a vertex there), the least speed on the line of two data points (a
    point inside that edge), the speed on the axis (the axis crosses the body)."""
    if exact is None:
        return None
    el = ms.element
    if el is None:
        return None
    on_axis = ms.distance == 0.0 and el.kind in ("interior", "face")
    if on_axis:
        return _field(exact.screw, "min_speed")
    if exact.speeds is None or any(i is None for i in el.data_points):
        return None
    idx = tuple(sorted(i for i in el.data_points if i is not None))
    if el.kind == "vertex" and len(idx) == 1:
        return exact.speeds.get(idx)
    if el.kind == "edge" and len(idx) == 2 and ms.kind == "point":
        return exact.speeds.get(idx)
    return None


def min_speed_html(ms: MinSpeedSet | None, units: Units, length: float = 0.0,
                   labels: Sequence[str] = (), exact: ExactForms | None = None,
                   speed_scale: float = 0.0, pending: bool = False, fit: bool = False) -> str:
    """Which points of the body are slowest, which element of the body they are (worded from
    the typed :class:`~kinematics.bodyset.BodyElement`) and the body's minimum speed, exact
    when the worker gave it; ``fit``: of the best rigid fit (badged as ω and the ISA are)."""
    if ms is None:
        return ""
    pts = np.asarray(ms.points, float)
    unit = _unit(units.length)
    el = ms.element
    kind = el.kind if el is not None else ""
    corners = [] if el is None else [
        _corner_name(c, el.data_points[i] if i < len(el.data_points) else None, labels, length)
        for i, c in enumerate(np.asarray(el.corners, float))]
    at = f", at distance {number(ms.distance, length)}{unit} from the ISA"
    span = f"from {float_vector(pts[0], length)} to {float_vector(pts[-1], length)}{unit}"
    if ms.kind == "segment_on_axis":
        text = f"the piece of the ISA inside the body, {span}"
    elif ms.kind == "segment_near_axis":
        if kind == "edge" and len(corners) == 2:
            text = f"the edge {corners[0]}–{corners[1]}, parallel to the ISA, {span}{at}"
        else:
            text = f"a segment of a face, parallel to the ISA, {span}{at}"
    elif kind == "vertex" and corners:
        where = (f" {float_vector(pts[0], length)}{unit}"
                 if el is not None and el.data_points and el.data_points[0] is not None else "")
        text = f"the vertex {corners[0]}{where}{at}"
    elif kind == "edge" and len(corners) == 2:
        text = (f"the point {float_vector(pts[0], length)}{unit} of the edge "
                f"{corners[0]}–{corners[1]}{at}")
    elif kind == "face" and ms.distance == 0.0:
        text = f"the point {float_vector(pts[0], length)}{unit} where the ISA crosses the plate"
    elif kind == "face":
        text = f"the point {float_vector(pts[0], length)}{unit} inside a face{at}"
    elif kind == "surface":
        text = f"the point {float_vector(pts[0], length)}{unit} of the surface nearest the ISA{at}"
    else:
        text = f"the single body point {float_vector(pts[0], length)}{unit}{at}"
    speed = ""
    if ms.speed is not None:
        value = scalar_html(ms.speed, _slowest_exact(ms, exact), speed_scale)
        speed = (f'<br><b>Minimum speed of the body:</b> {value}{_unit(units.velocity)}'
                 f'{_updating(pending)}')
    badge = ' <span class="fit-badge">best rigid fit</span>' if fit else ""
    return f'<p class="minset"><b>Points of minimum speed:</b>{badge} {text}{speed}</p>'


def conditions_html(comp: Compatibility | None) -> str:
    """The matrix of the compatibility conditions (shown under :data:`FOLDED_BLOCKS`'s
    title)."""
    if comp is None:
        return ""
    m = np.asarray(comp.conditions, float)
    if m.ndim != 2 or m.shape[0] > 6:
        return ""
    return f'<div class="conditions">{float_matrix(m, 1.0)}</div>'  # dimensionless (scaled)


def wrench_blocks(w: WrenchAnalysis, state: State, units: Units, exact: ExactForms | None,
                  exact_pending: bool) -> list[Block]:
    """The results for moments (force and line of action), as named blocks."""
    mag = Magnitudes(state)
    fit = not w.compatible
    ex = None if fit or exact is None else exact.wrench
    fit_badge = (' <span class="fit-badge">best fit (least squares)</span>' if fit else "")
    rows = [
        _row("force f, robust form<br><small>½Jf = −vect(MPᵀ)</small>",
             (vector_html(w.force, _field(ex, "force"), mag.force) + _unit(units.force))
             if w.force is not None else "not determined (collinear points)"),
        _row("force f, trace form<br><small>Df = −vect(M) (Exr 8.10)</small>",
             _trace_cell(w.force_trace, w.force_trace.omega, _field(ex, "force"),
                         _unit(units.force), mag.force)),
    ]
    if w.line_point is not None:
        rows.append(_row("line of action: point nearest O",
                         vector_html(w.line_point, _field(ex, "line_point"), mag.length)
                         + _unit(units.length)))
        rows.append(_row("line of action: direction",
                         vector_html(w.line_direction, _field(ex, "line_direction"))))
    if w.min_moment is not None:
        rows.append(_row("minimum moment (on the line)",
                         vector_html(w.min_moment, _field(ex, "min_moment"), mag.moment)
                         + _unit(units.moment)))
    out: list[Block] = [
        ("moments", compatibility_html(w.compatibility, "Moments", "MᵀP + PᵀM")),
        ("wrench", f'<h4>Wrench{fit_badge}{_updating(exact_pending and exact is None)}</h4>'
                   f'<table class="results">{"".join(rows)}</table>'),
        ("notes", _notes_html(w.warnings)),
        ("pending", _exact_note(exact, exact_pending)),
    ]
    return [block for block in out if block[1]]


BLOCK_KEYS = ("velocity", "moments", "error", "collinear", "trace_singular", "omega_zero",
              "omega", "wrench", "screw", "min_speed", "acceleration", "spherical", "notes",
              "pending", "conditions")
"""Every key :func:`results_blocks` may give, in the order the blocks are shown."""
FOLDED_BLOCKS = {"conditions": "PᵀṖ + ṖᵀP, scaled (every entry must vanish)"}
"""Blocks shown folded under a title, in a panel folder of their own: the browser keeps a
folder open while its content changes (an HTML ``<details>`` whose page is replaced at every
update closes again)."""


def results_blocks(results: Results, units: Units, exact: ExactForms | None = None,
                   exact_pending: bool = False) -> list[Block]:
    """The results as named blocks, in the order shown (pure: testable without a browser)."""
    if results.wrench is not None:
        return wrench_blocks(results.wrench, results.state, units, exact, exact_pending)
    if results.analysis is not None:
        return motion_blocks(results.analysis, results.state, units, exact, exact_pending)
    return [("error", _warn("<b>Cannot analyse these data:</b> "
                            + esc(results.error or "no result")))]


def results_html(results: Results, units: Units, exact: ExactForms | None = None,
                 exact_pending: bool = False) -> str:
    """The whole results block: :func:`results_blocks` joined."""
    body = "".join(text for _, text in results_blocks(results, units, exact, exact_pending))
    return f'<div class="k8-results">{body}</div>'


def about_html(preset: Preset, solutions: bool = True, questions: bool = True) -> str:
    """Title, summary and questions of a preset (all of it escaped: it comes from a file);
    without ``solutions`` (Solve mode) the worked solutions are left out, without
    ``questions`` the list of questions (Solve mode asks them part by part)."""
    parts = "".join(
        f'<li><b>({esc(p.label)})</b> {esc(p.question)}'
        + (f'<details class="solution"><summary>Worked solution</summary>'
           f'<p>{esc(p.explanation.strip())}</p></details>'
           if solutions and getattr(p, "explanation", None) else "")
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
    return (f'<div class="k8-about"><h3 class="title">{esc(preset_heading(preset))}</h3>'
            f'<p class="summary">{esc(preset.summary.strip())}</p>'
            + (f'<ol class="parts">{parts}</ol>' if questions else "")
            + f"{unit_note}{recon}</div>")


EXCERPT = 60
"""At most this many characters of a refused entry are quoted in its message (around the
character at fault): a 5 000-character paste is not echoed whole at every update."""


def _excerpt(length: int, pos: int) -> tuple[int, int]:
    """The [start, end) of at most :data:`EXCERPT` characters of a text of ``length``
    around ``pos``."""
    if length <= EXCERPT:
        return 0, length
    start = min(max(0, pos - EXCERPT // 2), length - EXCERPT)
    return start, start + EXCERPT


def errors_html(errors: Mapping[FieldKey, ExpressionError], labels: Sequence[str]) -> str:
    """One line per bad entry: which field, what is wrong, pointing at the character.

    ``labels`` are the points' names (``state.labels``)."""
    if not errors:
        return ""
    lines = []
    for (kind, i), err in sorted(errors.items()):
        name = field_label(kind, labels[i])
        text = err.text
        if err.position is not None and 0 <= err.position <= len(text):
            pos = err.position
            start, end = _excerpt(len(text), pos)
            bad = esc(text[pos]) if pos < len(text) else "&nbsp;"
            shown = ("…" * (start > 0) + esc(text[start:pos])
                     + f'<mark class="bad-char">{bad}</mark>' + esc(text[pos + 1:end])
                     + "…" * (end < len(text)))
            where = f" at character {pos + 1}"
        else:
            _, end = _excerpt(len(text), 0)
            shown = esc(text[:end]) + "…" * (end < len(text))
            where = ""
        lines.append(f'<div class="field-error" role="alert">⚠ <b>{esc(name)}</b>: '
                     f'{esc(err.reason)}{where}: <code>{shown}</code> — the last good value '
                     f"is still used.</div>")
    return "".join(lines)

