"""The proof exercises' identities (kinematics/proofs.py): they hold for every rigid motion
(exactly rigid data rounded once, any size and distance from the origin), fail for data that
are not rigid, and the formulas of Exercise 8.9 agree with finite differences of J along the
integrated motion. Seeded (hypothesis runs derandomized by default, tests/conftest.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import analyze, analyze_wrench
from kinematics.errors import CollinearPointsError, InputError
from kinematics.motion import motion, poses
from kinematics.proofs import (
    FD_TOL,
    IDENTITY_TOL,
    TraceKind,
    inertia_acceleration,
    inertia_acceleration_check,
    inertia_along,
    inertia_check,
    inertia_ellipsoid,
    inertia_rate,
    inertia_rate_check,
    inertia_tensor,
    live_identities,
    omega_squared_check,
    orthogonal_strain,
    orthogonality_check,
    trace_form_diagnosis,
    wrench_trace_check,
)
from kinematics.velocity import velocity_compatibility_residual
from tests.rigid import exact_rigid_motion

seeds = st.integers(0, 2**32 - 1)
log_distance = st.floats(-1.0, 4.0)  # the body 0.1 to 10⁴ body sizes from the origin
scale_k = st.integers(-6, 6)  # every datum × 10^k (millimetres or kilometres)




@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=st.integers(3, 6), d=log_distance, k=scale_k)
def test_every_identity_holds_for_rigid_motions(seed: int, n: int, d: float, k: int) -> None:
    m = exact_rigid_motion(seed, n, distance=10.0**d, scale_exponent=k)
    w, wd = m.omega, m.omega_dot  # exactly the motion's (time is not scaled)
    checks = [orthogonality_check(m.points, m.velocities), inertia_check(m.points),
              inertia_rate_check(m.points, m.velocities, w),
              inertia_acceleration_check(m.points, m.velocities, m.accelerations, w, wd)]
    if n == 3:
        checks.append(omega_squared_check(m.points, m.velocities, w))
    for c in checks:
        assert c.holds, (c.equation, c.relative, c.tolerance)
        # scale-free: the floor grows with the distance from the origin, never with k
        assert c.tolerance <= max(IDENTITY_TOL, 1e-11 * 10.0**d * 10), c.equation


def test_the_identities_are_scale_free() -> None:
    m = exact_rigid_motion(7, 3, distance=2.0)
    mm = exact_rigid_motion(7, 3, distance=2.0, scale_exponent=3)  # millimetres
    for f, power in ((lambda x: orthogonality_check(x.points, x.velocities), 6),
                     (lambda x: omega_squared_check(x.points, x.velocities, x.omega), 3)):
        a, b = f(m), f(mm)
        assert a.holds and b.holds and a.tolerance == b.tolerance
        # the scale has the dimension of the sides (length² for tr(PṖᵀ), length for Ḋω)
        assert math.isclose(a.scale * 10.0**power, b.scale, rel_tol=1e-12)


def test_exercise_8_4_on_the_cube_of_example_8_2_1c() -> None:
    p = [[0, 0, 0], [0, 1, 0], [0, 1, 1]]
    v = [[1, 1, 0], [0, 1, 1], [-1, 0, 1]]
    c = orthogonality_check(p, v)
    assert c.equation == "8.16" and c.holds and abs(float(c.lhs)) < 1e-15
    # ‖P‖² = tr R = 4/3, ‖Ṗ‖² = 14/9 + 2/9 + 14/9 = 10/3: the scale is ‖P‖‖Ṗ‖
    assert math.isclose(c.scale, math.sqrt(4 / 3 * 10 / 3), rel_tol=1e-12)


def test_the_book_strain_is_not_rigid_yet_keeps_the_trace_zero() -> None:
    """Exercise 8.4's converse fails: S = diag(0, 1, −1) on the cube's corners (tr(SR) = 0)."""
    p = np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1]], float)
    v = np.array([[1, 1, 0], [0, 1, 1], [-1, 0, 1]], float)
    S = np.diag([0.0, 1.0, -1.0])
    strained = v + (p - p.mean(axis=0)) @ S.T
    assert orthogonality_check(p, strained).holds
    assert float(velocity_compatibility_residual(p, strained)) > 0.1
    a = analyze(p, strained)
    assert not a.velocity.compatible
    # (p3 − p2)·(ṗ3 − ṗ2) = −1: the edge P2P3 shrinks
    assert float((p[2] - p[1]) @ (strained[2] - strained[1])) == -1.0


@settings(max_examples=40, deadline=None)
@given(seed=seeds, n=st.integers(3, 6), amount=st.floats(0.05, 5.0))
def test_orthogonal_strain_keeps_the_trace_and_breaks_rigidity(seed: int, n: int,
                                                               amount: float) -> None:
    m = exact_rigid_motion(seed, n)
    strained = orthogonal_strain(m.points, m.velocities, amount)
    assert orthogonality_check(m.points, strained).holds
    assert float(velocity_compatibility_residual(m.points, strained)) > 1e-4
    assert not analyze(m.points, strained).velocity.compatible
    # the ω of the data no longer explains the velocities: J̇ from the data differs
    assert not inertia_rate_check(m.points, strained, m.omega).holds


def test_orthogonal_strain_refuses_collinear_points_and_bad_amounts() -> None:
    line = [[0, 0, 0], [1, 1, 1], [2, 2, 2]]
    with pytest.raises(CollinearPointsError):
        orthogonal_strain(line, np.zeros((3, 3)))
    with pytest.raises(InputError, match="amount"):
        orthogonal_strain([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.zeros((3, 3)), math.nan)


def test_exercise_8_5_fails_for_non_rigid_data() -> None:
    m = exact_rigid_motion(3, 3)
    bad = m.velocities.copy()
    bad[0] += [0.3, 0.0, 0.0]
    a = analyze(m.points, bad)
    c = omega_squared_check(m.points, bad, a.omega)
    assert not c.holds and c.relative > 1e-3


def test_exercise_8_5_takes_three_points() -> None:
    m = exact_rigid_motion(3, 4)
    with pytest.raises(InputError, match="exactly 3 points"):
        omega_squared_check(m.points, m.velocities, m.omega)
    with pytest.raises(InputError, match="velocities"):
        omega_squared_check(m.points[:3], m.velocities, m.omega)
    with pytest.raises(InputError, match="omega"):
        omega_squared_check(m.points[:3], m.velocities[:3], [1, 2])


def test_exercise_8_9a_on_the_plate_of_example_8_3_1() -> None:
    s3 = math.sqrt(3)
    p = [[0.5, -s3 / 6, 0], [0, s3 / 3, 0], [-0.5, -s3 / 6, 0]]
    assert np.allclose(inertia_tensor(p), np.diag([0.5, 0.5, 1.0]), atol=1e-15)
    assert inertia_check(p).holds
    ell = inertia_ellipsoid(p)
    assert np.allclose(ell.moments, [0.5, 0.5, 1.0])
    # ρ² = 1/3 (every vertex at 1/√3 from C): the plane section is the circle through them
    assert np.allclose(ell.semi_axes, [1 / s3, 1 / s3, 1 / math.sqrt(6)])
    assert np.isclose(np.linalg.det(ell.rotation), 1.0)
    assert np.allclose(ell.rotation[:, 2] ** 2, [0, 0, 1])  # the largest moment: along Z


def test_the_ellipsoid_turns_with_the_body_and_refuses_collinear_points() -> None:
    m = exact_rigid_motion(11, 3)
    ell = inertia_ellipsoid(m.points)
    Q = poses(motion(m.omega, m.points[0], m.velocities[0]), [0.7]).rotations[0]
    d = np.array([1.0, -2.0, 0.5])
    moved = ell.moved(Q, d)
    direct = inertia_ellipsoid(m.points @ Q.T + d)
    assert np.allclose(moved.center, direct.center)
    assert np.allclose(moved.semi_axes, direct.semi_axes)
    J = inertia_tensor(m.points @ Q.T + d)
    J_from = moved.rotation @ np.diag(moved.moments) @ moved.rotation.T
    assert np.allclose(J, J_from, atol=1e-12 * np.abs(J).max())
    with pytest.raises(CollinearPointsError):
        inertia_ellipsoid([[0, 0, 0], [1, 0, 0], [3, 0, 0]])


def test_j_dot_and_j_ddot_formulas_agree_with_finite_differences_along_the_motion() -> None:
    m = exact_rigid_motion(5, 3)
    c = m.points.mean(axis=0)
    mo = motion(m.omega, c, m.velocities.mean(axis=0), m.omega_dot,
                m.accelerations.mean(axis=0))
    track = inertia_along(mo, m.points, np.linspace(0.0, 1.5, 7))
    assert all(track.agrees(k) for k in range(7))
    assert np.max(track.relative_dot) < 1e-6 and np.max(track.relative_ddot) < 1e-6
    # at t = 0 the formulas are those of the data
    assert np.allclose(track.J_dot[0], inertia_rate(m.points, m.omega))
    assert np.allclose(track.J_ddot[0], inertia_acceleration(m.points, m.omega, m.omega_dot))
    # and J moves: the check is not comparing zeros
    assert np.linalg.norm(track.J_dot[3]) > 0.05 * np.linalg.norm(track.J[3])


def test_a_wrong_formula_disagrees_with_the_finite_differences() -> None:
    """The check has teeth: J̈ without the 2ΩRΩ term (or with a sign slip in J̇) is told."""
    m = exact_rigid_motion(5, 3)
    mo = motion(m.omega, m.points.mean(axis=0), m.velocities.mean(axis=0))
    track = inertia_along(mo, m.points, [0.4])
    wrong_dot = -track.J_dot[0]
    err = np.linalg.norm(wrong_dot - track.J_dot_fd[0]) / np.linalg.norm(track.J_dot_fd[0])
    assert err > 1.0 > FD_TOL


def test_inertia_along_refuses_bad_times() -> None:
    m = exact_rigid_motion(5, 3)
    mo = motion(m.omega, m.points[0], m.velocities[0])
    with pytest.raises(InputError, match="times"):
        inertia_along(mo, m.points, [0.0, math.inf])


def test_exercise_8_10_the_demo_wrench_where_d_is_singular() -> None:
    p = [[0, 0, 0], [1, 0, 0], [0, -1, 0]]
    n = [[1, 1, 0], [1, 0, 1], [0, 1, 0]]
    d = trace_form_diagnosis(p)
    assert d.kind is TraceKind.TRACE_ZERO and d.singular and abs(d.trace) < 1e-15
    w = analyze_wrench(p, n)
    assert np.allclose(w.force, [0, 1, 1]) and w.force_trace.singular
    c = wrench_trace_check(p, n, w.force)
    assert c.holds  # D f = −vect(M) still holds: D just cannot give f alone
    assert np.allclose(c.rhs, [-1 / 6, 1 / 6, 0])
    # f + t(1, 1, 1) solves it too (P(1, 1, 1) = 0)
    assert wrench_trace_check(p, n, w.force + 0.7).holds


def test_trace_diagnosis_kinds() -> None:
    assert trace_form_diagnosis([[0, 0, 0], [1, 1, 1], [2, 2, 2]]).kind is TraceKind.COLLINEAR
    conv = trace_form_diagnosis([[1, 1, 1], [1, -1, 1], [-1, 1, -1]])  # demo-8.3-converse
    assert conv.kind is TraceKind.TRACE_SQUARES and abs(conv.relative_gap) < 1e-15
    regular = trace_form_diagnosis([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert regular.kind is TraceKind.REGULAR and regular.rcond > 0.01
    with pytest.raises(InputError, match="exactly 3 points"):
        trace_form_diagnosis([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])


def test_live_identities_say_why_one_is_missing() -> None:
    m = exact_rigid_motion(2, 4)
    ids = live_identities(m.points, m.velocities, None, m.omega, None)
    assert ids.orthogonality.holds and ids.inertia.holds and ids.inertia_rate.holds
    assert ids.omega_squared is None and "exactly three" in ids.reasons["omega_squared"]
    assert ids.inertia_acceleration is None and "accelerations" in ids.reasons[
        "inertia_acceleration"]
    line = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    ids = live_identities(line, np.zeros((3, 3)), None, None, None)
    assert ids.inertia_rate is None and "collinear" in ids.reasons["inertia_rate"]
