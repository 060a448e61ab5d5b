"""The Solve-mode fields of a preset's parts: answer kinds, yes/no polarity, choices, what a
part reveals, scene elements and steps; every bad field named with its file."""

from __future__ import annotations

from pathlib import Path

import pytest

from kinematics.derivation import STEP_KEYS
from scenes.presets import (
    INPUT_KINDS,
    SCENE_ELEMENTS,
    VERDICT_ANSWERS,
    PresetError,
    load_preset,
    load_presets,
)
from tests.test_presets import GOOD, write

PRESETS = load_presets()


def test_every_answer_has_an_input_kind_and_every_part_one_of_them() -> None:
    assert set(INPUT_KINDS.values()) == {"vector", "number", "yes_no", "choice",
                                        "point_or_segment", "line", "text"}
    for p in PRESETS.values():
        for part in p.parts:
            assert part.input_kind == INPUT_KINDS[part.answer]
            assert set(part.shows) <= set(SCENE_ELEMENTS)
            assert set(part.steps) <= set(STEP_KEYS)


def test_exercise_8_1_gives_the_velocity_of_p1_only() -> None:
    p = PRESETS["exercise-8.1"]
    assert p.given["velocities"] == (True, False, False)
    assert p.given["points"] == (True, True, True)
    assert dict(p.asked["velocities"]) == {"P2": "a", "P3": "c"}
    assert p.part("a").reveals == {"velocities": ("P2",)}
    assert p.part("d").shows == ("omega",) and "robust" in p.part("d").steps
    assert p.part("e").shows == ("screw_axis", "min_speed_set")


def test_every_other_preset_gives_all_its_data() -> None:
    for pid, p in PRESETS.items():
        if pid != "exercise-8.1":
            assert all(all(flags) for flags in p.given.values()), pid


def test_the_yes_no_reply_follows_the_question_as_asked() -> None:
    # "Can ω be found from D ω = vect(Ṗ) here?" — D is singular, so: no.
    part = PRESETS["exercise-8.2"].part("b")
    assert part.yes_means == "solvable" and part.expected is True
    assert part.expected_reply is False and part.prompt == "Can D ω = vect(Ṗ) be solved for ω here?"
    # "Is D singular?" — yes.
    assert PRESETS["demo-8.3-collinear"].part("a").expected_reply is True
    # "Check the acceleration data…" (incompatible): the field asks "compatible?" — no.
    part = PRESETS["exercise-8.8"].part("a")
    assert part.expected_reply is False
    assert part.prompt == "Are the accelerations compatible with a rigid motion?"
    assert PRESETS["exercise-8.11"].part("a").prompt == (
        "Are the moments compatible with a single wrench?")
    for p in PRESETS.values():
        for part in p.parts:
            assert (part.expected_reply is None) == (part.answer not in VERDICT_ANSWERS)


def test_the_new_answer_kinds_load() -> None:
    assert PRESETS["exercise-8.2"].part("d").expected_value == 1.0
    assert PRESETS["exercise-8.1"].part("f").input_kind == "number"
    choice = PRESETS["example-8.2.1c"].part("c")
    assert choice.options == ("a", "b", "c") and choice.expected == "c"
    assert set(choice.hints) == {"a", "b"}


def _part(extra: str, answer: str = "compatible", expected: str = "true") -> str:
    return GOOD.replace('answer = "compatible"\nexpected = true',
                        f'answer = "{answer}"\nexpected = {expected}\n{extra}')


@pytest.mark.parametrize(("text", "field", "words"), [
    (_part('yes_means = "maybe"'), "parts[0].yes_means", "expected one of compatible, "
                                                         "incompatible"),
    (_part('yes_means = "compatible"', "omega", '["1", "-1", "1"]'), "parts[0].yes_means",
     "only yes/no parts"),
    (_part("", "choice", '"c"'), "", "missing field 'parts[0].options'"),
    (_part('options = ["a"]', "choice", '"a"'), "parts[0].options", "at least 2"),
    (_part('options = ["a", "b"]', "choice", '"c"'), "parts[0].expected", "expected one of a, b"),
    (_part('options = ["a", "b"]\nhints = { z = "?" }', "choice", '"a"'), "parts[0].hints.z",
     "not an option"),
    (_part('options = ["a", "b"]'), "parts[0].options", "only choice parts"),
    (_part('reveals = { accelerations = ["P1"] }'), "parts[0].reveals.accelerations",
     "not a data kind of this preset"),
    (_part('reveals = { velocities = ["P7"] }'), "parts[0].reveals.velocities[0]",
     "unknown point 'P7'"),
    (_part('reveals = { velocities = [] }'), "parts[0].reveals.velocities",
     "expected a list of point labels"),
    (_part('shows = ["rainbow"]'), "parts[0].shows[0]", "expected one of omega"),
    (_part('steps = ["magic"]'), "parts[0].steps[0]", "expected one of centroid"),
    (_part('alternatives = [{ name = "x", value = true }]'), "parts[0].alternatives",
     "only value parts"),
    (_part('alternatives = [{ name = "ċ", value = ["1", "2"] }]', "omega", '["1", "-1", "1"]'),
     "parts[0].alternatives[0].value", "3 components"),
    (_part('alternatives = [{ value = ["1", "2", "3"] }]', "omega", '["1", "-1", "1"]'), "",
     "missing field 'parts[0].alternatives[0].name'"),
    (_part("", "pitch", '"x"'), "parts[0].expected", "unknown name 'x'"),
])
def test_a_bad_solve_field_is_named_with_its_file(tmp_path: Path, text: str, field: str,
                                                  words: str) -> None:
    with pytest.raises(PresetError) as info:
        load_preset(write(tmp_path, text))
    msg = str(info.value)
    assert msg.startswith("case.toml: "), msg
    assert info.value.field == field, msg
    assert words in msg, msg


def test_a_datum_revealed_twice_is_refused(tmp_path: Path) -> None:
    text = _part('reveals = { velocities = ["P2"] }') + (
        '\n[[parts]]\nlabel = "b"\nquestion = "Again?"\nanswer = "velocity"\npoint = "P2"\n'
        'expected = ["0", "1", "1"]\nreveals = { velocities = ["P2"] }\n')
    with pytest.raises(PresetError, match=r"parts\[1\]\.reveals\.velocities: 'P2' is already "
                                          r"revealed by part 'a'"):
        load_preset(write(tmp_path, text))


def test_a_file_alternative_is_read_as_its_kind(tmp_path: Path) -> None:
    text = _part('alternatives = [{ name = "the velocity of the centroid", value = ["0", '
                 '"2/3", "2/3"] }]', "omega", '["1", "-1", "1"]')
    part = load_preset(write(tmp_path, text)).parts[0]
    (name, value), = part.alternatives
    assert name == "the velocity of the centroid" and value.tolist() == [0, 2 / 3, 2 / 3]
