"""The panel's "Nearest rigid motion" folder: snap incompatible data to the least-squares
rigid field, see how far each vector moved, undo.

GUI handles only: the student's clicks go out through :class:`SnapCallbacks` (viser's event
loop, the student's own clicks only); what it shows comes in as plain values.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from kinematics.decimals import format_float
from scenes import fastprops
from scenes.results_html import esc

if TYPE_CHECKING:
    import viser

SNAP, UNDO = "⇲ Snap to the nearest rigid motion", "↶ Undo the snap"
RIGID_HTML = ('<p class="k8-help">The data are those of a rigid motion: nothing to snap. '
              "Make them incompatible (drag a handle) to try it.</p>")
INCOMPATIBLE_HTML = ('<p class="k8-help">Replaces the velocities (and the accelerations, when '
                     "drawn) by the rigid field nearest to them in the least-squares sense "
                     "(ω from J ω = 2 vect(ṖPᵀ), eq. 8.20; ċ kept), and shows how far each "
                     "arrow moved.</p>")


@dataclass(frozen=True)
class SnapCallbacks:
    snap: Callable[[], object]
    undo: Callable[[], object]


@dataclass(frozen=True)
class Moved:
    """How far one vector moved in a snap (for the panel's list)."""

    symbol: str
    """"ṗ1", "p̈2", …"""
    distance: float
    unit: str


def _from_user(event: Any) -> bool:
    return getattr(event, "client", None) is not None


class SnapPanel:
    """The "Nearest rigid motion" folder of one client's panel."""

    def __init__(self, gui: viser.GuiApi, callbacks: SnapCallbacks, *,
                 order: float | None = None) -> None:
        self.callbacks = callbacks
        self.folder = gui.add_folder("Nearest rigid motion (snap)", expand_by_default=False,
                                     order=order)
        with self.folder:
            self.snap = gui.add_button(SNAP, hint="Least-squares rigid velocities (8.18–8.20)")
            self.snap.on_click(self._on_snap)
            self.undo = gui.add_button(UNDO, visible=False)
            self.undo.on_click(self._on_undo)
            self.status = fastprops.LazyHtml(gui, self.folder)
        self._status = ""
        self._state: tuple[bool | None, bool] | None = None

    async def _on_snap(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.snap()

    async def _on_undo(self, event: Any) -> None:
        if _from_user(event):
            self.callbacks.undo()

    def set_visible(self, on: bool) -> None:
        if self.folder.visible != on:
            self.folder.visible = on

    def show(self, incompatible: bool | None, moved: Sequence[Moved] | None) -> None:
        """``incompatible``: the data are not rigid (a snap would change them), or None when
        that must not be said (Solve mode: it may answer a part); ``moved``: the last snap's
        distances while it can be undone (None: no snap to undo)."""
        state = (incompatible, moved is not None)
        if state != self._state:
            self.snap.disabled = not incompatible
            self.undo.visible = moved is not None
            self._state = state
        if moved is not None:
            rows = "".join(
                f"<li>{esc(m.symbol)} moved by {esc(format_float(m.distance))}"
                f"{' ' + esc(m.unit) if m.unit else ''}</li>" for m in moved)
            html = ('<p class="k8-help">✔ Snapped to the nearest rigid motion: the grey lines '
                    "are the old arrows, the dashed purple ones how far each tip moved.</p>"
                    f'<ul class="k8-moved">{rows}</ul>')
        elif incompatible is None:
            html = ""
        else:
            html = INCOMPATIBLE_HTML if incompatible else RIGID_HTML
        if html != self._status:
            self.status.content = html
            self._status = html
