"""A session's data as plain values (scenes.state): states from presets, immutable edits, the
calls into the kinematics core and the exact forms, without viser.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics.errors import ExpressionError
from scenes.exact_worker import compute_forms
from scenes.presets import load_presets
from scenes.state import (
    ExactForms,
    Frame,
    Results,
    VectorEntry,
    compute,
    dragged_entry,
    exact_key,
    format_vector,
    read_entry,
    state_from_preset,
)

PRESETS = load_presets()


def test_state_from_preset_keeps_the_text_and_the_exact_values() -> None:
    state = state_from_preset(PRESETS["example-8.3.1"])
    p1 = state.vectors["points"][0]
    assert p1.text == "1/2, -sqrt(3)/6, 0"
    assert p1.exact == ("1/2", "-sqrt(3)/6", "0")  # the canonical texts: the exact form's key
    assert np.allclose(p1.values, [0.5, -np.sqrt(3) / 6, 0.0])
    assert state.labels == ["P1", "P2", "P3"] and state.n == 3
    assert set(state.vectors) == {"points", "velocities", "accelerations"}
    assert not state.wrench and state_from_preset(PRESETS["exercise-8.11"]).wrench


def test_with_entry_leaves_the_old_state_alone() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    before = state.array("velocities")
    new = state.with_entry(("velocities", 1), read_entry("0, 0, 1", "v"))
    assert np.array_equal(state.array("velocities"), before)  # a render may still read it
    assert np.array_equal(new.vectors["velocities"][1].values, [0, 0, 1])
    assert new.vectors["velocities"][0].values is not state.vectors["velocities"][0].values


def test_compute_returns_typed_results_or_the_core_s_message() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    results = compute(state, None)
    assert results.analysis is not None and results.wrench is None and results.error is None
    assert np.allclose(results.analysis.omega, [1, -1, 1])  # Example 8.2.1 (c)
    wrench = compute(state_from_preset(PRESETS["exercise-8.11"]), None)
    assert wrench.wrench is not None and wrench.analysis is None
    assert np.allclose(wrench.wrench.force, [0, np.sqrt(3) / 3, np.sqrt(6) / 3])  # Exr 8.11 b
    # Two points: the core refuses them, and says why, in words.
    two = state.copy()
    two.labels = two.labels[:2]
    two.vectors = {k: v[:2] for k, v in two.vectors.items()}
    refused = compute(two, None)
    assert refused.analysis is None and refused.wrench is None
    assert refused.error is not None and "3 points" in refused.error


def test_read_entry_gives_the_floats_and_refuses_bad_text_by_position() -> None:
    entry = read_entry("sqrt(2)/3, 0, −1", "velocities[0]")
    assert np.allclose(entry.values, [np.sqrt(2) / 3, 0, -1], rtol=1e-15)
    assert entry.exact == ("sqrt(2)/3", "0", "-1") and entry.text == "sqrt(2)/3, 0, −1"
    with pytest.raises(ExpressionError) as info:
        read_entry("1, 2sqrt(3), 0", "velocities[0]")
    assert info.value.position == 4 and "implicit multiplication" in info.value.reason


def test_exact_key_needs_every_input_exact_and_names_equal_data_equally() -> None:
    a = state_from_preset(PRESETS["example-8.2.1c"])
    b = state_from_preset(PRESETS["example-8.2.1c"])
    assert exact_key(a) is not None and exact_key(a) == exact_key(b)
    drifted = a.with_entry(("velocities", 0), VectorEntry("1.5, 1, 0", np.array([1.5, 1, 0]),
                                                          None))
    assert exact_key(drifted) is None
    other = a.with_entry(("velocities", 0), read_entry("1, 1, 1", "v"))
    assert exact_key(other) not in (None, exact_key(a))
    # Spacing, brackets and the minus sign do not change the key.
    spelled = a.with_entry(("velocities", 2), read_entry("[ −1 ,0, 1 ]", "v"))
    assert a.vectors["velocities"][2].text == "-1, 0, 1" and exact_key(spelled) == exact_key(a)


def test_the_worker_function_gives_the_book_s_exact_answers_as_text() -> None:
    key = exact_key(state_from_preset(PRESETS["example-8.3.1"]))
    assert key is not None
    forms = compute_forms(key)
    assert isinstance(forms, ExactForms) and forms.key == key and not forms.timed_out
    # Example 8.3.1: ω = ½(−1, √2, 0), ω̇ = (0, 0, 1).
    assert forms.omega is not None and forms.omega.text == "½(−1, √2, 0)"
    assert forms.omega.decimals == pytest.approx((-0.5, np.sqrt(2) / 2, 0), abs=1e-15)
    assert forms.omega.mathml.startswith("<mrow>") and "<msqrt><mn>2</mn></msqrt>" in \
        forms.omega.mathml
    assert forms.omega_dot is not None and forms.omega_dot.text == "(0, 0, 1)"
    assert forms.screw is not None and set(forms.screw) >= {"point", "direction", "pitch"}
    pitch = forms.screw["pitch"]
    assert pitch is not None and pitch.text == "0" and pitch.decimals == (0.0,)  # a rotation
    wrench_key = exact_key(state_from_preset(PRESETS["exercise-8.11"]))
    assert wrench_key is not None and wrench_key[0] == "wrench"
    wrench = compute_forms(wrench_key)
    assert wrench.wrench is not None and wrench.omega is None
    force = wrench.wrench["force"]  # Exercise 8.11 (b): f = (0, √3/3, √6/3)
    assert force is not None and force.text == "⅓(0, √3, √6)"
    assert force.decimals == pytest.approx((0, np.sqrt(3) / 3, np.sqrt(6) / 3), abs=1e-15)


def test_a_frame_never_shows_the_exact_forms_of_other_data() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    key = exact_key(state)
    assert key is not None
    forms = compute_forms(key)
    assert Frame(compute(state, None), forms).exact is forms
    edited = state.with_entry(("velocities", 1), read_entry("0, 0, 1", "v"))
    assert Frame(compute(edited, None), forms).exact is None  # the previous edit's ω: dropped


def test_frame_is_plain_data_of_one_render() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    results = compute(state, None)
    frame = Frame(results)
    assert frame.state is state and frame.exact is None and not frame.exact_pending
    assert dict(frame.errors) == {} and frame.dragging is None
    assert isinstance(frame.results, Results)


def test_a_dragged_point_s_text_reads_back_with_its_round_off_as_zero() -> None:
    """A point dragged along y showed z = −1.39×10⁻⁴⁷ in its field, which the field itself
    refused when the student then edited y (found by a reviewer): the text is now what the
    parser reads, and the round-off is 0."""
    text = format_vector(np.array([0.0, 1.27, -1.39e-47]))
    assert text == "0, 1.27, 0"
    assert np.array_equal(read_entry(text, "p2").values, [0.0, 1.27, 0.0])
    big = format_vector(np.array([12345.678, -0.000015, 2.0e-30]))
    assert big == "1.235e4, -1.5e-5, 0"
    assert np.allclose(read_entry(big, "p2").values, [12350.0, -1.5e-5, 0.0])


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(min_value=-1e30, max_value=1e30, allow_nan=False,
                          allow_subnormal=True), min_size=3, max_size=3))
def test_every_dragged_vector_s_text_reads_back_to_its_four_digits(values: list[float]) -> None:
    v = np.array(values)
    back = read_entry(format_vector(v), "ṗ1").values
    big = float(np.max(np.abs(v)))
    for x, y in zip(v, back, strict=True):
        if abs(x) <= 1e-12 * big:
            assert y == 0.0
        else:
            assert abs(y - x) <= 5e-4 * abs(x), (x, y)


def test_a_drag_keeps_the_text_of_the_components_it_left_alone() -> None:
    typed = read_entry("-1/2, sqrt(3)/2, 0", "p3")
    moved = typed.values + np.array([0.0, 0.0, 0.0969])
    once = dragged_entry(typed, moved)
    assert once.text == "-1/2, sqrt(3)/2, 0.0969" and once.exact is None
    assert np.array_equal(once.values, moved)
    twice = dragged_entry(once, moved + np.array([0.25, 0.0, 0.0]))
    assert twice.text == "-0.25, sqrt(3)/2, 0.0969"  # still exact where it was
    # The student puts z back: x and y are read back as the very floats they were.
    back = read_entry("-0.25, sqrt(3)/2, 0", "p3")
    assert np.array_equal(back.values[:2], twice.values[:2])
