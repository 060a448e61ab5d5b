"""The panel's "Identities (Exercises 8.4, 8.5, 8.9)" folder and the "Wrench: D's singularity
(Exercise 8.10)" folder: the proof exercises' identities, both sides, live.

GUI handles only: what they show comes in typed (:mod:`kinematics.proofs`) and is laid out by
:mod:`scenes.proofs_html`; the student's actions go out through :class:`IdentitiesCallbacks`
(viser's event loop, the student's own actions only). Each identity is its own HTML element,
sent again only when its text changed (a drag that leaves an identity's decimals as they
were sends nothing for it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from kinematics.proofs import IdentityCheck, InertiaTrack, LiveIdentities, TraceDiagnosis
from scenes import fastprops
from scenes.panel import set_value
from scenes.proofs_html import (
    finite_difference_html,
    inertia_acceleration_html,
    inertia_html,
    inertia_rate_html,
    missing_html,
    omega_squared_html,
    orthogonality_html,
    trace_diagnosis_html,
)
from scenes.results_html import esc

if TYPE_CHECKING:
    import viser

IDENTITIES_TITLE = "Identities (Exercises 8.4, 8.5, 8.9)"
WRENCH_TITLE = "Wrench: D's singularity (Exercise 8.10)"
STRAIN = "⤡ Strain the velocities (keeps tr(PṖᵀ))"
INTRO_HTML = ('<p class="k8-help">Both sides of each identity for the data on screen, live '
              "while you drag; the difference is measured relative to the data's own size "
              "(so millimetres and metres agree). Play the motion (Motion folder) to compare "
              "J̇ and J̈ with finite differences along it.</p>")
WRENCH_INTRO = ('<p class="k8-help">Type the moments nₖ (force applied at Pₖ) or drag the '
                "points: the trace form D f = −vect(M) fails where D is singular, the robust "
                "form ½J f = −vect(MPᵀ) only for collinear points.</p>")
KEYS = ("orthogonality", "omega_squared", "inertia", "inertia_rate", "inertia_acceleration")
TITLES = {
    "omega_squared": ("vect(Ω²P) = Ḋω", "Exercise 8.5"),
    "inertia_rate": ("J̇ = RΩ − ΩR", "Exercise 8.9 (b)"),
    "inertia_acceleration": ("J̈ = RΩ̇ − Ω̇R − Ω²R − RΩ² + 2ΩRΩ", "Exercise 8.9 (c)"),
}


@dataclass(frozen=True)
class IdentitiesCallbacks:
    strain: Callable[[], object]
    """Replace the velocities by a non-rigid strain that keeps tr(PṖᵀ)."""
    ellipsoid: Callable[[bool], object]
    """Draw J's ellipsoid (or not)."""
    along: Callable[[bool], object]
    """Compare J̇ and J̈ with finite differences while the motion plays (or not)."""
    live: Callable[[bool], object]
    """Compute and show the identities on every change of the data (or not)."""


def _from_user(event: Any) -> bool:
    return getattr(event, "client", None) is not None


class _Html:
    """An HTML element whose content is sent only when it changes."""

    def __init__(self, gui: viser.GuiApi, within: Any) -> None:
        self.element = fastprops.LazyHtml(gui, within)

    @property
    def html(self) -> str:
        return self.element.content

    def set(self, html: str) -> bool:
        if html == self.element.content:
            return False
        self.element.content = html
        return True


class IdentitiesPanel:
    """The identities folder of one client's panel."""

    def __init__(self, gui: viser.GuiApi, callbacks: IdentitiesCallbacks, *,
                 order: float | None = None) -> None:
        self.gui = gui
        self.callbacks = callbacks
        self.order = order
        self.expanded = False
        self.ellipsoid_on = False
        self.along_on = False
        self.live_on = False
        self.sent = 0
        """Elements whose content was sent (for tests: a drag sends only what changed)."""
        self._build()

    def _build(self) -> None:
        gui = self.gui
        self.folder = gui.add_folder(IDENTITIES_TITLE, expand_by_default=self.expanded,
                                     order=self.order)
        with self.folder:
            gui.add_html(INTRO_HTML)
            self.live = gui.add_checkbox(
                "Show the identities live", initial_value=self.live_on,
                hint="Both sides of each identity, computed again on every drag")
            self.live.on_update(self._on_live)
            self.blocks = {key: _Html(gui, self.folder) for key in KEYS}
            self._laid: dict[str, tuple[object, ...]] = {}
            """What each block was laid out for (the same numbers: not laid out again)."""
            self.motion = _Html(gui, self.folder)
            self.strain = gui.add_button(
                STRAIN, hint="Adds S(pᵢ − c), S symmetric with tr(SR) = 0: lengths change, "
                             "tr(PṖᵀ) does not (Exercise 8.4: necessary, not sufficient)")
            self.strain.on_click(self._on_strain)
            self.ellipsoid = gui.add_checkbox(
                "Draw J's ellipsoid", initial_value=self.ellipsoid_on,
                hint="xᵀJx = const about C: long where the moment of inertia is small")
            self.ellipsoid.on_update(self._on_ellipsoid)
            self.along = gui.add_checkbox(
                "Check J̇, J̈ while the motion plays", initial_value=self.along_on,
                hint="Central differences of J along the integrated motion (Motion folder)")
            self.along.on_update(self._on_along)

    async def _on_strain(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.strain()

    async def _on_ellipsoid(self, event: Any) -> None:
        if _from_user(event):
            self.ellipsoid_on = bool(self.ellipsoid.value)
            self.callbacks.ellipsoid(self.ellipsoid_on)

    async def _on_live(self, event: Any) -> None:
        if _from_user(event):
            self.live_on = bool(self.live.value)
            self.callbacks.live(self.live_on)

    async def _on_along(self, event: Any) -> None:
        if _from_user(event):
            self.along_on = bool(self.along.value)
            self.callbacks.along(self.along_on)

    def open_as(self, expanded: bool, *, ellipsoid: bool = False) -> None:
        """A new preset: the folder open (or closed) as it asks, and with it the check along
        the motion on (or off); J's ellipsoid drawn or not. viser opens a folder only when it
        is created: it is made again when that changes."""
        if expanded != self.expanded:
            self.expanded = self.along_on = self.live_on = expanded
            self.ellipsoid_on = ellipsoid
            visible = self.folder.visible
            self.folder.remove()
            self._build()
            if not visible:
                self.folder.visible = False
            return
        if ellipsoid != self.ellipsoid_on:
            self.ellipsoid_on = ellipsoid
            set_value(self.ellipsoid, ellipsoid)  # its callback ignores the server's changes
        if expanded != self.along_on:
            self.along_on = expanded
            set_value(self.along, expanded)
        if expanded != self.live_on:
            self.live_on = expanded
            set_value(self.live, expanded)

    def set_visible(self, on: bool) -> None:
        if self.folder.visible != on:
            self.folder.visible = on
        if not on:  # nothing of it stays in the page (Solve mode: it may answer a part)
            self.clear()

    def clear(self) -> None:
        self._laid.clear()
        for block in (*self.blocks.values(), self.motion):
            self.sent += block.set("")

    def show(self, ids: LiveIdentities | None, rigid: bool, reason: str = "") -> None:
        """The identities of the data on screen (None: none, ``reason`` says why). A block
        whose numbers did not change is neither laid out nor sent again."""
        if ids is None:
            self._laid.clear()
            self.sent += self.blocks["orthogonality"].set(
                f'<p class="k8-help">{esc(reason)}</p>' if reason else "")
            for key in KEYS[1:]:
                self.sent += self.blocks[key].set("")
            return
        layouts: dict[str, Callable[[IdentityCheck], str]] = {
            "orthogonality": lambda c: orthogonality_html(c, rigid),
            "omega_squared": omega_squared_html, "inertia": inertia_html,
            "inertia_rate": inertia_rate_html,
            "inertia_acceleration": inertia_acceleration_html}
        for key in KEYS:
            check: IdentityCheck | None = getattr(ids, key)
            laid = (None if check is None else
                    (check.lhs.tobytes(), check.rhs.tobytes(), check.scale, check.tolerance),
                    rigid if key == "orthogonality" else None, ids.reasons.get(key))
            if self._laid.get(key) == laid:
                continue
            self._laid[key] = laid
            if check is not None:
                html = layouts[key](check)
            elif key in TITLES:
                title, where = TITLES[key]
                html = missing_html(title, where, ids.reasons.get(key, "not available"))
            else:
                html = ""
            self.sent += self.blocks[key].set(html)

    def show_motion(self, track: InertiaTrack | None, k: int = 0, t: float = 0.0,
                    unit: str = "") -> None:
        """The finite-difference check at instant ``k`` of the playing motion (None: not
        playing: nothing)."""
        html = "" if track is None else finite_difference_html(track, k, t, unit)
        self.sent += self.motion.set(html)


class WrenchPanel:
    """The Exercise 8.10 folder of one client's panel (wrench data only)."""

    def __init__(self, gui: viser.GuiApi, live: Callable[[bool], object], *,
                 order: float | None = None) -> None:
        self.gui = gui
        self.order = order
        self.expanded = False
        self.live_on = False
        self.on_live = live
        """Called with the student's "Show live" choice."""
        self._build()

    def _build(self) -> None:
        self.folder = self.gui.add_folder(WRENCH_TITLE, expand_by_default=self.expanded,
                                          order=self.order)
        with self.folder:
            self.gui.add_html(WRENCH_INTRO)
            self.live = self.gui.add_checkbox(
                "Show D’s diagnosis live", initial_value=self.live_on,
                hint="tr P, tr P² − tr² P, 1/cond D and both forms, on every change")
            self.live.on_update(self._on_live)
            self.status = _Html(self.gui, self.folder)

    async def _on_live(self, event: Any) -> None:
        if _from_user(event):
            self.live_on = bool(self.live.value)
            self.on_live(self.live_on)

    def open_as(self, expanded: bool) -> None:
        """Open (and live) for a preset that asks; made again when that changes."""
        if expanded != self.expanded:
            self.expanded = self.live_on = expanded
            visible = self.folder.visible
            self.folder.remove()
            self._build()
            if not visible:
                self.folder.visible = False

    def set_visible(self, on: bool) -> None:
        if self.folder.visible != on:
            self.folder.visible = on
        if not on:
            self.status.set("")

    def show(self, diagnosis: TraceDiagnosis | None, check: IdentityCheck | None,
             force: np.ndarray | None, force_trace: np.ndarray | None,
             reason: str = "") -> None:
        if diagnosis is None:
            self.status.set(f'<p class="k8-help">{esc(reason)}</p>' if reason else "")
            return
        self.status.set(trace_diagnosis_html(diagnosis, check, force, force_trace))
