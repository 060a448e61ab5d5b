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

import dataclasses
import json
import logging
import math
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from kinematics.errors import ExpressionError, KinematicsError
from kinematics.forward import snap_to_rigid
from kinematics.proofs import (
    InertiaEllipsoid,
    InertiaTrack,
    inertia_along,
    inertia_ellipsoid,
    live_identities,
    orthogonal_strain,
    trace_form_diagnosis,
    wrench_trace_check,
)
from kinematics.sweep import FrameSweep, frame_sweep
from scenes import exact_jobs, fastprops
from scenes.bodies import Body, shared_body
from scenes.camera import panel_px
from scenes.derivation_html import derivation_html
from scenes.ellipsoid_view import EllipsoidView
from scenes.exercise_panel import ExerciseCallbacks
from scenes.export import problem_json, solution_page
from scenes.identities_panel import IdentitiesCallbacks, IdentitiesPanel, WrenchPanel
from scenes.lab import Lab, LabInput
from scenes.motion_panel import MotionCallbacks, MotionPanel
from scenes.motion_view import MotionView
from scenes.panel import Panel, PanelCallbacks, set_value
from scenes.player import TICK_HZ, Player, Refusal, Track, track_of
from scenes.presets import PresetError, preset_from_upload
from scenes.results_html import esc, field_label
from scenes.snap_panel import Moved, SnapCallbacks, SnapPanel
from scenes.snap_view import SnapView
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
    dragged_entry,
    exact_key,
    format_vector,
    read_entry,
    state_from_preset,
    typeset_key,
)
from scenes.sweep_panel import AXES, GRID_DEGREES, SweepCallbacks, SweepPanel
from scenes.sweep_view import TurnedFrame
from scenes.ticker import Ticker
from scenes.view import View

if TYPE_CHECKING:
    import viser

    from scenes.presets import Preset

log = logging.getLogger(__name__)

DRAG_POINTS = "points"
WORKERS = 1
"""Threads of the pool that runs every session's updates (CPU-bound Python under one
interpreter lock: a few are enough; more only contend)."""

fastprops.share_prop_hints()  # every tab's handles: type hints computed once per class
fastprops.short_gui_ids()  # compressible element ids: a new tab's bytes on the wire

_POOL = ThreadPoolExecutor(max_workers=WORKERS, thread_name_prefix="session")
CAMERA_INTERVAL = 0.1
"""At most one label layout per this many seconds per tab for its camera moves (latest
camera wins; the last one of a move is always laid out)."""


_TICKER = Ticker(TICK_HZ)
"""The clock of every playing animation (one thread for the server)."""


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
class _Camera:
    """The client's camera as it last reported it (orbit, zoom, pan, resize)."""

    position: tuple[float, float, float]
    wxyz: tuple[float, float, float, float]
    fov: float
    width: float
    height: float


@dataclass(frozen=True)
class _Derivation:
    shown: bool


@dataclass(frozen=True)
class _Delivered:
    """A worker's exact derivation or typeset answers (shown only if still the data's)."""

    result: ExactDerivation | PresetTypeset


@dataclass(frozen=True)
class _Play:
    action: str
    """"play", "pause", "rewind", "speed" (``value``) or "paths" (``value`` 1 or 0)."""
    value: float
    epoch: int


@dataclass(frozen=True)
class _Tick:
    """The ticker's call while the motion plays: show the instant it is now."""


_TICK = _Tick()


@dataclass(frozen=True)
class _Upload:
    name: str
    content: bytes


@dataclass(frozen=True)
class _Export:
    what: str
    """"problem" (the JSON the command line reads) or "solution" (the derivation's page)."""
    epoch: int


@dataclass(frozen=True)
class _Sweep:
    axis: str | None
    degrees: float | None


SNAP_TO_SINGULAR_DEG = 0.6
"""A frame angle this close to a singular one (degrees) is taken as that angle exactly: the
slider moves in whole degrees, the singular angles are not whole."""


@dataclass(frozen=True)
class _Strain:
    """Replace the velocities by a non-rigid strain keeping tr(PṖᵀ) (Exercise 8.4)."""

    epoch: int


@dataclass(frozen=True)
class _Toggle:
    what: str
    """"ellipsoid" (J's ellipsoid drawn) or "along" (J̇, J̈ checked while playing)."""
    on: bool


LIVE_OFF = ("Tick “Show the identities live” to see both sides of each identity for the "
            "data on screen.")

WRENCH_OFF = "Tick “Show D’s diagnosis live” to see when and why D fails for these points."

FD_EVERY = 4
"""The finite-difference check of J along a playing motion is computed at every 4th instant
of the track (91 of 361: its text changes five times a second at ×1)."""


@dataclass(frozen=True)
class _Snap:
    undo: bool
    """False: snap to the nearest rigid motion; True: undo the last snap."""
    epoch: int


_Input = Any  # one of the input types above, or a drag mode (str) / show-acc flag (bool)


def _same_values(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    if a is None or b is None:
        return a is b
    if a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes():
        return True  # the usual case, a few times cheaper than array_equal (-0.0 is 0.0)
    return bool(np.array_equal(a, b))


class Session:
    """One browser tab: its state, its scene (:class:`View`) and its panel (:class:`Panel`)."""

    def __init__(self, client: viser.ClientHandle, presets: Mapping[str, Preset],
                 preset_id: str | None = None, *, css: str = "", present: bool = False,
                 preset_notes: Sequence[str] = ()) -> None:
        if not presets:
            raise ValueError("no presets to show")
        self.client = client
        self.presets = presets
        self._builtin_ids = frozenset(presets)
        self._css = css
        self.lock = threading.RLock()
        """Held while inputs are applied and rendered (by one thread at a time)."""
        self.closed = False
        self.state: State | None = None
        self._opened: State | None = None
        """The state the preset opened with (:meth:`_data_changed`)."""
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
        self.player: Player | None = None
        """The motion being played (or paused), with its track; None: not playing."""
        self.play_refusal: Refusal | None = None
        self._play_speed = 1.0
        self._play_paths = True
        self._sweep_axis = "z"
        self._sweep_degrees = 0.0
        self._sweep_active = False
        """The student has used the frame-rotation controls (the sweep is computed only then:
        it is not free, and most never open it)."""
        self._sweep_for: tuple[Any, ...] | None = None
        self._sweep: FrameSweep | None = None
        self._sweep_reason = ""
        """Why the data have no sweep (kept with the cached sweep: every render says it)."""
        self._snap_undo: tuple[State, list[Moved]] | None = None
        """The data before the last snap and how far it moved each vector (until the data
        change again)."""
        self._camera_latest: _Camera | None = None
        self._camera_put = -1e9
        """When a camera was last handed to the worker (time.monotonic)."""
        self._camera_timer: Any = None
        """The event loop's delayed hand-over of the latest camera, while one is due."""
        self.camera_layouts = 0
        """Label layouts done for camera moves (for tests and benchmarks)."""
        self.show_ellipsoid = False
        self.check_along = False
        """Compare J̇, J̈ with finite differences while the motion plays (costs a panel
        update every few frames: off unless asked for, or the preset opens the identities)."""
        self.identities_live = False
        """Compute the identities on every render (the preset opens their folder, or the
        student asked: a closed folder costs a drag nothing)."""
        self.wrench_live = False
        self._ellipsoid_for: tuple[bytes, InertiaEllipsoid | None] | None = None
        """J's ellipsoid of the points (by their bytes): a velocity drag does not redo it."""
        self._inertia_track: InertiaTrack | None = None
        """J along the playing motion, every :data:`FD_EVERY`-th instant (Exercise 8.9)."""
        # One atomic block for the whole build: viser wakes its event loop for every message
        # queued outside one (a write to a socket each, ~250 per tab), and the browser gets
        # the tab in one piece.
        fastprops.widen_window(client)
        with self.lock, client.atomic():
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
            self.motion_view = MotionView(client.scene)
            self.motion_panel = MotionPanel(client.gui, MotionCallbacks(
                play=self.play_motion, rewind=lambda: self._put(
                    ("play", "rewind"), _Play("rewind", 0.0, self._epoch)),
                speed=lambda x: self._put(("play", "speed"), _Play("speed", x, self._epoch)),
                paths=lambda on: self._put(("play", "paths"),
                                           _Play("paths", float(on), self._epoch))),
                order=self.panel.order_after_results(2 / 3))
            self.snap_view = SnapView(client.scene)
            self.snap_panel = SnapPanel(client.gui, SnapCallbacks(
                snap=lambda: self._put(("snap",), _Snap(False, self._epoch)),
                undo=lambda: self._put(("snap",), _Snap(True, self._epoch))),
                order=self.panel.order_after_results(1 / 3))
            self.turned_frame = TurnedFrame(client.scene)
            self.ellipsoid_view = EllipsoidView(client.scene)
            self.identities_panel = IdentitiesPanel(client.gui, IdentitiesCallbacks(
                strain=lambda: self._put(("strain",), _Strain(self._epoch)),
                ellipsoid=lambda on: self._put(("ellipsoid",), _Toggle("ellipsoid", bool(on))),
                along=lambda on: self._put(("along",), _Toggle("along", bool(on))),
                live=lambda on: self._put(("live",), _Toggle("live", bool(on)))),
                order=self.panel.order_after_results(0.3))
            self.wrench_panel = WrenchPanel(
                client.gui, lambda on: self._put(("wrench_live",), _Toggle("wrench", bool(on))),
                order=self.panel.order_after_results(0.31))
            after = self.panel.order_after_results
            self.lab = Lab(client, lambda item: self._put(item.key, dataclasses.replace(
                item, epoch=self._epoch)), orders=(after(1 / 12), after(1 / 6), after(1 / 4)))
            self.sweep_panel = SweepPanel(client.gui, SweepCallbacks(
                axis=lambda a: self._put(("sweep", "axis"), _Sweep(str(a), None)),
                angle=lambda d: self._put(("sweep", "angle"), _Sweep(None, float(d)))),
                order=self.panel.order_after_results(5 / 6))
            gui = client.gui
            # A teacher's files that did not load (--presets-dir), and a file of one's own.
            notes = "".join(f"<li>{esc(n)}</li>" for n in preset_notes)
            self.preset_notes = gui.add_html(
                f'<div class="k8-preset-notes">⚠ Preset files not loaded (fix them and '
                f"restart):<ul>{notes}</ul></div>" if notes else "",
                order=self.panel.order_after_preset(1 / 3))
            self.export_folder = gui.add_folder("Files (export, open)", expand_by_default=False,
                                                order=self.panel.order_after_results(11 / 12))
            with self.export_folder:
                self.export_problem = gui.add_button(
                    "Download problem (JSON)",
                    hint="The data on screen, as `python -m kinematics analyze FILE` reads them")
                self.export_solution = gui.add_button(
                    "Download worked solution (HTML)",
                    hint="The derivation step by step, a page any browser shows")
                self.upload = gui.add_upload_button(
                    "Open preset file (.toml)", mime_type=".toml",
                    hint="Load a preset file of your own into this tab only")
                self.upload_status = gui.add_html("")
            self._upload_status = ""

            async def on_upload(event: Any) -> None:
                if getattr(event, "client", None) is not None:
                    file = event.target.value
                    self._put(("upload",), _Upload(str(file.name), bytes(file.content)),
                              drop_pending=True)

            self.upload.on_upload(on_upload)

            async def on_export(event: Any) -> None:
                if getattr(event, "client", None) is not None:
                    what = "problem" if event.target is self.export_problem else "solution"
                    self._put(("export", what), _Export(what, self._epoch))

            self.export_problem.on_click(on_export)
            self.export_solution.on_click(on_export)
            if preset_id is None or preset_id not in presets:
                preset_id = next(iter(presets))
            self._apply_preset(preset_id)
        # viser keeps the last frame it sent a tab (the whole build) until it sends another.
        fastprops.release_last_frame(client, self.upload_status._impl.uuid)
        on_camera = getattr(getattr(client, "camera", None), "on_update", None)
        if on_camera is not None:
            on_camera(self._on_camera)

    # ---- the camera (viser's event loop) ----------------------------------------------------

    async def _on_camera(self, camera: Any) -> None:
        """The browser's camera moved: keep the latest and hand it to the worker at most
        once per ``CAMERA_INTERVAL`` (async: it runs on viser's event loop, where it only
        records, never waits and never lays anything out)."""
        try:
            state = camera._state  # one consistent snapshot (viser replaces it per message)
            latest = _Camera(
                tuple(float(v) for v in state.position),  # type: ignore[arg-type]
                tuple(float(v) for v in state.wxyz),  # type: ignore[arg-type]
                float(state.fov), float(state.image_width), float(state.image_height))
        except (AttributeError, TypeError, ValueError):
            return
        self._camera_latest = latest
        if self._camera_timer is not None:
            return  # a hand-over is due: it takes the latest
        wait = self._camera_put + CAMERA_INTERVAL - time.monotonic()
        if wait <= 0:
            self._hand_camera()
        else:
            import asyncio

            self._camera_timer = asyncio.get_running_loop().call_later(
                wait, self._hand_camera)

    def _hand_camera(self) -> None:
        self._camera_timer = None
        latest = self._camera_latest
        if latest is None or self.closed:
            return
        self._camera_put = time.monotonic()
        self._put(("camera",), latest)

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

    def play_motion(self, on: bool) -> None:
        """Play (or pause) the motion of the current data."""
        self._put(("play",), _Play("play" if on else "pause", 0.0, self._epoch))

    def _tick(self) -> None:  # the ticker's thread: record and return
        self._put(("tick",), _TICK)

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
        _TICKER.remove(self)
        with self._pending_lock:
            self.closed = True
            self._pending.clear()
        with self.lock:  # a render in progress finishes first
            self._exact_generation += 1
            self._exact_key = None
            self.state = self.results = self.exact = None
            self.errors.clear()
            self._body = None
        self.lab.close()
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
        recompute = render = schedule_exact = render_lab = False
        poses: list[float] = []
        for item in batch:
            if isinstance(item, _Tick):
                self._show_instant()
                continue
            if isinstance(item, _Play):
                if item.epoch == self._epoch:
                    render |= self._apply_play(item)
                continue
            if isinstance(item, _Upload):
                self._apply_upload(item)
                recompute = render = schedule_exact = False  # the load renders itself
                continue
            if isinstance(item, _Export):
                if item.epoch == self._epoch and not self.solving:
                    self._send_export(item.what)
                continue
            if isinstance(item, _Sweep):
                if item.axis is not None and item.axis in AXES:
                    self._sweep_axis = item.axis
                if item.degrees is not None and 0.0 <= item.degrees <= 360.0:
                    self._sweep_degrees = item.degrees
                self._sweep_active = True
                render = True
                continue
            if isinstance(item, _Toggle):
                if item.what == "ellipsoid":
                    self.show_ellipsoid = item.on
                    render = True
                elif item.what == "live":
                    self.identities_live = item.on
                    render = True
                elif item.what == "wrench":
                    self.wrench_live = item.on
                    render = True
                else:
                    self.check_along = item.on
                    self._start_inertia_track()
                continue
            if isinstance(item, _Strain):
                if item.epoch == self._epoch and not self.solving and self._apply_strain():
                    recompute = render = True
                continue
            if isinstance(item, LabInput):
                if item.epoch == self._epoch and not self.solving and not self.state.wrench:
                    changed = self._apply_lab(item)
                    recompute |= changed
                    schedule_exact |= changed
                    lab_only = item.action in ("noise", "seed") and not changed
                    render_lab |= lab_only
                    render |= not lab_only  # the noise alone: only the lab's parts
                continue
            if isinstance(item, _Snap):
                if item.epoch == self._epoch and not self.solving:
                    changed = self._apply_snap(item.undo)
                    recompute |= changed
                    render |= changed
                    schedule_exact |= changed and item.undo
                continue
            if self._snap_undo is not None and isinstance(item, _Pose | _Text | _Preset
                                                          | _Mode):
                self._drop_snap()
                render = True
            if self.player is not None and self._stops_motion(item):
                self._stop_motion()
                render = True
            if isinstance(item, _Preset):
                if item.preset_id is None:  # Reset to preset: the data, not the mode
                    self._apply_preset(self.state.preset_id, attempt=self.attempt)
                else:
                    self._apply_preset(item.preset_id)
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
            elif isinstance(item, _Camera):
                moved = self.view.follow_camera(item.position, item.wxyz, item.fov,
                                                item.width, item.height)
                # The panel's width follows the screen, as the view normalises it: a canvas
                # viser draws at a lowered pixel ratio (slow frames) is the full screen, so
                # the panel does not jump with it; a window made smaller narrows it.
                if self.view.present:
                    self.panel.set_width(panel_px(self.view.screen().width, True))
                self.camera_layouts += 1
                if moved and not render:
                    self.client.flush()
            elif isinstance(item, _Derivation):
                self.show_derivation = item.shown
                render = True
            elif isinstance(item, _Delivered):
                render |= self._delivered(item.result)
            elif self.solving and isinstance(item, _Pose | _Text):
                pass  # Solve mode: the data are fixed
            elif isinstance(item, _Pose):
                if self.player is not None and self.player.playing:
                    continue  # a pose in flight when playing started: the handles are off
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
                    self.panel.set_presentation(item.on,
                                                panel_px(self.view.screen().width, item.on))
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
        if recompute and self.lab.forward_on:
            self.state = self.lab.drive(self.state)  # the motion sets the velocities
        if schedule_exact:
            self._request_exact()
        if recompute:
            self.results = compute(self.state, self._body)
        if render:
            self._render()
            now = time.perf_counter()
            self.timing.samples.extend(now - t for t in poses)
        elif render_lab and self.results is not None:
            with fastprops.sent_together(self.client):
                self.lab.show(self.state, self.results, self.view.scales, self.panel.units)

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
            (kind, pose.index), dragged_entry(self.state.vectors[kind][pose.index], new_values))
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

    def _apply_upload(self, item: _Upload) -> None:
        """A preset file of the student's own: validated as the presets folder's are, added
        to this tab's picker (only), and shown; a bad file is named with its field, and the
        preset on screen stays."""
        try:
            preset = preset_from_upload(item.name, item.content)
            if preset.id in self._builtin_ids:
                raise PresetError(f"the id {preset.id!r} is a preset the app already has: "
                                  "rename the file and its id", item.name, "id")
            shared_body(preset.body) if preset.body is not None else None  # the body builds
        except ValueError as exc:  # PresetError, or a body trimesh cannot build
            self._set_upload_status(f'<p class="k8-motion-bad">⚠ Cannot open '
                                    f"{esc(item.name)}: {esc(exc)}</p>")
            return
        self.presets = {**self.presets, preset.id: preset}  # this tab's own copy
        self.panel.add_preset(preset)
        self._set_upload_status(f'<p class="k8-help">✔ Opened {esc(item.name)} (this tab '
                                "only).</p>")
        if self.player is not None:
            self._stop_motion()
        self._drop_snap()
        self._apply_preset(preset.id)

    def _set_upload_status(self, html: str) -> None:
        if html != self._upload_status:
            self.upload_status.content = self._upload_status = html
            self.client.flush()

    def _send_export(self, what: str) -> None:
        """A download of the data on screen (never in Solve mode: the worked solution, and the
        data themselves, may answer parts)."""
        assert self.state is not None
        preset = self.presets.get(self.state.preset_id)
        if what == "problem":
            name, content = f"{self.state.preset_id}.json", problem_json(self.state, preset)
        else:
            name = f"{self.state.preset_id}-solution.html"
            content = solution_page(self.state, preset, self._css)
        try:
            self.client.send_file_download(name, content, save_immediately=True)
        except AttributeError:
            log.warning("this client cannot download files")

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
        self.state = self._opened = state_from_preset(preset)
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
                            self.drag_mode, handles=not self.solving, marks=preset.marks)
            self.panel.build(preset, self.state, self.drag_modes(), self.drag_mode,
                             self.show_accelerations, solve=self.solving)
            # The motion plays in Explore only (it shows ω and the axis), for point motions.
            self.motion_panel.set_visible(not self.solving and not self.state.wrench)
            self.snap_panel.set_visible(not self.solving and not self.state.wrench)
            self.sweep_panel.set_visible(not self.solving and not self.state.wrench)
            # The identities answer proof parts: Explore only (demos open in it).
            self.identities_panel.open_as(preset.opens in ("identities", "inertia"),
                                          ellipsoid=preset.opens == "inertia")
            self.show_ellipsoid = self.identities_panel.ellipsoid_on
            self.check_along = self.identities_panel.along_on
            self.identities_live = self.identities_panel.live_on
            self.identities_panel.set_visible(not self.solving and not self.state.wrench)
            self.wrench_panel.open_as(preset.opens == "wrench")
            self.wrench_live = self.wrench_panel.live_on
            self.wrench_panel.set_visible(not self.solving and self.state.wrench)
            self.lab.reset(visible=not self.solving and not self.state.wrench,
                           taken=tuple(text.split()[0] for text, _ in preset.marks if text))
            self._arm_body_click()
            # Solve mode: the data and the derivation may answer parts (no export).
            self.export_problem.visible = self.export_solution.visible = not self.solving
            self._sweep_for = self._sweep = None
            self.play_refusal = None
            self._show_motion_state()
            self.view.fit_to_results(self.results, solve=self.solving)
            self._render()

    def _rebuild_view(self) -> None:
        """The scene drawn again for the current data (after a change of its sizes)."""
        assert self.state is not None
        self.results = compute(self.state, self._body)
        with self.client.atomic():
            # As the preset was shown: no handles and the points' own camera in Solve mode
            # (a handle at an arrow tip, or a view along ω, would give an answer away).
            self.view.build(self.state, self._body.mesh if self._body is not None else None,
                            self.drag_mode, handles=not self.solving,
                            marks=self.presets[self.state.preset_id].marks)
            self.view.fit_to_results(self.results, solve=self.solving)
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

    # ---- the frame-rotation sweep (Exercise 8.12) ------------------------------------------

    def _show_sweep(self) -> None:
        """The sweep for the data and the chosen axis (computed again only when either
        changed) and the current angle; nothing until the student used the controls."""
        state = self.state
        if not self._sweep_active or self.solving or state is None or state.wrench:
            self.turned_frame.hide()
            return
        axis = np.array(AXES[self._sweep_axis])
        key = (state, self._sweep_axis)
        if self._sweep_for != key:
            self._sweep_for, self._sweep, self._sweep_reason = key, None, ""
            if state.n != 3:
                self._sweep_reason = (f"The trace form takes exactly three points; these data "
                                      f"have {state.n}.")
            else:
                try:
                    self._sweep = frame_sweep(state.points(), state.array("velocities"), axis,
                                              np.radians(GRID_DEGREES))
                except KinematicsError as exc:
                    self._sweep_reason = f"No sweep: {exc}."
        sweep = self._sweep
        if sweep is None:
            self.sweep_panel.show(None, self._sweep_degrees,
                                  self._sweep_reason or "No sweep for these data.")
            self.turned_frame.hide()
            return
        radians = math.radians(self._sweep_degrees)
        for s in sweep.singular_angles:  # whole degrees cannot hit a singular angle
            gap = abs((math.degrees(s.angle) - self._sweep_degrees + 180.0) % 360.0 - 180.0)
            if gap <= SNAP_TO_SINGULAR_DEG:
                radians = s.angle
        current = frame_sweep(state.points(), state.array("velocities"), axis, [radians])
        self.sweep_panel.show(sweep, self._sweep_degrees, current=current)
        if self.view.scales is not None:
            self.turned_frame.show(axis, radians, self.view.scales.size)

    # ---- the proof exercises' identities (8.4, 8.5, 8.9, 8.10) -----------------------------

    def _identities_shown(self) -> bool:
        return not self.solving and self.state is not None and not self.state.wrench

    def _show_identities(self) -> None:
        """Both sides of each identity for the data on screen (Explore only: they answer the
        demos' proof parts), J's ellipsoid, and for moments D's condition (Exercise 8.10).
        A few 3×3 products: done on every render; the panel sends only what changed."""
        state, results = self.state, self.results
        a = None if results is None else results.analysis
        if state is None or results is None or self.solving:
            self.ellipsoid_view.hide()
            return
        if state.wrench:
            self.ellipsoid_view.hide()
            self._show_wrench_trace()
            return
        if a is None:
            self.identities_panel.show(None, False, results.error or "No result for these data.")
            self.ellipsoid_view.hide()
            return
        if self.player is None:  # while it plays (or is paused) it is where the body is
            self._show_ellipsoid(a.points)
        if not self.identities_live:
            self.identities_panel.show(None, False, LIVE_OFF)
            return
        # The data's accelerations, drawn or not ("Draw p̈, ω̇" is the scene's only: the
        # results give ω̇ either way, and so does J̈'s identity).
        accelerations = state.array("accelerations")
        try:
            ids = live_identities(a.points, state.array("velocities"), accelerations,
                                  a.omega, a.omega_dot if accelerations is not None else None)
        except KinematicsError as exc:
            self.identities_panel.show(None, False, f"No identities: {exc}.")
        else:
            self.identities_panel.show(ids, a.velocity.compatible)

    def _show_ellipsoid(self, points: np.ndarray, rotation: np.ndarray | None = None,
                        translation: np.ndarray | None = None) -> None:
        if not self.show_ellipsoid or self.solving:
            self.ellipsoid_view.hide()
            return
        key = points.tobytes()
        if self._ellipsoid_for is None or self._ellipsoid_for[0] != key:
            try:
                self._ellipsoid_for = (key, inertia_ellipsoid(points))
            except KinematicsError:  # collinear: J singular, no bounded ellipsoid
                self._ellipsoid_for = (key, None)
        ell = self._ellipsoid_for[1]
        if ell is None:
            self.ellipsoid_view.hide()
            return
        if rotation is not None and translation is not None:
            ell = ell.moved(rotation, translation)
        self.ellipsoid_view.show(ell)

    def _start_inertia_track(self) -> None:
        """J along the playing motion, when asked for (none: the panel's block is empty)."""
        player, state = self.player, self.state
        self._inertia_track = None
        if (player is not None and state is not None and self.check_along
                and player.track.motion is not None and self._identities_shown()):
            try:
                self._inertia_track = inertia_along(
                    player.track.motion, state.points(), player.track.times[::FD_EVERY])
            except KinematicsError:
                self._inertia_track = None
        if self._inertia_track is None:
            self.identities_panel.show_motion(None)
        elif player is not None:
            self._show_inertia_instant(player.track, player.index(time.monotonic()))
        self.client.flush()

    def _show_inertia_instant(self, track: Track, k: int) -> None:
        """A frame of the playing motion: the finite-difference check of J̇ and J̈ at the
        nearest computed instant before it, and J's ellipsoid moved with the body."""
        fd = self._inertia_track
        if self.state is None:
            return
        if fd is not None:
            j = min(len(fd.times) - 1, k // FD_EVERY)
            self.identities_panel.show_motion(fd, j, float(fd.times[j]), self._time_unit())
        if self.show_ellipsoid:
            self._show_ellipsoid(self.state.points(), track.rotations[k], track.translations[k])

    def _show_wrench_trace(self) -> None:
        state, results = self.state, self.results
        assert state is not None and results is not None
        w = results.wrench
        if not self.wrench_live:
            self.wrench_panel.show(None, None, None, None, WRENCH_OFF)
            return
        if w is None:
            self.wrench_panel.show(None, None, None, None,
                                   results.error or "No result for these data.")
            return
        if state.n != 3:
            self.wrench_panel.show(None, None, None, None,
                                   f"D is defined for exactly three points; these data have "
                                   f"{state.n}.")
            return
        points, moments = state.points(), state.array("moments")
        try:
            diagnosis = trace_form_diagnosis(points)
            check = (wrench_trace_check(points, moments, w.force)
                     if w.force is not None and w.compatible else None)
        except KinematicsError as exc:
            self.wrench_panel.show(None, None, None, None, f"No diagnosis: {exc}.")
            return
        self.wrench_panel.show(diagnosis, check, w.force, w.force_trace.omega)

    def _apply_strain(self) -> bool:
        """The velocities replaced by ṗᵢ + S(pᵢ − c), tr(SR) = 0 (Exercise 8.4's
        counterexample); True if the data changed."""
        state = self.state
        assert state is not None
        velocities = state.array("velocities")
        if velocities is None or state.wrench:
            return False
        try:
            strained = orthogonal_strain(state.points(), velocities)
        except KinematicsError:
            return False
        if self.player is not None:
            self._stop_motion()
        self._drop_snap()
        new = state
        for i, v in enumerate(strained):
            new = new.with_entry(("velocities", i), VectorEntry(format_vector(v), v.copy(), None))
            self.errors.pop(("velocities", i), None)
        self.state = new
        self._new_exact()  # strained floats: nothing exact to show
        return True

    # ---- snap to the nearest rigid motion --------------------------------------------------

    def _incompatible(self) -> bool:
        """The data shown are not those of a rigid motion (a snap would change them)."""
        a = None if self.results is None else self.results.analysis
        if a is None or self.solving:
            return False
        if not a.velocity.compatible:
            return True
        return bool(self.show_accelerations and a.acceleration is not None
                    and not a.acceleration.compatible)

    def _apply_snap(self, undo: bool) -> bool:
        """Snap (or undo the snap); True if the data changed."""
        assert self.state is not None
        if undo:
            if self._snap_undo is None:
                return False
            self.state = self._snap_undo[0]
            self._drop_snap()
            return True
        if not self._incompatible():
            return False
        state = self.state
        kinds = ["velocities"]
        if self.show_accelerations and "accelerations" in state.vectors:
            kinds.append("accelerations")
        try:
            snap = snap_to_rigid(state.points(), state.array("velocities"),
                                 state.array("accelerations") if len(kinds) == 2 else None)
        except KinematicsError:
            return False
        new_values = {"velocities": snap.velocities}
        if len(kinds) == 2 and snap.accelerations is not None:
            new_values["accelerations"] = snap.accelerations
        new, moved, moves = state, [], []
        sc = self.view.scales
        for kind, values in new_values.items():
            old = state.array(kind)
            assert old is not None
            for i, v in enumerate(values):
                new = new.with_entry((kind, i), VectorEntry(format_vector(v), v.copy(), None))
                self.errors.pop((kind, i), None)
                unit = (self.panel.units.velocity if kind == "velocities"
                        else self.panel.units.acceleration)
                moved.append(Moved(field_label(kind, state.labels[i]),
                                   float(np.linalg.norm(v - old[i])), unit))
            if sc is not None:
                moves.append((old, values, sc.vector if kind == "velocities"
                              else sc.acceleration))
        self._snap_undo = (state, moved)
        self.state = new
        self._new_exact()  # snapped floats: nothing exact to show
        if sc is not None:
            self.snap_view.show(state.points(), moves, sc.size,
                                thickness=1.6 if self.view.present else 1.0)
        return True

    def _arm_body_click(self) -> None:
        """The body takes clicks only while "Add points by clicking the body" is ticked (a
        clickable mesh would take the pointer from the drag handles over it)."""
        self.view.set_body_click(self.lab.clicked if self.lab.armed and self.lab.visible
                                 else None)

    def _apply_lab(self, item: LabInput) -> bool:
        """An input of the lab's folders (forward motion, points, noise); True if the data
        changed. Points added or removed resize the fields and the scene in place."""
        assert self.state is not None
        change = self.lab.apply(item, self.state, self.results,
                                self._body.mesh if self._body is not None else None)
        if item.action == "arm":
            self._arm_body_click()
        if item.action == "forward":
            self.panel.set_disabled("velocities", self.lab.forward_on)
            if self.lab.forward_on and self.drag_mode != DRAG_POINTS:
                self.drag_mode = DRAG_POINTS  # the velocities follow the points
                set_value(self.panel.drag, DRAG_POINTS)
        if change is None:
            return False
        if self.player is not None:
            self._stop_motion()
        self._drop_snap()
        n = self.state.n
        self.state = change.state
        if change.state.n != n:
            if change.removed is not None:  # later points moved up: older inputs are stale
                self._epoch += 1
                self.errors = {k: e for k, e in self.errors.items() if k[1] < change.removed}
            self._dragging = None
            self.view.resize(self.state, self.drag_mode)
            self.panel.resize(self.state, change.removed)
        return True

    def _drop_snap(self) -> None:
        """The data changed after a snap (or it was undone): no ghosts, nothing to undo."""
        self._snap_undo = None
        self.snap_view.hide()

    # ---- the motion (play / pause) -----------------------------------------------------

    def _stops_motion(self, item: _Input) -> bool:
        """Inputs that change the data or the scene under a playing (or paused) motion."""
        if isinstance(item, _Pose):
            return not (self.player is not None and self.player.playing)
        return isinstance(item, _Text | _Preset | _Mode | bool) or (
            isinstance(item, _Display) and item.what == "present")

    def _apply_play(self, item: _Play) -> bool:
        """Play, pause, rewind, speed, paths; True if the scene must be rendered again."""
        now = time.monotonic()
        if item.action == "speed":
            self._play_speed = item.value
            if self.player is not None:
                self.player.set_speed(item.value, now)
            return False
        if item.action == "paths":
            self._play_paths = bool(item.value)
            self.motion_view.set_paths(self._play_paths)
            self.client.flush()
            return False
        if item.action == "rewind":
            if self.player is not None:
                self.player.rewind(now)
                self._show_instant()
            return False
        if item.action == "pause":
            if self.player is not None and self.player.playing:
                self.player.pause(now)
                _TICKER.remove(self)
                self.view.handles_suspended = False
                self._show_motion_state()
                return True
            return False
        # play
        if self.solving or self.results is None or self.state is None or self.state.wrench:
            return False
        if self.player is None:
            assert self.view.scales is not None
            track = track_of(self.results.analysis, self.view.scales.size,
                             with_accelerations=self.show_accelerations)
            if isinstance(track, Refusal):
                self.play_refusal = track
                self._show_motion_state()
                return False
            self.play_refusal = None
            self.player = Player(track, now, speed=self._play_speed)
            self._start_inertia_track()
            with self.client.atomic():
                self.motion_view.show(
                    track, self.state.points(),
                    self._body.mesh if self._body is not None else None,
                    self.view.scales.size, paths=self._play_paths,
                    thickness=1.6 if self.view.present else 1.0)
        self.player.play(now)
        self.view.handles_suspended = True
        _TICKER.add(self, self._tick)
        self._show_motion_state()
        return True

    def _show_instant(self) -> None:
        """One frame of the playing motion: the moving copy at the instant it is now."""
        player = self.player
        if player is None:
            _TICKER.remove(self)
            return
        now = time.monotonic()
        k = player.index(now)
        with fastprops.sent_together(self.client):  # atomic, then flushed
            self.motion_view.move(k)
            self.motion_panel.show_time(player.time(now), player.track.span, self._time_unit())
            self._show_inertia_instant(player.track, k)

    def _stop_motion(self) -> None:
        """Stop playing and remove the moving copy (the data or the scene changed)."""
        _TICKER.remove(self)
        self.player = None
        self.play_refusal = None
        self._inertia_track = None
        self.identities_panel.show_motion(None)
        self.motion_view.hide()
        self.view.handles_suspended = False
        self._show_motion_state()

    def _show_motion_state(self) -> None:
        player = self.player
        track: Track | None = None if player is None else player.track
        self.motion_panel.show_state(player is not None and player.playing, track,
                                     self.play_refusal, self._time_unit())

    def _time_unit(self) -> str:
        velocity = self.panel.units.velocity
        return velocity.split("/", 1)[1].strip() if "/" in velocity else ""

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
        with fastprops.sent_together(self.client):  # atomic, then flushed
            self.view.update(frame)
            self.panel.update(frame)
            if self.attempt is not None:
                self.panel.exercise.update(
                    self.attempt.progress, self.attempt.earned(),
                    None if self.typeset is None else self.typeset.answers,
                    data_changed=self._data_changed())
            self.panel.show_given(
                given_html(self.attempt.preset, frame.solve.given,
                           None if self.typeset is None else self.typeset.given)
                if self.attempt is not None and frame.solve is not None else "")
            self.panel.show_derivation(self._derivation(frame))
            self._show_sweep()
            self._show_identities()
            self.lab.show(frame.state, frame.results, self.view.scales, self.panel.units)
            self.snap_panel.show(None if self.solving else self._incompatible(),
                                 None if self._snap_undo is None else self._snap_undo[1])
        self.renders += 1

    def _data_changed(self) -> bool:
        """The data on screen are not the preset's as it opened (an edit, a drag, a point
        added, a motion driven, the frame turned), whatever their text says."""
        now, opened = self.state, self._opened
        if now is None or opened is None or now is opened:
            return False
        if now.labels != opened.labels or now.vectors.keys() != opened.vectors.keys():
            return True
        if not _same_values(now.fixed_point, opened.fixed_point):
            return True
        return any(not _same_values(a.values, b.values) for kind in now.vectors
                   for a, b in zip(now.vectors[kind], opened.vectors[kind]))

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
