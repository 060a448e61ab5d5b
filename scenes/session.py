"""One browser tab's session: its problem data and its update cycle.

Flow, in one direction only::

    input (drag a gizmo, type in a field, pick a preset)
      -> Session.state  (plain data: points, velocities, accelerations and their exact forms)
      -> kinematics.analyze(...)  ->  Analysis
      -> View.update(...) + Panel.update(...)   (scene nodes and panel changed in place)

Every handler runs under the session's lock: viser runs plain ``def`` callbacks in a thread
pool, so two events of one tab may arrive on two threads at once. Sessions share nothing
mutable; one student's drag never touches another tab's scene.

Exact results (sympy) are computed off the lock in a small worker pool, only when every
input is exact, on preset load and on typed edits — never per drag event.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from kinematics import analyze, analyze_wrench
from kinematics.display import format_float
from kinematics.errors import ExpressionError, KinematicsError
from kinematics.expressions import parse_value

if TYPE_CHECKING:
    import viser

log = logging.getLogger(__name__)

KINDS = ("points", "velocities", "accelerations", "moments")
"""The vector fields a preset may carry, one vector per point."""

DRAG_POINTS = "points"


# ----------------------------------------------------------------------------- parsing


class FieldError(ValueError):
    """A typed vector that cannot be used.

    ``text`` is the whole field, ``position`` the 0-based index of the offending character
    in it (or ``None``), ``reason`` the message without the position.
    """

    def __init__(self, reason: str, text: str, position: int | None = None) -> None:
        self.reason = reason
        self.text = text
        self.position = position
        where = f" (character {position + 1})" if position is not None else ""
        super().__init__(f"{reason}{where}")


def _split_components(text: str) -> list[tuple[int, str]]:
    """Split ``text`` at top-level commas; each piece with its start offset in ``text``.

    One pair of enclosing brackets, ``(…)`` or ``[…]``, around the whole vector is allowed.
    """
    start, end = 0, len(text)
    stripped = text.strip()
    if len(stripped) >= 2 and (stripped[0], stripped[-1]) in (("(", ")"), ("[", "]")):
        # Only if the opening bracket closes at the very end.
        lead = text.index(stripped[0])
        depth = 0
        closes_at_end = True
        for k in range(lead, len(text.rstrip())):
            ch = text[k]
            if ch in "([":
                depth += 1
            elif ch in ")]":
                depth -= 1
                if depth == 0 and k != len(text.rstrip()) - 1:
                    closes_at_end = False
                    break
        if closes_at_end:
            start, end = lead + 1, len(text.rstrip()) - 1
    pieces: list[tuple[int, str]] = []
    depth = 0
    piece_start = start
    for k in range(start, end):
        ch = text[k]
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == "," and depth == 0:
            pieces.append((piece_start, text[piece_start:k]))
            piece_start = k + 1
    pieces.append((piece_start, text[piece_start:end]))
    return pieces


def parse_vector(text: str, where: str) -> tuple[np.ndarray, tuple[Any, ...] | None]:
    """Three comma-separated values (exact expressions or decimals) -> floats and sympy forms.

    Returns ``(values, exprs)``; ``exprs`` is ``None`` unless every component is exact.
    Raises :class:`FieldError` (with the character position in ``text``) on a bad entry.
    Every component goes through :func:`kinematics.exact.parse_value`, the whitelisted parser.
    """
    if len(text) > 2000:
        raise FieldError("the entry is too long", text, None)
    pieces = _split_components(text)
    if len(pieces) != 3:
        raise FieldError(f"expected 3 components separated by commas, got {len(pieces)}", text,
                         None)
    values = np.empty(3)
    exprs: list[Any] = []
    for k, (offset, piece) in enumerate(pieces):
        lead = len(piece) - len(piece.lstrip())
        body = piece.strip()
        if not body:
            raise FieldError(f"component {k + 1} is empty", text, offset)
        try:
            value, expr = parse_value(body, f"{where}[{k}]")
        except ExpressionError as exc:
            pos = None if exc.position is None else offset + lead + int(exc.position)
            raise FieldError(f"component {k + 1}: {exc.reason}", text, pos) from None
        except (ValueError, TypeError, OverflowError) as exc:  # defensive: parser bug
            raise FieldError(f"component {k + 1}: {exc}", text, offset + lead) from None
        if not np.isfinite(value):
            raise FieldError(f"component {k + 1} is not a finite number", text, offset + lead)
        values[k] = value
        exprs.append(expr)
    exact = None if any(e is None for e in exprs) else tuple(exprs)
    return values, exact


def format_vector(values: np.ndarray) -> str:
    """Text for a vector that has no exact form (after a drag): ``"0.7071, 0, -0.5"``."""
    return ", ".join(format_float(float(x)).replace("−", "-") for x in values)


# ----------------------------------------------------------------------------- state


@dataclass
class VectorEntry:
    """One vector of the data: the text in its field, its floats, its exact form if any."""

    text: str
    values: np.ndarray
    exact: tuple[Any, ...] | None


@dataclass
class State:
    """The problem as plain data (no viser, no results)."""

    preset_id: str
    labels: list[str]
    vectors: dict[str, list[VectorEntry]]
    """Kinds present in this preset (see :data:`KINDS`), one entry per point."""
    fixed_point: np.ndarray | None = None
    wrench: bool = False

    @property
    def n(self) -> int:
        return len(self.labels)

    def array(self, kind: str) -> np.ndarray | None:
        if kind not in self.vectors:
            return None
        return np.array([e.values for e in self.vectors[kind]], dtype=float)

    def exact(self, kind: str) -> list[tuple[Any, ...]] | None:
        """The exact vectors of ``kind``, or None if any of them is not exact (or absent)."""
        entries = self.vectors.get(kind)
        if entries is None or any(e.exact is None for e in entries):
            return None
        return [e.exact for e in entries]  # type: ignore[misc]

    def copy(self) -> State:
        return State(
            self.preset_id,
            list(self.labels),
            {k: [VectorEntry(e.text, e.values.copy(), e.exact) for e in v]
             for k, v in self.vectors.items()},
            None if self.fixed_point is None else self.fixed_point.copy(),
            self.wrench,
        )


def _preset_vectors(preset: Any, kind: str) -> list[VectorEntry] | None:
    """The preset's vectors of ``kind`` as entries (text as written in the preset file)."""
    values = getattr(preset, kind, None)
    if values is None:
        return None
    values = np.asarray(values, dtype=float)
    written = getattr(preset, f"{kind}_text", None)
    entries = []
    for i, row in enumerate(values):
        text = None
        if written is not None and i < len(written) and written[i] is not None:
            w = written[i]
            text = w if isinstance(w, str) else ", ".join(str(x).strip() for x in w)
        if text is None:
            text = format_vector(row)
        try:
            parsed, exact = parse_vector(text, f"{kind}[{i}]")
            # The preset file is the authority on the values; keep its floats.
            if not np.allclose(parsed, row, rtol=1e-9, atol=1e-12):
                exact = None
                text = format_vector(row)
        except FieldError:
            exact = None
            text = format_vector(row)
        entries.append(VectorEntry(text, row.copy(), exact))
    return entries


def state_from_preset(preset: Any) -> State:
    """The initial state of ``preset``: its data, with the exact strings as written."""
    vectors: dict[str, list[VectorEntry]] = {}
    for kind in KINDS:
        entries = _preset_vectors(preset, kind)
        if entries is not None:
            vectors[kind] = entries
    n = len(vectors["points"])
    labels = list(getattr(preset, "labels", None) or [f"P{k + 1}" for k in range(n)])
    fixed = getattr(preset, "fixed_point", None)
    return State(
        preset_id=preset.id,
        labels=labels,
        vectors=vectors,
        fixed_point=None if fixed is None else np.asarray(fixed, dtype=float),
        wrench="moments" in vectors and "velocities" not in vectors,
    )


# ----------------------------------------------------------------------------- results


@dataclass(frozen=True)
class Results:
    """What one recompute produced: the analysis (or the wrench analysis) of a state."""

    state: State
    analysis: Any | None = None
    wrench: Any | None = None
    error: str | None = None
    """A message when the core refused the data (e.g. an InputError)."""


def compute(state: State, body: Any | None) -> Results:
    """Run the kinematics core on ``state`` (the only place the app calls it)."""
    try:
        if state.wrench:
            return Results(state, wrench=analyze_wrench(
                state.array("points"), state.array("moments"), labels=state.labels))
        return Results(state, analysis=analyze(
            state.array("points"),
            state.array("velocities"),
            state.array("accelerations"),
            body=body,
            fixed_point=state.fixed_point,
            labels=state.labels,
        ))
    except KinematicsError as exc:
        return Results(state, error=str(exc))


# Exact (sympy) results: shared cache and workers; sympy is slow, the same preset is opened
# by many students.
_EXACT_POOL = ThreadPoolExecutor(max_workers=2, thread_name_prefix="exact")
_EXACT_CACHE: OrderedDict[tuple, dict[str, Any] | None] = OrderedDict()
_EXACT_CACHE_LOCK = threading.Lock()
_EXACT_CACHE_SIZE = 128


def _exact_key(state: State) -> tuple | None:
    """A cache key of the exact inputs, or None when there is nothing exact to compute."""
    if state.wrench:
        from kinematics import symbolic

        if not hasattr(symbolic, "exact_wrench"):
            return None
    kinds = ("points", "moments") if state.wrench else ("points", "velocities", "accelerations")
    parts: list[Any] = [state.wrench]
    for kind in kinds:
        if kind not in state.vectors:
            parts.append(None)
            continue
        ex = state.exact(kind)
        if ex is None:
            return None
        parts.append(tuple(tuple(str(c) for c in v) for v in ex))
    return tuple(parts)


def compute_exact(state: State) -> dict[str, Any] | None:
    """Exact ω, ω̇ and screw axis (or force) of ``state``, or None if an input is inexact.

    Calls :mod:`kinematics.symbolic`; a failure there is logged and treated as "no exact
    form" (the floats stay on screen).
    """
    key = _exact_key(state)
    if key is None:
        return None
    with _EXACT_CACHE_LOCK:
        if key in _EXACT_CACHE:
            _EXACT_CACHE.move_to_end(key)
            return _EXACT_CACHE[key]
    out: dict[str, Any] = {}
    p = state.exact("points")
    try:
        from kinematics import symbolic

        if state.wrench:
            fn = getattr(symbolic, "exact_wrench", None)
            if fn is not None:
                wrench = fn(p, state.exact("moments"))
                if wrench is not None:
                    wrench = {k: (list(x) if hasattr(x, "shape") else x) for k, x in wrench.items()}
                out["wrench"] = wrench
        else:
            v = state.exact("velocities")
            omega = symbolic.exact_omega(p, v)
            out["omega"] = None if omega is None else list(omega)
            screw = symbolic.exact_screw(p, v, omega) if omega is not None else None
            if screw is not None:
                screw = {k: (list(x) if hasattr(x, "shape") else x) for k, x in screw.items()}
            out["screw"] = screw
            a = state.exact("accelerations")
            if a is not None and omega is not None:
                omega_dot = symbolic.exact_omega_dot(p, v, a, omega)
                out["omega_dot"] = None if omega_dot is None else list(omega_dot)
    except Exception:  # noqa: BLE001 - sympy may raise anything; floats remain correct
        log.exception("exact computation failed for preset %s", state.preset_id)
        out = {}
    with _EXACT_CACHE_LOCK:
        _EXACT_CACHE[key] = out
        while len(_EXACT_CACHE) > _EXACT_CACHE_SIZE:
            _EXACT_CACHE.popitem(last=False)
    return out


# ----------------------------------------------------------------------------- session


@dataclass
class Timing:
    """Server-side latency of drag events: gizmo event received -> scene flushed (seconds)."""

    samples: deque = field(default_factory=lambda: deque(maxlen=2000))

    def median_ms(self) -> float | None:
        if not self.samples:
            return None
        return float(np.median(np.asarray(self.samples))) * 1e3


class Session:
    """One browser tab: its state, its scene (:class:`View`) and its panel (:class:`Panel`)."""

    def __init__(self, client: viser.ClientHandle, presets: dict[str, Any],
                 preset_id: str | None = None, *, css: str = "") -> None:
        from scenes.panel import Panel
        from scenes.view import View

        if not presets:
            raise ValueError("no presets to show")
        self.client = client
        self.presets = presets
        self.lock = threading.RLock()
        self.closed = False
        self.state: State | None = None
        self.results: Results | None = None
        self.exact: dict[str, Any] | None = None
        self.exact_pending = False
        self.drag_mode = "velocities"
        self.show_accelerations = False
        self.errors: dict[tuple[str, int], FieldError] = {}
        self.timing = Timing()
        self._body_mesh: Any | None = None
        self._exact_generation = 0
        self._drag_seq = 0
        self._seq_lock = threading.Lock()
        self._dragging: int | None = None
        with self.lock:
            self.view = View(client, on_gizmo=self.on_gizmo)
            self.panel = Panel(client, presets, self, css=css)
            self.load_preset(preset_id if preset_id in presets else next(iter(presets)))

    # ---- inputs ------------------------------------------------------------------------

    def load_preset(self, preset_id: str) -> None:
        """Show ``preset_id`` from its file's data (also "Reset to preset")."""
        with self.lock:
            if self.closed:
                return
            preset = self.presets[preset_id]
            from scenes.bodies import build_body

            try:
                self._body_mesh = build_body(preset.body) if preset.body is not None else None
            except ValueError:
                log.exception("cannot build the body of preset %s", preset_id)
                self._body_mesh = None
            self.state = state_from_preset(preset)
            self.errors.clear()
            self.exact = None
            kinds = self.field_kinds()
            # A preset that gives accelerations is about them: show them from the start.
            self.show_accelerations = "accelerations" in kinds
            if self.drag_mode not in self.drag_modes():
                self.drag_mode = self.drag_modes()[0]
            with self.client.atomic():
                self.view.build(self.state, self._body_mesh)
                self.panel.build(preset, self.state, self.drag_modes(), self.drag_mode)
            self.results = compute(self.state, self._body_mesh)
            self.view.fit_to_results(self.results)
            self._render(refresh_fields=False)
            self._schedule_exact()

    def field_kinds(self) -> list[str]:
        assert self.state is not None
        return [k for k in KINDS if k in self.state.vectors]

    def drag_modes(self) -> list[str]:
        """What the gizmos may move: the vector field(s) of the preset, or the points."""
        assert self.state is not None
        kinds = self.field_kinds()
        main = "moments" if self.state.wrench else "velocities"
        modes = [main, DRAG_POINTS]
        if "accelerations" in kinds:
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
                self.panel.set_show_accelerations(True)
            self._recompute(refresh_fields=False)

    def set_show_accelerations(self, show: bool) -> None:
        with self.lock:
            if self.closed:
                return
            self.show_accelerations = bool(show)
            self._recompute(refresh_fields=False)

    def edit_field(self, kind: str, index: int, text: str) -> bool:
        """A typed vector. Returns True if accepted; a bad entry leaves the state unchanged."""
        with self.lock:
            if self.closed or self.state is None or kind not in self.state.vectors:
                return False
            if not 0 <= index < self.state.n:
                return False
            try:
                values, exact = parse_vector(text, f"{kind}[{index}]")
            except FieldError as exc:
                self.errors[(kind, index)] = exc
                with self.client.atomic():
                    self.panel.show_field_errors(self.errors, self.state)
                self.client.flush()
                return False
            self.errors.pop((kind, index), None)
            new_state = self.state.copy()
            new_state.vectors[kind][index] = VectorEntry(text, values, exact)
            self.state = new_state
            self._recompute(refresh_fields=False)
            self._schedule_exact()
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
            if np.array_equal(new_values, old.values) and phase != "end":
                return
            if not np.array_equal(new_values, old.values):
                new_state = self.state.copy()
                new_state.vectors[kind][index] = VectorEntry(format_vector(new_values),
                                                             new_values, None)
                self.state = new_state
                self.errors.pop((kind, index), None)
                self.exact = None
                self.exact_pending = False
                self._exact_generation += 1  # a pending exact result is for the old data
            self._recompute(refresh_fields=True, skip_gizmo=self._dragging)
            self.timing.samples.append(time.perf_counter() - t0)

    def close(self) -> None:
        """Free the session (client disconnected)."""
        with self.lock:
            self.closed = True
            self._exact_generation += 1

    # ---- update cycle ------------------------------------------------------------------

    def _recompute(self, *, refresh_fields: bool, skip_gizmo: int | None = None) -> None:
        assert self.state is not None
        self.results = compute(self.state, self._body_mesh)
        self._render(refresh_fields=refresh_fields, skip_gizmo=skip_gizmo)

    def _render(self, *, refresh_fields: bool, skip_gizmo: int | None = None) -> None:
        assert self.results is not None
        with self.client.atomic():
            self.view.update(self.results, self.drag_mode, self.show_accelerations,
                             skip_gizmo=skip_gizmo)
            self.panel.update(self.results, self.exact, self.exact_pending, self.errors,
                              refresh_fields=refresh_fields)
        self.client.flush()

    def _schedule_exact(self) -> None:
        """Start the exact computation if every input is exact; the panel shows it when done."""
        assert self.state is not None
        self._exact_generation += 1
        generation = self._exact_generation
        state = self.state
        self.exact = None
        if _exact_key(state) is None:
            if self.exact_pending:
                self.exact_pending = False
                self._render(refresh_fields=False)
            return
        self.exact_pending = True

        def work() -> None:
            if generation != self._exact_generation or self.closed:
                return
            try:
                result = compute_exact(state)
            except Exception:  # noqa: BLE001 - keep the floats, drop the "computing" note
                log.exception("exact computation failed")
                result = None
            with self.lock:
                if generation != self._exact_generation or self.closed:
                    return
                self.exact = result
                self.exact_pending = False
                self._render(refresh_fields=False)

        _EXACT_POOL.submit(work).add_done_callback(_log_failure)

    def wait_exact(self, timeout: float = 10.0) -> bool:
        """Block until the pending exact computation finished (for tests)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if not self.exact_pending:
                    return True
            time.sleep(0.01)
        return False


def _log_failure(future: Any) -> None:
    exc = future.exception()
    if exc is not None:
        log.error("exact-result worker failed", exc_info=exc)


def make_session_factory(presets: dict[str, Any], preset_id: str | None,
                         css: str = "") -> Callable[[viser.ClientHandle], Session]:
    """A ``client -> Session`` builder for ``server.on_client_connect``."""

    def factory(client: viser.ClientHandle) -> Session:
        return Session(client, presets, preset_id, css=css)

    return factory
