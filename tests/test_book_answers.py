"""Every number the chapter prints for its examples, to 1e-12."""

from __future__ import annotations

import numpy as np

from kinematics import analyze, omega_dot_robust, omega_dot_trace, omega_robust, omega_trace
from kinematics.acceleration import W_matrix
from kinematics.matrices import D_matrix, J_matrix, P_matrix, R_matrix, cross_product_matrix, vect

S2, S3, S6 = np.sqrt(2), np.sqrt(3), np.sqrt(6)
TOL = 1e-12

CUBE_P = np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1]], dtype=float)
CUBE_V = np.array([[1, 1, 0], [0, 1, 1], [-1, 0, 1]], dtype=float)

PLATE_P = np.array([[0.5, -S3 / 6, 0], [0, S3 / 3, 0], [-0.5, -S3 / 6, 0]])
PLATE_V = np.array([[0, 0, (4 - S2) / 4], [0, 0, (4 - S3) / 4], [0, 0, (4 + S2) / 4]])
PLATE_A = np.array([
    [-6 + 4 * S3, 12 - 3 * S2, 0],
    [-(8 * S3 + 3 * S6), -3 * S3, 0],
    [6 + 4 * S3, -12 + 3 * S2, 0],
]) / 24

EX82_P = np.array([[1, 1, 1], [1, -1, 1], [-1, 1, -1]], dtype=float)
EX82_V = np.array([[1, 1, 1], [3, 1, -1], [-1, 1, 3]], dtype=float)


def close(a: object, b: object) -> None:
    np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float),
                               rtol=0, atol=TOL)


class TestExample821c:
    def test_centroid_and_P_matrices_match_the_book(self) -> None:
        close(CUBE_P.mean(axis=0), np.array([0, 2, 1]) / 3)
        close(CUBE_V.mean(axis=0), np.array([0, 2, 2]) / 3)
        close(P_matrix(CUBE_P), np.array([[0, 0, 0], [-2, 1, 1], [-1, -1, 2]]) / 3)
        close(P_matrix(CUBE_V), np.array([[3, 0, -3], [1, 1, -2], [-2, 1, 1]]) / 3)

    def test_PtPdot_is_the_books_skew_matrix(self) -> None:
        P, Pd = P_matrix(CUBE_P), P_matrix(CUBE_V)
        close(P.T @ Pd, np.array([[0, -1, 1], [1, 0, -1], [-1, 1, 0]]) / 3)

    def test_D_and_vect_Pdot_match_the_book(self) -> None:
        close(D_matrix(P_matrix(CUBE_P)), np.array([[3, 0, 0], [2, 2, -1], [1, 1, 1]]) / 6)
        close(vect(P_matrix(CUBE_V)), np.array([3, -1, 1]) / 6)

    def test_trace_form_gives_omega_1_minus1_1(self) -> None:
        close(omega_trace(CUBE_P, CUBE_V), [1, -1, 1])

    def test_omega_lies_in_null_space_of_Pdot_transpose(self) -> None:
        close(P_matrix(CUBE_V).T @ np.array([1, -1, 1]), np.zeros(3))

    def test_analyze_reports_compatible_with_both_forms_agreeing(self) -> None:
        a = analyze(CUBE_P, CUBE_V)
        assert a.velocity.compatible and not a.omega_is_fit
        close(a.omega, [1, -1, 1])
        close(a.trace_form.omega, [1, -1, 1])
        assert a.velocity.mismatched_pairs == ()


class TestExample822:
    def test_R_J_and_J_inverse_match_the_book(self) -> None:
        R = R_matrix(P_matrix(CUBE_P))
        close(R, np.array([[0, 0, 0], [0, 2, 1], [0, 1, 2]]) / 3)
        J = J_matrix(R)
        # Slip in the text: the matrix it prints as J, (1/6)[4 0 0; 0 2 −1; 0 −1 2], is ½J
        # (tr R = 4/3, so J = (1/3)[4 0 0; 0 2 −1; 0 −1 2]); its "J⁻¹" is (½J)⁻¹, so ω is right.
        close(J, np.array([[4, 0, 0], [0, 2, -1], [0, -1, 2]]) / 3)
        close(0.5 * J, np.array([[4, 0, 0], [0, 2, -1], [0, -1, 2]]) / 6)
        close(np.linalg.inv(0.5 * J), np.array([[3, 0, 0], [0, 8, 4], [0, 4, 8]]) / 2)

    def test_vect_PdotPt_and_robust_omega_match_the_book(self) -> None:
        P, Pd = P_matrix(CUBE_P), P_matrix(CUBE_V)
        close(Pd @ P.T, np.array([[0, -3, -3], [0, -1, -2], [0, 2, 1]]) / 3)
        close(vect(Pd @ P.T), np.array([4, -3, 3]) / 6)
        close(omega_robust(CUBE_P, CUBE_V), [1, -1, 1])


class TestExample831:
    def test_P_and_Pdot_match_the_book(self) -> None:
        close(PLATE_P.mean(axis=0), np.zeros(3))
        close(P_matrix(PLATE_P), np.array([[3, 0, -3], [-S3, 2 * S3, -S3], [0, 0, 0]]) / 6)
        close(PLATE_V.mean(axis=0), [0, 0, (12 - S3) / 12])
        close(P_matrix(PLATE_V),
              np.array([[0, 0, 0], [0, 0, 0], [S3 - 3 * S2, -2 * S3, S3 + 3 * S2]]) / 12)
        close(P_matrix(PLATE_P).T @ P_matrix(PLATE_V), np.zeros((3, 3)))

    def test_D_vect_and_omega_match_the_book(self) -> None:
        D = D_matrix(P_matrix(PLATE_P))
        close(D, np.array([[2 * S3, 0, 3], [S3, 3, S3], [0, 0, 3 + 2 * S3]]) / 12)
        close(vect(P_matrix(PLATE_V)), np.array([-2 * S3, -S3 + 3 * S2, 0]) / 24)
        close(omega_trace(PLATE_P, PLATE_V), np.array([-1, S2, 0]) / 2)
        close(omega_robust(PLATE_P, PLATE_V), np.array([-1, S2, 0]) / 2)

    def test_screw_axis_point_and_direction_match_the_book(self) -> None:
        a = analyze(PLATE_P, PLATE_V, PLATE_A)
        w = np.array([-1, S2, 0]) / 2
        close(w @ w, 0.75)
        close(cross_product_matrix(w) @ a.centroid_velocity, (12 - S3) / 24 * np.array([S2, 1, 0]))
        close(a.screw_axis.point, (12 - S3) / 18 * np.array([S2, 1, 0]))
        close(a.screw_axis.direction, S3 / 3 * np.array([-1, S2, 0]))
        close(a.screw_axis.point @ a.screw_axis.direction, 0.0)

    def test_accelerations_are_compatible_as_the_book_shows(self) -> None:
        P, Pd, Pdd = P_matrix(PLATE_P), P_matrix(PLATE_V), P_matrix(PLATE_A)
        close(PLATE_A.mean(axis=0), [-S6 / 24, -S3 / 24, 0])
        close(Pdd, np.array([
            [-6 + 4 * S3 + S6, -8 * S3 - 2 * S6, 6 + 4 * S3 + S6],
            [12 - 3 * S2 + S3, -2 * S3, -12 + 3 * S2 + S3],
            [0, 0, 0]]) / 24)
        close(P.T @ Pdd, np.array([
            [-21 + 6 * S6, 6 - 24 * S3 - 6 * S6, 15 + 24 * S3],
            [6 + 24 * S3 - 6 * S6, -12, 6 - 24 * S3 + 6 * S6],
            [15 - 24 * S3, 6 + 24 * S3 + 6 * S6, -21 - 6 * S6]]) / 144)
        close(Pd.T @ Pd, np.array([
            [21 - 6 * S6, -6 + 6 * S6, -15],
            [-6 + 6 * S6, 12, -6 - 6 * S6],
            [-15, -6 - 6 * S6, 21 + 6 * S6]]) / 144)
        close(Pdd.T @ P + 2 * Pd.T @ Pd + P.T @ Pdd, np.zeros((3, 3)))
        assert analyze(PLATE_P, PLATE_V, PLATE_A).acceleration.compatible

    def test_omega_squared_terms_and_trace_form_omega_dot_match_the_book(self) -> None:
        w = np.array([-1, S2, 0]) / 2
        Om = cross_product_matrix(w)
        close(Om, np.array([[0, 0, S2], [0, 0, 1], [-S2, -1, 0]]) / 2)
        close(Om @ Om, np.array([[-2, -S2, 0], [-S2, -1, 0], [0, 0, -3]]) / 4)
        P = P_matrix(PLATE_P)
        close(Om @ Om @ P, np.array([
            [-6 + S6, -2 * S6, 6 + S6], [-3 * S2 + S3, -2 * S3, 3 * S2 + S3], [0, 0, 0]]) / 24)
        # The first row of the book's W lost its formatting (errata); recomputed: (4√3, −8√3, 4√3).
        W = W_matrix(P, P_matrix(PLATE_A), w)
        close(W, np.array([[4 * S3, -8 * S3, 4 * S3], [12, 0, -12], [0, 0, 0]]) / 24)
        close(vect(W), np.array([3, S3, 3 + 2 * S3]) / 12)
        close(omega_dot_trace(PLATE_P, PLATE_A, w), [0, 0, 1])
        close(W.T @ np.array([0, 0, 1]), np.zeros(3))  # Theorem 8.3.1


class TestExample832:
    def test_robust_omega_dot_intermediates_match_the_book(self) -> None:
        P, Pdd = P_matrix(PLATE_P), P_matrix(PLATE_A)
        R = R_matrix(P)
        close(R, np.diag([1, 1, 0]) / 2)
        close(J_matrix(R), np.diag([1, 1, 2]) / 2)
        close(Pdd @ P.T, np.array([[-2, -4 - S2, 0], [4 - S2, -1, 0], [0, 0, 0]]) / 8)
        Om = cross_product_matrix(np.array([-1, S2, 0]) / 2)
        # Slip in the text: it prints Ω²R with the opposite sign. Ω² is negative semidefinite and
        # R positive semidefinite, so tr(Ω²R) ≤ 0; only −(1/8)[2 √2 0; √2 1 0; 0 0 0] makes the
        # book's next line, P̈Pᵀ − Ω²R = ½[0 −1 0; 1 0 0; 0 0 0], come out.
        close(Om @ Om @ R, -np.array([[2, S2, 0], [S2, 1, 0], [0, 0, 0]]) / 8)
        close(Pdd @ P.T - Om @ Om @ R, np.array([[0, -1, 0], [1, 0, 0], [0, 0, 0]]) / 2)
        close(vect(Pdd @ P.T - Om @ Om @ R), [0, 0, 0.5])

    def test_robust_omega_dot_is_0_0_1(self) -> None:
        close(omega_dot_robust(PLATE_P, PLATE_A, np.array([-1, S2, 0]) / 2), [0, 0, 1])
        close(analyze(PLATE_P, PLATE_V, PLATE_A).omega_dot, [0, 0, 1])


class TestExercises:
    def test_exercise_8_2_trace_form_is_singular_but_robust_form_answers(self) -> None:
        a = analyze(EX82_P, EX82_V)
        assert a.velocity.compatible
        assert not a.collinear
        assert a.trace_form.singular and "not collinear" in a.trace_form.reason
        P = P_matrix(EX82_P)
        close(np.trace(P @ P), np.trace(P) ** 2)  # the converse of Exercise 8.3 fails here
        close(a.omega, [1, 1, 1])

    def test_exercise_8_7_zero_velocities_give_omega_dot_1_1_1(self) -> None:
        a = analyze(EX82_P, np.zeros((3, 3)), EX82_V)
        assert a.omega_zero and a.screw_axis is None
        assert a.acceleration.compatible
        close(a.omega_dot, [1, 1, 1])

    def test_exercise_8_8_zero_accelerations_of_a_rotating_cube_are_incompatible(self) -> None:
        a = analyze(CUBE_P, CUBE_V, np.zeros((3, 3)))
        assert a.velocity.compatible
        assert not a.acceleration.compatible  # a spinning body needs centripetal accelerations
        # Best fit: 2 J⁻¹ vect(−Ω² R), recomputed by hand.
        Om = cross_product_matrix(np.array([1.0, -1, 1]))
        R = R_matrix(P_matrix(CUBE_P))
        close(a.omega_dot, 2 * np.linalg.solve(J_matrix(R), vect(-Om @ Om @ R)))

    def test_exercise_8_13_ball_wheel_omega_is_2_2_2(self) -> None:
        p = np.array([[0, -30, 30], [0, 30, 30], [0, 0, 0]], dtype=float)
        v = np.array([[120, -60, -60], [0, -60, 60], [0, 0, 0]], dtype=float)
        a = analyze(p, v)
        assert a.velocity.compatible
        close(a.omega, [2, 2, 2])
