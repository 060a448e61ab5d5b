"""Load and check the presets: the chapter's examples and exercises as TOML files.

One file per preset in ``scenes/presets/`` (``<id>.toml``); a teacher copies one, edits it,
and loads it. A bad file raises :class:`PresetError` whose message names the file and the
field, e.g. ``"example-8.2.1c.toml: data.velocities[1][2]: unknown name 'x' ..."``.

Numbers in a file are TOML numbers or exact-expression strings (``"sqrt(2)/4"``), parsed only
by :func:`kinematics.expressions.parse_value` (a whitelist parser: no eval).

File format (every table and field; unknown fields are refused, to catch typos)::

    id = "example-8.2.1c"        # = the file name stem; letters, digits, . - _
    kind = "example"             # example | exercise | demo
    number = "8.2.1 (c)"         # as the book numbers it; sorted naturally
    title = "..."
    summary = "..."              # the situation and what to find
    units = { length = "m", velocity = "m/s" }   # optional; also acceleration,
                                 # angular_velocity, angular_acceleration, force, moment
    reconstructed = "..."        # optional: what was reconstructed (figures not in the text)

    [body]                       # the picture the points belong to (scenes.bodies)
    shape = "cube"               # cube: origin, size | plate: vertices (3), thickness (optional,
                                 # default 2 % of the longest edge) | tetrahedron: vertices (4) |
                                 # ball: center, radius | mesh: file (relative to this file), scale

    [data]
    labels = ["P1", "P2", "P3"]  # optional (default P1..Pn)
    points = [[...], ...]        # n >= 3 rows of 3 numbers
    velocities = [[...], ...]    # n rows; or moments = [...] (wrench exercises 8.10-8.11)
    accelerations = [[...], ...] # optional, with velocities
    fixed_point = [...]          # optional: spherical motion (Exercise 8.6)

    [[parts]]                    # at least one; labels unique
    label = "a"
    question = "..."
    answer = "omega"             # see ANSWERS and Part for what `expected` holds
    expected = ["1", "-1", "1"]  # optional
    of = "accelerations"         # compatible/incompatible parts only (default velocities)
    point = "P2"                 # velocity parts only: whose velocity
    explanation = "..."
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from kinematics.expressions import parse_value
from scenes.bodies import SHAPES, BodySpec

__all__ = [
    "ANSWERS", "KINDS", "PRESETS_DIR", "SHAPES", "BodySpec", "Part", "Preset", "PresetError",
    "load_preset", "load_presets", "preset_ids",
]

PRESETS_DIR = Path(__file__).resolve().parent / "presets"

KINDS = ("example", "exercise", "demo")
ANSWERS = (
    "compatible", "incompatible", "omega", "omega_dot", "min_speed_set", "velocity",
    "trace_singular", "force", "line_of_action", "min_moment", "text",
)
VERDICT_ANSWERS = ("compatible", "incompatible", "trace_singular")
VECTOR_ANSWERS = ("omega", "omega_dot", "velocity", "force", "min_moment")
UNIT_KEYS = ("length", "velocity", "acceleration", "angular_velocity",
             "angular_acceleration", "force", "moment")
OF_VALUES = ("velocities", "accelerations", "moments")

_TOP_KEYS = ("id", "kind", "number", "title", "summary", "units", "reconstructed", "body",
             "data", "parts")
_DATA_KEYS = ("labels", "points", "velocities", "accelerations", "moments", "fixed_point")
_PART_KEYS = ("label", "question", "answer", "expected", "explanation", "of", "point")
_BODY_KEYS = {
    "cube": ("shape", "origin", "size"),
    "plate": ("shape", "vertices", "thickness"),
    "tetrahedron": ("shape", "vertices"),
    "ball": ("shape", "center", "radius"),
    "mesh": ("shape", "file", "scale"),
}
_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


class PresetError(ValueError):
    """A preset file is malformed; the message starts with the file name and the field."""

    def __init__(self, message: str, file: str = "", field: str = "") -> None:
        self.file = file
        self.field = field
        self.reason = message
        prefix = ": ".join(x for x in (file, field) if x)
        super().__init__(f"{prefix}: {message}" if prefix else message)


Exact = Any  # a sympy expression


@dataclass(frozen=True, eq=False)
class Part:
    """One question of a preset.

    ``expected`` is the value as written in the file (strings, numbers, booleans, lists as
    tuples, tables as dicts) or ``None`` (a proof, or nothing to check). Its meaning depends on
    ``answer``:

    * ``compatible`` / ``incompatible`` / ``trace_singular``: a boolean, whether the claim the
      answer names holds (``answer = "incompatible"``, ``expected = true``: the data are not
      compatible). ``of`` says which data: ``velocities`` (default), ``accelerations`` or
      ``moments`` (default when the preset gives moments);
    * ``omega``, ``omega_dot``, ``force``, ``min_moment``: a 3-vector;
    * ``velocity``: a 3-vector, the velocity of the point ``point`` (a label of ``data.labels``);
    * ``line_of_action``: a table ``{ point = [...], direction = [...] }`` (any point of the line,
      any nonzero vector along it);
    * ``min_speed_set``: a list of one point (the set is that point) or two (the segment
      between them);
    * ``text``: no expected value.

    ``expected_value`` is the same with every number as a float (vectors as read-only ndarrays,
    booleans unchanged); ``expected_exact`` holds sympy expressions where every number was
    exact, else ``None``.
    """

    label: str
    question: str
    answer: str
    expected: Any
    explanation: str
    of: str | None = None
    point: str | None = None
    expected_value: Any = None
    expected_exact: Any = None

    @property
    def compatible(self) -> bool | None:
        """For a compatible/incompatible part: whether the data are compatible."""
        if self.answer == "compatible" and isinstance(self.expected, bool):
            return self.expected
        if self.answer == "incompatible" and isinstance(self.expected, bool):
            return not self.expected
        return None


@dataclass(frozen=True, eq=False)
class Preset:
    """A loaded preset. Arrays are float, read-only, one row per point.

    ``*_text`` keep the entries as written (strings; numbers as ``str``); ``*_exact`` hold
    tuples of sympy expressions when every entry was exact, else ``None``.
    """

    id: str
    kind: str
    number: str
    title: str
    summary: str
    units: Mapping[str, str]
    reconstructed: str | None
    body: BodySpec
    labels: tuple[str, ...]
    points: np.ndarray
    velocities: np.ndarray | None
    accelerations: np.ndarray | None
    moments: np.ndarray | None
    fixed_point: np.ndarray | None
    points_text: tuple[tuple[str, ...], ...]
    velocities_text: tuple[tuple[str, ...], ...] | None
    accelerations_text: tuple[tuple[str, ...], ...] | None
    moments_text: tuple[tuple[str, ...], ...] | None
    fixed_point_text: tuple[str, ...] | None
    points_exact: tuple[tuple[Exact, ...], ...] | None
    velocities_exact: tuple[tuple[Exact, ...], ...] | None
    accelerations_exact: tuple[tuple[Exact, ...], ...] | None
    moments_exact: tuple[tuple[Exact, ...], ...] | None
    fixed_point_exact: tuple[Exact, ...] | None
    parts: tuple[Part, ...]
    path: Path

    def unit(self, quantity: str) -> str:
        """The unit of ``quantity`` (a key of ``units``), ``""`` when unitless."""
        return self.units.get(quantity, "")


# --------------------------------------------------------------------------- loading


def load_preset(path: str | Path) -> Preset:
    """Read, parse and validate one preset file."""
    path = Path(path)
    ctx = _Ctx(path.name)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise PresetError(f"cannot read the file: {exc.strerror or exc}", path.name) from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise PresetError(f"not UTF-8 text (byte {exc.start})", path.name) from exc
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise PresetError(f"TOML syntax error: {exc}", path.name) from exc
    return _build(doc, path.resolve(), ctx)


def load_presets(folder: str | Path | None = None) -> dict[str, Preset]:
    """Every ``*.toml`` preset of ``folder`` (default: the built-in ones), by id.

    Ordered examples first, then exercises, then demos, each in the book's order of numbers
    (natural order: 8.2.1 before 8.2.10).
    """
    folder = PRESETS_DIR if folder is None else Path(folder)
    if not folder.is_dir():
        raise PresetError(f"no such folder: {folder}")
    presets: list[Preset] = []
    seen: dict[str, Path] = {}
    for file in sorted(folder.glob("*.toml")):
        preset = load_preset(file)
        if preset.id in seen:
            raise PresetError(f"duplicate id {preset.id!r} (also in {seen[preset.id].name})",
                              file.name, "id")
        seen[preset.id] = file
        presets.append(preset)
    presets.sort(key=_order_key)
    return {p.id: p for p in presets}


def preset_ids(folder: str | Path | None = None) -> list[str]:
    """The ids of :func:`load_presets`, in its order."""
    return list(load_presets(folder))


def natural_key(text: str) -> tuple:
    """Sort key splitting digits: "8.2.1 (c)" < "8.2.2" < "8.2.10"."""
    return tuple((0, int(tok), "") if tok.isdigit() else (1, 0, tok.lower())
                 for tok in re.findall(r"\d+|[A-Za-z]+", text))


def _order_key(p: Preset) -> tuple:
    return (KINDS.index(p.kind), natural_key(p.number), p.id)


# --------------------------------------------------------------------------- validation


class _Ctx:
    """The file being read, so that every error names it."""

    def __init__(self, file: str) -> None:
        self.file = file

    def error(self, field: str, message: str) -> PresetError:
        return PresetError(message, self.file, field)


def _require(ctx: _Ctx, table: dict, key: str, where: str) -> Any:
    if key not in table:
        return _missing(ctx, key, where)
    return table[key]


def _missing(ctx: _Ctx, key: str, where: str) -> Any:
    field = f"{where}.{key}" if where else key
    raise PresetError(f"missing field {field!r}", ctx.file)


def _check_keys(ctx: _Ctx, table: dict, allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            field = f"{where}.{key}" if where else key
            raise ctx.error(field, f"unknown field (expected one of {', '.join(allowed)})")


def _string(ctx: _Ctx, value: Any, field: str, allow_empty: bool = False) -> str:
    if not isinstance(value, str):
        raise ctx.error(field, f"expected a string, got {_describe(value)}")
    if not allow_empty and not value.strip():
        raise ctx.error(field, "must not be empty")
    return value


def _table(ctx: _Ctx, value: Any, field: str) -> dict:
    if not isinstance(value, dict):
        raise ctx.error(field, f"expected a table, got {_describe(value)}")
    return value


def _choice(ctx: _Ctx, value: Any, options: tuple[str, ...], field: str) -> str:
    if not isinstance(value, str) or value not in options:
        raise ctx.error(field, f"expected one of {', '.join(options)}, got {value!r}")
    return value


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


def _number(ctx: _Ctx, value: Any, field: str) -> tuple[float, Exact | None, str]:
    """One number (TOML number or exact string): (float, sympy or None, text as written)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ctx.error(field, f"expected a number or an expression string, got {_describe(value)}")
    if isinstance(value, float) and not math.isfinite(value):
        raise ctx.error(field, f"must be a finite number, got {value!r}")
    try:
        x, exact = parse_value(value, field)
    except ValueError as exc:
        msg = str(exc)
        if msg.startswith(field + ":"):
            msg = msg[len(field) + 1:].strip()
        raise ctx.error(field, msg) from exc
    x = float(x)
    if not math.isfinite(x):
        raise ctx.error(field, f"must be a finite number, got {value!r} = {x}")
    return x, exact, value if isinstance(value, str) else repr(value)


def _triple(ctx: _Ctx, value: Any, field: str) -> tuple[np.ndarray, tuple | None, tuple[str, ...]]:
    if not isinstance(value, list):
        raise ctx.error(field, f"expected a list of 3 numbers, got {_describe(value)}")
    if len(value) != 3:
        raise ctx.error(field, f"expected 3 components, got {len(value)}")
    parsed = [_number(ctx, v, f"{field}[{j}]") for j, v in enumerate(value)]
    arr = np.array([p[0] for p in parsed], dtype=float)
    exact = tuple(p[1] for p in parsed)
    return arr, (exact if all(e is not None for e in exact) else None), tuple(p[2] for p in parsed)


def _vectors(ctx: _Ctx, value: Any, field: str, count: int | None = None
             ) -> tuple[np.ndarray, tuple | None, tuple[tuple[str, ...], ...]]:
    """A list of 3-vectors → (n×3 float array, exact rows or None, texts)."""
    if not isinstance(value, list):
        raise ctx.error(field, f"expected a list of [x, y, z] rows, got {_describe(value)}")
    if count is not None and len(value) != count:
        raise ctx.error(field, f"expected {count} rows (one per point), got {len(value)}")
    rows = [_triple(ctx, row, f"{field}[{i}]") for i, row in enumerate(value)]
    arr = np.array([r[0] for r in rows], dtype=float).reshape(len(rows), 3)
    arr.setflags(write=False)
    exact_rows = [r[1] for r in rows]
    exact = tuple(exact_rows) if rows and all(e is not None for e in exact_rows) else None
    return arr, exact, tuple(r[2] for r in rows)


def _build(doc: dict, path: Path, ctx: _Ctx) -> Preset:
    _check_keys(ctx, doc, _TOP_KEYS, "")
    pid = _string(ctx, _require(ctx, doc, "id", ""), "id")
    if not _ID_RE.match(pid):
        raise ctx.error("id", f"use letters, digits, '.', '-', '_' only, got {pid!r}")
    if pid != path.stem:
        raise ctx.error("id", f"{pid!r} does not match the file name (expected {path.stem!r})")
    kind = _choice(ctx, _require(ctx, doc, "kind", ""), KINDS, "kind")
    number = _string(ctx, _require(ctx, doc, "number", ""), "number")
    title = _string(ctx, _require(ctx, doc, "title", ""), "title")
    summary = _string(ctx, _require(ctx, doc, "summary", ""), "summary")

    units: dict[str, str] = {}
    if "units" in doc:
        utable = _table(ctx, doc["units"], "units")
        _check_keys(ctx, utable, UNIT_KEYS, "units")
        for key, val in utable.items():
            units[key] = _string(ctx, val, f"units.{key}", allow_empty=True)

    reconstructed = None
    if "reconstructed" in doc:
        reconstructed = _string(ctx, doc["reconstructed"], "reconstructed")

    # ---- data
    data = _table(ctx, _require(ctx, doc, "data", ""), "data")
    _check_keys(ctx, data, _DATA_KEYS, "data")
    points, points_exact, points_text = _vectors(ctx, _require(ctx, data, "points", "data"),
                                                 "data.points")
    n = len(points)
    if n < 3:
        raise ctx.error("data.points", f"at least 3 points are needed, got {n}")
    if "velocities" in data and "moments" in data:
        raise ctx.error("data.moments", "give either velocities or moments, not both")
    if "velocities" not in data and "moments" not in data:
        raise PresetError("missing field 'data.velocities' (or 'data.moments')", ctx.file)
    vecs: dict[str, tuple] = {}
    for key in ("velocities", "accelerations", "moments"):
        if key in data:
            vecs[key] = _vectors(ctx, data[key], f"data.{key}", count=n)
        else:
            vecs[key] = (None, None, None)
    if "moments" in data and "accelerations" in data:
        raise ctx.error("data.accelerations", "accelerations go with velocities, not moments")
    fixed = fixed_exact = fixed_text = None
    if "fixed_point" in data:
        fixed, fixed_exact, fixed_text = _triple(ctx, data["fixed_point"], "data.fixed_point")
        fixed.setflags(write=False)
    if "labels" in data:
        labels_raw = data["labels"]
        if not isinstance(labels_raw, list) or len(labels_raw) != n:
            raise ctx.error("data.labels", f"expected a list of {n} names (one per point), got "
                                           f"{_describe(labels_raw)}")
        labels = tuple(_string(ctx, s, f"data.labels[{i}]") for i, s in enumerate(labels_raw))
        if len(set(labels)) != n:
            dup = next(s for s in labels if labels.count(s) > 1)
            raise ctx.error("data.labels", f"duplicate label {dup!r}")
    else:
        labels = tuple(f"P{i + 1}" for i in range(n))

    # ---- body
    body = _body(ctx, _table(ctx, _require(ctx, doc, "body", ""), "body"), path)

    # ---- parts
    parts_raw = _require(ctx, doc, "parts", "")
    if not isinstance(parts_raw, list) or not parts_raw:
        raise ctx.error("parts", "expected at least one [[parts]] table")
    parts = []
    seen_labels: set[str] = set()
    for i, praw in enumerate(parts_raw):
        part = _part(ctx, _table(ctx, praw, f"parts[{i}]"), f"parts[{i}]", labels,
                     has_accelerations=vecs["accelerations"][0] is not None,
                     has_moments=vecs["moments"][0] is not None)
        if part.label in seen_labels:
            raise ctx.error(f"parts[{i}].label", f"duplicate part label {part.label!r}")
        seen_labels.add(part.label)
        parts.append(part)

    return Preset(
        id=pid, kind=kind, number=number, title=title, summary=summary,
        units=MappingProxyType(units),
        reconstructed=reconstructed, body=body, labels=labels,
        points=points, velocities=vecs["velocities"][0],
        accelerations=vecs["accelerations"][0], moments=vecs["moments"][0], fixed_point=fixed,
        points_text=points_text, velocities_text=vecs["velocities"][2],
        accelerations_text=vecs["accelerations"][2], moments_text=vecs["moments"][2],
        fixed_point_text=fixed_text,
        points_exact=points_exact, velocities_exact=vecs["velocities"][1],
        accelerations_exact=vecs["accelerations"][1], moments_exact=vecs["moments"][1],
        fixed_point_exact=fixed_exact,
        parts=tuple(parts), path=path,
    )


def _body(ctx: _Ctx, table: dict, path: Path) -> BodySpec:
    shape = _choice(ctx, _require(ctx, table, "shape", "body"), SHAPES, "body.shape")
    _check_keys(ctx, table, _BODY_KEYS[shape], "body")

    def positive(key: str) -> float:
        x, _, _ = _number(ctx, table[key], f"body.{key}")
        if x <= 0:
            raise ctx.error(f"body.{key}", f"must be positive, got {table[key]!r}")
        return x

    def triple(key: str) -> tuple[float, float, float]:
        arr, _, _ = _triple(ctx, _require(ctx, table, key, "body"), f"body.{key}")
        return (float(arr[0]), float(arr[1]), float(arr[2]))

    def vertices(count: int) -> tuple[tuple[float, float, float], ...]:
        arr, _, _ = _vectors(ctx, _require(ctx, table, "vertices", "body"), "body.vertices",
                             count=None)
        if len(arr) != count:
            raise ctx.error("body.vertices", f"a {shape} needs {count} vertices, got {len(arr)}")
        return tuple((float(a), float(b), float(c)) for a, b, c in arr)

    if shape == "cube":
        _require(ctx, table, "size", "body")
        return BodySpec(shape, origin=triple("origin"), size=positive("size"))
    if shape == "plate":
        verts = vertices(3)
        a, b, c = (np.array(v) for v in verts)
        longest = max(np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c))
        if longest == 0 or np.linalg.norm(np.cross(b - a, c - a)) <= 1e-12 * longest**2:
            raise ctx.error("body.vertices", "the three vertices are collinear (no triangle)")
        thickness = positive("thickness") if "thickness" in table else None
        return BodySpec(shape, vertices=verts, thickness=thickness)
    if shape == "tetrahedron":
        verts = vertices(4)
        arr = np.array(verts)
        scale = float(np.max(np.linalg.norm(arr - arr.mean(axis=0), axis=1)))
        if scale == 0 or abs(np.linalg.det(arr[1:] - arr[0])) <= 1e-12 * scale**3:
            raise ctx.error("body.vertices", "the four vertices are coplanar (no volume)")
        return BodySpec(shape, vertices=verts)
    if shape == "ball":
        _require(ctx, table, "radius", "body")
        return BodySpec(shape, center=triple("center"), radius=positive("radius"))
    # mesh
    name = _string(ctx, _require(ctx, table, "file", "body"), "body.file")
    file = (path.parent / name).resolve()
    if not file.is_file():
        raise ctx.error("body.file", f"mesh file not found: {name!r} (looked in {path.parent})")
    scale = positive("scale") if "scale" in table else 1.0
    return BodySpec(shape, file=file, scale=scale)


def _part(ctx: _Ctx, table: dict, where: str, labels: tuple[str, ...], *,
          has_accelerations: bool, has_moments: bool) -> Part:
    _check_keys(ctx, table, _PART_KEYS, where)
    label = _string(ctx, _require(ctx, table, "label", where), f"{where}.label")
    question = _string(ctx, _require(ctx, table, "question", where), f"{where}.question")
    answer = _choice(ctx, _require(ctx, table, "answer", where), ANSWERS, f"{where}.answer")
    explanation = _string(ctx, table.get("explanation", ""), f"{where}.explanation",
                          allow_empty=True)

    of = None
    if answer in ("compatible", "incompatible"):
        default = "moments" if has_moments else "velocities"
        of = _choice(ctx, table.get("of", default), OF_VALUES, f"{where}.of")
        if of == "accelerations" and not has_accelerations:
            raise ctx.error(f"{where}.of", "the preset gives no data.accelerations")
        if of == "moments" and not has_moments:
            raise ctx.error(f"{where}.of", "the preset gives no data.moments")
        if of == "velocities" and has_moments:
            raise ctx.error(f"{where}.of", "the preset gives moments, not velocities")
    elif "of" in table:
        raise ctx.error(f"{where}.of", f"only compatible/incompatible parts take 'of', "
                                       f"this part's answer is {answer!r}")

    point = None
    if answer == "velocity":
        point = _string(ctx, _require(ctx, table, "point", where), f"{where}.point")
        if point not in labels:
            raise ctx.error(f"{where}.point", f"unknown point {point!r} (labels: "
                                              f"{', '.join(labels)})")
    elif "point" in table:
        raise ctx.error(f"{where}.point", "only velocity parts name a point")

    expected = value = exact = None
    if "expected" in table:
        expected, value, exact = _expected(ctx, table["expected"], answer, f"{where}.expected")
    return Part(label=label, question=question, answer=answer, expected=expected,
                explanation=explanation, of=of, point=point, expected_value=value,
                expected_exact=exact)


def _expected(ctx: _Ctx, raw: Any, answer: str, field: str) -> tuple[Any, Any, Any]:
    """Validate ``expected`` against ``answer``: (as written, floats, exact or None)."""
    if answer in VERDICT_ANSWERS:
        if not isinstance(raw, bool):
            raise ctx.error(field, f"a {answer!r} part expects true or false, got {_describe(raw)}")
        return raw, raw, raw
    if answer in VECTOR_ANSWERS:
        arr, exact, text = _triple(ctx, raw, field)
        arr.setflags(write=False)
        return tuple(raw), arr, exact
    if answer == "line_of_action":
        table = _table(ctx, raw, field)
        for key in table:
            if key not in ("point", "direction"):
                raise ctx.error(f"{field}.{key}", "unknown field (expected point, direction)")
        out_raw, out_val, out_exact = {}, {}, {}
        for key in ("point", "direction"):
            if key not in table:
                raise PresetError(f"missing field '{field}.{key}'", ctx.file)
            arr, exact, _ = _triple(ctx, table[key], f"{field}.{key}")
            arr.setflags(write=False)
            out_raw[key], out_val[key], out_exact[key] = tuple(table[key]), arr, exact
        if not np.linalg.norm(out_val["direction"]) > 0:
            raise ctx.error(f"{field}.direction", "must not be the zero vector")
        exact_all = out_exact if all(v is not None for v in out_exact.values()) else None
        return out_raw, out_val, exact_all
    if answer == "min_speed_set":
        if not isinstance(raw, list) or len(raw) not in (1, 2):
            raise ctx.error(field, "expected a list of 1 point (the set is a point) or 2 points "
                                   f"(a segment), got {_describe(raw)}")
        arr, exact, _ = _vectors(ctx, raw, field)
        return tuple(tuple(r) for r in raw), arr, exact
    # text
    raise ctx.error(field, "a 'text' part has no expected value; put the answer in "
                           "'explanation'")
