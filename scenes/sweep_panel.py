"""The panel's "Frame rotation (Exercise 8.12)" folder: turn the reference frame about an
axis, and watch D's conditioning and J's eigenvalues against the angle.

A plot (viser's uPlot) of 1/cond(D) and J's eigenvalues (divided by the largest) over
0–360°, the current angle marked on it; the singular angles marked on the slider and listed
in words; at the current angle, ω by both forms in the turned frame (the trace form failing
where D is singular). GUI handles only: the student's actions go out through
:class:`SweepCallbacks`, what it shows comes in as a :class:`kinematics.sweep.FrameSweep`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import viser.uplot as uplot

from kinematics.decimals import format_float
from kinematics.sweep import FrameSweep, SingularKind
from scenes import fastprops
from scenes.results_html import esc

if TYPE_CHECKING:
    import viser

AXES: dict[str, tuple[float, float, float]] = {
    "x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
    "(1, 1, 1)": (1.0, 1.0, 1.0), "(1, 2, 3)": (1.0, 2.0, 3.0)}
"""The axes the frame can turn about (the dropdown's choices)."""
GRID_DEGREES = np.linspace(0.0, 360.0, 361)
KIND_WORDS = {SingularKind.TRACE_ZERO: "tr P = 0",
              SingularKind.TRACE_SQUARES: "tr P² = tr² P"}
INTRO_HTML = ('<p class="k8-help">Turn the reference frame about an axis: the data are the '
              "same motion in other coordinates. D = ½[tr P 1 − P] (8.10) changes with the "
              "frame and is singular where tr P = 0 or tr P² = tr² P (marked on the slider); "
              "J = tr R 1 − R (8.19) only turns with it: its eigenvalues stay put.</p>")


@dataclass(frozen=True)
class SweepCallbacks:
    axis: Callable[[str], object]
    angle: Callable[[float], object]
    """Degrees."""


def _from_user(event: Any) -> bool:
    return getattr(event, "client", None) is not None


def _vector(v: np.ndarray) -> str:
    return "(" + ", ".join(format_float(float(x)) for x in v) + ")"


class SweepPanel:
    """The frame-rotation folder of one client's panel."""

    def __init__(self, gui: viser.GuiApi, callbacks: SweepCallbacks, *,
                 order: float | None = None) -> None:
        self.callbacks = callbacks
        self.gui = gui
        self.folder = gui.add_folder("Frame rotation (Exercise 8.12)", expand_by_default=False,
                                     order=order)
        with self.folder:
            self.intro = gui.add_html(INTRO_HTML)
            self.axis = gui.add_dropdown("Turn about", options=tuple(AXES), initial_value="z",
                                         hint="The axis the reference frame turns about")
            self.axis.on_update(self._on_axis)
            self.angle = gui.add_slider("Frame angle θ (°)", min=0.0, max=360.0, step=1.0,
                                        initial_value=0.0)
            self.angle.on_update(self._on_angle)
            self.plot: viser.GuiUplotHandle | None = None
            self.status = fastprops.LazyHtml(gui, self.folder)
        self._status = ""
        self._marks: tuple[Any, ...] | None = None
        self._sweep: FrameSweep | None = None

    async def _on_axis(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.axis(str(self.axis.value))

    async def _on_angle(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.angle(float(self.angle.value))

    def set_visible(self, on: bool) -> None:
        if self.folder.visible != on:
            self.folder.visible = on

    def _data(self, sweep: FrameSweep, degrees: float) -> tuple[np.ndarray, ...]:
        lam = sweep.J_eigenvalues
        top = float(np.max(lam)) or 1.0
        marker = np.full(len(GRID_DEGREES), np.nan)
        k = int(round(degrees)) % 360
        marker[k] = sweep.rcond_D[k]
        return (GRID_DEGREES, sweep.rcond_D, *(lam[:, j] / top for j in range(3)), marker)

    def show(self, sweep: FrameSweep | None, degrees: float, reason: str = "",
             current: FrameSweep | None = None) -> None:
        """The plot and the words for ``sweep`` (on :data:`GRID_DEGREES`), the current angle
        ``degrees`` marked and ``current`` (the sweep at that one angle, exactly) described;
        or why there is none (``reason``)."""
        if sweep is None:
            if self.plot is not None:
                self.plot.visible = False
            html = f'<p class="k8-help">{esc(reason)}</p>' if reason else ""
            self._set_status(html)
            self._sweep = None
            return
        data = self._data(sweep, degrees)
        if self.plot is None:
            with self.folder:
                self.plot = self.gui.add_uplot(
                    data, (
                        uplot.Series(label="θ (°)"),
                        uplot.Series(label="1/cond D", stroke="#D55E00", width=2),
                        uplot.Series(label="λ₁(J)/λmax", stroke="#0072B2", width=2, dash=(6, 3)),
                        uplot.Series(label="λ₂(J)/λmax", stroke="#009E73", width=2, dash=(2, 2)),
                        uplot.Series(label="λ₃(J)/λmax", stroke="#56B4E9", width=2),
                        uplot.Series(label="θ now", stroke="#000000", width=0,
                                     points=uplot.Series_Points(show=True, size=10,
                                                                fill="#000000")),
                    ),
                    scales={"x": uplot.Scale(time=False, range=(0.0, 360.0)),
                            "y": uplot.Scale(range=(0.0, 1.05))},
                    legend=uplot.Legend(show=True), aspect=1.6)
        else:
            if not self.plot.visible:
                self.plot.visible = True
            self.plot.data = data
        self._sweep = sweep
        marks = tuple((round(math.degrees(s.angle), 1), "") for s in sweep.singular_angles)
        if marks != self._marks:
            fastprops.set_slider_marks(self.angle, marks or None)
            self._marks = marks
        self._set_status(self._words(sweep, current if current is not None else sweep, degrees))

    def _words(self, sweep: FrameSweep, now: FrameSweep, degrees: float) -> str:
        if sweep.always_singular is not None:
            where = ("D is singular at <b>every</b> angle about this axis (tr P = 0 in every "
                     "such frame)")
        elif sweep.singular_angles:
            where = "D is singular at θ = " + ", ".join(
                f"{math.degrees(s.angle):.1f}° ({KIND_WORDS[s.kind]})"
                for s in sweep.singular_angles)
        else:
            where = "D is regular at every angle about this axis"
        k = 0 if now is not sweep else int(round(degrees)) % 360
        theta = math.degrees(float(now.angles[k]))
        if now.trace_singular[k]:
            trace = "<b>✖ fails</b>: D is singular here"
        else:
            trace = esc(_vector(now.omega_trace[k]))
        robust = esc(_vector(now.omega_robust[k]))
        lam = ", ".join(format_float(float(x)) for x in now.J_eigenvalues[k])
        return (f'<p class="k8-help">{where}.</p>'
                f'<p class="k8-help">At θ = {theta:.4g}°: 1/cond D = '
                f"{format_float(float(now.rcond_D[k]))}; J's eigenvalues {lam} (the same at "
                f"every angle).<br>ω, trace form (8.9): {trace}<br>"
                f"ω, robust form (8.20): {robust} (in the turned frame)</p>")

    def _set_status(self, html: str) -> None:
        if html != self._status:
            self.status.content = html
            self._status = html
