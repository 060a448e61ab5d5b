"""Wrench from moments (Exercises 8.10–8.11) and spherical motion (Exercise 8.6)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import analyze, analyze_wrench
from kinematics.matrices import D_matrix, P_matrix, vect
from kinematics.results import NoteCode
from tests.rigid import random_rigid_motion, well_spread_points

S2, S3, S6 = np.sqrt(2), np.sqrt(3), np.sqrt(6)
TETRA = np.array([[0, 0, 0], [0.5, S3 / 2, 0], [-0.5, S3 / 2, 0]])
MOMENTS_8_11 = np.array([[-S2 / 4, 0, 0], [3 * S2 / 12, -2 * S6 / 12, 2 * S3 / 12],
                         [3 * S2 / 12, 2 * S6 / 12, -2 * S3 / 12]])


def test_exercise_8_11_force_is_the_unit_vector_from_P1_to_P4() -> None:
    w = analyze_wrench(TETRA, MOMENTS_8_11)
    assert w.compatible
    np.testing.assert_allclose(w.force, [0, S3 / 3, S6 / 3], atol=1e-12)
    np.testing.assert_allclose(w.force_trace.omega, [0, S3 / 3, S6 / 3], atol=1e-12)
    # D f = −vect(M) (Exercise 8.10), checked directly.
    M = P_matrix(MOMENTS_8_11)
    np.testing.assert_allclose(D_matrix(P_matrix(TETRA)) @ w.force, -vect(M), atol=1e-12)
    np.testing.assert_allclose(w.min_moment, np.zeros(3), atol=1e-12)
    # the line of action passes through (0, √3/6, −√6/12) along f
    q = np.array([0, S3 / 6, -S6 / 12]) - w.line_point
    assert np.linalg.norm(q - (q @ w.line_direction) * w.line_direction) < 1e-12


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 8))
def test_random_wrench_gives_back_force_central_axis_and_least_moment(seed, n) -> None:
    rng = np.random.default_rng(seed)
    p = well_spread_points(rng, n, 1.0)
    f, n0 = rng.normal(size=3), rng.normal(size=3)
    moments = n0 + np.cross(p, f)  # n_k = n_O + p_k × f
    w = analyze_wrench(p, moments)
    assert w.compatible
    np.testing.assert_allclose(w.force, f, rtol=1e-9, atol=1e-12)
    least = (n0 @ f) / (f @ f) * f
    np.testing.assert_allclose(w.min_moment, least, rtol=1e-9, atol=1e-12)
    # the moment about any point of the line of action is the least one
    x = w.line_point + 0.7 * w.line_direction
    np.testing.assert_allclose(n0 + np.cross(x, f), least, rtol=1e-8, atol=1e-10)


def test_moments_that_no_wrench_gives_are_flagged() -> None:
    bad = MOMENTS_8_11.copy()
    bad[1, 0] += 0.3
    w = analyze_wrench(TETRA, bad)
    assert not w.compatible and w.compatibility.mismatched_pairs


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 8))
def test_spherical_motion_about_its_fixed_point_is_compatible(seed, n) -> None:
    rng = np.random.default_rng(seed)
    p = well_spread_points(rng, n, 1.0)
    o, w, wd = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    r = p - o
    v = np.cross(w, r)
    a = np.cross(wd, r) + np.cross(w, np.cross(w, r))
    res = analyze(p, v, a, fixed_point=o)
    assert res.velocity.compatible and res.acceleration.compatible
    assert res.spherical.compatible and res.spherical.residual < 1e-9
    # the screw axis of a spherical motion passes through the fixed point, with zero pitch
    q = o - res.screw_axis.point
    e = res.screw_axis.direction
    assert np.linalg.norm(q - (q @ e) * e) < 1e-9 * (1 + np.linalg.norm(o))
    assert res.screw_axis.pitch == pytest.approx(0, abs=1e-9)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_rigid_motion_that_moves_the_fixed_point_fails_the_spherical_test(seed) -> None:
    m = random_rigid_motion(seed, 4, 1.0)
    o = m.points.mean(axis=0) + np.random.default_rng(seed).normal(size=3)
    # o's velocity under the rigid motion; skip the rare motions that almost fix o
    v_o = m.velocities[0] + np.cross(m.omega, o - m.points[0])
    if np.linalg.norm(v_o) < 1e-3 * np.linalg.norm(m.velocities):
        return
    res = analyze(m.points, m.velocities, fixed_point=o)
    assert res.velocity.compatible  # rigid, but O is not at rest
    assert not res.spherical.compatible
    assert any(pc.j == 4 for pc in res.spherical.mismatched_pairs)  # a pair with O (index 4)
    assert res.note(NoteCode.SPHERICAL_INCOMPATIBLE) is not None
