"""A session's data as plain values (scenes.state): states from presets, immutable edits, the
calls into the kinematics core and the exact forms, without viser.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from kinematics.expressions import parse_vector_text
from scenes.presets import load_presets
from scenes.state import (
    ExactForms,
    Frame,
    Results,
    VectorEntry,
    compute,
    compute_exact,
    exact_key,
    state_from_preset,
)

PRESETS = load_presets()


def test_state_from_preset_keeps_the_text_and_the_exact_values() -> None:
    state = state_from_preset(PRESETS["example-8.3.1"])
    p1 = state.vectors["points"][0]
    assert p1.text == "1/2, -sqrt(3)/6, 0"
    assert p1.exact is not None and sp.simplify(p1.exact[1] + sp.sqrt(3) / 6) == 0
    assert np.allclose(p1.values, [0.5, -np.sqrt(3) / 6, 0.0])
    assert state.labels == ["P1", "P2", "P3"] and state.n == 3
    assert set(state.vectors) == {"points", "velocities", "accelerations"}
    assert not state.wrench and state_from_preset(PRESETS["exercise-8.11"]).wrench


def test_with_entry_leaves_the_old_state_alone() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    before = state.array("velocities")
    values, exact = parse_vector_text("0, 0, 1", "v")
    new = state.with_entry(("velocities", 1), VectorEntry("0, 0, 1", values, exact))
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


def test_exact_key_needs_every_input_exact_and_names_equal_data_equally() -> None:
    a = state_from_preset(PRESETS["example-8.2.1c"])
    b = state_from_preset(PRESETS["example-8.2.1c"])
    assert exact_key(a) is not None and exact_key(a) == exact_key(b)
    drifted = a.with_entry(("velocities", 0), VectorEntry("1.5, 1, 0", np.array([1.5, 1, 0]),
                                                          None))
    assert exact_key(drifted) is None and compute_exact(drifted) is None
    other = a.with_entry(("velocities", 0),
                         VectorEntry("1, 1, 1", *parse_vector_text("1, 1, 1", "v")))
    assert exact_key(other) not in (None, exact_key(a))


def test_compute_exact_gives_the_book_s_exact_answers() -> None:
    forms = compute_exact(state_from_preset(PRESETS["example-8.3.1"]))
    assert isinstance(forms, ExactForms) and forms.omega is not None
    # Example 8.3.1: ω = ½(−1, √2, 0), ω̇ = (0, 0, 1).
    assert [sp.simplify(x - y) for x, y in zip(forms.omega, (-sp.Rational(1, 2),
                                                             sp.sqrt(2) / 2, 0))] == [0, 0, 0]
    assert forms.omega_dot is not None and list(forms.omega_dot) == [0, 0, 1]
    assert forms.screw is not None and set(forms.screw) >= {"point", "direction", "pitch"}
    wrench = compute_exact(state_from_preset(PRESETS["exercise-8.11"]))
    assert wrench is not None and wrench.wrench is not None and wrench.omega is None
    force = wrench.wrench["force"]
    assert [sp.simplify(x - y) for x, y in zip(force, (0, sp.sqrt(3) / 3, sp.sqrt(6) / 3))] \
        == [0, 0, 0]


def test_frame_is_plain_data_of_one_render() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    results = compute(state, None)
    frame = Frame(results)
    assert frame.state is state and frame.exact is None and not frame.exact_pending
    assert dict(frame.errors) == {} and frame.dragging is None
    assert isinstance(frame.results, Results)
