"""analyze(): degenerate data, bad input, warnings and the JSON form."""

from __future__ import annotations

import json

import numpy as np
import pytest

from kinematics import (
    CollinearPointsError,
    FormulationSingularError,
    InputError,
    analyze,
    omega_robust,
    omega_trace,
    screw_axis,
)
from kinematics.report import analysis_to_json
from kinematics.results import NoteCode
from tests.test_book_answers import CUBE_P, CUBE_V, EX82_P, EX82_V, PLATE_A, PLATE_P, PLATE_V


def test_pure_translation_has_omega_zero_and_no_screw_axis() -> None:
    a = analyze(CUBE_P, np.tile([1.0, 2.0, 3.0], (3, 1)))
    assert a.omega_zero and np.array_equal(a.omega, np.zeros(3))
    assert a.screw_axis is None and a.velocity.compatible
    assert a.note(NoteCode.TRANSLATION) is not None
    data = analysis_to_json(a)
    assert data["screw_axis"] is None and data["omega"] == [0.0, 0.0, 0.0]


def test_body_at_rest_is_said_to_be_at_rest() -> None:
    a = analyze(CUBE_P, np.zeros((3, 3)))
    assert a.omega_zero and a.screw_axis is None
    assert a.note(NoteCode.AT_REST) is not None


def test_translation_with_round_off_noise_is_still_a_translation() -> None:
    v = np.tile([1.0, 2.0, 3.0], (3, 1)) + 1e-14 * np.random.default_rng(0).normal(size=(3, 3))
    a = analyze(CUBE_P, v)
    assert a.velocity.compatible and a.omega_zero


def test_collinear_points_are_data_not_errors() -> None:
    p = np.array([[0, 0, 0], [1, 1, 1], [3, 3, 3]], dtype=float)
    a = analyze(p, np.array([[0, 1, -1], [0, 1, -1], [0, 1, -1]], dtype=float))
    assert a.collinear and a.omega is None and a.screw_axis is None
    assert a.trace_form.singular and "collinear" in a.trace_form.reason
    assert a.note(NoteCode.COLLINEAR) is not None
    with pytest.raises(CollinearPointsError, match="collinear"):
        omega_robust(p, np.zeros((3, 3)))
    with pytest.raises(FormulationSingularError, match="collinear"):
        omega_trace(p, np.zeros((3, 3)))


def test_coincident_points_say_they_coincide() -> None:
    a = analyze(np.ones((3, 3)), np.zeros((3, 3)))
    assert a.collinear and a.note(NoteCode.COINCIDENT) is not None


def test_exercise_8_2_trace_form_raises_a_specific_error() -> None:
    with pytest.raises(FormulationSingularError, match="not collinear"):
        omega_trace(EX82_P, EX82_V)


def test_tr_P_zero_is_named_as_the_reason() -> None:
    c, s = 2 / np.sqrt(13), -3 / np.sqrt(13)
    Q = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    a = analyze(CUBE_P @ Q.T, CUBE_V @ Q.T)
    assert a.trace_form.singular and "tr P = 0" in a.trace_form.reason
    np.testing.assert_allclose(a.omega, Q @ [1, -1, 1], atol=1e-12)


@pytest.mark.parametrize(
    ("points", "velocities", "where", "match"),
    [
        ([[0, 0, 0], [1, 0, 0]], [[0, 0, 0], [0, 0, 0]], "points", "at least 3 points"),
        ([[0, 0], [1, 0], [0, 1]], [[0, 0], [0, 0], [0, 0]], "points", "shape"),
        (CUBE_P, CUBE_V[:2], "velocities", "expected 3 velocities"),
        (CUBE_P, [[0, 0, 0], [0, 0, float("nan")], [0, 0, 0]], "velocities[1][2]", "finite"),
        (CUBE_P, [[0, 0, 0], [0, 0, 0], [float("inf"), 0, 0]], "velocities[2][0]", "finite"),
        ("abc", CUBE_V, "points", "expected"),
    ],
)
def test_bad_input_is_named(points, velocities, where, match) -> None:
    with pytest.raises(InputError, match=match) as info:
        analyze(points, velocities)
    assert info.value.where == where


def test_bad_tolerance_is_refused() -> None:
    with pytest.raises(InputError, match="tolerance"):
        analyze(CUBE_P, CUBE_V, tol=0.0)
    with pytest.raises(InputError, match="tolerance"):
        analyze(CUBE_P, CUBE_V, tol=float("nan"))


def test_mismatched_accelerations_are_named() -> None:
    with pytest.raises(InputError, match="accelerations") as info:
        analyze(CUBE_P, CUBE_V, np.zeros((4, 3)))
    assert info.value.where == "accelerations"


def test_example_8_2_1a_style_message_names_the_projections() -> None:
    v = CUBE_V.copy()
    v[1] = [1, 0, 1]  # along P1P2 (the Y axis): ṗ1 has 1, ṗ2 has 0
    a = analyze(CUBE_P, v)
    assert not a.velocity.compatible
    assert "ṗ1 and ṗ2 have different components along P1P2: 1.000 vs 0.000" in a.velocity.messages


def test_labels_appear_in_messages() -> None:
    v = CUBE_V.copy()
    v[1] = [1, 0, 1]
    a = analyze(CUBE_P, v, labels=["A", "B", "C"])
    assert any("along AB" in m for m in a.velocity.messages)


def test_json_has_the_documented_keys_and_is_serialisable() -> None:
    data = analysis_to_json(analyze(PLATE_P, PLATE_V, PLATE_A))
    for key in ("n_points", "collinear", "omega", "velocity", "trace_formulation",
                "screw_axis", "omega_dot", "acceleration", "warnings"):
        assert key in data
    assert set(data["velocity"]) >= {"compatible", "residual", "mismatched_pairs"}
    assert set(data["trace_formulation"]) >= {"singular", "omega"}
    assert set(data["screw_axis"]) >= {"direction", "point", "pitch", "min_speed"}
    assert set(data["acceleration"]) >= {"compatible", "residual"}
    json.dumps(data, allow_nan=False)


def test_json_trace_formulation_is_null_for_four_points() -> None:
    p = np.vstack([CUBE_P, [[1.0, 0, 0]]])
    w = np.array([1.0, -1, 1])
    v = np.cross(w, p - p[0]) + CUBE_V[0]
    data = analysis_to_json(analyze(p, v))
    assert data["trace_formulation"] is None and data["velocity"]["compatible"]
    np.testing.assert_allclose(data["omega"], w, atol=1e-12)


def test_screw_axis_velocity_is_pitch_times_omega_and_points_on_it_move_slowest() -> None:
    w = np.array([0.3, -1.0, 2.0])
    a_point, a_vel = np.array([1.0, 2.0, 3.0]), np.array([0.5, 0.1, -0.7])
    s = screw_axis(w, a_point, a_vel)
    np.testing.assert_allclose(s.axis_velocity, s.pitch * w)
    assert s.pitch == pytest.approx(w @ a_vel / (w @ w))
    on_axis = s.point + 2.5 * s.direction
    speed_on = np.linalg.norm(a_vel + np.cross(w, on_axis - a_point))
    assert speed_on == pytest.approx(s.min_speed)
    off = on_axis + 0.1 * np.cross(s.direction, [1.0, 0, 0])
    assert np.linalg.norm(a_vel + np.cross(w, off - a_point)) > speed_on
    assert s.point @ w == pytest.approx(0.0, abs=1e-12)


def test_screw_axis_refuses_zero_omega() -> None:
    with pytest.raises(InputError, match="no screw axis"):
        screw_axis(np.zeros(3), np.zeros(3), np.ones(3))


def test_incompatible_accelerations_name_the_required_difference() -> None:
    a = analyze(CUBE_P, CUBE_V, np.zeros((3, 3)))
    assert not a.acceleration.compatible
    assert any("rigidity needs a difference" in m for m in a.acceleration.messages)


def test_a_pure_expansion_is_incompatible_and_not_called_a_translation() -> None:
    p = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [-1, -1, -1]])
    a = analyze(p, 0.5 * p)  # every point moves away from the origin: not rigid
    assert not a.velocity.compatible and a.omega_zero and a.screw_axis is None
    assert a.note(NoteCode.TRANSLATION) is None
    assert a.note(NoteCode.FIT_TRANSLATION) is not None
