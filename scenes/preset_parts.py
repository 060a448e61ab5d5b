"""The ``[[parts]]`` of a preset: one question each, what kind of answer it takes, its expected
value, and what answering it reveals (see the file format in :mod:`scenes.presets`).

Every refusal is a :class:`~scenes.preset_fields.PresetError` naming the file and the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from kinematics.derivation import STEP_KEYS
from scenes.preset_fields import (
    Ctx,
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

__all__ = [
    "ANSWERS", "DEFAULT_SHOWS", "DEFAULT_STEPS", "ELEMENT_ANSWERS", "INPUT_KINDS", "OF_VALUES",
    "SCENE_ELEMENTS", "VECTOR_ANSWERS", "VERDICT_ANSWERS", "YES_MEANS", "Part", "parse_part",
]

INPUT_KINDS: Mapping[str, str] = MappingProxyType({
    "compatible": "yes_no", "incompatible": "yes_no", "trace_singular": "yes_no",
    "omega": "vector", "omega_dot": "vector", "velocity": "vector", "force": "vector",
    "min_moment": "vector",
    "pitch": "number", "min_speed": "number",
    "choice": "choice",
    "min_speed_set": "point_or_segment",
    "line_of_action": "line",
    "text": "text",
})
"""Each ``answer`` (the quantity asked for) → the kind of field the student answers in:
``vector``, ``number``, ``yes_no``, ``choice``, ``point_or_segment``, ``line`` or ``text``."""
ANSWERS = tuple(INPUT_KINDS)
VERDICT_ANSWERS = ("compatible", "incompatible", "trace_singular")
VECTOR_ANSWERS = ("omega", "omega_dot", "velocity", "force", "min_moment")
NUMBER_ANSWERS = ("pitch", "min_speed")
OF_VALUES = ("velocities", "accelerations", "moments")
YES_MEANS: Mapping[str, tuple[str, str]] = MappingProxyType({
    "compatible": ("compatible", "incompatible"),
    "incompatible": ("compatible", "incompatible"),
    "trace_singular": ("singular", "solvable"),
})
"""What a "yes" to the question asserts, by answer; the first is the default."""

SCENE_ELEMENTS = ("omega", "omega_dot", "screw_axis", "min_speed_set", "pair_checks", "force",
                  "line_of_action")
"""The scene elements a part can switch on once answered or revealed."""
DEFAULT_SHOWS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "compatible": ("pair_checks",), "incompatible": ("pair_checks",),
    "omega": ("omega",), "omega_dot": ("omega_dot",),
    "min_speed_set": ("screw_axis", "min_speed_set"), "pitch": ("screw_axis",),
    "min_speed": ("screw_axis", "min_speed_set"),
    "force": ("force",), "line_of_action": ("line_of_action",), "min_moment": ("line_of_action",),
})
ELEMENT_ANSWERS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "pair_checks": ("compatible", "incompatible"), "min_speed_set": ("min_speed_set",),
    "omega": ("omega",), "omega_dot": ("omega_dot",), "force": ("force",),
    "line_of_action": ("line_of_action",),
})
"""The parts' answers a scene element draws: in Solve mode it is drawn only once every part
of the preset with one of them is earned, whichever part shows it (answering or revealing
Exercise 8.1 (f), how fast the slowest points move, drew the slowest points, the answer to
(e); found by a reviewer)."""
_VELOCITY_STEPS = ("centroid", "matrices", "compatibility")
_OMEGA_STEPS = (*_VELOCITY_STEPS, "trace_form", "robust")
DEFAULT_STEPS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "compatible": _VELOCITY_STEPS, "incompatible": _VELOCITY_STEPS,
    "trace_singular": ("centroid", "matrices", "trace_form"),
    "omega": _OMEGA_STEPS, "force": _OMEGA_STEPS,
    "omega_dot": (*_OMEGA_STEPS, "acc_matrices", "acc_compatibility", "acc_trace_form",
                  "acc_robust"),
    "min_speed_set": (*_OMEGA_STEPS, "screw_axis"), "pitch": (*_OMEGA_STEPS, "screw_axis"),
    "min_speed": (*_OMEGA_STEPS, "screw_axis"),
    "line_of_action": (*_OMEGA_STEPS, "screw_axis"), "min_moment": (*_OMEGA_STEPS, "screw_axis"),
})
"""The steps of :func:`kinematics.derivation.derive` that explain a part, by answer (the
acceleration compatibility parts add theirs, see :attr:`Part.steps`)."""

_PART_KEYS = ("label", "question", "answer", "expected", "explanation", "of", "point",
              "yes_means", "options", "hints", "reveals", "shows", "steps", "alternatives")


@dataclass(frozen=True, eq=False)
class Part:
    """One question of a preset.

    ``expected`` is the value as written in the file (strings, numbers, booleans, lists as
    tuples, tables as dicts) or ``None`` (a proof, or nothing to check). Its meaning depends on
    ``answer``:

    * ``compatible`` / ``incompatible`` / ``trace_singular``: a boolean, whether the claim the
      answer names holds (``answer = "incompatible"``, ``expected = true``: the data are not
      compatible). ``of`` says which data: ``velocities`` (default), ``accelerations`` or
      ``moments`` (default when the preset gives moments). The student replies yes or no to
      the question as written; ``yes_means`` says what a yes asserts (see
      :attr:`expected_reply`);
    * ``omega``, ``omega_dot``, ``force``, ``min_moment``: a 3-vector;
    * ``velocity``: a 3-vector, the velocity of the point ``point`` (a label of ``data.labels``);
    * ``pitch``: a number, the pitch of the screw axis; ``min_speed``: a number, the least
      speed of the body's points;
    * ``choice``: one of ``options`` (labels such as ``"a"``); ``hints`` maps a wrong option
      to a sentence shown when it is chosen;
    * ``line_of_action``: a table ``{ point = [...], direction = [...] }`` (any point of the line,
      any nonzero vector along it);
    * ``min_speed_set``: a list of one point (the set is that point) or two (the segment
      between them);
    * ``text``: no expected value.

    ``expected_value`` is the same with every number as a float (vectors as read-only ndarrays,
    booleans unchanged); ``expected_exact`` holds sympy expressions where every number was
    exact, else ``None``.

    Solve mode: ``reveals`` maps a data kind to the labels of the points whose datum this part
    asks for (``{"velocities": ("P2",)}``): those data are not given until the part is answered
    or revealed. ``shows`` are the scene elements (:data:`SCENE_ELEMENTS`) and ``steps`` the
    derivation steps (:data:`kinematics.derivation.STEP_KEYS`) the part switches on.
    ``alternatives`` are named wrong values the file adds to those computed from the data
    (:mod:`scenes.exercise`), each ``(name, value)`` with the value as ``expected_value``.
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
    yes_means: str | None = None
    options: tuple[str, ...] = ()
    hints: Mapping[str, str] = field(default_factory=dict)
    reveals: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    shows: tuple[str, ...] = ()
    steps: tuple[str, ...] = ()
    alternatives: tuple[tuple[str, Any], ...] = ()

    @property
    def compatible(self) -> bool | None:
        """For a compatible/incompatible part: whether the data are compatible."""
        if self.answer == "compatible" and isinstance(self.expected, bool):
            return self.expected
        if self.answer == "incompatible" and isinstance(self.expected, bool):
            return not self.expected
        return None

    @property
    def input_kind(self) -> str:
        """The kind of answer field: a value of :data:`INPUT_KINDS`."""
        return INPUT_KINDS[self.answer]

    @property
    def expected_reply(self) -> bool | None:
        """For a yes/no part: True when the right reply to the question is yes."""
        if self.answer not in VERDICT_ANSWERS or not isinstance(self.expected, bool):
            return None
        if self.answer == "trace_singular":
            singular = self.expected
            return singular if self.yes_means == "singular" else not singular
        compatible = self.compatible
        return compatible if self.yes_means == "compatible" else not compatible

    @property
    def prompt(self) -> str | None:
        """For a yes/no part: the yes/no question its field asks ("Are the accelerations
        compatible with a rigid motion?"), whatever the wording of ``question`` ("Show that
        …"); None for other parts."""
        if self.yes_means is None:
            return None
        if self.yes_means in ("compatible", "incompatible"):
            if self.of == "moments":
                return f"Are the moments {self.yes_means} with a single wrench?"
            return f"Are the {self.of} {self.yes_means} with a rigid motion?"
        if self.yes_means == "singular":
            return "Is the trace formulation's D singular here?"
        return "Can D ω = vect(Ṗ) be solved for ω here?"

    @property
    def graded(self) -> bool:
        """Whether the part is graded (it has an expected value and is not free text)."""
        return self.answer != "text" and self.expected is not None


# --------------------------------------------------------------------------- parsing


def parse_part(ctx: Ctx, raw: Any, where: str, labels: tuple[str, ...], kinds: tuple[str, ...]
               ) -> Part:
    """Validate one ``[[parts]]`` table; ``kinds`` are the data kinds the preset gives
    (``"velocities"``, ``"accelerations"``, ``"moments"``)."""
    tbl = table(ctx, raw, where)
    check_keys(ctx, tbl, _PART_KEYS, where)
    label = string(ctx, require(ctx, tbl, "label", where), f"{where}.label")
    question = string(ctx, require(ctx, tbl, "question", where), f"{where}.question")
    answer = choice(ctx, require(ctx, tbl, "answer", where), ANSWERS, f"{where}.answer")
    explanation = string(ctx, tbl.get("explanation", ""), f"{where}.explanation",
                         allow_empty=True)
    has_moments = "moments" in kinds

    of = None
    if answer in ("compatible", "incompatible"):
        default = "moments" if has_moments else "velocities"
        of = choice(ctx, tbl.get("of", default), OF_VALUES, f"{where}.of")
        if of not in kinds:
            raise ctx.error(f"{where}.of", f"the preset gives no data.{of}")
        if of == "velocities" and has_moments:
            raise ctx.error(f"{where}.of", "the preset gives moments, not velocities")
    elif "of" in tbl:
        raise ctx.error(f"{where}.of", f"only compatible/incompatible parts take 'of', "
                                       f"this part's answer is {answer!r}")

    point = None
    if answer == "velocity":
        point = string(ctx, require(ctx, tbl, "point", where), f"{where}.point")
        if point not in labels:
            raise ctx.error(f"{where}.point", f"unknown point {point!r} (labels: "
                                              f"{', '.join(labels)})")
    elif "point" in tbl:
        raise ctx.error(f"{where}.point", "only velocity parts name a point")

    yes_means = None
    if answer in YES_MEANS:
        yes_means = choice(ctx, tbl.get("yes_means", YES_MEANS[answer][0]), YES_MEANS[answer],
                           f"{where}.yes_means")
    elif "yes_means" in tbl:
        raise ctx.error(f"{where}.yes_means", "only yes/no parts (compatible, incompatible, "
                                              "trace_singular) take 'yes_means'")

    options: tuple[str, ...] = ()
    hints: dict[str, str] = {}
    if answer == "choice":
        options = _options(ctx, require(ctx, tbl, "options", where), f"{where}.options")
        if "hints" in tbl:
            htable = table(ctx, tbl["hints"], f"{where}.hints")
            for key, text in htable.items():
                if key not in options:
                    raise ctx.error(f"{where}.hints.{key}", f"not an option (options: "
                                                            f"{', '.join(options)})")
                hints[key] = string(ctx, text, f"{where}.hints.{key}")
    else:
        for key in ("options", "hints"):
            if key in tbl:
                raise ctx.error(f"{where}.{key}", "only choice parts take options and hints")

    expected = value = exact = None
    if "expected" in tbl:
        expected, value, exact = _expected(ctx, tbl["expected"], answer, f"{where}.expected",
                                           options)
    elif answer == "choice":
        raise PresetError(f"missing field '{where}.expected'", ctx.file)

    alternatives: list[tuple[str, Any]] = []
    if "alternatives" in tbl:
        if answer in VERDICT_ANSWERS or answer in ("choice", "text"):
            raise ctx.error(f"{where}.alternatives", "only value parts (vectors, numbers, "
                                                     "points, lines) take alternatives")
        raw_alts = tbl["alternatives"]
        if not isinstance(raw_alts, list):
            raise ctx.error(f"{where}.alternatives", f"expected a list of {{ name, value }} "
                                                     f"tables, got {describe(raw_alts)}")
        for k, alt in enumerate(raw_alts):
            at = f"{where}.alternatives[{k}]"
            atable = table(ctx, alt, at)
            check_keys(ctx, atable, ("name", "value"), at)
            name = string(ctx, require(ctx, atable, "name", at), f"{at}.name")
            _, alt_value, _ = _expected(ctx, require(ctx, atable, "value", at), answer,
                                        f"{at}.value", options)
            alternatives.append((name, alt_value))

    return Part(label=label, question=question, answer=answer, expected=expected,
                explanation=explanation, of=of, point=point, expected_value=value,
                expected_exact=exact, yes_means=yes_means, options=options,
                hints=MappingProxyType(hints),
                reveals=_reveals(ctx, tbl, where, labels, kinds),
                shows=_names(ctx, tbl, "shows", where, SCENE_ELEMENTS,
                             DEFAULT_SHOWS.get(answer, ())),
                steps=_names(ctx, tbl, "steps", where, STEP_KEYS, _default_steps(answer, of)),
                alternatives=tuple(alternatives))


def _default_steps(answer: str, of: str | None) -> tuple[str, ...]:
    if of == "accelerations":
        return (*_OMEGA_STEPS, "acc_matrices", "acc_compatibility")
    return DEFAULT_STEPS.get(answer, ())


def _options(ctx: Ctx, raw: Any, field_name: str) -> tuple[str, ...]:
    if not isinstance(raw, list) or len(raw) < 2:
        raise ctx.error(field_name, f"expected a list of at least 2 option labels, got "
                                    f"{describe(raw)}")
    out = tuple(string(ctx, x, f"{field_name}[{k}]") for k, x in enumerate(raw))
    if len({x.lower() for x in out}) != len(out):
        raise ctx.error(field_name, "duplicate option label")
    return out


def _reveals(ctx: Ctx, tbl: dict, where: str, labels: tuple[str, ...], kinds: tuple[str, ...]
             ) -> Mapping[str, tuple[str, ...]]:
    if "reveals" not in tbl:
        return MappingProxyType({})
    field_name = f"{where}.reveals"
    rtable = table(ctx, tbl["reveals"], field_name)
    out: dict[str, tuple[str, ...]] = {}
    for kind, names in rtable.items():
        at = f"{field_name}.{kind}"
        if kind not in kinds:
            raise ctx.error(at, f"not a data kind of this preset (it gives {', '.join(kinds)})")
        if not isinstance(names, list) or not names:
            raise ctx.error(at, f"expected a list of point labels, got {describe(names)}")
        chosen = tuple(string(ctx, n, f"{at}[{k}]") for k, n in enumerate(names))
        for k, n in enumerate(chosen):
            if n not in labels:
                raise ctx.error(f"{at}[{k}]", f"unknown point {n!r} (labels: "
                                              f"{', '.join(labels)})")
        out[kind] = chosen
    return MappingProxyType(out)


def _names(ctx: Ctx, tbl: dict, key: str, where: str, allowed: tuple[str, ...],
           default: tuple[str, ...]) -> tuple[str, ...]:
    if key not in tbl:
        return default
    raw = tbl[key]
    if not isinstance(raw, list):
        raise ctx.error(f"{where}.{key}", f"expected a list of names, got {describe(raw)}")
    return tuple(choice(ctx, x, allowed, f"{where}.{key}[{k}]") for k, x in enumerate(raw))


def _expected(ctx: Ctx, raw: Any, answer: str, field_name: str, options: tuple[str, ...]
              ) -> tuple[Any, Any, Any]:
    """Validate ``expected`` against ``answer``: (as written, floats, exact or None)."""
    if answer in VERDICT_ANSWERS:
        if not isinstance(raw, bool):
            raise ctx.error(field_name, f"a {answer!r} part expects true or false, got "
                                        f"{describe(raw)}")
        return raw, raw, raw
    if answer in VECTOR_ANSWERS:
        arr, exact, _ = triple(ctx, raw, field_name)
        arr.setflags(write=False)
        return tuple(raw), arr, exact
    if answer in NUMBER_ANSWERS:
        x, exact, _ = number(ctx, raw, field_name)
        return raw, x, exact
    if answer == "choice":
        option = choice(ctx, raw, options, field_name)
        return option, option, option
    if answer == "line_of_action":
        ltable = table(ctx, raw, field_name)
        for key in ltable:
            if key not in ("point", "direction"):
                raise ctx.error(f"{field_name}.{key}", "unknown field (expected point, direction)")
        out_raw, out_val, out_exact = {}, {}, {}
        for key in ("point", "direction"):
            if key not in ltable:
                raise PresetError(f"missing field '{field_name}.{key}'", ctx.file)
            arr, exact, _ = triple(ctx, ltable[key], f"{field_name}.{key}")
            arr.setflags(write=False)
            out_raw[key], out_val[key], out_exact[key] = tuple(ltable[key]), arr, exact
        if not np.linalg.norm(out_val["direction"]) > 0:
            raise ctx.error(f"{field_name}.direction", "must not be the zero vector")
        exact_all = out_exact if all(v is not None for v in out_exact.values()) else None
        return out_raw, out_val, exact_all
    if answer == "min_speed_set":
        if not isinstance(raw, list) or len(raw) not in (1, 2):
            raise ctx.error(field_name, "expected a list of 1 point (the set is a point) or 2 "
                                        f"points (a segment), got {describe(raw)}")
        arr, exact, _ = vectors(ctx, raw, field_name)
        return tuple(tuple(r) for r in raw), arr, exact
    # text
    raise ctx.error(field_name, "a 'text' part has no expected value; put the answer in "
                                "'explanation'")
