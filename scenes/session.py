"""One browser tab's session: its problem data and its update cycle.

Flow, in one direction only::

    input (drag a gizmo, type in a field, pick a preset)       on_gizmo / edit_field / load_preset
      -> Session._pending    the latest input of each source, in arrival order
      -> the session's worker (one at a time per session, on a pool shared by all sessions):
         apply the inputs -> State -> compute(state) -> Frame
         -> View.update(frame) + Panel.update(frame)   only what differs from what is shown
         -> flush

The session is the only part that knows the others: the view and the panel get plain data
(:class:`~scenes.state.Frame`) and report the student's actions through callbacks
(``on_gizmo`` and :class:`~scenes.panel.PanelCallbacks`); neither imports this module.

Latest value wins: an event handler only records its input (a handle's latest pose replaces
the one still waiting; a field's latest text replaces its earlier one and moves to the end, so
inputs are applied in the order they were last given) and makes sure one job of this session
is queued on the shared pool. That job takes everything pending, applies it in order,
computes and renders once, flushes, and queues itself again if more arrived meanwhile (at
the back of the pool's queue: busy sessions take turns). Poses that arrive while a render
runs are coalesced; no typed value is lost or applied out of order, and the last input is
what the session ends showing. No thread waits on a session's lock; no thread per session.

Exact results (sympy) are computed in worker processes (:mod:`scenes.exact_jobs`), only when
every input is exact, on preset load and on typed edits — never per drag event. The request
is made before the render of the new data (a preset's forms, computed at start, or any
cached ones show in that very render; else the panel says "computing…"); what a worker
sends later (ω and ω̇ first, then the rest) comes back as one more pending input, shown only
if its key is still the data's. Typed text is read without sympy
(:func:`scenes.state.read_entry`: floats and the canonical texts that key the exact forms).
"""

from __future__ import annotations

import json
import logging
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from kinematics.errors import ExpressionError
from scenes import exact_jobs
from scenes.bodies import Body, shared_body
from scenes.derivation_html import derivation_html
from scenes.exercise_panel import ExerciseCallbacks
from scenes.panel import Panel, PanelCallbacks
from scenes.solve import Attempt, given_html, opens_in_solve
from scenes.state import (
    DerivationKey,
    ExactDerivation,
    ExactForms,
    ExactKey,
    FieldKey,
    Frame,
    PresetTypeset,
    Results,
    State,
    VectorEntry,
    compute,
    derivation_key,
    derivation_of,
    exact_key,
    format_vector,
    read_entry,
    state_from_preset,
    typeset_key,
)
from scenes.view import View

if TYPE_CHECKING:
    import viser

    from scenes.presets import Preset

log = logging.getLogger(__name__)

DRAG_POINTS = "points"
WORKERS = 3
"""Threads of the pool that runs every session's updates (CPU-bound Python under one
interpreter lock: a few are enough; more only contend)."""

_POOL = ThreadPoolExecutor(max_workers=WORKERS, thread_name_prefix="session")


def shutdown_workers() -> None:
    """Stop the update pool (the server is stopping): queued updates are dropped."""
    _POOL.shutdown(wait=False, cancel_futures=True)


@dataclass
class Timing:
    """Server-side latency of drag events: gizmo event received -> scene flushed (seconds)."""

    samples: deque[float] = field(default_factory=lambda: deque(maxlen=2000))

    def median_ms(self) -> float | None:
        if not self.samples:
            return None
        return float(np.median(np.asarray(self.samples))) * 1e3


# ----------------------------------------------------------------------------- inputs


@dataclass(frozen=True)
class _Pose:
    index: int
    position: np.ndarray
    final: bool
    """The release ("end") pose: applied and rendered even if the handle did not move."""
    epoch: int
    received: float


@dataclass(frozen=True)
class _Text:
    kind: str
    index: int
    text: str
    epoch: int


@dataclass(frozen=True)
class _Preset:
    preset_id: str | None
    """None: "Reset to preset" (the one shown when the reset is applied)."""


@dataclass(frozen=True)
class _Exact:
    generation: int
    result: ExactForms


@dataclass(frozen=True)
class _Display:
    what: str
    """"present" (presentation mode) or "handles" (the drag handles shown)."""
    on: bool


@dataclass(frozen=True)
class _Check:
    label: str
    text: str
    epoch: int


@dataclass(frozen=True)
class _Reveal:
    label: str
    epoch: int


@dataclass(frozen=True)
class _Mode:
    explore: bool
    epoch: int


@dataclass(frozen=True)
class _Download:
    epoch: int


@dataclass(frozen=True)
class _Derivation:
    shown: bool


@dataclass(frozen=True)
class _Delivered:
    """A worker's exact derivation or typeset answers (shown only if still the data's)."""

    result: ExactDerivation | PresetTypeset


_Input = Any  # one of the input types above, or a drag mode (str) / show-acc flag (bool)


class Session:
    """One browser tab: its state, its scene (:class:`View`) and its panel (:class:`Panel`)."""

    def __init__(self, client: viser.ClientHandle, presets: Mapping[str, Preset],
                 preset_id: str | None = None, *, css: str = "", present: bool = False
                 ) -> None:
        if not presets:
            raise ValueError("no presets to show")
        self.client = client
        self.presets = presets
        self.lock = threading.RLock()
        """Held while inputs are applied and rendered (by one thread at a time)."""
        self.closed = False
        self.state: State | None = None
        self.results: Results | None = None
        self.exact: ExactForms | None = None
        self.exact_pending = False
        self.drag_mode = "velocities"
        self.show_accelerations = False
        self.errors: dict[FieldKey, ExpressionError] = {}
        self.attempt: Attempt | None = None
        """The student's work on the preset's parts (None: the preset has none)."""
        self.show_derivation = False
        self._derivation_for: Any = None
        self._derivation_html = ""
        self._derivation_key: DerivationKey | None = None
        """The exact derivation asked of the pool (None: none asked, the data inexact)."""
        self.exact_derivation: ExactDerivation | None = None
        """The pool's exact derivation of ``_derivation_key`` (None: not arrived yet)."""
        self.typeset: PresetTypeset | None = None
        """The preset's answers and given data typeset by the pool (None: not arrived yet;
        the panel writes decimals meanwhile)."""
        self.timing = Timing()
        self.renders = 0
        self._body: Body | None = None
        self._exact_generation = 0
        self._exact_key: ExactKey | None = None
        """The key of the exact forms the data need (None: not every input is exact)."""
        self._epoch = 0
        """Preset loads applied: inputs given for an earlier preset's handles are dropped."""
        self._dragging: int | None = None
        self._pending: OrderedDict[tuple[Any, ...], _Input] = OrderedDict()
        self._pending_lock = threading.Lock()
        self._scheduled = False
        with self.lock:
            self.view = View(client, on_gizmo=self.on_gizmo)
            self.view.present = present
            self.panel = Panel(client, presets, PanelCallbacks(
                preset_chosen=self.load_preset,
                reset=self.reset,
                drag_mode_chosen=self.set_drag_mode,
                show_accelerations=self.set_show_accelerations,
                field_edited=self.edit_field,
                presentation=self.set_presentation,
                show_handles=self.set_show_handles,
                show_derivation=self.set_show_derivation,
            ), css=css, present=present, exercise=ExerciseCallbacks(
                check=self.check_part, reveal=self.reveal_part, explore=self.to_explore,
                solve=self.to_solve, download=self.download))
            if preset_id is None or preset_id not in presets:
                preset_id = next(iter(presets))
            self._apply_preset(preset_id)

    # ---- inputs (any thread; they only record and return) -------------------------------

    def load_preset(self, preset_id: str) -> None:
        """Show ``preset_id`` from its file's data (inputs still pending are dropped)."""
        if preset_id in self.presets:
            self._put(("preset",), _Preset(preset_id), drop_pending=True)

    def reset(self) -> None:
        """"Reset to preset": the current preset's data again."""
        self._put(("preset",), _Preset(None), drop_pending=True)

    def set_drag_mode(self, mode: str) -> None:
        self._put(("mode",), str(mode))

    def set_show_accelerations(self, show: bool) -> None:
        self._put(("show_acc",), bool(show))

    def set_presentation(self, on: bool) -> None:
        """Presentation mode on or off (the scene is drawn again at its sizes)."""
        self._put(("present",), _Display("present", bool(on)))

    def set_show_handles(self, on: bool) -> None:
        self._put(("handles",), _Display("handles", bool(on)))

    def edit_field(self, kind: str, index: int, text: str) -> None:
        """A typed vector (applied by the worker; a bad entry leaves the data unchanged)."""
        self._put(("field", kind, index), _Text(kind, index, str(text), self._epoch))

    def check_part(self, label: str, text: str) -> None:
        """Check the answer to a part (graded by the worker, on the server)."""
        self._put(("check", label), _Check(label, str(text), self._epoch))

    def reveal_part(self, label: str) -> None:
        self._put(("reveal", label), _Reveal(label, self._epoch))

    def to_explore(self) -> None:
        """Leave Solve mode: everything shown (counts as revealing every part)."""
        self._put(("mode",), _Mode(True, self._epoch), drop_pending=True)

    def to_solve(self) -> None:
        """Back to Solve mode: the preset's data again, a new attempt."""
        self._put(("mode",), _Mode(False, self._epoch), drop_pending=True)

    def download(self) -> None:
        """"Download my answers": the answer sheet of the attempt, saved by the browser."""
        self._put(("download",), _Download(self._epoch))

    def set_show_derivation(self, shown: bool) -> None:
        self._put(("derivation",), _Derivation(bool(shown)))

    @property
    def solving(self) -> bool:
        """Solve mode: the data are fixed, only what the attempt allows is shown."""
        return self.attempt is not None and not self.attempt.explore

    def on_gizmo(self, index: int, position: np.ndarray, phase: str) -> None:
        """A drag-handle event (viser's event loop: returns at once)."""
        if phase == "start":
            self._dragging = index
            return
        self._put(("pose", index), _Pose(index, np.asarray(position, float).copy(),
                                         phase == "end", self._epoch, time.perf_counter()))

    def close(self) -> None:
        """Free the session (client disconnected): pending work is dropped, nothing more is
        sent, and the data are let go."""
        with self._pending_lock:
            self.closed = True
            self._pending.clear()
        with self.lock:  # a render in progress finishes first
            self._exact_generation += 1
            self._exact_key = None
            self.state = self.results = self.exact = None
            self.errors.clear()
            self._body = None
        exact_jobs.cancel(self)
        exact_jobs.cancel(self._derivation_owner)
        exact_jobs.cancel(self._typeset_owner)

    @property
    def _derivation_owner(self) -> tuple[Session, str]:
        """This session's owner of derivation jobs (one request at a time: latest wins)."""
        return (self, "derivation")

    @property
    def _typeset_owner(self) -> tuple[Session, str]:
        return (self, "typeset")

    def _put(self, key: tuple[Any, ...], item: _Input, *, drop_pending: bool = False) -> None:
        with self._pending_lock:
            if self.closed:
                return
            if drop_pending:
                self._pending.clear()
            self._pending.pop(key, None)  # the latest value, at the end of the queue
            self._pending[key] = item
            if self._scheduled:
                return
            self._scheduled = True
        self._submit()

    def _submit(self) -> None:
        try:
            _POOL.submit(self._drain)
        except RuntimeError:  # the pool is shut down: the server is stopping
            with self._pending_lock:
                self._pending.clear()
                self._scheduled = False

    # ---- the worker ----------------------------------------------------------------------

    def _drain(self) -> None:
        """One turn of this session's worker: everything pending, one render."""
        try:
            with self._pending_lock:
                batch = list(self._pending.values())
                self._pending.clear()
            if batch and not self.closed:
                with self.lock:
                    if not self.closed:
                        self._apply(batch)
        except Exception:  # noqa: BLE001 - one bad update must not stop the session
            if not self.closed:
                log.exception("session update failed")
        finally:
            with self._pending_lock:
                again = bool(self._pending) and not self.closed
                self._scheduled = again
            if again:
                self._submit()

    def _apply(self, batch: list[_Input]) -> None:
        assert self.state is not None
        recompute = render = schedule_exact = False
        poses: list[float] = []
        for item in batch:
            if isinstance(item, _Preset):
                self._apply_preset(item.preset_id or self.state.preset_id)
                recompute = render = schedule_exact = False  # done by the load itself
            elif isinstance(item, _Mode):
                if item.epoch == self._epoch and self.attempt is not None:
                    self._apply_mode(item.explore)
                    recompute = render = schedule_exact = False
            elif isinstance(item, _Check | _Reveal):
                if item.epoch == self._epoch and self.attempt is not None:
                    try:
                        if isinstance(item, _Check):
                            self.attempt.check(item.label, item.text)
                        else:
                            self.attempt.reveal(item.label)
                    except KeyError:
                        pass  # no such part (a stale or forged event)
                    render = True
            elif isinstance(item, _Download):
                if item.epoch == self._epoch and self.attempt is not None:
                    self._send_answers()
            elif isinstance(item, _Derivation):
                self.show_derivation = item.shown
                render = True
            elif isinstance(item, _Delivered):
                render |= self._delivered(item.result)
            elif self.solving and isinstance(item, _Pose | _Text):
                pass  # Solve mode: the data are fixed
            elif isinstance(item, _Pose):
                if item.epoch == self._epoch:
                    moved = self._apply_pose(item)
                    if item.final and self._dragging == item.index:
                        self._dragging = None
                    recompute |= moved
                    render |= moved or item.final
                    poses.append(item.received)
            elif isinstance(item, _Text):
                if item.epoch == self._epoch and self._apply_text(item):
                    recompute = render = schedule_exact = True
                else:
                    render = True  # the error shown (or taken away)
            elif isinstance(item, _Exact):
                if (item.generation == self._exact_generation
                        and item.result.key == self._exact_key):
                    self.exact = item.result
                    self.exact_pending = not item.result.complete
                    render = True
            elif isinstance(item, _Display):
                if item.what == "handles":
                    self.view.show_handles = item.on
                    render = True
                elif item.on != self.view.present:
                    self.view.present = item.on
                    self.panel.set_presentation(item.on)
                    self._rebuild_view()
                    recompute = render = False  # done by the rebuild
            elif isinstance(item, bool):
                self.show_accelerations = item
                recompute = render = True
            elif isinstance(item, str) and item in self.drag_modes():
                self.drag_mode = item
                if item == "accelerations":
                    self.show_accelerations = True
                recompute = render = True
        if schedule_exact:
            self._request_exact()
        if recompute:
            self.results = compute(self.state, self._body)
        if render:
            self._render()
            now = time.perf_counter()
            self.timing.samples.extend(now - t for t in poses)

    def _apply_pose(self, pose: _Pose) -> bool:
        """A handle's pose into the data; True if the data changed."""
        assert self.state is not None
        kind = self.drag_mode
        if kind not in self.state.vectors or not 0 <= pose.index < self.state.n:
            return False
        new_values = self.view.value_from_gizmo(kind, pose.index, pose.position, self.state)
        if not np.all(np.isfinite(new_values)):
            return False
        if np.array_equal(new_values, self.state.vectors[kind][pose.index].values):
            return False
        self.state = self.state.with_entry(
            (kind, pose.index), VectorEntry(format_vector(new_values), new_values, None))
        self.errors.pop((kind, pose.index), None)
        self._new_exact()  # inexact data now: nothing exact to show
        return True

    def _apply_text(self, item: _Text) -> bool:
        """A typed vector into the data; False (and the error noted) if it is refused."""
        assert self.state is not None
        key = (item.kind, item.index)
        if item.kind not in self.state.vectors or not 0 <= item.index < self.state.n:
            return False
        try:
            entry = read_entry(item.text, f"{item.kind}[{item.index}]")  # no sympy
        except ExpressionError as exc:
            self.errors[key] = exc
            return False
        self.errors.pop(key, None)
        self.state = self.state.with_entry(key, entry)
        return True

    def _send_answers(self) -> None:
        assert self.attempt is not None
        doc = self.attempt.document()
        content = (json.dumps(doc, ensure_ascii=False, indent=2) + "\n").encode("utf-8")
        try:
            # save_immediately: saved at once (else viser only shows a link in a notice).
            self.client.send_file_download(f"answers-{self.attempt.preset.id}.json", content,
                                           save_immediately=True)
        except AttributeError:
            log.warning("this client cannot download files")

    def _apply_mode(self, explore: bool) -> None:
        """Explore (the attempt's parts all count as revealed) or Solve again (a new
        attempt): the preset is shown again in that mode."""
        assert self.state is not None and self.attempt is not None
        if explore:
            self.attempt.to_explore()
            self._apply_preset(self.state.preset_id, attempt=self.attempt)
        else:
            self._apply_preset(self.state.preset_id,
                               attempt=Attempt(self.presets[self.state.preset_id]))

    def _apply_preset(self, preset_id: str, attempt: Attempt | None = None) -> None:
        """Show ``preset_id`` from its file's data: an exercise in Solve mode, anything else
        in Explore (or in the mode of ``attempt``)."""
        preset = self.presets[preset_id]
        if attempt is None and preset.parts:
            attempt = Attempt(preset, explore=not opens_in_solve(preset))
            if attempt.explore:
                attempt.to_explore()
        self.attempt = attempt
        self._derivation_for = None
        self._derivation_key = None  # asked again (from the cache) by the next render
        self.exact_derivation = None
        self._request_typeset(preset)
        try:
            self._body = shared_body(preset.body) if preset.body is not None else None
        except ValueError:
            log.exception("cannot build the body of preset %s", preset_id)
            self._body = None
        self._epoch += 1
        self.state = state_from_preset(preset)
        self.errors.clear()
        self._dragging = None  # the old handles are gone, and their "end" events with them
        # A preset that gives accelerations is about them: show them from the start.
        self.show_accelerations = "accelerations" in self.state.vectors
        if self.drag_mode not in self.drag_modes():
            self.drag_mode = self.drag_modes()[0]
        if self.solving:
            self._new_exact()  # Solve mode shows no results: nothing exact until Explore
        else:
            self._request_exact()
        self.results = compute(self.state, self._body)
        with self.client.atomic():
            self.view.build(self.state, self._body.mesh if self._body is not None else None,
                            self.drag_mode, handles=not self.solving)
            self.panel.build(preset, self.state, self.drag_modes(), self.drag_mode,
                             self.show_accelerations, solve=self.solving)
            self.view.fit_to_results(self.results, solve=self.solving)
            self._render()

    def _rebuild_view(self) -> None:
        """The scene drawn again for the current data (after a change of its sizes)."""
        assert self.state is not None
        self.results = compute(self.state, self._body)
        with self.client.atomic():
            self.view.build(self.state, self._body.mesh if self._body is not None else None,
                            self.drag_mode)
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

    # ---- update cycle ------------------------------------------------------------------

    def frame(self) -> Frame:
        """What the browser should show now, as plain data."""
        assert self.results is not None
        solve = self.attempt.view() if self.attempt is not None else None
        return Frame(self.results, self.exact, self.exact_pending, dict(self.errors),
                     self.drag_mode, self.show_accelerations, self._dragging, solve)

    def _derivation(self, frame: Frame) -> str:
        """The derivation section's HTML: computed only while it is shown, and again only
        when the data changed (decimals, in-process: a few ms)."""
        if not self.show_derivation:
            return ""
        solve = frame.solve
        if solve is not None:
            missing = [k for k, flags in solve.given.items() if not all(flags)]
            if missing:
                return ('<p class="k8-help">The steps use every datum: answer or reveal the '
                        "parts that ask for data first.</p>")
            if not solve.steps:
                return ('<p class="k8-help">Answer or reveal a part to see the steps that '
                        "explain it.</p>")
        steps = None if solve is None else solve.steps
        key = derivation_key(frame.state)
        if key != self._derivation_key:
            self._request_derivation(key)
        exact = self.exact_derivation
        if exact is None or exact.key != key or exact.derivation is None:
            exact = None
        pending = exact is None and key is not None and self.exact_derivation is None
        last = self._derivation_for
        if (last is None or last[0] is not frame.state or last[1] != steps
                or last[2] is not exact or last[3] != pending):
            d = derivation_of(frame.state) if exact is None else exact.derivation
            self._derivation_html = (
                derivation_html(d, steps, pending=pending) if d is not None
                else f'<p class="k8-help">No derivation: {frame.results.error or "?"}</p>')
            # states are never changed in place
            self._derivation_for = (frame.state, steps, exact, pending)
        return self._derivation_html

    def _request_derivation(self, key: DerivationKey | None) -> None:
        """Ask the pool for the exact derivation of ``key`` (the data's, every input exact;
        None: a drag made them inexact, nothing is asked and the earlier request is
        dropped). A cached one is shown by this render; else the decimals are, and the
        pool's delivery comes back as one more input."""
        self._derivation_key = key
        self.exact_derivation = None
        owner = self._derivation_owner
        if key is None:
            exact_jobs.cancel(owner)
            return

        def deliver(result: ExactDerivation) -> None:  # the pool's delivery thread
            if not self.closed:
                self._put(("derivation_result",), _Delivered(result))

        result = exact_jobs.request(key, deliver, owner=owner)
        assert result is None or isinstance(result, ExactDerivation)
        self.exact_derivation = result

    def _request_typeset(self, preset: Preset) -> None:
        """Ask the pool for ``preset``'s answers and given data typeset (computed at start
        for every exercise: normally in the cache)."""
        key = typeset_key(preset)
        if self.typeset is not None and self.typeset.key == key:
            return
        self.typeset = None
        if key is None:
            exact_jobs.cancel(self._typeset_owner)
            return

        def deliver(result: PresetTypeset) -> None:
            if not self.closed:
                self._put(("typeset_result", result.key), _Delivered(result))

        result = exact_jobs.request(key, deliver, owner=self._typeset_owner)
        assert result is None or isinstance(result, PresetTypeset)
        self.typeset = result

    def _delivered(self, result: ExactDerivation | PresetTypeset) -> bool:
        """A worker's derivation or typeset answers: kept if still the data's (a result for
        data since changed is dropped); True if the panel must show it."""
        assert self.state is not None
        if isinstance(result, ExactDerivation):
            if result.key != self._derivation_key:
                return False
            self.exact_derivation = result
            return self.show_derivation
        if result.key != typeset_key(self.presets[self.state.preset_id]):
            return False
        self.typeset = result
        return True

    def _render(self) -> None:
        frame = self.frame()
        with self.client.atomic():
            self.view.update(frame)
            self.panel.update(frame)
            if self.attempt is not None:
                self.panel.exercise.update(
                    self.attempt.progress, self.attempt.earned(),
                    None if self.typeset is None else self.typeset.answers)
            self.panel.show_given(
                given_html(self.attempt.preset, frame.solve.given,
                           None if self.typeset is None else self.typeset.given)
                if self.attempt is not None and frame.solve is not None else "")
            self.panel.show_derivation(self._derivation(frame))
        self.client.flush()
        self.renders += 1

    def _new_exact(self) -> None:
        """The data changed: exact forms computed (or being computed) for the old are stale;
        the pool drops this session's request (once: later drag events find none)."""
        self._exact_generation += 1
        self.exact = None
        self.exact_pending = False
        if self._exact_key is not None:
            self._exact_key = None
            exact_jobs.cancel(self)

    def _request_exact(self) -> None:
        """Ask the pool for the exact forms of the new data, if every input is exact: cached
        forms are shown by the render that follows; else the panel says they are pending and
        the pool's delivery comes back as one more input. Cheap (a lookup and a queued job):
        it never delays the decimals."""
        assert self.state is not None
        self._new_exact()
        key = exact_key(self.state)
        if key is None:
            return
        self._exact_key = key
        generation = self._exact_generation

        def deliver(forms: ExactForms) -> None:  # the pool's delivery thread
            if generation == self._exact_generation and not self.closed:
                self._put(("exact",), _Exact(generation, forms))

        forms = exact_jobs.request(key, deliver, owner=self)
        assert forms is None or isinstance(forms, ExactForms)
        self.exact, self.exact_pending = forms, forms is None

    # ---- for tests and benchmarks -------------------------------------------------------

    def wait_idle(self, timeout: float = 10.0) -> bool:
        """Block until every input given so far has been applied and rendered."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._pending_lock:
                if not self._scheduled and not self._pending:
                    return True
            time.sleep(0.002)
        return False

    def wait_exact(self, timeout: float = 10.0) -> bool:
        """Block until the pending exact computation finished and was shown (for tests)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.wait_idle(max(0.0, deadline - time.monotonic())):
                with self.lock:
                    if not self.exact_pending:
                        return True
            time.sleep(0.01)
        return False
