"""Load and check the presets: the chapter's examples and exercises as TOML files.

One file per preset in ``scenes/presets/`` (``<id>.toml``); a teacher copies one, edits it,
and loads it. A bad file raises :class:`PresetError` whose message names the file and the
field, e.g. ``"example-8.2.1c.toml: data.velocities[1][2]: unknown name 'x' ..."``.

Numbers in a file are TOML numbers or exact-expression strings (``"sqrt(2)/4"``), parsed only
by :func:`kinematics.expressions.parse_value` (a whitelist parser: no eval).

File format (every table and field; unknown fields are refused, to catch typos)::

    id = "example-8.2.1c"        # = the file name stem; letters, digits, . - _
    kind = "example"             # example | exercise | demo  (exercises open in Solve mode,
                                 # examples and demos in Explore)
    number = "8.2.1 (c)"         # as the book numbers it; sorted naturally
    title = "..."
    menu = "..."                 # optional: the short title shown in the preset menu (at most
                                 # MENU_MAX characters; default: title); title is the heading
    summary = "..."              # the situation and what to find
    units = { length = "m", velocity = "m/s" }   # optional; also acceleration,
                                 # angular_velocity, angular_acceleration, force, moment
    reconstructed = "..."        # optional: what was reconstructed (figures not in the text)
    marks = [{ label = "M", at = ["0", "sqrt(3)/2", "0"] }]   # optional: other points the
                                 # questions name (not data: marked and labelled in the scene)
    opens = "identities"         # optional: a folder of the panel opened at the start, one
                                 # of OPENS: identities (Exercises 8.4, 8.5, 8.9: both sides
                                 # of each identity, live) | inertia (the same, with J's
                                 # ellipsoid drawn) | wrench (Exercise 8.10: D's singularity
                                 # for a wrench, both forms)

    [body]                       # the picture the points belong to (scenes.bodies)
    shape = "cube"               # cube: origin, size | plate: vertices (3), thickness (optional,
                                 # default 2 % of the longest edge) | tetrahedron: vertices (4) |
                                 # ball: center, radius | mesh: file (relative to this file), scale

    [data]                       # ALL the data, also those a part asks for (see reveals)
    labels = ["P1", "P2", "P3"]  # optional (default P1..Pn)
    points = [[...], ...]        # n >= 3 rows of 3 numbers
    velocities = [[...], ...]    # n rows; or moments = [...] (wrench exercises 8.10-8.11)
    accelerations = [[...], ...] # optional, with velocities
    fixed_point = [...]          # optional: spherical motion (Exercise 8.6)

    [[parts]]                    # at least one; labels unique
    label = "a"
    question = "..."
    answer = "omega"             # the quantity asked for, one of ANSWERS; it decides the kind
                                 # of answer field (INPUT_KINDS) and what `expected` holds
                                 # (see Part)
    expected = ["1", "-1", "1"]  # optional (none for proofs)
    of = "accelerations"         # compatible/incompatible parts only (default velocities)
    point = "P2"                 # velocity parts only: whose velocity
    yes_means = "solvable"       # yes/no parts: what a "yes" to the question as written
                                 # asserts: compatible | incompatible (default compatible) for
                                 # compatible/incompatible parts, singular | solvable (default
                                 # singular) for trace_singular ("Can D ω = vect(Ṗ) be solved?"
                                 # is yes_means = "solvable")
    options = ["a", "b", "c"]    # choice parts: the option labels; expected = "c"
    hints = { a = "..." }        # choice parts, optional: a sentence for a wrong option
    reveals = { velocities = ["P2"] }   # optional: the data this part ASKS FOR. They are not
                                 # GIVEN in Solve mode until the part is answered or revealed
                                 # (Exercise 8.1 gives ṗ1 only: (a) reveals ṗ2, (c) ṗ3);
                                 # every datum no part reveals is given
    shows = ["omega"]            # optional: scene elements switched on once answered or
                                 # revealed (SCENE_ELEMENTS; default by answer, DEFAULT_SHOWS)
    steps = ["robust"]           # optional: derivation steps it explains (default by answer)
    alternatives = [{ name = "the velocity of P3", value = [...] }]   # optional: named wrong
                                 # values for the feedback ("This is the velocity of P3, not
                                 # ..."), added to those computed from the data
    explanation = "..."          # the worked solution; matrices and vectors written like
                                 # (1/3)[[0, −1, 1], [1, 0, −1], [−1, 1, 0]] or (1/2, √3/2, 0)
                                 # are typeset as MathML (scenes.math_text)

:attr:`Preset.given` says, datum by datum, what Solve mode shows at the start.
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

from scenes.bodies import SHAPES, BodySpec
from scenes.preset_fields import (
    Ctx,
    Exact,
    PresetError,
    check_keys,
    choice,
    describe,
    number,
    require,
    string,
    table,
    triple,
    vectors,
)
from scenes.preset_parts import (
    ANSWERS,
    INPUT_KINDS,
    OF_VALUES,
    SCENE_ELEMENTS,
    VECTOR_ANSWERS,
    VERDICT_ANSWERS,
    YES_MEANS,
    Part,
    parse_part,
)

__all__ = [
    "ANSWERS", "DATA_KINDS", "INPUT_KINDS", "KINDS", "OF_VALUES", "OPENS", "PRESETS_DIR",
    "SCENE_ELEMENTS", "SHAPES", "VECTOR_ANSWERS", "VERDICT_ANSWERS", "YES_MEANS", "BodySpec",
    "Part", "Preset", "PresetError", "UPLOAD_LIMIT", "load_preset", "load_presets",
    "load_teacher_presets", "preset_from_upload", "natural_key", "preset_ids",
]

PRESETS_DIR = Path(__file__).resolve().parent / "presets"

KINDS = ("example", "exercise", "demo")
MENU_MAX = 28
"""Longest short title (``menu``). The built-in presets' menu texts ("Example 8.2.1 (a) — "
and the title) fit the menu's box at 1280×720 and in presentation mode at 1920×1080, as
measured in the browser by tests/test_present_browser.py; about 45 characters fit."""
DATA_KINDS = ("velocities", "accelerations", "moments")
"""The per-point data a preset may give besides the points (a part may ask for them)."""
UNIT_KEYS = ("length", "velocity", "acceleration", "angular_velocity",
             "angular_acceleration", "force", "moment")

_TOP_KEYS = ("id", "kind", "number", "title", "menu", "summary", "units", "reconstructed", "marks",
             "opens", "body", "data", "parts")
_MARK_KEYS = ("label", "at")
OPENS = ("identities", "inertia", "wrench")
"""The panel folders a preset may open at its start (``opens``)."""
_DATA_KEYS = ("labels", "points", "velocities", "accelerations", "moments", "fixed_point")
_BODY_KEYS = {
    "cube": ("shape", "origin", "size"),
    "plate": ("shape", "vertices", "thickness"),
    "tetrahedron": ("shape", "vertices"),
    "ball": ("shape", "center", "radius"),
    "mesh": ("shape", "file", "scale"),
}
_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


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
    menu: str
    """The preset menu's short title (the file's ``menu``, else its ``title``)."""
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
    marks: tuple[tuple[str, tuple[float, float, float]], ...] = ()
    """Other points the questions name (label, position): drawn and labelled, not data."""
    opens: str | None = None
    """A folder of the panel opened at the start (one of :data:`OPENS`), or None."""
    uploaded: tuple[str, str] | None = None
    """For a file uploaded into a tab (:func:`preset_from_upload`): its name and text, which
    a worker process reads again (:func:`preset_from_source`); None for a file on disk."""

    def unit(self, quantity: str) -> str:
        """The unit of ``quantity`` (a key of ``units``), ``""`` when unitless."""
        return self.units.get(quantity, "")

    @property
    def asked(self) -> Mapping[str, Mapping[str, str]]:
        """The data the parts ask for: kind → {point label: label of the part revealing it}."""
        out: dict[str, dict[str, str]] = {}
        for part in self.parts:
            for kind, names in part.reveals.items():
                for name in names:
                    out.setdefault(kind, {})[name] = part.label
        return MappingProxyType({k: MappingProxyType(v) for k, v in out.items()})

    @property
    def given(self) -> Mapping[str, tuple[bool, ...]]:
        """Datum by datum, whether the question gives it (Solve mode shows it from the start):
        kind (``points``, ``velocities``, …) → one flag per point. The points are always
        given; a datum is not given when a part asks for it (:attr:`Part.reveals`)."""
        asked = self.asked
        out = {"points": (True,) * len(self.labels)}
        for kind in DATA_KINDS:
            if getattr(self, kind) is not None:
                names = asked.get(kind, {})
                out[kind] = tuple(label not in names for label in self.labels)
        return MappingProxyType(out)

    def part(self, label: str) -> Part:
        """The part labelled ``label`` (KeyError if there is none)."""
        for part in self.parts:
            if part.label == label:
                return part
        raise KeyError(label)


# --------------------------------------------------------------------------- loading


def load_preset(path: str | Path) -> Preset:
    """Read, parse and validate one preset file."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise PresetError(f"cannot read the file: {exc.strerror or exc}", path.name) from exc
    return _build(_toml(raw, path.name), path.resolve(), Ctx(path.name))


def _toml(raw: bytes, name: str) -> dict:
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise PresetError(f"not UTF-8 text (byte {exc.start})", name) from exc
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise PresetError(f"TOML syntax error: {exc}", name) from exc


UPLOAD_LIMIT = 256 * 1024
"""Largest preset file a tab may upload (bytes): presets are a few kilobytes of text."""


def preset_from_upload(name: str, raw: bytes) -> Preset:
    """A preset file uploaded into one tab ("Open preset file"): validated as a file of the
    presets folder is, except that it can name no mesh file (there is no folder to find it
    in) and must be at most :data:`UPLOAD_LIMIT` bytes."""
    base = Path(str(name)).name or "upload.toml"
    if not base.endswith(".toml"):
        raise PresetError("expected a .toml preset file", base)
    if len(raw) > UPLOAD_LIMIT:
        raise PresetError(f"the file has {len(raw):,} bytes; a preset file may have at most "
                          f"{UPLOAD_LIMIT:,}", base)
    doc = _toml(raw, base)
    body = doc.get("body")
    if isinstance(body, dict) and "file" in body:
        raise PresetError("a mesh file cannot come with an uploaded preset: describe the body "
                          "by its shape (box, ball, plate, …) or use `--presets-dir`", base,
                          "body.file")
    preset = _build(doc, (Path("/uploaded") / base), Ctx(base))
    return dataclasses.replace(preset, uploaded=(base, raw.decode("utf-8")))


def preset_from_source(path: str, uploaded: tuple[str, str] | None) -> Preset:
    """The preset again, in another process: from its file, or from an upload's name and
    text (:attr:`Preset.uploaded`)."""
    if uploaded is None:
        return load_preset(path)
    return preset_from_upload(uploaded[0], uploaded[1].encode("utf-8"))


def load_teacher_presets(folder: str | Path, known: Mapping[str, Preset]
                         ) -> tuple[dict[str, Preset], list[PresetError]]:
    """A teacher's presets (``--presets-dir``): every ``*.toml`` of ``folder`` that loads, by
    id, and the errors of those that do not (each names its file and field; one bad file
    does not stop the others). An id that ``known`` (the built-in presets) already has is an
    error too."""
    folder = Path(folder)
    if not folder.is_dir():
        raise PresetError(f"no such folder: {folder}")
    found: dict[str, Preset] = {}
    errors: list[PresetError] = []
    for file in sorted(folder.glob("*.toml")):
        try:
            preset = load_preset(file)
        except PresetError as exc:
            errors.append(exc)
            continue
        if preset.id in known or preset.id in found:
            errors.append(PresetError(f"duplicate id {preset.id!r}: a preset with this id is "
                                      "already loaded (rename the file and its id)",
                                      file.name, "id"))
            continue
        found[preset.id] = preset
    ordered = sorted(found.values(), key=_order_key)
    return {p.id: p for p in ordered}, errors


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


def _build(doc: dict, path: Path, ctx: Ctx) -> Preset:
    check_keys(ctx, doc, _TOP_KEYS, "")
    pid = string(ctx, require(ctx, doc, "id", ""), "id")
    if not _ID_RE.match(pid):
        raise ctx.error("id", f"use letters, digits, '.', '-', '_' only, got {pid!r}")
    if pid != path.stem:
        raise ctx.error("id", f"{pid!r} does not match the file name (expected {path.stem!r})")
    kind = choice(ctx, require(ctx, doc, "kind", ""), KINDS, "kind")
    book_number = string(ctx, require(ctx, doc, "number", ""), "number")
    title = string(ctx, require(ctx, doc, "title", ""), "title")
    menu = title
    if "menu" in doc:
        menu = string(ctx, doc["menu"], "menu").strip()
        if not menu or len(menu) > MENU_MAX:
            raise ctx.error("menu", f"expected 1 to {MENU_MAX} characters (the menu's box "
                                    f"shows no more), got {len(menu)}")
    summary = string(ctx, require(ctx, doc, "summary", ""), "summary")

    units: dict[str, str] = {}
    if "units" in doc:
        utable = table(ctx, doc["units"], "units")
        check_keys(ctx, utable, UNIT_KEYS, "units")
        for key, val in utable.items():
            units[key] = string(ctx, val, f"units.{key}", allow_empty=True)

    reconstructed = None
    if "reconstructed" in doc:
        reconstructed = string(ctx, doc["reconstructed"], "reconstructed")
    opens = choice(ctx, doc["opens"], OPENS, "opens") if "opens" in doc else None

    # ---- data
    data = table(ctx, require(ctx, doc, "data", ""), "data")
    check_keys(ctx, data, _DATA_KEYS, "data")
    points, points_exact, points_text = vectors(ctx, require(ctx, data, "points", "data"),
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
            vecs[key] = vectors(ctx, data[key], f"data.{key}", count=n)
        else:
            vecs[key] = (None, None, None)
    if "moments" in data and "accelerations" in data:
        raise ctx.error("data.accelerations", "accelerations go with velocities, not moments")
    fixed = fixed_exact = fixed_text = None
    if "fixed_point" in data:
        fixed, fixed_exact, fixed_text = triple(ctx, data["fixed_point"], "data.fixed_point")
        fixed.setflags(write=False)
    if "labels" in data:
        labels_raw = data["labels"]
        if not isinstance(labels_raw, list) or len(labels_raw) != n:
            raise ctx.error("data.labels", f"expected a list of {n} names (one per point), got "
                                           f"{describe(labels_raw)}")
        labels = tuple(string(ctx, s, f"data.labels[{i}]") for i, s in enumerate(labels_raw))
        if len(set(labels)) != n:
            dup = next(s for s in labels if labels.count(s) > 1)
            raise ctx.error("data.labels", f"duplicate label {dup!r}")
    else:
        labels = tuple(f"P{i + 1}" for i in range(n))

    # ---- body
    body = _body(ctx, table(ctx, require(ctx, doc, "body", ""), "body"), path)

    marks = []
    if "marks" in doc:
        marks_raw = doc["marks"]
        if not isinstance(marks_raw, list):
            raise ctx.error("marks", f"expected a list of {{ label, at }} tables, got "
                                     f"{describe(marks_raw)}")
        for i, mraw in enumerate(marks_raw):
            mtable = table(ctx, mraw, f"marks[{i}]")
            check_keys(ctx, mtable, _MARK_KEYS, f"marks[{i}]")
            mlabel = string(ctx, require(ctx, mtable, "label", f"marks[{i}]"),
                            f"marks[{i}].label")
            at, _, _ = triple(ctx, require(ctx, mtable, "at", f"marks[{i}]"), f"marks[{i}].at")
            marks.append((mlabel, (float(at[0]), float(at[1]), float(at[2]))))

    # ---- parts
    parts_raw = require(ctx, doc, "parts", "")
    if not isinstance(parts_raw, list) or not parts_raw:
        raise ctx.error("parts", "expected at least one [[parts]] table")
    kinds = tuple(k for k in DATA_KINDS if vecs[k][0] is not None)
    parts = []
    seen_labels: set[str] = set()
    revealed: dict[tuple[str, str], str] = {}
    for i, praw in enumerate(parts_raw):
        part = parse_part(ctx, praw, f"parts[{i}]", labels, kinds)
        if part.label in seen_labels:
            raise ctx.error(f"parts[{i}].label", f"duplicate part label {part.label!r}")
        seen_labels.add(part.label)
        for data_kind, names in part.reveals.items():
            for name in names:
                if (data_kind, name) in revealed:
                    raise ctx.error(f"parts[{i}].reveals.{data_kind}",
                                    f"{name!r} is already revealed by part "
                                    f"{revealed[data_kind, name]!r}")
                revealed[data_kind, name] = part.label
        parts.append(part)

    return Preset(
        id=pid, kind=kind, number=book_number, title=title, menu=menu, summary=summary,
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
        parts=tuple(parts), path=path, marks=tuple(marks), opens=opens,
    )


def _body(ctx: Ctx, tbl: dict, path: Path) -> BodySpec:
    shape = choice(ctx, require(ctx, tbl, "shape", "body"), SHAPES, "body.shape")
    check_keys(ctx, tbl, _BODY_KEYS[shape], "body")

    def positive(key: str) -> float:
        x, _, _ = number(ctx, tbl[key], f"body.{key}")
        if x <= 0:
            raise ctx.error(f"body.{key}", f"must be positive, got {tbl[key]!r}")
        return x

    def point3(key: str) -> tuple[float, float, float]:
        arr, _, _ = triple(ctx, require(ctx, tbl, key, "body"), f"body.{key}")
        return (float(arr[0]), float(arr[1]), float(arr[2]))

    def vertices(count: int) -> tuple[tuple[float, float, float], ...]:
        arr, _, _ = vectors(ctx, require(ctx, tbl, "vertices", "body"), "body.vertices",
                             count=None)
        if len(arr) != count:
            raise ctx.error("body.vertices", f"a {shape} needs {count} vertices, got {len(arr)}")
        return tuple((float(a), float(b), float(c)) for a, b, c in arr)

    if shape == "cube":
        require(ctx, tbl, "size", "body")
        return BodySpec(shape, origin=point3("origin"), size=positive("size"))
    if shape == "plate":
        verts = vertices(3)
        a, b, c = (np.array(v) for v in verts)
        longest = max(np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c))
        if longest == 0 or np.linalg.norm(np.cross(b - a, c - a)) <= 1e-12 * longest**2:
            raise ctx.error("body.vertices", "the three vertices are collinear (no triangle)")
        thickness = positive("thickness") if "thickness" in tbl else None
        return BodySpec(shape, vertices=verts, thickness=thickness)
    if shape == "tetrahedron":
        verts = vertices(4)
        arr = np.array(verts)
        scale = float(np.max(np.linalg.norm(arr - arr.mean(axis=0), axis=1)))
        if scale == 0 or abs(np.linalg.det(arr[1:] - arr[0])) <= 1e-12 * scale**3:
            raise ctx.error("body.vertices", "the four vertices are coplanar (no volume)")
        return BodySpec(shape, vertices=verts)
    if shape == "ball":
        require(ctx, tbl, "radius", "body")
        return BodySpec(shape, center=point3("center"), radius=positive("radius"))
    # mesh
    name = string(ctx, require(ctx, tbl, "file", "body"), "body.file")
    file = (path.parent / name).resolve()
    if not file.is_file():
        raise ctx.error("body.file", f"mesh file not found: {name!r} (looked in {path.parent})")
    scale = positive("scale") if "scale" in tbl else 1.0
    return BodySpec(shape, file=file, scale=scale)
