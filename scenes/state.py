"""One session's problem as plain data, and the calls into the kinematics core.

The data types every part of a session shares (no viser here, nothing of the scene or the
panel): :class:`State` (the problem: points, velocities, accelerations or moments, each with
the text of its field and the canonical text of its exact form), :class:`Results` (what
:func:`compute` made of a state), :class:`ExactForms` (what a worker process made of
:func:`exact_key` with sympy: strings, see :mod:`scenes.exact_worker`), and :class:`Frame`
(everything one render shows). :mod:`scenes.session` builds them, :mod:`scenes.view` and
:mod:`scenes.panel` read them; this module imports neither, nor sympy.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Collection, Hashable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Protocol

import numpy as np

from kinematics import Analysis, WrenchAnalysis, analyze, analyze_wrench, vec3
from kinematics.bodyset import slowest
from kinematics.decimals import format_typable, without_round_off
from kinematics.errors import ExpressionError, KinematicsError
from kinematics.grammar_float import Undecided, float_text, read_vector_text
from kinematics.vector_fields import parse_vector_with

if TYPE_CHECKING:
    from kinematics.bodyset import MinSpeedSet
    from kinematics.derivation import Derivation
    from scenes.presets import Preset

__all__ = ["KINDS", "ExactForms", "ExactKey", "ExactValue", "FieldKey", "Frame", "Results",
           "SolveView", "State", "VectorEntry", "compute", "derivation_of", "exact_key",
           "DerivationKey", "ExactDerivation", "ExactResult", "PresetTypeset", "TypesetKey",
           "derivation_key", "dragged_entry", "failed_result", "format_vector", "read_entry",
           "state_from_preset", "typeset_key"]

KINDS = ("points", "velocities", "accelerations", "moments")
"""The vector fields a preset may carry, one vector per point."""

FieldKey = tuple[str, int]
"""A data field: (kind, point index), e.g. ("velocities", 0) for ṗ1."""


def format_vector(values: np.ndarray) -> str:
    """Text for a vector that has no exact form (after a drag): ``"0.7071, 0, -0.5"``, that
    the field reads back (:func:`~kinematics.decimals.format_typable`), a component that is
    round-off beside the others written 0 (a point dragged along y keeps z = 0, not
    −1.4e−47)."""
    return ", ".join(format_typable(x) for x in without_round_off(values))


# ----------------------------------------------------------------------------- state


ExactText = tuple[str, str, str]
"""A vector's exact form: the canonical texts of its components
(:attr:`kinematics.grammar.Parser.canonical`), e.g. ``("sqrt(2)/3", "0", "-1")``."""


@dataclass
class VectorEntry:
    """One vector of the data: the text in its field, its floats, its exact form if any (the
    canonical texts of its components; None after a drag)."""

    text: str
    values: np.ndarray
    exact: ExactText | None
    pieces: tuple[str, ...] | None = None
    """The texts of the components, when known without reading ``text`` again (a drag's
    entry: the next drag step needs them)."""


def dragged_entry(before: VectorEntry, values: np.ndarray) -> VectorEntry:
    """The entry of a vector a handle moved to ``values``: a component the drag left as it
    was keeps its text (an exact ``sqrt(3)/2`` stays so), the others are written as
    :func:`format_vector` writes them. So a student who then edits one component gets the
    others back as they were: with them all rounded to four digits, Exercise 8.1's P3 put
    back at z = 0 after a drag left the data incompatible (√3/2 read back as 0.866; found by
    a reviewer)."""
    pieces = before.pieces if before.pieces is not None else _pieces(before.text)
    shown = without_round_off(values)
    texts = []
    for k, x in enumerate(values):
        piece = pieces[k] if pieces is not None else None
        kept = (piece is not None and float(x) == float(before.values[k])
                and (before.exact is not None or _reads_exactly(piece, float(x))))
        texts.append(piece if kept and piece is not None else format_typable(shown[k]))
    return VectorEntry(", ".join(texts), np.array(values, dtype=float), None, tuple(texts))


@lru_cache(maxsize=512)
def _pieces(text: str) -> tuple[str, ...] | None:
    """A vector field's text split into its components' texts (None: not a vector's text).
    Cached: a drag asks again at every step for the text of the step before."""
    try:
        return tuple(parse_vector_with(text, "", str))
    except ExpressionError:
        return None


@lru_cache(maxsize=512)
def _reads_exactly(text: str, x: float) -> bool:
    """``text`` (a component of an earlier drag's field) reads back as ``x`` exactly; a typed
    entry's components do by construction (its floats were read from them)."""
    try:
        return float_text(text)[0] == x
    except (ExpressionError, Undecided):
        return False


def read_entry(text: str, where: str) -> VectorEntry:
    """A typed vector field as an entry: its floats and its exact form, read without sympy
    (:func:`kinematics.grammar_float.read_vector_text`). Raises
    :class:`~kinematics.errors.ExpressionError` on refused text."""
    values, exact = read_vector_text(text, where)
    return VectorEntry(text, values, exact)


@dataclass(eq=False)
class State:
    """The problem as plain data (no viser, no results).

    A state is never changed in place (an edit makes a new one), so two states are equal
    only when they are the same object: the generated field-by-field ``==`` reached the
    entries' numpy arrays and raised ("truth value of an array is ambiguous") where the lab's
    noise study and the frame sweep compare their keys, at every typed edit (found by a
    reviewer)."""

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

    def points(self) -> np.ndarray:
        """The points (every state has them), n×3."""
        return np.array([e.values for e in self.vectors["points"]], dtype=float)

    def exact(self, kind: str) -> list[ExactText] | None:
        """The exact vectors of ``kind``, or None if any of them is not exact (or absent)."""
        entries = self.vectors.get(kind)
        if entries is None:
            return None
        exact = [e.exact for e in entries]
        if any(e is None for e in exact):
            return None
        return [e for e in exact if e is not None]

    def copy(self) -> State:
        return State(
            self.preset_id,
            list(self.labels),
            {k: [VectorEntry(e.text, e.values.copy(), e.exact) for e in v]
             for k, v in self.vectors.items()},
            None if self.fixed_point is None else self.fixed_point.copy(),
            self.wrench,
        )

    def with_entry(self, key: FieldKey, entry: VectorEntry) -> State:
        """A copy of this state with one vector replaced (states are never changed in place:
        a render in progress keeps the state it started with)."""
        new = self.copy()
        kind, index = key
        new.vectors[kind][index] = entry
        return new

    def with_values(self, kind: str, values: np.ndarray) -> State:
        """A copy with every vector of ``kind`` replaced by ``values`` (n, 3): floats, no
        exact form (computed data: a forward motion's field)."""
        new = self.copy()
        new.vectors[kind] = [VectorEntry(format_vector(v), np.array(v, dtype=float), None)
                             for v in values]
        return new

    def with_point(self, label: str, entries: Mapping[str, VectorEntry]) -> State:
        """A copy with one more point (``entries``: one per kind of this state)."""
        if set(entries) != set(self.vectors):
            raise ValueError(f"expected entries of {sorted(self.vectors)}, got {sorted(entries)}")
        new = self.copy()
        new.labels.append(label)
        for kind, entry in entries.items():
            new.vectors[kind].append(entry)
        return new

    def without_point(self, index: int) -> State:
        """A copy without point ``index`` (the later points move up one place)."""
        if not 0 <= index < self.n:
            raise IndexError(index)
        new = self.copy()
        del new.labels[index]
        for entries in new.vectors.values():
            del entries[index]
        return new

    def new_label(self, taken: Collection[str] = ()) -> str:
        """A label for one more point: P<n+1>, or the next P<k> that neither a point nor
        ``taken`` (the names of the body points a question marks, such as Exercise 8.1's P4)
        already has."""
        k = self.n + 1
        while f"P{k}" in self.labels or f"P{k}" in taken:
            k += 1
        return f"P{k}"


def _preset_vectors(preset: Preset, kind: str) -> list[VectorEntry] | None:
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
        exact: ExactText | None = None
        try:
            parsed, exact = read_vector_text(text, f"{kind}[{i}]")
            # The preset file is the authority on the values; keep its floats.
            if not np.allclose(parsed, row, rtol=1e-9, atol=1e-12):
                exact = None
        except ExpressionError:
            exact = None
        if exact is None:
            text = format_vector(row)
        entries.append(VectorEntry(text, row.copy(), exact))
    return entries


def state_from_preset(preset: Preset) -> State:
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
    """What one recompute produced: the analysis (or the wrench analysis) of a state.

    Exactly one of ``analysis``, ``wrench`` and ``error`` is set.
    """

    state: State
    analysis: Analysis | None = None
    wrench: WrenchAnalysis | None = None
    error: str | None = None
    """A message when the core refused the data (e.g. an InputError)."""


class Body(Protocol):
    """What :func:`compute` needs of a body (:class:`scenes.bodies.Body`)."""

    def min_speed_set(self, axis_point: np.ndarray, axis_direction: np.ndarray
                      ) -> MinSpeedSet: ...


def compute(state: State, body: Body | None) -> Results:
    """Run the kinematics core on ``state`` (floats; the only place the app calls it).

    The body's minimum-speed set comes from :meth:`scenes.bodies.Body.min_speed_set`, which
    remembers it by screw axis: data that leave ω and ċ as they were (an acceleration
    dragged, a checkbox, a mode, the exact forms arriving) do not recompute it.
    """
    try:
        if state.wrench:
            return Results(state, wrench=analyze_wrench(
                state.points(), state.array("moments"), labels=state.labels))
        analysis = analyze(
            state.points(),
            state.array("velocities"),
            state.array("accelerations"),
            fixed_point=state.fixed_point,
            labels=state.labels,
        )
        axis = analysis.screw_axis
        if body is not None and axis is not None:
            found = body.min_speed_set(axis.point, axis.direction)
            w = analysis.omega
            omega_norm = 0.0 if w is None else vec3.norm(w.tolist())
            analysis = dataclasses.replace(analysis, min_speed_set=slowest(
                found, axis.min_speed, omega_norm, analysis.points))
        return Results(state, analysis=analysis)
    except KinematicsError as exc:
        return Results(state, error=str(exc))


def _rows(values: np.ndarray | None) -> list[list[float]] | None:
    return None if values is None else [[float(x) for x in row] for row in values]


def derivation_of(state: State) -> Derivation | None:
    """The chapter's computation of ``state`` step by step, in decimals (cheap: a few ms;
    the exact derivation runs sympy and is not done here). None if the core refuses the
    data."""
    from kinematics.derivation import derive

    try:
        if state.wrench:
            return derive(_rows(state.points()), _rows(state.array("moments")), kind="wrench",
                          exact=False)
        return derive(_rows(state.points()), _rows(state.array("velocities")),
                      _rows(state.array("accelerations")), exact=False)
    except KinematicsError:
        return None


# ----------------------------------------------------------------------------- exact forms

ExactKey = tuple[str, tuple[tuple[str, tuple[ExactText, ...]], ...]]
"""The exact inputs of a state: ``("motion", (("points", rows), ("velocities", rows), …))``
or ``("wrench", (("points", rows), ("moments", rows)))``, rows of canonical texts. Equal
data give equal keys whatever their spacing or spelling; a worker rebuilds the exact
inputs from the key alone."""


@dataclass(frozen=True)
class ExactValue:
    """One exact quantity as the panel shows it, laid out by a worker process."""

    mathml: str
    """Presentation MathML fragment (without ``<math>``): ``<mrow>…</mrow>``."""
    text: str
    """The same in plain text, for the aria-label: ``"½(−1, √2, 0)"``, ``"√2/2"``."""
    decimals: tuple[float, ...]
    """The exact value's floats (3 for a vector, 1 for a scalar)."""


@dataclass(frozen=True)
class ExactForms:
    """Exact results of the inputs ``key`` (every input exact); ``None`` where there is no
    exact form (collinear points, ω = 0, a budget of :mod:`kinematics.symbolic` or the pool's
    time limit ran out, a value the layout could not show)."""

    key: ExactKey
    omega: ExactValue | None = None
    omega_dot: ExactValue | None = None
    screw: Mapping[str, ExactValue | None] | None = None
    """``point``, ``direction``, ``pitch``, ``min_speed``, ``axis_velocity``."""
    wrench: Mapping[str, ExactValue | None] | None = None
    """``force``, ``line_point``, ``line_direction``, ``min_moment``, ``pitch``."""
    speeds: Mapping[tuple[int, ...], ExactValue | None] | None = None
    """The exact speed of data point i, keyed ``(i,)``, and the least speed on the line of
    data points i and j, keyed ``(i, j)``: the body's slowest speed when its slowest point is
    a vertex or an edge point there (:func:`kinematics.symbolic.exact_slowest_speeds`)."""
    complete: bool = True
    """False for the first delivery of a job: ω and ω̇ (the screw axis follows)."""
    timed_out: bool = False
    """Abandoned after the pool's time limit: only the decimals can be shown."""


def _exact_kinds(state: State) -> tuple[str, ...]:
    return ("points", "moments") if state.wrench else ("points", "velocities", "accelerations")


def exact_key(state: State) -> ExactKey | None:
    """The exact inputs of ``state`` as a hashable key (for the cache shared by all sessions),
    or None when an input is inexact: then there is nothing exact to compute."""
    parts: list[tuple[str, tuple[ExactText, ...]]] = []
    for kind in _exact_kinds(state):
        if kind not in state.vectors:
            continue
        rows = state.exact(kind)
        if rows is None:
            return None
        parts.append((kind, tuple(rows)))
    return ("wrench" if state.wrench else "motion", tuple(parts))


DerivationKey = tuple[str, ExactKey]
"""The exact derivation of a state's data: ``("derivation", exact_key(state))``."""


def derivation_key(state: State) -> DerivationKey | None:
    """The key of the exact derivation of ``state`` (None when an input is inexact: a drag
    made it so, and only the decimals are shown)."""
    key = exact_key(state)
    return None if key is None else ("derivation", key)


@dataclass(frozen=True)
class ExactDerivation:
    """The exact derivation of ``key``'s data, computed and laid out (MathML, text) by a
    worker process: :class:`~kinematics.derivation.Derivation` holds strings and floats
    only. ``derivation`` None: none (refused data, over the time limit): the decimals stay."""

    key: DerivationKey
    derivation: Derivation | None = None
    timed_out: bool = False
    complete: bool = True


TypesetKey = tuple[str, ...]
"""An exercise preset's earned answers typeset: ``("typeset", preset id, preset file)``, or
for a file uploaded into a tab ``("typeset", preset id, path, name, text)``."""


def typeset_key(preset: Preset) -> TypesetKey | None:
    """The key of ``preset``'s typeset answers (None: it has no parts): its id and file, or,
    for a file uploaded into a tab, its name and text (the worker reads it from the key)."""
    if not preset.parts:
        return None
    if preset.uploaded is not None:
        return ("typeset", preset.id, str(preset.path), *preset.uploaded)
    return ("typeset", preset.id, str(preset.path))


@dataclass(frozen=True)
class PresetTypeset:
    """An exercise preset's exact forms laid out by a worker process (sympy's MathML), kept
    by the serving process and sent to a browser only for what it has earned."""

    key: TypesetKey
    answers: Mapping[str, str] = field(default_factory=dict)
    """Part label → the answer and the worked solution as HTML (for earned parts only)."""
    given: Mapping[FieldKey, str] = field(default_factory=dict)
    """(kind, point index) → the datum as an exact row vector (MathML)."""
    fixed_point: str | None = None
    timed_out: bool = False
    complete: bool = True


ExactResult = ExactForms | ExactDerivation | PresetTypeset
"""What a worker of :mod:`scenes.exact_jobs` sends back for a key."""


def failed_result(key: Hashable, timed_out: bool = False) -> ExactResult:
    """The empty result of ``key`` (the job failed or ran out of time): decimals only."""
    kind = key[0] if isinstance(key, tuple) and key else None
    if kind == "derivation":
        return ExactDerivation(key, timed_out=timed_out)  # type: ignore[arg-type]
    if kind == "typeset":
        return PresetTypeset(key, timed_out=timed_out)  # type: ignore[arg-type]
    return ExactForms(key, timed_out=timed_out)  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- one render


@dataclass(frozen=True)
class SolveView:
    """What Solve mode lets the browser see (:meth:`scenes.solve.Attempt.view`); a frame
    without one (Explore) shows everything."""

    given: Mapping[str, tuple[bool, ...]]
    """Datum by datum (kind → one flag per point), whether it is given (or was earned)."""
    elements: frozenset[str]
    """Scene elements switched on (:data:`scenes.preset_parts.SCENE_ELEMENTS`)."""
    steps: tuple[str, ...]
    """Derivation steps of the earned parts."""
    earned: frozenset[str]
    """Labels of the parts answered or revealed."""

    def shows(self, kind: str, index: int) -> bool:
        flags = self.given.get(kind)
        return flags is None or bool(flags[index])


@dataclass(frozen=True)
class Frame:
    """Everything one render shows, as plain data: ``View.update(frame)`` and
    ``Panel.update(frame)`` draw it and change only what differs from what is shown."""

    results: Results
    exact: ExactForms | None = None
    """Shown only when they are the exact forms of this frame's state (a result that
    arrives for older data is dropped here, whoever built the frame)."""
    exact_pending: bool = False
    """Exact forms are being computed for these data (the panel says so)."""
    errors: Mapping[FieldKey, ExpressionError] = field(default_factory=dict)
    """Fields whose text was refused; the data keep their last good value."""
    drag_mode: str = "velocities"
    show_accelerations: bool = False
    dragging: int | None = None
    """The handle the student holds: the browser owns its pose, the view leaves it alone."""
    solve: SolveView | None = None
    """Solve mode: only what this allows is drawn; None (Explore): everything."""

    def __post_init__(self) -> None:
        if self.exact is not None and self.exact.key != exact_key(self.results.state):
            object.__setattr__(self, "exact", None)

    @property
    def state(self) -> State:
        return self.results.state

