"""Properties of random rigid motions (hypothesis): n = 3…10 points, scales 1e−3…1e3."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import (
    CollinearPointsError,
    analyze,
    omega_dot_robust,
    omega_robust,
    velocity_compatibility_residual,
)
from kinematics.matrices import D_matrix, J_matrix, P_matrix, R_matrix, cross_product_matrix, vect
from kinematics.results import NoteCode
from tests.rigid import random_rigid_motion, random_rotation

seeds = st.integers(0, 2**32 - 1)
sizes = st.integers(3, 10)
scales = st.sampled_from([1e-3, 1e-2, 0.1, 1.0, 10.0, 1e2, 1e3])
RTOL = 1e-8


def assert_vec_close(actual: np.ndarray, expected: np.ndarray, rtol: float = RTOL) -> None:
    assert np.linalg.norm(actual - expected) <= rtol * np.linalg.norm(expected) + 1e-300


@settings(max_examples=150, deadline=None)
@given(seed=seeds, n=sizes, scale=scales)
def test_rigid_motions_are_compatible_and_give_back_omega_and_omega_dot(seed, n, scale) -> None:
    m = random_rigid_motion(seed, n, scale)
    a = analyze(m.points, m.velocities, m.accelerations)
    assert a.velocity.compatible and a.acceleration.compatible
    assert a.velocity.mismatched_pairs == () and a.acceleration.mismatched_pairs == ()
    assert a.velocity.trace_residual < 1e-9 and a.acceleration.trace_residual < 1e-9
    assert a.velocity.null_space_residual < 1e-9 and a.acceleration.null_space_residual < 1e-9
    assert_vec_close(a.omega, m.omega)
    assert_vec_close(a.omega_dot, m.omega_dot)


@settings(max_examples=100, deadline=None)
@given(seed=seeds, n=sizes, scale=scales)
def test_rotating_the_frame_rotates_omega_and_omega_dot(seed, n, scale) -> None:
    m = random_rigid_motion(seed, n, scale)
    Q = random_rotation(np.random.default_rng(seed + 1))
    a = analyze(m.points, m.velocities, m.accelerations)
    b = analyze(m.points @ Q.T, m.velocities @ Q.T, m.accelerations @ Q.T)
    assert_vec_close(b.omega, Q @ a.omega)
    assert_vec_close(b.omega_dot, Q @ a.omega_dot)
    assert_vec_close(b.screw_axis.point, Q @ a.screw_axis.point)
    assert b.velocity.residual == pytest.approx(a.velocity.residual, abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(seed=seeds, n=sizes, scale=scales)
def test_translating_the_frame_changes_nothing_but_the_axis_position(seed, n, scale) -> None:
    m = random_rigid_motion(seed, n, scale)
    d = scale * np.random.default_rng(seed + 2).normal(size=3) * 5
    a = analyze(m.points, m.velocities, m.accelerations)
    b = analyze(m.points + d, m.velocities, m.accelerations)
    assert_vec_close(b.omega, a.omega)
    assert_vec_close(b.omega_dot, a.omega_dot)
    assert b.velocity.compatible and b.acceleration.compatible
    assert b.screw_axis.pitch == pytest.approx(a.screw_axis.pitch, rel=1e-7, abs=1e-12 * scale)
    # The translated axis is the same line moved by d.
    moved = a.screw_axis.point + d - b.screw_axis.point
    e = b.screw_axis.direction
    assert np.linalg.norm(moved - (moved @ e) * e) <= 1e-7 * (np.linalg.norm(d) + scale)


@settings(max_examples=100, deadline=None)
@given(seed=seeds, n=sizes, scale=scales, k=st.integers(0, 9),
       size=st.sampled_from([1e-6, 1e-4, 1e-2, 1.0]))
def test_a_non_rigid_perturbation_is_flagged_with_the_pair_that_breaks(seed, n, scale, k, size):
    m = random_rigid_motion(seed, n, scale)
    k = k % n
    j = (k + 1) % n
    u = (m.points[j] - m.points[k]) / np.linalg.norm(m.points[j] - m.points[k])
    v = m.velocities.copy()
    v[k] += size * np.linalg.norm(m.velocities - m.velocities.mean(axis=0)) * u  # stretches Pk–Pj
    a = analyze(m.points, v)
    assert not a.velocity.compatible and a.omega_is_fit
    broken = {(pc.i, pc.j) for pc in a.velocity.mismatched_pairs}
    assert (min(k, j), max(k, j)) in broken
    assert all(f"P{k + 1}" in msg for msg in a.velocity.messages)


@settings(max_examples=100, deadline=None)
@given(seed=seeds, scale=scales)
def test_trace_and_robust_forms_agree_wherever_D_is_regular(seed, scale) -> None:
    m = random_rigid_motion(seed, 3, scale)
    a = analyze(m.points, m.velocities, m.accelerations)
    tf = a.trace_form
    if tf.singular:
        assert tf.omega is None and tf.omega_dot is None and tf.reason
    else:
        rtol = max(1e-8, 1e-12 / tf.rcond)  # the trace form loses accuracy as D nears singular
        assert_vec_close(tf.omega, a.omega, rtol=rtol)
        assert_vec_close(tf.omega_dot, a.omega_dot, rtol=rtol)


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes)
def test_millimetres_and_metres_give_the_same_verdicts(seed, n) -> None:
    m = random_rigid_motion(seed, n, 1.0)
    rng = np.random.default_rng(seed)
    v = m.velocities + 1e-3 * rng.normal(size=m.velocities.shape)  # slightly non-rigid
    a = analyze(m.points, v, m.accelerations)
    b = analyze(1e3 * m.points, 1e3 * v, 1e3 * m.accelerations)
    assert a.velocity.compatible == b.velocity.compatible
    assert b.velocity.residual == pytest.approx(a.velocity.residual, rel=1e-9)
    assert_vec_close(b.omega, a.omega)
    assert [pc.agrees for pc in a.velocity.pairs] == [pc.agrees for pc in b.velocity.pairs]


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=st.integers(4, 10))
def test_robust_form_is_the_least_squares_estimate_for_noisy_data(seed, n) -> None:
    m = random_rigid_motion(seed, n, 1.0)
    rng = np.random.default_rng(seed)
    v = m.velocities + 0.1 * rng.normal(size=m.velocities.shape)
    w = omega_robust(m.points, v)
    r = m.points - m.points.mean(axis=0)
    rel = v - v.mean(axis=0)
    # Least squares of Σ‖ṙ_i − ω × r_i‖² = Σ‖ṙ_i + CPM(r_i) ω‖², solved independently.
    A = np.concatenate([cross_product_matrix(ri) for ri in r])
    w_ls = np.linalg.lstsq(-A, rel.reshape(-1), rcond=None)[0]
    assert_vec_close(w, w_ls, rtol=1e-10)


@settings(max_examples=50, deadline=None)
@given(seed=seeds, n=sizes)
def test_batched_omega_equals_one_by_one(seed, n) -> None:
    ms = [random_rigid_motion(seed + k, n, 1.0) for k in range(5)]
    P = np.stack([m.points for m in ms])
    V = np.stack([m.velocities for m in ms])
    A = np.stack([m.accelerations for m in ms])
    batch = omega_robust(P, V)
    for k, m in enumerate(ms):
        assert_vec_close(batch[k], m.omega)
    assert np.all(velocity_compatibility_residual(P, V) < 1e-9)
    wd = omega_dot_robust(P, A, batch)
    for k, m in enumerate(ms):
        assert_vec_close(wd[k], m.omega_dot)


@settings(max_examples=100, deadline=None)
@given(seed=seeds)
def test_theorem_A1_vect_of_SA(seed) -> None:
    rng = np.random.default_rng(seed)
    s, A = rng.normal(size=3), rng.normal(size=(3, 3))
    lhs = vect(cross_product_matrix(s) @ A)
    rhs = 0.5 * (np.trace(A) * np.eye(3) - A) @ s
    assert_vec_close(lhs, rhs, rtol=1e-12)


@settings(max_examples=100, deadline=None)
@given(seed=seeds)
def test_D_inverse_is_alpha_one_minus_beta_P_squared(seed) -> None:
    """(8.11)–(8.12), for non-collinear points with tr P ≠ 0."""
    m = random_rigid_motion(seed, 3, 1.0)
    P = P_matrix(m.points)
    t, t2 = np.trace(P), np.trace(P @ P)
    if abs(t) < 1e-3 or abs(t2 - t * t) < 1e-3:
        return
    alpha, beta = 2 / t, 4 / (t * (t2 - t * t))
    np.testing.assert_allclose(np.linalg.inv(D_matrix(P)), alpha * np.eye(3) - beta * P @ P,
                               rtol=1e-7, atol=1e-9 * np.abs(np.linalg.inv(D_matrix(P))).max())


@settings(max_examples=100, deadline=None)
@given(seed=seeds, t=st.floats(-5, 5), n=sizes)
def test_collinear_points_have_tr_P2_equal_tr2_P_and_singular_J(seed, t, n) -> None:
    """Exercise 8.3 (for three points) and Exercise 8.12 (J singular iff collinear)."""
    rng = np.random.default_rng(seed)
    base, direction = rng.normal(size=3), rng.normal(size=3)
    p = base + np.outer(rng.normal(size=n) + t, direction)
    P = P_matrix(p)
    if n == 3:
        assert np.trace(P @ P) == pytest.approx(np.trace(P) ** 2, abs=1e-9 * np.sum(P * P))
    assert abs(np.linalg.det(J_matrix(R_matrix(P)))) <= 1e-9 * np.trace(R_matrix(P)) ** 3
    with pytest.raises(CollinearPointsError, match="collinear"):
        omega_robust(p, rng.normal(size=(n, 3)))
    a = analyze(p, np.zeros((n, 3)) + 1.0)
    assert a.collinear and a.omega is None and a.screw_axis is None
    assert a.note(NoteCode.COLLINEAR) is not None


@settings(max_examples=100, deadline=None)
@given(seed=seeds)
def test_J_is_frame_invariant(seed) -> None:
    """Exercise 8.12: under a rotation Q, J becomes Q J Qᵀ (same eigenvalues); D does not."""
    m = random_rigid_motion(seed, 3, 1.0)
    Q = random_rotation(np.random.default_rng(seed))
    P = P_matrix(m.points)
    J, JQ = J_matrix(R_matrix(P)), J_matrix(R_matrix(Q @ P))
    np.testing.assert_allclose(JQ, Q @ J @ Q.T, atol=1e-12 * np.abs(J).max())


@settings(max_examples=100, deadline=None)
@given(seed=seeds)
def test_exercise_8_5_vect_Omega2_P_equals_D_dot_omega(seed) -> None:
    m = random_rigid_motion(seed, 3, 1.0)
    P, Pd = P_matrix(m.points), P_matrix(m.velocities)
    Om = cross_product_matrix(m.omega)
    D_dot = 0.5 * (np.trace(Pd) * np.eye(3) - Pd)
    assert_vec_close(vect(Om @ Om @ P), D_dot @ m.omega, rtol=1e-10)


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes, scale=scales)
def test_common_velocity_added_changes_omega_not_at_all(seed, n, scale) -> None:
    m = random_rigid_motion(seed, n, scale)
    extra = scale * np.random.default_rng(seed).normal(size=3)
    a = analyze(m.points, m.velocities + extra)
    assert a.velocity.compatible
    assert_vec_close(a.omega, m.omega)


@settings(max_examples=200, deadline=None)
@given(seed=seeds, rank=st.integers(0, 3), log_scale=st.floats(-6, 6))
def test_frobenius_rcond_brackets_the_true_reciprocal_condition_number(seed, rank, log_scale):
    from kinematics.velocity import rcond_frobenius

    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    s = np.sort(np.exp(rng.uniform(-8, 0, size=3)))[::-1]
    s[rank:] = 0.0
    A = 10.0**log_scale * U @ np.diag(s) @ V.T
    r = float(rcond_frobenius(A))
    true = s[2] / s[0] if rank == 3 else 0.0
    if rank < 3:
        assert r < 1e-9
    else:
        assert true - 1e-12 <= r <= 3 * true + 1e-12


def test_large_batches_are_processed_blockwise_with_the_same_result() -> None:
    from kinematics import velocity

    ms = [random_rigid_motion(k, 4, 1.0) for k in range(50)]
    P = np.stack([m.points for m in ms] * 3).reshape(3, 50, 4, 3)
    V = np.stack([m.velocities for m in ms] * 3).reshape(3, 50, 4, 3)
    A = np.stack([m.accelerations for m in ms] * 3).reshape(3, 50, 4, 3)
    whole = omega_robust(P, V)
    whole_dot = omega_dot_robust(P, A, whole)
    old = velocity.CHUNK
    velocity.CHUNK = 7  # force many blocks, with a ragged last one
    try:
        np.testing.assert_array_equal(omega_robust(P, V), whole)
        np.testing.assert_array_equal(omega_dot_robust(P, A, whole), whole_dot)
    finally:
        velocity.CHUNK = old
    np.testing.assert_allclose(whole[1], np.stack([m.omega for m in ms]), rtol=1e-9)


@settings(max_examples=150, deadline=None)
@given(seed=seeds, log_scale=st.floats(-6, 6))
def test_pure_python_inverse_matches_numpy_and_brackets_rcond(seed, log_scale) -> None:
    from kinematics import vec3

    rng = np.random.default_rng(seed)
    M = 10.0**log_scale * rng.normal(size=(3, 3))
    b = rng.normal(size=3)
    inv = vec3.Inverse(tuple(map(tuple, M.tolist())))
    s = np.linalg.svd(M, compute_uv=False)
    np.testing.assert_allclose(inv @ b, np.linalg.solve(M, b), rtol=1e-7 * s[0] / s[2])
    assert s[2] / s[0] * (1 - 1e-9) <= inv.rcond <= 3 * s[2] / s[0] * (1 + 1e-9)
    assert inv.det == pytest.approx(np.linalg.det(M), rel=1e-9)
