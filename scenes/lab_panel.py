"""The panel's folders for the forward problem, the points and the noise study.

* "Forward problem (set the motion)": a checkbox that makes the motion, not the data, set the
  velocities; the motion given by ω and one point's velocity, or by a screw axis (direction,
  a point, pitch) and the angular speed; each field typed as the data fields are.
* "Points (add, remove)": a typed point, a checkbox to add points by clicking the body, the
  point to remove.
* "Noise (least squares)": the noise level (a percentage of the rms speed), the seed, and the
  outcome of 10⁴ noisy trials: words and a histogram (viser's uPlot).

GUI handles only: the student's actions go out through :class:`LabCallbacks` (viser's event
loop, the student's own actions only); what the folders show comes in as plain values and
HTML written elsewhere (:mod:`scenes.lab`).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import viser.uplot as uplot

from scenes import fastprops
from scenes.panel import set_value

if TYPE_CHECKING:
    import viser

TWIST, SCREW = "ω and one point's velocity", "screw axis and angular speed"
MOTION_KINDS = {TWIST: "twist", SCREW: "screw"}
FORWARD_FIELDS: dict[str, tuple[str, str, str]] = {
    # name: (kind of motion, label, hint)
    "omega": ("twist", "ω", "The angular velocity: x, y, z"),
    "point": ("twist", "point a", "A body point: x, y, z"),
    "velocity": ("twist", "ȧ (velocity of a)", "The velocity of a: x, y, z"),
    "direction": ("screw", "axis direction e", "Along the screw axis: x, y, z (any length)"),
    "axis_point": ("screw", "axis point b", "A point of the axis: x, y, z"),
    "pitch": ("screw", "pitch h", "A length: the axis points move with h ω"),
    "speed": ("screw", "angular speed ‖ω‖", "ω = speed · e/‖e‖ (a negative speed turns back)"),
}
FORWARD_HELP = ('<p class="k8-help">The forward problem: give the motion, and the velocity of '
                "every point follows, ṗ = ȧ + ω × (p − a) (3.49). While this is ticked the "
                "velocities are not data: drag or add points to see the field there. Untick "
                "it to solve the inverse problem with these velocities as data.</p>")
POINTS_HELP = ('<p class="k8-help">From 3 to 12 points. A new point gets the velocity of the '
               "motion on screen there (the best rigid fit when the data are not rigid).</p>")
NOISE_HELP = ('<p class="k8-help">Measurement noise: Gaussian noise of this size (a fraction of '
              "the rms speed, per coordinate) is added to the velocities, ω is estimated by "
              "least squares (8.20) in 10 000 trials (the same seed gives the same trials).</p>")
MAX_NOISE_PERCENT = 20.0


@dataclass(frozen=True)
class LabCallbacks:
    forward: Callable[[bool], object]
    """The forward checkbox."""
    motion_kind: Callable[[str], object]
    """"twist" or "screw"."""
    motion_field: Callable[[str, str], object]
    """(a name of :data:`FORWARD_FIELDS`, the field's text)."""
    add_point: Callable[[str], object]
    """The typed point's text (the Add button)."""
    arm_click: Callable[[bool], object]
    remove_point: Callable[[int], object]
    noise: Callable[[float], object]
    """The noise level, percent of the rms speed."""
    seed: Callable[[int], object]


def _from_user(event: Any) -> bool:
    return getattr(event, "client", None) is not None


class _Html:
    """An HTML element that is sent only when its text changes."""

    def __init__(self, gui: viser.GuiApi, within: Any) -> None:
        self.element = fastprops.LazyHtml(gui, within)

    @property
    def html(self) -> str:
        return self.element.content

    def show(self, html: str) -> None:
        self.element.content = html


class LabPanel:
    """The three folders of one client's panel."""

    def __init__(self, gui: viser.GuiApi, callbacks: LabCallbacks, *,
                 orders: tuple[float, float, float] | None = None) -> None:
        self.gui = gui
        self.callbacks = callbacks
        o_fwd, o_pts, o_noise = orders if orders is not None else (None, None, None)
        # ---- the forward problem
        self.forward_folder = gui.add_folder("Forward problem (set the motion)",
                                             expand_by_default=False, order=o_fwd)
        with self.forward_folder:
            self.forward_help = gui.add_html(FORWARD_HELP)
            self.forward = gui.add_checkbox("The motion sets the velocities",
                                            initial_value=False)
            self.forward.on_update(self._on_forward)
            self.motion_kind = gui.add_dropdown("Motion given by", options=tuple(MOTION_KINDS),
                                                initial_value=TWIST)
            self.motion_kind.on_update(self._on_kind)
            self.motion_fields: dict[str, viser.GuiTextHandle] = {}
            for name, (_, label, hint) in FORWARD_FIELDS.items():
                handle = gui.add_text(label, initial_value="", hint=hint)
                handle.on_update(self._on_field(name))
                self.motion_fields[name] = handle
            self.forward_status = _Html(gui, self.forward_folder)
        self._field_text: dict[str, str] = {k: "" for k in FORWARD_FIELDS}
        self._field_marked: dict[str, bool] = {}
        self._seen: dict[str, str] = {}
        """The session's text of each field when last shown: a field is written only when
        that changes (never to take back what a student typed and the session dropped)."""
        self._typed: dict[str, deque[str]] = {}
        """The student's latest edits of each field since the panel last wrote it: a frame
        made from one of them is shown without writing it back (the browser shows a newer
        edit, or that one: as :class:`scenes.panel.Panel` does for the data fields)."""
        # ---- the points
        self.points_folder = gui.add_folder("Points (add, remove)", expand_by_default=False,
                                            order=o_pts)
        with self.points_folder:
            self.points_help = gui.add_html(POINTS_HELP)
            self.new_point = gui.add_text("New point", initial_value="",
                                          hint="x, y, z (exact forms work: sqrt(2)/2, …)")
            self.add = gui.add_button("+ Add the point")
            self.add.on_click(self._on_add)
            self.click = gui.add_checkbox("Add points by clicking the body",
                                          initial_value=False,
                                          hint="A click on the body adds the point clicked")
            self.click.on_update(self._on_arm)
            self.remove_choice = gui.add_dropdown("Point to remove", options=("P1",),
                                                  initial_value="P1")
            self.remove = gui.add_button("− Remove the point")
            self.remove.on_click(self._on_remove)
            self.points_status = _Html(gui, self.points_folder)
        self._labels: tuple[str, ...] = ("P1",)
        # ---- the noise study
        self.noise_folder = gui.add_folder("Noise (least squares)", expand_by_default=False,
                                           order=o_noise)
        with self.noise_folder:
            self.noise_help = gui.add_html(NOISE_HELP)
            self.noise = gui.add_slider("Noise (% of rms speed)", min=0.0,
                                        max=MAX_NOISE_PERCENT, step=0.5, initial_value=0.0)
            self.noise.on_update(self._on_noise)
            self.seed = gui.add_number("Seed", initial_value=0, min=0, max=2**31 - 1, step=1,
                                       hint="The random draws: the same seed, the same trials")
            self.seed.on_update(self._on_seed)
            self.noise_status = _Html(gui, self.noise_folder)
            self.plot: viser.GuiUplotHandle | None = None
            self.noise_words = _Html(gui, self.noise_folder)
        self._visible: bool | None = None

    # ---- callbacks (viser's event loop: record and return) ------------------------------

    async def _on_forward(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.forward(bool(self.forward.value))

    async def _on_kind(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.motion_kind(MOTION_KINDS.get(str(self.motion_kind.value), "twist"))

    def _on_field(self, name: str) -> Callable[[Any], Any]:
        async def callback(event: Any) -> None:
            if _from_user(event):
                text = str(event.target.value)
                self._field_text[name] = text  # the browser shows it
                self._typed.setdefault(name, deque(maxlen=16)).append(text)
                self.callbacks.motion_field(name, text)

        return callback

    async def _on_add(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.add_point(str(self.new_point.value))

    async def _on_arm(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.arm_click(bool(self.click.value))

    async def _on_remove(self, event: Any) -> None:
        if _from_user(event):
            label = str(self.remove_choice.value)
            if label in self._labels:
                self.callbacks.remove_point(self._labels.index(label))

    async def _on_noise(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.noise(float(self.noise.value))

    async def _on_seed(self, event: Any) -> None:
        if _from_user(event):
            try:
                self.callbacks.seed(int(self.seed.value))
            except (TypeError, ValueError):
                pass

    # ---- what they show (the session's worker) ------------------------------------------

    def set_visible(self, on: bool) -> None:
        """Shown in Explore for point motions; hidden (and never filled) in Solve mode."""
        if on != self._visible:
            for folder in (self.forward_folder, self.points_folder, self.noise_folder):
                folder.visible = on
            self._visible = on

    def show_forward(self, on: bool, kind: str, texts: dict[str, str],
                     errors: dict[str, str], status: str) -> None:
        """The forward folder: the checkbox, the fields of the motion's kind (their texts as
        the session holds them; a refused field keeps the student's text, marked ⚠)."""
        if bool(self.forward.value) != on:
            set_value(self.forward, on)
        option = TWIST if kind == "twist" else SCREW
        if self.motion_kind.value != option:
            set_value(self.motion_kind, option)
        for name, handle in self.motion_fields.items():
            visible = FORWARD_FIELDS[name][0] == kind
            if handle.visible != visible:
                handle.visible = visible
            marked = name in errors
            if self._field_marked.get(name, False) != marked:
                label = FORWARD_FIELDS[name][1]
                handle.label = f"{label} ⚠" if marked else label
                self._field_marked[name] = marked
            text = texts.get(name, "")
            if text == self._seen.get(name, ""):
                continue  # the session's text is unchanged: the field keeps what was typed
            self._seen[name] = text
            if not marked and text != self._field_text.get(name) and text not in (
                    self._typed.get(name, ())):
                set_value(handle, text)
                self._field_text[name] = text
                self._typed.pop(name, None)
        self.forward_status.show(status)

    def show_points(self, labels: Sequence[str], armed: bool, status: str) -> None:
        labels = tuple(labels)
        if labels != self._labels:
            self.remove_choice.options = labels
            self._labels = labels
            if self.remove_choice.value not in labels:
                set_value(self.remove_choice, labels[-1])
        if bool(self.click.value) != armed:
            set_value(self.click, armed)
        self.points_status.show(status)

    def show_noise(self, status: str, words: str,
                   histogram: tuple[np.ndarray, np.ndarray] | None) -> None:
        """``histogram``: (edges, counts) of the trials' errors ‖ω_k − ω‖; None: no plot."""
        self.noise_status.show(status)
        self.noise_words.show(words)
        if histogram is None:
            if self.plot is not None and self.plot.visible:
                self.plot.visible = False
            return
        data = _step(*histogram)
        if self.plot is None:
            with self.noise_folder:
                self.plot = self.gui.add_uplot(
                    data, (
                        uplot.Series(label="‖δω‖ (error of ω)"),
                        uplot.Series(label="trials", stroke="#0072B2", width=2,
                                     fill="rgba(0, 114, 178, 0.25)"),
                    ),
                    scales={"x": uplot.Scale(time=False)},
                    legend=uplot.Legend(show=True), aspect=1.6,
                    order=self.noise_status.element.order + 0.5)
        else:
            if not self.plot.visible:
                self.plot.visible = True
            self.plot.data = data


def _step(edges: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A histogram as a line uPlot draws: up and along each bar (x ascending, each edge
    twice)."""
    x = np.repeat(np.asarray(edges, float), 2)
    y = np.concatenate([[0.0], np.repeat(np.asarray(counts, float), 2), [0.0]])
    return x, y
