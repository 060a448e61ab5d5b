"""The panel's "Motion" folder: play / pause the instantaneous motion, its speed and paths.

Holds GUI handles only; the student's actions go out through :class:`MotionCallbacks` (run on
viser's event loop, only for the student's own actions), what it shows comes in as plain
values (:meth:`MotionPanel.show_state`, :meth:`MotionPanel.show_time`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from scenes import fastprops
from scenes.player import REFUSALS, SPEEDS, Refusal, Track
from scenes.results_html import esc

if TYPE_CHECKING:
    import viser

PLAY, PAUSE = "▶ Play the motion", "‖ Pause"
REWIND = "↺ Back to t = 0"
IDLE_HTML = ('<p class="k8-help">Plays the motion these data describe at this instant: the '
             "body turns about the screw axis and slides along it (with accelerations drawn, "
             "ω and the axis change as ω̇ says). Drag handles are off while it plays.</p>")


@dataclass(frozen=True)
class MotionCallbacks:
    play: Callable[[bool], object]
    """Play (True) or pause (False)."""
    rewind: Callable[[], object]
    speed: Callable[[float], object]
    paths: Callable[[bool], object]


def _from_user(event: Any) -> bool:
    return getattr(event, "client", None) is not None


def describe(track: Track, unit: str) -> str:
    """What the loop shows, in words (units: the data's time unit, if known)."""
    u = f" {unit}" if unit else ""
    what = ("a slide of two body sizes (a translation: no axis)" if track.kind == "slide"
            else "the time ω takes to change by its own size" if track.capped
            else "one turn about the screw axis")
    moving = " The axis moves: ω changes as ω̇ says." if track.varying else ""
    return f"One loop: {what} (t from 0 to {track.span:.4g}{u}).{moving}"


class MotionPanel:
    """The "Motion" folder of one client's panel."""

    def __init__(self, gui: viser.GuiApi, callbacks: MotionCallbacks, *,
                 order: float | None = None) -> None:
        self.callbacks = callbacks
        self.folder = gui.add_folder("Motion (play)", expand_by_default=False, order=order)
        with self.folder:
            self.play = gui.add_button(PLAY, hint="Animate the motion of these data")
            self.play.on_click(self._on_play)
            self.rewind = gui.add_button(REWIND)
            self.rewind.on_click(self._on_rewind)
            self.speed = gui.add_dropdown("Speed", options=tuple(SPEEDS), initial_value="×1",
                                          hint="×1: one loop in 8 s")
            self.speed.on_update(self._on_speed)
            self.paths = gui.add_checkbox("Paths of the points", initial_value=True)
            self.paths.on_update(self._on_paths)
            self.status = gui.add_html(IDLE_HTML)
            self.clock = fastprops.LazyHtml(gui, self.folder)
        self._status = IDLE_HTML
        self._clock = ""
        self.playing = False
        self._label = PLAY

    async def _on_play(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.play(not self.playing)

    async def _on_rewind(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.rewind()

    async def _on_speed(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.speed(SPEEDS.get(str(self.speed.value), 1.0))

    async def _on_paths(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.paths(bool(self.paths.value))

    # ---- what it shows (the session's worker) -------------------------------------------

    def set_visible(self, on: bool) -> None:
        if self.folder.visible != on:
            self.folder.visible = on

    def show_state(self, playing: bool, track: Track | None, refusal: Refusal | None,
                   unit: str) -> None:
        """The button's label, and the status line: what the loop is, or why none plays."""
        self.playing = playing
        label = PAUSE if playing else PLAY
        if label != self._label:
            self.play.label = self._label = label
        if refusal is not None:
            html = f'<p class="k8-motion-bad">⚠ Cannot play: {esc(REFUSALS[refusal])}.</p>'
        elif track is not None:
            html = f'<p class="k8-help">{esc(describe(track, unit))}</p>'
        else:
            html = IDLE_HTML
        if html != self._status:
            fastprops.set_content(self.status, html)
            self._status = html
        if track is None and self._clock:
            self.clock.content = ""
            self._clock = ""

    def show_time(self, t: float, span: float, unit: str) -> None:
        """The elapsed motion time (sent only when its text changes)."""
        u = f" {unit}" if unit else ""
        html = (f'<p class="k8-clock">t = {t:.3f}{u} '
                f'<span class="k8-help">of {span:.4g}{u}</span></p>')
        if html != self._clock:
            self.clock.content = html
            self._clock = html
