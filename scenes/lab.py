"""The forward problem, adding and removing points, and the noise study, for one session.

:class:`Lab` holds what the student set in the three folders of :mod:`scenes.lab_panel`
(the motion, the noise level and seed, whether a click adds a point) and turns their inputs
into new data: :meth:`Lab.apply` takes a :class:`LabInput` and the data on screen and returns
the new data (a :class:`Change`), or None with the reason in the folder's status; the session
applies the change as it applies a typed value (its worker, latest input wins, a refused one
keeps the last good data on screen). :meth:`Lab.show` fills the folders and the noise cloud
for a frame (the noise study is computed again only when the data, the level or the seed
changed, and only while the level is above 0).

The computations are the core's (:mod:`kinematics.forward`, :mod:`kinematics.noise`,
:mod:`kinematics.picking`, :mod:`kinematics.screw`); typed text is read by the project's
whitelisted grammar without sympy (:func:`scenes.state.read_entry`,
:func:`kinematics.grammar_float.read_text`). No viser here except through the panel and the
view it owns.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from kinematics.decimals import format_float, without_round_off
from kinematics.errors import ExpressionError, KinematicsError
from kinematics.forward import (
    acceleration_field,
    snap_to_rigid,
    twist_from_screw,
    velocity_field,
)
from kinematics.grammar_float import read_text
from kinematics.noise import (
    NoiseStudy,
    NoiseTrials,
    error_histogram,
    noise_trials,
    rule_ratio,
    study_at,
)
from kinematics.picking import first_hit
from kinematics.screw import screw_axis
from scenes.lab_panel import FORWARD_FIELDS, LabCallbacks, LabPanel
from scenes.noise_view import NoiseCloud
from scenes.results_html import esc
from scenes.state import State, VectorEntry, format_vector, read_entry

if TYPE_CHECKING:
    import trimesh
    import viser

    from scenes.drawing import Scales
    from scenes.results_html import Units
    from scenes.state import Results

MIN_POINTS, MAX_POINTS = 3, 12
TRIALS = 10_000
HISTOGRAM_BINS = 40
SCALARS = ("pitch", "speed")


@dataclass(frozen=True)
class LabInput:
    """One action in the lab's folders (see :class:`scenes.lab_panel.LabCallbacks`)."""

    action: str
    """"forward", "kind", "field", "add", "click", "arm", "remove", "noise", "seed"."""
    name: str = ""
    text: str = ""
    value: float = 0.0
    ray: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    epoch: int = 0

    @property
    def key(self) -> tuple[str, ...]:
        """Inputs of one key replace one another while waiting (the latest wins)."""
        return ("lab", self.action, self.name)


@dataclass(frozen=True)
class Change:
    """New data from the lab: ``removed`` is the index of a point taken out (the later ones
    moved up one place)."""

    state: State
    removed: int | None = None


def _text(x: float) -> str:
    return format_float(float(x)).replace("−", "-")


def _clean(v: np.ndarray) -> np.ndarray:
    """Components that are round-off of the vector's largest (a fit's 1e-17 beside 0.6)
    set to 0, so that the field shows what a student would type."""
    top = float(np.max(np.abs(v))) if v.size else 0.0
    return np.where(np.abs(v) <= 1e-12 * top, 0.0, v)


def _nice_ceil(x: float) -> float:
    """The least 1, 2 or 5 times a power of ten ≥ ``x`` (the histogram's range: a round
    number that stays put while the noise grows, so the bars visibly widen)."""
    if not x > 0 or not math.isfinite(x):
        return 1.0
    power = 10.0 ** math.floor(math.log10(x))
    for step in (1.0, 2.0, 5.0, 10.0):
        if step * power >= x * (1 - 1e-12):
            return step * power
    return 10.0 * power


def _vec(v: np.ndarray) -> str:
    """A vector's decimals, its round-off beside the other components shown as 0."""
    return "(" + ", ".join(format_float(x) for x in without_round_off(v)) + ")"


class Lab:
    """One session's forward problem, points and noise study (module docs)."""

    def __init__(self, client: viser.ClientHandle, put: Callable[[LabInput], None], *,
                 orders: tuple[float, float, float] | None = None) -> None:
        self.panel = LabPanel(client.gui, LabCallbacks(
            forward=lambda on: put(LabInput("forward", value=float(on))),
            motion_kind=lambda kind: put(LabInput("kind", text=kind)),
            motion_field=lambda name, text: put(LabInput("field", name=name, text=text)),
            add_point=lambda text: put(LabInput("add", text=text)),
            arm_click=lambda on: put(LabInput("arm", value=float(on))),
            remove_point=lambda index: put(LabInput("remove", value=float(index))),
            noise=lambda percent: put(LabInput("noise", value=percent)),
            seed=lambda seed: put(LabInput("seed", value=float(seed))),
        ), orders=orders)
        self.cloud = NoiseCloud(client.scene)
        self._put = put
        self._taken: tuple[str, ...] = ()
        self.forward_on = False
        self.kind = "twist"
        self.texts: dict[str, str] = {}
        self.values: dict[str, Any] = {}
        """The motion's last good values (vectors and the two scalars)."""
        self.errors: dict[str, str] = {}
        self.armed = False
        self.noise_percent = 0.0
        self.seed = 0
        self.study: NoiseStudy | None = None
        self._study_for: tuple[Any, ...] | None = None
        self._trials: NoiseTrials | None = None
        """The seeded draws for the data (a change of the level alone only rescales them)."""
        self._trials_for: tuple[Any, ...] | None = None
        self._trials_reason = ""
        self._noise_reason = ""
        self._points_message = ""
        self._visible = False

    # ---- per preset ----------------------------------------------------------------------

    def reset(self, visible: bool, taken: tuple[str, ...] = ()) -> None:
        """A preset (or a mode) was loaded: the data are the file's (no forward motion);
        the folders shown in Explore for point motions only (they would answer parts).
        ``taken``: names a new point must not get (the body points the preset marks)."""
        self._taken = taken
        self.forward_on = False
        self.errors.clear()
        self._points_message = ""
        self._study_for = None
        self._visible = visible
        self.panel.set_visible(visible)
        if not visible:
            self.cloud.hide()

    @property
    def visible(self) -> bool:
        """The folders are shown (Explore, a point motion)."""
        return self._visible

    def close(self) -> None:
        """The session ends: let the trials and the data go."""
        self.study = self._trials = None
        self._study_for = self._trials_for = None

    def clicked(self, origin: np.ndarray, direction: np.ndarray) -> None:
        """A click on the body (viser's event loop): recorded, applied by the worker."""
        if self.armed:
            self._put(LabInput("click", ray=(tuple(map(float, origin)),
                                             tuple(map(float, direction)))))

    # ---- inputs (the session's worker) ---------------------------------------------------

    def apply(self, item: LabInput, state: State, results: Results | None,
              mesh: trimesh.Trimesh | None) -> Change | None:
        """The new data ``item`` makes of ``state``, or None (nothing changed, or refused:
        the reason is in the folder's status)."""
        action = item.action
        if action == "noise":
            if math.isfinite(item.value):
                self.noise_percent = min(max(float(item.value), 0.0), 100.0)
            return None
        if action == "seed":
            if math.isfinite(item.value) and item.value >= 0:
                self.seed = int(item.value)
            return None
        if action == "arm":
            self.armed = bool(item.value)
            return None
        if action == "forward":
            return self._set_forward(bool(item.value), state)
        if action == "kind":
            if item.text in ("twist", "screw") and item.text != self.kind:
                self._convert(item.text)
            return self._drive_change(state)
        if action == "field":
            if item.name in FORWARD_FIELDS and self._read_field(item.name, item.text):
                return self._drive_change(state)
            return None
        if action == "add":
            try:
                entry = read_entry(item.text, "new point")
            except ExpressionError as exc:
                self._points_message = f"⚠ Cannot add the point: {exc}"
                return None
            return self._add(state, entry)
        if action == "click":
            if mesh is None or item.ray is None:
                self._points_message = "⚠ There is no body to click on."
                return None
            try:
                hit = first_hit(mesh.vertices, mesh.faces, item.ray[0], item.ray[1])
            except KinematicsError as exc:
                self._points_message = f"⚠ Cannot read the click: {exc}"
                return None
            if hit is None:
                self._points_message = "⚠ The click missed the body: no point added."
                return None
            return self._add(state, VectorEntry(format_vector(hit), hit, None))
        if action == "remove":
            index = int(item.value)
            if not 0 <= index < state.n:
                return None
            if state.n <= MIN_POINTS:
                self._points_message = (f"⚠ Cannot remove {state.labels[index]}: ω needs at "
                                        f"least {MIN_POINTS} points.")
                return None
            self._points_message = f"✔ Removed {state.labels[index]}."
            return Change(state.without_point(index), removed=index)
        return None

    def drive(self, state: State) -> State:
        """``state`` with the velocities the forward motion gives its points (itself when
        off, or when they are those already)."""
        twist = self.twist() if self.forward_on else None
        if twist is None:
            return state
        field = velocity_field(*twist, state.points())
        current = state.array("velocities")
        if current is not None and np.array_equal(current, field):
            return state
        return state.with_values("velocities", field)

    def twist(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(ω, a, ȧ) of the motion set (None before it was set)."""
        v = self.values
        try:
            if self.kind == "twist":
                return v["omega"], v["point"], v["velocity"]
            t = twist_from_screw(v["direction"], v["axis_point"], v["pitch"], v["speed"])
            return t.omega, t.point, t.velocity
        except (KeyError, KinematicsError):
            return None

    def _drive_change(self, state: State) -> Change | None:
        new = self.drive(state)
        return None if new is state else Change(new)

    def _set_forward(self, on: bool, state: State) -> Change | None:
        if on == self.forward_on:
            return None
        if not on:
            self.forward_on = False
            self.errors.clear()
            return None  # the velocities stay: they are the data now
        try:  # start from the motion on screen (its best rigid fit)
            fit = snap_to_rigid(state.points(), state.array("velocities"))
        except KinematicsError as exc:
            self.errors = {"omega": f"no motion to start from ({exc})"}
            return None
        self._set_twist(fit.omega, state.points()[0], fit.velocities[0])
        self.kind_twist_to_screw()
        self.errors.clear()
        self.forward_on = True
        return Change(self.drive(state))

    def _set_twist(self, omega: np.ndarray, point: np.ndarray, velocity: np.ndarray) -> None:
        for name, value in (("omega", omega), ("point", point), ("velocity", velocity)):
            self.values[name] = _clean(np.array(value, dtype=float))
            self.texts[name] = format_vector(self.values[name])

    def kind_twist_to_screw(self) -> None:
        """The screw fields from the twist fields (the same motion)."""
        w, a, v = self.values["omega"], self.values["point"], self.values["velocity"]
        speed = float(np.linalg.norm(w))
        if speed > 0:
            axis = screw_axis(w, a, v)
            direction, point, pitch = axis.direction, axis.point, axis.pitch
            if abs(pitch) * speed <= 1e-12 * float(np.linalg.norm(v)):
                pitch = 0.0  # round-off of a motion without slide
        else:  # no axis: keep the one shown, turning at speed 0
            direction = self.values.get("direction", np.array([0.0, 0.0, 1.0]))
            point = self.values.get("axis_point", np.zeros(3))
            pitch = 0.0
        self.values.update(direction=_clean(np.array(direction, float)),
                           axis_point=_clean(np.array(point, float)),
                           pitch=float(pitch), speed=speed)
        self.texts.update(direction=format_vector(self.values["direction"]),
                          axis_point=format_vector(self.values["axis_point"]),
                          pitch=_text(pitch), speed=_text(speed))

    def _convert(self, kind: str) -> None:
        """Switch the way the motion is given, keeping the motion."""
        twist = self.twist()
        self.kind = kind
        self.errors.clear()
        if twist is None:
            return
        if kind == "screw":
            self._set_twist(*twist)
            self.kind_twist_to_screw()
        else:
            self._set_twist(*twist)

    def _read_field(self, name: str, text: str) -> bool:
        """A typed field of the motion: True if it was taken (a refused one keeps the last
        good value and says why)."""
        label = FORWARD_FIELDS[name][1]
        self.texts[name] = text
        try:
            if name in SCALARS:
                value: Any = read_text(text, label)[0]
            else:
                value = read_entry(text, label).values
        except ExpressionError as exc:
            # The message without the field's name: the status line puts it in front.
            message = str(exc)
            self.errors[name] = message.removeprefix(f"{exc.where}: ") if exc.where else message
            return False
        old = self.values.get(name)
        self.values[name] = value
        if self.kind == "screw" and self.twist() is None:  # a zero direction
            self.values[name] = old
            self.errors[name] = "expected a nonzero direction for the screw axis"
            return False
        self.errors.pop(name, None)
        return self.forward_on

    def _add(self, state: State, entry: VectorEntry) -> Change | None:
        if state.n >= MAX_POINTS:
            self._points_message = f"⚠ Cannot add a point: at most {MAX_POINTS} points."
            return None
        p = entry.values
        entries: dict[str, VectorEntry] = {"points": entry}
        accs = state.array("accelerations")
        try:
            fit = snap_to_rigid(state.points(), state.array("velocities"), accs)
        except KinematicsError as exc:
            self._points_message = f"⚠ Cannot add a point: {exc}"
            return None
        twist = self.twist() if self.forward_on else None
        if twist is not None:
            v = velocity_field(*twist, p[None])[0]
        else:
            v = velocity_field(fit.omega, fit.centroid, fit.centroid_velocity, p[None])[0]
        entries["velocities"] = VectorEntry(format_vector(v), v, None)
        if accs is not None:
            assert fit.omega_dot is not None and fit.centroid_acceleration is not None
            acc = acceleration_field(fit.omega, fit.omega_dot, fit.centroid,
                                     fit.centroid_velocity, fit.centroid_acceleration,
                                     p[None])[0]
            entries["accelerations"] = VectorEntry(format_vector(acc), acc, None)
        label = state.new_label(self._taken)
        self._points_message = f"✔ Added {label} at {_vec(p)}."
        return Change(state.with_point(label, entries))

    # ---- what the folders and the cloud show (the session's worker, in a render) -----------

    def show(self, state: State, results: Results, scales: Scales | None,
             units: Units) -> None:
        if not self._visible:
            return
        self._show_forward(units)
        self.panel.show_points(state.labels, self.armed, self._points_html(state))
        self._show_noise(state, results, scales, units)

    def _show_forward(self, units: Units) -> None:
        status = ""
        if self.errors:
            status = "".join(
                f'<p class="k8-motion-bad">⚠ {esc(FORWARD_FIELDS.get(k, ("", k))[1])}: '
                f"{esc(e)} (the last good motion stays)</p>" for k, e in self.errors.items())
        twist = self.twist()
        if self.forward_on and twist is not None:
            w = _vec(twist[0])
            u = f" {units.omega}" if units.omega else ""
            status += (f'<p class="k8-help">✔ The velocities are those of this motion: ω = '
                       f"{esc(w)}{esc(u)}. The results below are the inverse problem solved "
                       "from them (the same ω).</p>")
        self.panel.show_forward(self.forward_on, self.kind, self.texts, self.errors, status)

    def _points_html(self, state: State) -> str:
        html = (f'<p class="k8-help">{state.n} points: {esc(", ".join(state.labels))} '
                f"({MIN_POINTS} … {MAX_POINTS}).</p>")
        if self._points_message:
            cls = "k8-motion-bad" if self._points_message.startswith("⚠") else "k8-help"
            html += f'<p class="{cls}">{esc(self._points_message)}</p>'
        return html

    def _show_noise(self, state: State, results: Results, scales: Scales | None,
                    units: Units) -> None:
        if self.noise_percent <= 0.0:
            self.study, self._study_for = None, None
            self.cloud.hide()
            self.panel.show_noise('<p class="k8-help">Move the slider to add noise.</p>', "",
                                  None)
            return
        key = (state, self.noise_percent, self.seed)  # states are never changed in place
        if key != self._study_for:
            self._study_for, self.study, self._noise_reason = key, None, ""
            try:
                if self._trials_for != key[::2]:  # new data or seed: new draws
                    self._trials_for, self._trials = key[::2], None
                    self._trials = noise_trials(state.points(), state.array("velocities"),
                                                trials=TRIALS, seed=self.seed)
                if self._trials is not None:  # else the data's error is said below
                    self.study = study_at(self._trials, self.noise_percent / 100.0)
                else:
                    self._noise_reason = self._trials_reason
            except KinematicsError as exc:
                self._noise_reason = self._trials_reason = f"No noise study for these data: {exc}."
        study = self.study
        a = results.analysis
        if study is None or a is None or scales is None:
            self.cloud.hide()
            self.panel.show_noise(f'<p class="k8-motion-bad">⚠ {esc(self._noise_reason)}</p>'
                                  if self._noise_reason else "", "", None)
            return
        self.cloud.show(a.centroid + scales.angular * study.omega,
                        scales.angular * (study.estimates - study.omega), scales.size)
        self.panel.show_noise(self._noise_status(study, state, units),
                              self._noise_words(study, state.n, units),
                              error_histogram(study, HISTOGRAM_BINS,
                                              _nice_ceil(3.0 * study.predicted_rms_error)))

    def _noise_status(self, study: NoiseStudy, state: State, units: Units) -> str:
        uw = f" {units.omega}" if units.omega else ""
        return (f'<p class="k8-help">σ = {esc(format_float(study.sigma))}'
                f"{esc(' ' + units.velocity if units.velocity else '')} per coordinate "
                f"({esc(format_float(self.noise_percent))} % of the rms speed), seed "
                f"{self.seed}.<br>ω without noise: {esc(_vec(study.omega))}{esc(uw)}<br>"
                f"ω from one noisy measurement (least squares): "
                f"{esc(_vec(study.estimates[0]))}<br>mean of {study.trials:,} trials: "
                f"{esc(_vec(study.mean))}</p>")

    def _noise_words(self, study: NoiseStudy, n: int, units: Units) -> str:
        uw = f" {units.omega}" if units.omega else ""
        ul = f" {units.length}" if units.length else ""
        ratio = rule_ratio(study)
        return (f'<p class="k8-help">Purple dots: the tips of the {study.trials:,} estimated '
                f"ω (2,000 drawn). rms error of ω: <b>{esc(format_float(study.rms_error))}"
                f"{esc(uw)}</b>; predicted σ√tr J⁻¹ = "
                f"{esc(format_float(study.predicted_rms_error))}.<br>Rule of thumb: error ≈ "
                f"(3/√2)·σ/(ρ√n) = {esc(format_float(study.rule_of_thumb))} with n = {n} "
                f"points spread ρ = {esc(format_float(study.spread))}{esc(ul)} (rms distance "
                f"from the centroid): measured / rule = <b>{esc(format_float(ratio))}</b>. "
                "Twice the noise, twice the error; four times the points or twice the "
                "spread, half the error: the ratio stays (1 for points spread alike in every "
                "direction, more the flatter they lie).</p>")
