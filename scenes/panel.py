"""The control panel of one session: preset picker, editable data, results.

The panel holds the GUI handles and nothing else: its HTML comes from :mod:`scenes.results_html`
(pure functions), what it shows from a :class:`~scenes.state.Frame`, and what the student does
goes out through :class:`PanelCallbacks` (the panel never sees the session).

Feedback loop: assigning ``handle.value`` from the server runs that handle's ``on_update``
callbacks at once (an async one is scheduled on the event loop), with ``event.client =
None``; those are ignored here, so the server can keep the fields in step with the drag
handles without re-entering the session.
"""

from __future__ import annotations

import functools
import re
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Coroutine, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar

from scenes import fastprops
from scenes.exercise_panel import ExerciseCallbacks, ExercisePanel
from scenes.results_html import (
    BLOCK_KEYS,
    FIELD_SYMBOLS,
    FOLDED_BLOCKS,
    LEGEND_HTML,
    Units,
    about_html,
    errors_html,
    field_label,
    preset_option,
    results_blocks,
)

if TYPE_CHECKING:
    import viser

    from scenes.presets import Preset
    from scenes.state import ExpressionError, FieldKey, Frame, State

T = TypeVar("T")

RESULTS_CLASS = "k8-results"
"""Every results block is wrapped in an element of this class (the CSS scope, and what the
tests and the load client look for)."""

HEADER_HTML = (
    '<details class="k8-header"><summary><b>Rigid-body motion from point data</b> — '
    "Angeles, ch. 8</summary><i>Fundamentals of Robotic Mechanical Systems</i>, ch. 8. "
    "Drag the handles at the arrow tips, or type exact values below (e.g. "
    "<code>sqrt(2)/2, 0, -1/2</code>).</details>")
HEADER_SOLVE_HTML = (
    '<details class="k8-header"><summary><b>Rigid-body motion from point data</b> — '
    "Angeles, ch. 8</summary><i>Fundamentals of Robotic Mechanical Systems</i>, ch. 8. "
    "Answer the parts of the exercise below; the scene shows what the question gives."
    "</details>")
DATA_HELP_HTML = (
    '<div class="k8-help">One vector per field: three values separated by commas. '
    "Exact forms work: <code>1/2</code>, <code>sqrt(3)/6</code>, "
    "<code>(4-sqrt(2))/4</code>, <code>pi</code>.</div>")


PRESENT_MARKER = '<span class="k8-present" hidden></span>'
"""While this element is in the page, presentation mode's rules of static/style.css apply
(they are scoped with ``body:has(.k8-present)``)."""
PRESENT_WIDTH_PX = 640
NORMAL_WIDTH_PX = 384
"""The panel's width in presentation mode and normally (viser's "large", 24 em)."""


@dataclass(frozen=True)
class PanelCallbacks:
    """What the student did in the panel, reported to whoever owns the panel (the session).

    Called on viser's event loop, in the order the student acted, only for the student's own
    actions (never for the server's assignments): they must only record and return.
    """

    preset_chosen: Callable[[str], object]
    """A preset id picked in the dropdown."""
    reset: Callable[[], object]
    """"Reset to preset" clicked."""
    drag_mode_chosen: Callable[[str], object]
    """What the handles move: "velocities" (or "moments"), "points", "accelerations"."""
    show_accelerations: Callable[[bool], object]
    """The "Draw p̈, ω̇" checkbox."""
    field_edited: Callable[[str, int, str], object]
    """(kind, point index, the field's whole text) after the student edited a data field."""
    presentation: Callable[[bool], object] | None = None
    """The "Presentation mode" checkbox (large text and figure for a projector)."""
    show_handles: Callable[[bool], object] | None = None
    """The "Show drag handles" checkbox."""

    show_derivation: Callable[[bool], object] = lambda shown: None
    """The "Show the steps" checkbox of the derivation section."""


CROSSING = 2.0
"""Seconds within which a write by the panel and a student's edit of the same field may cross
on the way (the server's queue under load, the network, the browser): the student's text is
then sent back once applied (:meth:`Panel.update`). Outside it the browser already showed the
panel's write before the student typed, and nothing is sent back."""


def _block_order(key: str) -> int:
    """Where a block of :func:`scenes.results_html.results_blocks` goes in the results."""
    return BLOCK_KEYS.index(key) if key in BLOCK_KEYS else len(BLOCK_KEYS)


def set_value(handle: viser.GuiInputHandle[T], value: T) -> None:
    """Assign an input's value from the server (typed: ``value`` must match the handle).

    viser 1.1.1 declares the ``value`` setter apart from its getter (another method sits in
    between), so mypy reads the property as read-only; the setter exists and is what viser's
    own examples use. This is the one place that assignment is written.
    """
    handle.value = value  # type: ignore[misc]


@functools.lru_cache(maxsize=4)
def compact_css(css: str) -> str:
    """The style sheet without comments and runs of white space (sent to every tab; computed
    once per style sheet, not per tab)."""
    css = re.sub(r"/\*.*?\*/", "", css, flags=re.S)
    css = re.sub(r"\s+", " ", css)
    return re.sub(r"\s*([{};:,>])\s*", r"\1", css).strip()


@functools.lru_cache(maxsize=4)
def style_html(css: str) -> str:
    """The style element every tab gets (one string shared by every tab's handle)."""
    return f"<style>{compact_css(css)}</style>" if css else ""


class Panel:
    """GUI handles of one client, created once (preset-independent part) and per preset."""

    def __init__(self, client: viser.ClientHandle, presets: Mapping[str, Preset],
                 callbacks: PanelCallbacks, *, css: str = "", present: bool = False,
                 exercise: ExerciseCallbacks | None = None) -> None:
        self.gui = gui = client.gui
        self.callbacks = callbacks
        self.units = Units(None)
        self.option_to_id = {sys.intern(preset_option(p)): pid for pid, p in presets.items()}
        self.id_to_option = {pid: opt for opt, pid in self.option_to_id.items()}
        try:
            gui.configure_theme(control_width="large", show_share_button=False,
                                brand_color=(0, 114, 178))
        except Exception:  # noqa: BLE001 - cosmetic only
            pass
        self.style = gui.add_html(style_html(css))
        self.header = gui.add_html(HEADER_HTML)
        self.preset = gui.add_dropdown("Preset", options=tuple(self.option_to_id),
                                       initial_value=next(iter(self.option_to_id)))
        self.preset.on_update(self._on_preset)
        self.problem = gui.add_folder("Problem")
        with self.problem:
            self.about = gui.add_html("")
        self.given = fastprops.LazyHtml(gui)
        """Solve mode: the data the question gives (the data fields are not shown)."""
        self._given_html = ""
        self.reset = gui.add_button("Reset to preset")
        self.reset.on_click(self._on_reset)
        # No hint (tooltip) here: a tooltip opens above its control, and the pointer rests
        # on this row after a preset is picked from the list above: it covered "Reset to
        # preset". The options say what is dragged.
        self.drag = gui.add_dropdown("Drag", options=("velocities", "points"),
                                     initial_value="velocities")
        self.drag.on_update(self._on_drag)
        # The scene's arrows only ("Draw": the results list ω̇ either way; a reviewer read
        # "Show" as the panel's too). No hint, as for "Drag" above.
        self.show_acc = gui.add_checkbox("Draw p̈, ω̇", initial_value=False)
        self.show_acc.on_update(self._on_show_acc)
        # Display toggles, folded (secondary: the results stay above the fold at 1280×720).
        self.display = gui.add_folder("Display", expand_by_default=present)
        with self.display:
            self._add_display_toggles(callbacks, present)
        # Presentation mode's CSS (static/style.css) applies while this marker is in the page.
        self.present_marker = fastprops.LazyHtml(gui)
        self._width_sent: float | None = None
        self.set_presentation(present)
        self.legend = gui.add_html(LEGEND_HTML)
        # The results: one HTML element per block of results_blocks(), created the first
        # time the block has something to say, emptied when it has nothing (an update sends
        # only the blocks whose text changed).
        self.results = gui.add_folder(None)
        self._blocks: dict[str, viser.GuiHtmlHandle] = {}
        self._block_html: dict[str, str] = {}
        self._block_folders: dict[str, Any] = {}
        """The folders of :data:`scenes.results_html.FOLDED_BLOCKS` (hidden while empty)."""
        # The exercise's parts after the results (Solve mode shows no results: they follow the
        # given data; in Explore the results stay above the fold at 1280×720).
        self.exercise_folder = gui.add_folder("Exercise")
        self._exercise_order = self.exercise_folder.order
        """Its place in Explore; in Solve mode it follows the given data (there are no
        results), so that the first part's question and answer field are above the fold at
        1280×720, the display toggles and the legend below them."""
        self.exercise = ExercisePanel(gui, self.exercise_folder, exercise or ExerciseCallbacks(
            check=lambda label, text: None, reveal=lambda label: None,
            explore=lambda: None, solve=lambda: None, download=lambda: None))
        self.derivation_folder = gui.add_folder("Derivation (step by step)",
                                                expand_by_default=False)
        with self.derivation_folder:
            self.derivation_toggle = gui.add_checkbox(
                "Show the steps", initial_value=False,
                hint="The chapter's computation for the data shown, step by step (computed "
                     "only while this is ticked)")
            self.derivation_toggle.on_update(self._on_derivation)
            self.derivation = fastprops.LazyHtml(gui, self.derivation_folder)
        self._derivation_html = ""
        self.data_folder = gui.add_folder("Data (editable)")
        with self.data_folder:
            self.data_help = gui.add_html(DATA_HELP_HTML)
            self.errors = fastprops.LazyHtml(gui, self.data_folder)
        self.fields: dict[FieldKey, viser.GuiTextHandle] = {}
        self._field_labels: dict[FieldKey, str] = {}
        self._field_lock = threading.Lock()
        """Guards the three below: the student's edits (event loop) and the session's worker
        (a pool thread) both note what a field shows."""
        self._field_text: dict[FieldKey, str] = {}
        """What each field shows in the browser as far as the server knows: the text the panel
        last wrote, or the student's latest edit (never sent back: the browser has it)."""
        self._field_typed: dict[FieldKey, deque[str]] = {}
        """The student's latest edits of each field since the panel last wrote it: applied,
        they are not written back (the browser shows them, or a newer edit is on its way)."""
        self._field_written: dict[FieldKey, float] = {}
        """When the panel last wrote each field (``time.monotonic()``)."""
        self._field_seen: dict[FieldKey, str] = {}
        """Each field's text in the data of the last frame shown: a frame writes a field only
        when its data changed (a frame computed before the student's edit arrived, shown
        after it, is no write: its data are the same as before)."""
        self._field_echo: set[FieldKey] = set()
        """Fields the student edited within :data:`CROSSING` of a write by the panel: the
        write may have reached the browser after the student's typing and replaced it there,
        so the student's text is sent back once it is applied."""
        self._field_marked: dict[FieldKey, bool] = {}
        self._errors_html = ""
        self._show_acc_sent: bool | None = None
        self.solve_mode = False
        self.disabled_kinds: frozenset[str] = frozenset()

    # ---- callbacks (viser's event loop) -------------------------------------------------
    #
    # async: viser awaits them on its event loop as each message arrives, so they read the
    # value the student just sent and hand it over in arrival order (the session only records
    # it). Plain callbacks would wait in viser's thread pool, in any order, and read the
    # handle's value after the session's worker may have overwritten it (a value typed right
    # after releasing a handle was then lost under load).

    @staticmethod
    def _from_user(event: Any) -> bool:
        return getattr(event, "client", None) is not None

    async def _on_preset(self, event: Any) -> None:
        if not self._from_user(event):
            return
        pid = self.option_to_id.get(self.preset.value)
        if pid is not None:
            self.callbacks.preset_chosen(pid)

    async def _on_reset(self, event: Any) -> None:
        if not self._from_user(event):
            return
        self.callbacks.reset()

    async def _on_drag(self, event: Any) -> None:
        if not self._from_user(event):
            return
        self.callbacks.drag_mode_chosen(self.drag.value)

    async def _on_show_acc(self, event: Any) -> None:
        if not self._from_user(event):
            return
        self.callbacks.show_accelerations(self.show_acc.value)

    def _add_display_toggles(self, callbacks: PanelCallbacks, present: bool) -> None:
        gui = self.gui
        self.show_handles = gui.add_checkbox("Show drag handles", initial_value=True,
                                             hint="The handles at the arrow tips")
        self.show_handles.on_update(self._on_flag(self.show_handles, callbacks.show_handles))
        self.present = gui.add_checkbox("Presentation mode", initial_value=present,
                                        hint="Large text, thick arrows: for a projector")
        self.present.on_update(self._on_flag(self.present, callbacks.presentation))

    def _on_flag(self, handle: viser.GuiInputHandle[bool],
                 callback: Callable[[bool], object] | None) -> Callable[[Any], None]:
        def on_update(event: Any) -> None:
            if callback is not None and self._from_user(event):
                callback(bool(handle.value))

        return on_update

    def order_after_preset(self, fraction: float = 0.5) -> float:
        """A GUI order between the preset picker (0) and the next element (1)."""
        low = float(self.preset._impl.props.order)
        return low + fraction * (float(self.problem._impl.props.order) - low)

    def add_preset(self, preset: Preset) -> None:
        """Offer one more preset in this tab's picker (a file the student uploaded); one of
        the same id is replaced."""
        option = preset_option(preset)
        old = self.id_to_option.pop(preset.id, None)
        if old is not None:
            self.option_to_id.pop(old, None)
        self.option_to_id[option] = preset.id
        self.id_to_option[preset.id] = option
        self.preset.options = tuple(self.option_to_id)

    def order_after_results(self, fraction: float = 0.5) -> float:
        """A GUI order between the results (0) and the exercise section (1): where a folder
        the session adds (the motion, the snap) sits."""
        low = float(self.results._impl.props.order)
        return low + fraction * (float(self.exercise_folder._impl.props.order) - low)

    def set_presentation(self, on: bool, width: float | None = None) -> None:
        """Presentation mode's panel: its CSS on (or off) and a wider panel, ``width`` px
        wide (the session's choice for the tab's screen; by default the widest)."""
        set_value(self.present, on)
        self.present_marker.content = PRESENT_MARKER if on else ""
        self.set_width(width if width is not None else
                       (PRESENT_WIDTH_PX if on else NORMAL_WIDTH_PX))

    def set_width(self, width: float) -> None:
        """The panel's width in CSS px (sent only when it changes)."""
        width = float(width)
        if width == self._width_sent:
            return
        self._width_sent = width
        try:
            self.gui.main_panel.set_width(width)
        except Exception:  # noqa: BLE001 - cosmetic only (no placement API)
            pass

    async def _on_derivation(self, event: Any) -> None:
        if not self._from_user(event):
            return
        self.callbacks.show_derivation(bool(self.derivation_toggle.value))

    def _field_callback(self, kind: str, index: int) -> Callable[[Any], Coroutine[Any, Any, None]]:
        key = (kind, index)

        async def callback(event: Any) -> None:
            if not self._from_user(event):
                return
            text = event.target.value
            with self._field_lock:
                if self.fields.get(key) is event.target:  # not a removed preset's field
                    if time.monotonic() - self._field_written.get(key, -CROSSING) < CROSSING:
                        self._field_echo.add(key)
                    self._field_text[key] = text
                    self._field_typed.setdefault(key, deque(maxlen=16)).append(text)
            self.callbacks.field_edited(kind, index, text)

        return callback

    # ---- per preset ---------------------------------------------------------------------

    def build(self, preset: Preset, state: State, drag_modes: Sequence[str], drag_mode: str,
              show_accelerations: bool, *, solve: bool = False) -> None:
        """Show ``preset``: its text, and one text field per vector of its data (none in
        Solve mode: the data are fixed, the given ones listed, no worked solutions)."""
        gui = self.gui
        self.units = Units(preset)
        self.solve_mode = solve
        self.exercise.build(preset, explore=not solve)
        order = self.given.order + 0.5 if solve else self._exercise_order
        if self.exercise_folder.order != order:
            self.exercise_folder.order = order
        for element in (self.reset, self.drag, self.data_folder, self.show_handles):
            if element.visible != (not solve):  # Solve mode: fixed data, no handles
                element.visible = not solve
        header = HEADER_SOLVE_HTML if solve else HEADER_HTML
        if self.header.content != header:
            self.header.content = header
        if self._given_html:
            self.given.content = self._given_html = ""
        if self._derivation_html:
            self.derivation.content = self._derivation_html = ""
        set_value(self.preset, self.id_to_option[preset.id])
        self.drag.options = tuple(drag_modes)
        set_value(self.drag, drag_mode)
        self.show_acc.visible = "accelerations" in state.vectors and not solve
        set_value(self.show_acc, show_accelerations)
        # Solve mode: the questions are the exercise section's, one per part (not twice).
        self.about.content = sys.intern(about_html(preset, solutions=not solve,
                                                   questions=not solve))
        self.errors.content = self._errors_html = ""
        self._show_acc_sent = show_accelerations
        for handle in self.fields.values():
            handle.remove()
        self.disabled_kinds = frozenset()
        with self._field_lock:
            self.fields = {}
            self._field_text = {}
            self._field_typed = {}
            self._field_written = {}
            self._field_seen = {}
            self._field_echo = set()
        self._field_labels = {}
        self._field_marked = {}
        with self.data_folder:
            for kind in (() if solve else state.vectors):
                for i, entry in enumerate(state.vectors[kind]):
                    label = field_label(kind, state.labels[i])
                    handle = gui.add_text(
                        label, initial_value=entry.text,
                        hint=f"{FIELD_SYMBOLS[kind][1]} of {state.labels[i]}: x, y, z")
                    handle.on_update(self._field_callback(kind, i))
                    with self._field_lock:
                        self.fields[(kind, i)] = handle
                        self._field_text[(kind, i)] = entry.text
                        self._field_seen[(kind, i)] = entry.text
                    self._field_labels[(kind, i)] = label

    def resize(self, state: State, removed: int | None = None) -> None:
        """The data gained or lost points (``removed``: the index taken out, the later
        points moved up one place): the fields of the points kept stay (relabelled; their
        text follows at the next :meth:`update`), those of points gone are removed, new
        points get new fields after the last of their kind."""
        n = state.n
        with self._field_lock:
            for key in [k for k in self.fields if k[1] >= n]:
                self.fields.pop(key).remove()
                for book in (self._field_text, self._field_typed, self._field_written,
                             self._field_seen):
                    book.pop(key, None)
                self._field_echo.discard(key)
                self._field_labels.pop(key, None)
                self._field_marked.pop(key, None)
            if removed is not None:
                for key in [k for k in self.fields if k[1] >= removed]:
                    self._field_typed.pop(key, None)
                    self._field_echo.discard(key)
        for kind in () if self.solve_mode else state.vectors:
            for i in range(n):
                key = (kind, i)
                label = field_label(kind, state.labels[i])
                handle = self.fields.get(key)
                if handle is not None:
                    if self._field_labels[key] != label or self._field_marked.get(key):
                        handle.label = label
                        self._field_labels[key] = label
                        self._field_marked[key] = False
                    continue
                prev = self.fields[(kind, i - 1)].order
                later = [h.order for h in self.fields.values() if h.order > prev]
                with self.data_folder:
                    handle = self.gui.add_text(
                        label, initial_value=state.vectors[kind][i].text,
                        hint=f"{FIELD_SYMBOLS[kind][1]} of {state.labels[i]}: x, y, z",
                        order=0.5 * (prev + min(later, default=prev + 2.0)),
                        disabled=kind in self.disabled_kinds)
                handle.on_update(self._field_callback(kind, i))
                with self._field_lock:
                    self.fields[key] = handle
                    self._field_text[key] = self._field_seen[key] = state.vectors[kind][i].text
                self._field_labels[key] = label

    def set_disabled(self, kind: str, on: bool) -> None:
        """The fields of ``kind`` read-only (the forward problem sets the velocities)."""
        if on == (kind in self.disabled_kinds):
            return
        self.disabled_kinds = self.disabled_kinds | {kind} if on else self.disabled_kinds - {kind}
        for (k, _), handle in self.fields.items():
            if k == kind:
                handle.disabled = on

    # ---- per event ----------------------------------------------------------------------

    def show_field_errors(self, errors: Mapping[FieldKey, ExpressionError],
                          labels: Sequence[str]) -> None:
        """Mark the bad fields (label gets "⚠") and say what is wrong; results untouched."""
        for key, handle in self.fields.items():
            marked = key in errors
            if self._field_marked.get(key, False) != marked:
                base = self._field_labels[key]
                handle.label = f"{base} ⚠" if marked else base
                self._field_marked[key] = marked
        html = errors_html(errors, labels)
        if html != self._errors_html:
            self.errors.content = self._errors_html = html

    def update(self, frame: Frame) -> None:
        """Show ``frame``: fields whose data changed (a drag), the checkbox, the results
        blocks whose text changed; nothing the browser already shows is sent again."""
        state = frame.state
        for key, handle in list(self.fields.items()):
            kind, i = key
            with self._field_lock:
                latest = handle.value  # the student's latest edit, or the panel's last write
                text = state.vectors[kind][i].text
                changed = text != self._field_seen.get(key)
                self._field_seen[key] = text
                if key in self._field_echo and (key in frame.errors
                                                or state.vectors[kind][i].text == latest):
                    # The student's text is applied (or refused): make sure the browser
                    # shows it, not the panel's write that crossed it.
                    self._field_echo.discard(key)
                    handle._queue_update("value", latest)  # viser skips an equal assignment
                    self._field_written[key] = time.monotonic()  # a write an edit may cross
                    continue
                if key in frame.errors:
                    continue  # keep the student's bad text in place to fix it
                if changed and text != self._field_text.get(key) and text not in (
                        self._field_typed.get(key, ())):
                    fastprops.set_text(handle, text)  # its callback ignores the server
                    self._field_text[key] = text
                    self._field_typed.pop(key, None)
                    self._field_echo.discard(key)  # this write replaces the student's text
                    self._field_written[key] = time.monotonic()
        if frame.show_accelerations != self._show_acc_sent:
            set_value(self.show_acc, frame.show_accelerations)
            self._show_acc_sent = frame.show_accelerations
        if frame.solve is None:
            self._show_blocks(results_blocks(frame.results, self.units, frame.exact,
                                             frame.exact_pending))
        else:  # Solve mode: no results (they would answer the parts)
            self._show_blocks(())
        self.show_field_errors(frame.errors, state.labels)

    def show_given(self, html: str) -> None:
        if html != self._given_html:
            self.given.content = self._given_html = html

    @property
    def derivation_wanted(self) -> bool:
        return bool(self.derivation_toggle.value)

    def show_derivation(self, html: str) -> None:
        if html != self._derivation_html:
            self.derivation.content = self._derivation_html = html

    def _show_blocks(self, blocks: Sequence[tuple[str, str]]) -> None:
        # Interned: the tabs showing the same results hold one copy of each block's HTML
        # (freed with the last tab that shows it).
        wanted = {key: sys.intern(f'<div class="{RESULTS_CLASS}">{html}</div>')
                  for key, html in blocks}
        for key in self._blocks.keys() - wanted.keys():
            if self._block_html[key]:
                self._blocks[key].content = self._block_html[key] = ""
                if key in self._block_folders:
                    self._block_folders[key].visible = False
        for key, html in wanted.items():
            handle = self._blocks.get(key)
            if handle is None:
                order = _block_order(key)
                with self.results:
                    if key in FOLDED_BLOCKS:
                        folder = self.gui.add_folder(FOLDED_BLOCKS[key], order=float(order),
                                                     expand_by_default=False)
                        self._block_folders[key] = folder
                        with folder:
                            self._blocks[key] = self.gui.add_html(html)
                    else:
                        self._blocks[key] = self.gui.add_html(html, order=float(order))
            elif html != self._block_html[key]:
                fastprops.set_content(handle, html)
                if key in self._block_folders and not self._block_html[key]:
                    self._block_folders[key].visible = True
            self._block_html[key] = html

    def results_html(self) -> str:
        """The results as shown: every non-empty block, in order (for tests)."""
        return "".join(self._block_html[key] for key in sorted(self._block_html,
                                                                key=_block_order)
                       if self._block_html[key])
