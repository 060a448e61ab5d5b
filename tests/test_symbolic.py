"""Exact ω, ω̇ and screw axis (kinematics.symbolic) against the book's worked examples."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from kinematics.display import vector_text
from kinematics.errors import InputError
from kinematics.expressions import parse_vectors
from kinematics.radicals import radical_form
from kinematics.symbolic import exact_omega, exact_omega_dot, exact_screw

R = sympy.Rational
S2, S3, S6 = sympy.sqrt(2), sympy.sqrt(3), sympy.sqrt(6)


def assert_exactly(result: sympy.Matrix | None, expected: list) -> None:
    assert result is not None
    assert result.shape == (3, 1)
    for got, want in zip(result, expected, strict=True):
        assert sympy.simplify(got - want) == 0, (got, want)


# Example 8.3.1: the equilateral plate of Fig. 8.2 (centroid at the origin).
PLATE_POINTS = [[R(1, 2), -S3 / 6, 0], [0, S3 / 3, 0], [R(-1, 2), -S3 / 6, 0]]
PLATE_VELOCITIES = [[0, 0, (4 - S2) / 4], [0, 0, (4 - S3) / 4], [0, 0, (4 + S2) / 4]]
PLATE_ACCELERATIONS = [
    [R(1, 24) * (-6 + 4 * S3), R(1, 24) * (12 - 3 * S2), 0],
    [-R(1, 24) * (8 * S3 + 3 * S6), -R(1, 24) * 3 * S3, 0],
    [R(1, 24) * (6 + 4 * S3), R(1, 24) * (-12 + 3 * S2), 0],
]
PLATE_OMEGA = [R(-1, 2), S2 / 2, 0]


def test_plate_angular_velocity_is_exactly_the_books_example_8_3_1() -> None:
    assert_exactly(exact_omega(PLATE_POINTS, PLATE_VELOCITIES), PLATE_OMEGA)


def test_plate_screw_axis_point_nearest_origin_is_exact() -> None:
    screw = exact_screw(PLATE_POINTS, PLATE_VELOCITIES)
    assert screw is not None
    assert_exactly(screw["point"], [(12 - S3) / 18 * S2, (12 - S3) / 18, 0])


def test_plate_screw_axis_direction_is_omega_over_its_norm() -> None:
    screw = exact_screw(PLATE_POINTS, PLATE_VELOCITIES, exact_omega(PLATE_POINTS,
                                                                     PLATE_VELOCITIES))
    assert screw is not None
    assert_exactly(screw["direction"], [-S3 / 3, S3 / 3 * S2, 0])


def test_plate_motion_is_a_pure_rotation_zero_pitch() -> None:
    screw = exact_screw(PLATE_POINTS, PLATE_VELOCITIES)
    assert screw is not None
    assert screw["pitch"] == 0
    assert_exactly(screw["axis_velocity"], [0, 0, 0])


def test_screw_axis_point_is_perpendicular_to_the_axis() -> None:
    screw = exact_screw(PLATE_POINTS, PLATE_VELOCITIES)
    assert screw is not None
    assert sympy.simplify(screw["point"].dot(screw["direction"])) == 0


def test_plate_angular_acceleration_is_exactly_the_books_example_8_3_2() -> None:
    omega = exact_omega(PLATE_POINTS, PLATE_VELOCITIES)
    assert_exactly(exact_omega_dot(PLATE_POINTS, PLATE_VELOCITIES, PLATE_ACCELERATIONS,
                                   omega), [0, 0, 1])


def test_angular_acceleration_computes_omega_when_not_given() -> None:
    assert_exactly(exact_omega_dot(PLATE_POINTS, PLATE_VELOCITIES, PLATE_ACCELERATIONS),
                   [0, 0, 1])


def test_plate_results_display_as_in_the_book() -> None:
    screw = exact_screw(PLATE_POINTS, PLATE_VELOCITIES)
    assert screw is not None
    assert vector_text(exact_omega(PLATE_POINTS, PLATE_VELOCITIES)) == "½(−1, √2, 0)"
    assert vector_text(screw["point"]) == "(12 − √3)/18·(√2, 1, 0)"
    assert vector_text(screw["direction"]) == "√3/3·(−1, √2, 0)"


def test_plate_from_typed_strings_gives_the_same_exact_omega() -> None:
    _, points = parse_vectors([["1/2", "-sqrt(3)/6", 0], [0, "sqrt(3)/3", 0],
                               ["-1/2", "-sqrt(3)/6", 0]], "points")
    _, velocities = parse_vectors([[0, 0, "(4-sqrt(2))/4"], [0, 0, "(4-sqrt(3))/4"],
                                   [0, 0, "(4+sqrt(2))/4"]], "velocities")
    assert_exactly(exact_omega(points, velocities), PLATE_OMEGA)


# Example 8.2.1(c): the unit cube of Fig. 8.1c.
CUBE_POINTS = [[0, 0, 0], [0, 1, 0], [0, 1, 1]]
CUBE_VELOCITIES = [[1, 1, 0], [0, 1, 1], [-1, 0, 1]]


def test_cube_angular_velocity_is_exactly_example_8_2_1c() -> None:
    assert_exactly(exact_omega(CUBE_POINTS, CUBE_VELOCITIES), [1, -1, 1])


def _float_rows(rows: list) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in rows])


def _numpy_omega_and_omega_dot(points: list, velocities: list, accelerations: list
                               ) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (8.20) and (8.33) in floats, written independently of kinematics.symbolic."""
    def centered(rows: list) -> np.ndarray:
        a = _float_rows(rows)
        return (a - a.mean(axis=0)).T

    def vect(a: np.ndarray) -> np.ndarray:
        return 0.5 * np.array([a[2, 1] - a[1, 2], a[0, 2] - a[2, 0], a[1, 0] - a[0, 1]])

    p, p_dot, p_ddot = centered(points), centered(velocities), centered(accelerations)
    r = p @ p.T
    j = np.trace(r) * np.eye(3) - r
    w = 2 * np.linalg.solve(j, vect(p_dot @ p.T))
    big = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    w_dot = 2 * np.linalg.solve(j, vect(p_ddot @ p.T - big @ big @ r))
    return w, w_dot


def test_cube_with_zero_accelerations_exercise_8_8_matches_the_float_formula() -> None:
    zero = [[0, 0, 0]] * 3
    omega_dot = exact_omega_dot(CUBE_POINTS, CUBE_VELOCITIES, zero)
    assert omega_dot is not None
    assert all(x.is_Rational for x in omega_dot)
    _, expected = _numpy_omega_and_omega_dot(CUBE_POINTS, CUBE_VELOCITIES, zero)
    np.testing.assert_allclose([float(x) for x in omega_dot], expected, atol=1e-14)


def test_exact_results_agree_with_the_float_formulas_on_the_plate() -> None:
    w, w_dot = _numpy_omega_and_omega_dot(PLATE_POINTS, PLATE_VELOCITIES,
                                          PLATE_ACCELERATIONS)
    exact_w = exact_omega(PLATE_POINTS, PLATE_VELOCITIES)
    exact_w_dot = exact_omega_dot(PLATE_POINTS, PLATE_VELOCITIES, PLATE_ACCELERATIONS)
    assert exact_w is not None and exact_w_dot is not None
    np.testing.assert_allclose([float(x) for x in exact_w], w, atol=1e-14)
    np.testing.assert_allclose([float(x) for x in exact_w_dot], w_dot, atol=1e-14)


def test_rigid_motion_with_a_given_screw_recovers_it_exactly() -> None:
    # velocities of a screw motion about the axis through a = (1, 0, 0) along ω = (0, 0, 2)
    # with pitch 3: v(p) = 3ω + ω × (p − a)
    omega = sympy.Matrix([0, 0, 2])
    a = sympy.Matrix([1, 0, 0])
    points = [[0, 0, 0], [1, 1, 0], [0, 2, 1], [3, 1, 2]]
    velocities = [list(3 * omega + omega.cross(sympy.Matrix(p) - a)) for p in points]
    assert_exactly(exact_omega(points, velocities), [0, 0, 2])
    screw = exact_screw(points, velocities)
    assert screw is not None
    assert screw["pitch"] == 3
    assert_exactly(screw["point"], [1, 0, 0])
    assert_exactly(screw["direction"], [0, 0, 1])
    assert_exactly(screw["axis_velocity"], [0, 0, 6])


def test_collinear_points_have_no_exact_omega() -> None:
    points = [[0, 0, 0], [S2, S2, 0], [2 * S2, 2 * S2, 0]]
    velocities = [[0, 0, 1], [0, 0, 2], [0, 0, 3]]
    assert exact_omega(points, velocities) is None
    assert exact_omega_dot(points, velocities, [[0, 0, 0]] * 3) is None
    assert exact_screw(points, velocities) is None


def test_coincident_points_have_no_exact_omega() -> None:
    assert exact_omega([[1, 2, 3]] * 3, [[0, 0, 0]] * 3) is None


def test_translation_has_no_screw_axis() -> None:
    assert_exactly(exact_omega(CUBE_POINTS, [[1, 2, 3]] * 3), [0, 0, 0])
    assert exact_screw(CUBE_POINTS, [[1, 2, 3]] * 3) is None


def test_inexact_input_has_no_exact_result() -> None:
    velocities = [[1.0, 1, 0], [0, 1, 1], [-1, 0, 1]]
    assert exact_omega(CUBE_POINTS, velocities) is None
    assert exact_screw(CUBE_POINTS, velocities) is None


def test_huge_input_is_not_attempted() -> None:
    huge = (1 + S2 + S3 + sympy.sqrt(5) + sympy.sqrt(7)) ** 64
    assert exact_omega([[huge, 0, 0], [0, 1, 0], [0, 0, 1]], CUBE_VELOCITIES) is None


def test_inputs_may_be_tuples_as_stored_by_presets() -> None:
    points = tuple(tuple(p) for p in CUBE_POINTS)
    velocities = tuple(tuple(v) for v in CUBE_VELOCITIES)
    assert_exactly(exact_omega(points, velocities), [1, -1, 1])


@pytest.mark.parametrize("points, velocities, where", [
    ([[0, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 0, 0]], "points"),
    (CUBE_POINTS, [[1, 1, 0], [0, 1, 1]], "velocities"),
    (CUBE_POINTS, [[1, 1, 0], [0, 1], [-1, 0, 1]], "velocities[1]"),
])
def test_malformed_shapes_raise_input_error(points: list, velocities: list,
                                            where: str) -> None:
    with pytest.raises(InputError) as info:
        exact_omega(points, velocities)
    assert info.value.where == where


_SURDS = st.sampled_from([sympy.Integer(1), S2, S3, sympy.sqrt(5)])
_ENTRY = st.builds(lambda k, d, r: R(k, d) * r, st.integers(-5, 5), st.integers(1, 4), _SURDS)
_VECTOR = st.lists(_ENTRY, min_size=3, max_size=3).map(sympy.Matrix)


@settings(max_examples=12, deadline=None)
@given(omega=_VECTOR, axis_point=_VECTOR, pitch=st.integers(-2, 2).map(R),
       points=st.lists(st.lists(_ENTRY, min_size=3, max_size=3), min_size=3, max_size=4))
def test_a_rigid_screw_motion_with_radicals_is_recovered_exactly(
        omega: sympy.Matrix, axis_point: sympy.Matrix, pitch: sympy.Rational,
        points: list) -> None:
    # v(p) = h ω + ω × (p − a): a screw motion of pitch h about the axis through a along ω
    p = sympy.Matrix(points)
    centered = p - sympy.ones(p.rows, 1) * (sympy.ones(1, p.rows) * p) / p.rows
    assume(omega != sympy.zeros(3, 1) and (centered.T * centered).rank() >= 2)
    velocities = [list(pitch * omega + omega.cross(sympy.Matrix(row) - axis_point))
                  for row in points]
    # The property is the algebra's, not the clock's: no wall-clock budget (on a loaded
    # machine the default 2 s ran out and gave None; the budget has tests of its own).
    w = exact_omega(points, velocities, time_budget=math.inf)
    assert w is not None
    assert all(radical_form(x - y) == 0 for x, y in zip(w, omega, strict=True))
    screw = exact_screw(points, velocities, w, time_budget=math.inf)
    assert screw is not None
    assert radical_form(screw["pitch"] - pitch) == 0
    # the point lies on the axis (a − p₀ ∥ ω) and is perpendicular to it
    offset = screw["point"] - axis_point
    assert all(radical_form(x) == 0 for x in offset.cross(omega))
    assert radical_form(screw["point"].dot(omega)) == 0


def test_exact_wrench_of_exercise_8_11_is_the_unit_force_from_P1_to_P4() -> None:
    from kinematics.symbolic import exact_wrench

    s2, s3, s6 = sympy.sqrt(2), sympy.sqrt(3), sympy.sqrt(6)
    points = [[0, 0, 0], [sympy.Rational(1, 2), s3 / 2, 0], [-sympy.Rational(1, 2), s3 / 2, 0]]
    moments = [[-s2 / 4, 0, 0], [3 * s2 / 12, -2 * s6 / 12, 2 * s3 / 12],
               [3 * s2 / 12, 2 * s6 / 12, -2 * s3 / 12]]
    w = exact_wrench(points, moments)
    assert all(sympy.simplify(a - b) == 0 for a, b in zip(w["force"], [0, s3 / 3, s6 / 3]))
    assert all(sympy.simplify(x) == 0 for x in w["min_moment"])
    assert all(sympy.simplify(a - b) == 0 for a, b in zip(w["line_point"], [0, s3 / 6, -s6 / 12]))


def test_exact_screw_gives_the_minimum_speed() -> None:
    from kinematics.symbolic import exact_screw

    points = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    # ω = (0, 0, 1) and a translation (0, 0, 2) along it: pitch 2, minimum speed 2
    velocities = [[0, 0, 2], [0, 1, 2], [-1, 0, 2]]
    s = exact_screw(points, velocities)
    assert s["pitch"] == 2 and s["min_speed"] == 2
