"""One browser tab's session: its problem data and its update cycle.

Flow, in one direction only::

    input (drag a gizmo, type in a field, pick a preset)       on_gizmo / edit_field / load_preset
      -> Session.state       plain data (scenes.state.State)
      -> compute(state)      kinematics.analyze  ->  Results
      -> Frame               what to show: results, exact forms, field errors, modes
      -> View.update(frame) + Panel.update(frame)   scene nodes and panel changed in place

The session is the only part that knows the others: the view and the panel get plain data
(:class:`~scenes.state.Frame`) and report the student's actions through callbacks
(``on_gizmo`` and :class:`~scenes.panel.PanelCallbacks`); neither imports this module.

Every handler runs under the session's lock: viser runs plain ``def`` callbacks in a thread
pool, so two events of one tab may arrive on two threads at once. Sessions share nothing
mutable; one student's drag never touches another tab's scene.

Exact results (sympy) are computed in worker processes (:mod:`scenes.exact_jobs`), only when
every input is exact, on preset load and on typed edits — never per drag event. The one hook:
:meth:`Session._schedule_exact` runs *before* the render of new data (cached forms — every
preset's — show in that very render, else the panel says "computing…"), and
:meth:`Session._deliver_exact` shows forms that arrive later if their key is still the data's.

Seams for a per-session worker: the input handlers only turn an event into a new
:class:`~scenes.state.State` (``State.with_entry``) and call :meth:`Session._recompute`;
``compute`` → :meth:`Session.frame` → :meth:`Session._render` is the whole output side. A
worker that keeps only the latest pending input per session would run that tail; the
``Frame`` it renders is a value, so it can be compared with the last one sent.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from kinematics.errors import ExpressionError
from scenes import exact_jobs
from scenes.bodies import build_body
from scenes.panel import Panel, PanelCallbacks
from scenes.state import (
    ExactForms,
    ExactKey,
    FieldKey,
    Frame,
    Results,
    State,
    VectorEntry,
    compute,
    exact_key,
    format_vector,
    read_entry,
    state_from_preset,
)
from scenes.view import View

if TYPE_CHECKING:
    import trimesh
    import viser

    from scenes.presets import Preset

log = logging.getLogger(__name__)

DRAG_POINTS = "points"


@dataclass
class Timing:
    """Server-side latency of drag events: gizmo event received -> scene flushed (seconds)."""

    samples: deque[float] = field(default_factory=lambda: deque(maxlen=2000))

    def median_ms(self) -> float | None:
        if not self.samples:
            return None
        return float(np.median(np.asarray(self.samples))) * 1e3


class Session:
    """One browser tab: its state, its scene (:class:`View`) and its panel (:class:`Panel`)."""

    def __init__(self, client: viser.ClientHandle, presets: Mapping[str, Preset],
                 preset_id: str | None = None, *, css: str = "") -> None:
        if not presets:
            raise ValueError("no presets to show")
        self.client = client
        self.presets = presets
        self.lock = threading.RLock()
        self.closed = False
        self.state: State | None = None
        self.results: Results | None = None
        self.exact: ExactForms | None = None
        self.exact_pending = False
        self.drag_mode = "velocities"
        self.show_accelerations = False
        self.errors: dict[FieldKey, ExpressionError] = {}
        self.timing = Timing()
        self._body_mesh: trimesh.Trimesh | None = None
        self._exact_key: ExactKey | None = None
        """The key of the exact forms the data need (None: not every input is exact)."""
        self._drag_seq = 0
        self._seq_lock = threading.Lock()
        self._dragging: int | None = None
        with self.lock:
            self.view = View(client, on_gizmo=self.on_gizmo)
            self.panel = Panel(client, presets, PanelCallbacks(
                preset_chosen=self.load_preset,
                reset=self.reset,
                drag_mode_chosen=self.set_drag_mode,
                show_accelerations=self.set_show_accelerations,
                field_edited=self.edit_field,
            ), css=css)
            if preset_id is None or preset_id not in presets:
                preset_id = next(iter(presets))
            self.load_preset(preset_id)

    # ---- inputs ------------------------------------------------------------------------

    def load_preset(self, preset_id: str) -> None:
        """Show ``preset_id`` from its file's data (also "Reset to preset")."""
        with self.lock:
            if self.closed:
                return
            preset = self.presets[preset_id]
            try:
                self._body_mesh = build_body(preset.body) if preset.body is not None else None
            except ValueError:
                log.exception("cannot build the body of preset %s", preset_id)
                self._body_mesh = None
            self.state = state_from_preset(preset)
            self.errors.clear()
            self._schedule_exact()
            self._dragging = None  # the old handles are gone, and their "end" events with them
            # A preset that gives accelerations is about them: show them from the start.
            self.show_accelerations = "accelerations" in self.state.vectors
            if self.drag_mode not in self.drag_modes():
                self.drag_mode = self.drag_modes()[0]
            with self.client.atomic():
                self.view.build(self.state, self._body_mesh)
                self.panel.build(preset, self.state, self.drag_modes(), self.drag_mode,
                                 self.show_accelerations)
            self.results = compute(self.state, self._body_mesh)
            self.view.fit_to_results(self.results)
            self._render()

    def drag_modes(self) -> list[str]:
        """What the gizmos may move: the vector field(s) of the preset, or the points."""
        assert self.state is not None
        main = "moments" if self.state.wrench else "velocities"
        modes = [main, DRAG_POINTS]
        if "accelerations" in self.state.vectors:
            modes.append("accelerations")
        return modes

    def reset(self) -> None:
        with self.lock:
            if self.state is not None:
                self.load_preset(self.state.preset_id)

    def set_drag_mode(self, mode: str) -> None:
        with self.lock:
            if self.closed or self.state is None or mode not in self.drag_modes():
                return
            self.drag_mode = mode
            if mode == "accelerations":
                self.show_accelerations = True
            self._recompute()

    def set_show_accelerations(self, show: bool) -> None:
        with self.lock:
            if self.closed:
                return
            self.show_accelerations = bool(show)
            self._recompute()

    def edit_field(self, kind: str, index: int, text: str) -> bool:
        """A typed vector. Returns True if accepted; a bad entry leaves the state unchanged."""
        with self.lock:
            if self.closed or self.state is None or kind not in self.state.vectors:
                return False
            if not 0 <= index < self.state.n:
                return False
            try:
                entry = read_entry(text, f"{kind}[{index}]")  # floats and key, no sympy
            except ExpressionError as exc:
                self.errors[(kind, index)] = exc
                with self.client.atomic():
                    self.panel.show_field_errors(self.errors, self.state.labels)
                self.client.flush()
                return False
            self.errors.pop((kind, index), None)
            self.state = self.state.with_entry((kind, index), entry)
            self._schedule_exact()  # before the render: never the previous edit's forms
            self._recompute()
            return True

    def on_gizmo(self, index: int, position: np.ndarray, phase: str) -> None:
        """A drag-handle event (viser thread pool). Recomputes on every "update" event."""
        t0 = time.perf_counter()
        with self._seq_lock:  # not the session lock: counts arrivals while a recompute runs
            self._drag_seq += 1
            seq = self._drag_seq
        with self.lock:
            if self.closed or self.state is None:
                return
            if phase == "start":
                self._dragging = index
                return
            if phase == "update" and seq != self._drag_seq:
                return  # a newer event is queued behind us with a later pose: skip this one
            if phase == "end":
                self._dragging = None
            kind = self.drag_mode
            if kind not in self.state.vectors or not 0 <= index < self.state.n:
                return
            new_values = self.view.value_from_gizmo(kind, index, np.asarray(position, float),
                                                    self.state)
            if not np.all(np.isfinite(new_values)):
                return
            old = self.state.vectors[kind][index]
            changed = not np.array_equal(new_values, old.values)
            if not changed and phase != "end":
                return
            if changed:
                self.state = self.state.with_entry(
                    (kind, index), VectorEntry(format_vector(new_values), new_values, None))
                self.errors.pop((kind, index), None)
                if self._exact_key is not None:  # the first drag event only
                    self._schedule_exact()
            self._recompute()
            self.timing.samples.append(time.perf_counter() - t0)

    def close(self) -> None:
        """Free the session (client disconnected)."""
        with self.lock:
            self.closed = True
            self._exact_key = None
        exact_jobs.cancel(self)

    # ---- update cycle ------------------------------------------------------------------

    def frame(self) -> Frame:
        """What the browser should show now, as plain data."""
        assert self.results is not None
        return Frame(self.results, self.exact, self.exact_pending, dict(self.errors),
                     self.drag_mode, self.show_accelerations, self._dragging)

    def _recompute(self) -> None:
        assert self.state is not None
        self.results = compute(self.state, self._body_mesh)
        self._render()

    def _render(self) -> None:
        frame = self.frame()
        with self.client.atomic():
            self.view.update(frame)
            self.panel.update(frame)
        self.client.flush()

    def _schedule_exact(self) -> None:
        """Ask for the exact forms of the current data, if every input is exact: from the
        pool's cache at once, else :meth:`_deliver_exact` shows them when they come (the
        panel says "computing the exact forms…" meanwhile). Call it *before* rendering new
        data: the render then never shows the forms of older data."""
        assert self.state is not None
        key = exact_key(self.state)
        self._exact_key = key
        if key is None:
            exact_jobs.cancel(self)
            self.exact, self.exact_pending = None, False
            return
        forms = exact_jobs.request(key, self._deliver_exact, owner=self)
        self.exact, self.exact_pending = forms, forms is None

    def _deliver_exact(self, forms: ExactForms) -> None:
        """Exact forms from the pool (its delivery thread): ω and ω̇ first, then the rest.
        Forms for data that have changed since are dropped."""
        with self.lock:
            if self.closed or forms.key != self._exact_key:
                return
            self.exact, self.exact_pending = forms, not forms.complete
            self._render()

    def wait_exact(self, timeout: float = 10.0) -> bool:
        """Block until the pending exact computation finished (for tests)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if not self.exact_pending:
                    return True
            time.sleep(0.01)
        return False

