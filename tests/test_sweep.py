"""Exercise 8.12's frame sweep (kinematics.sweep): D depends on the frame, J does not."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import CollinearPointsError, InputError
from kinematics.matrices import D_matrix, P_matrix
from kinematics.motion import rotation_matrix
from kinematics.sweep import (
    SingularKind,
    TrigSeries,
    frame_sweep,
    roots_degree1,
    roots_degree2,
)
from kinematics.velocity import rcond_frobenius
from tests.rigid import random_rigid_motion

seeds = st.integers(0, 2**32 - 1)
GRID = np.linspace(0.0, 2 * np.pi, 1441)
SLACK = 1e-9
"""A root at a grid point may be found a few ε to its other side (the sign there is noise)."""

# Exercise 8.2: D is singular in the book's own frame (tr P² = tr² P there)
EX82_P = np.array([[1.0, 1, 1], [1, -1, 1], [-1, 1, -1]])
EX82_V = np.array([[1.0, 1, 1], [3, 1, -1], [-1, 1, 3]])


def _has_root_in(roots, lo: float, hi: float) -> bool:
    """A root in [lo, hi] (within SLACK), the angles taken modulo 2π (2π − ε is reported 0)."""
    return any(lo - SLACK <= t + k * 2 * np.pi <= hi + SLACK for t in roots for k in (0, 1))


def _case(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    m = random_rigid_motion(seed, 3, 1.0)
    axis = np.random.default_rng(seed + 7).normal(size=3)
    return m.points, m.velocities, axis


@settings(max_examples=60, deadline=None)
@given(seed=seeds)
def test_J_eigenvalues_are_the_same_at_every_frame_angle(seed) -> None:
    p, v, axis = _case(seed)
    s = frame_sweep(p, v, axis, GRID)
    spread = np.ptp(s.J_eigenvalues, axis=0)
    assert np.all(spread <= 1e-13 * s.J_eigenvalues.max())
    assert s.J_eigenvalues.min() > 0  # non-collinear: J positive definite in every frame


@settings(max_examples=60, deadline=None)
@given(seed=seeds)
def test_the_robust_omega_is_the_rotated_omega(seed) -> None:
    m = random_rigid_motion(seed, 3, 1.0)
    axis = np.random.default_rng(seed + 7).normal(size=3)
    s = frame_sweep(m.points, m.velocities, axis, GRID)
    Q = rotation_matrix(axis, GRID)
    expected = np.einsum("tji,j->ti", Q, m.omega)  # Q(θ)ᵀω
    assert np.abs(s.omega_robust - expected).max() <= 1e-10 * np.linalg.norm(m.omega)
    # the trace form agrees where D is comfortably invertible, and is NaN where it is singular
    ok = s.rcond_D > 1e-4
    assert np.abs(s.omega_trace[ok] - expected[ok]).max() <= 1e-8 * np.linalg.norm(m.omega)
    assert np.all(np.isnan(s.omega_trace[s.trace_singular]))


@settings(max_examples=80, deadline=None)
@given(seed=seeds)
def test_D_is_singular_exactly_at_the_found_angles(seed) -> None:
    p, v, axis = _case(seed)
    s = frame_sweep(p, v, axis, GRID)
    found = np.array([a.angle for a in s.singular_angles])
    if found.size:
        at = frame_sweep(p, v, axis, found)
        assert np.all(at.rcond_D <= 1e-12)
        for a, tr, gap in zip(s.singular_angles, at.trace_P, at.trace_gap):
            value = tr if a.kind is SingularKind.TRACE_ZERO else gap
            assert abs(value) <= 1e-12 * float(np.sum(P_matrix(p) ** 2))
    # every sign change of tr P or tr P² − tr² P on the grid holds a found angle of that kind
    for kind, f in ((SingularKind.TRACE_ZERO, s.trace_P), (SingularKind.TRACE_SQUARES,
                                                           s.trace_gap)):
        roots = np.array([a.angle for a in s.singular_angles if a.kind is kind])
        for k in np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)[0]:
            assert _has_root_in(roots, GRID[k], GRID[k + 1])
        # and every found angle is a sign change or a tangency (|f| tiny there, f' ≈ 0)
        assert len(roots) <= np.count_nonzero(np.sign(f[:-1]) * np.sign(f[1:]) <= 0) + 2
    # away from the found angles D is invertible
    if found.size:
        gap = np.min(np.abs(np.angle(np.exp(1j * (GRID[:, None] - found[None, :])))), axis=1)
        assert np.all(s.rcond_D[gap > 1e-3] > 0)
    else:
        assert np.all(s.rcond_D > 0)


@settings(max_examples=60, deadline=None)
@given(seed=seeds)
def test_det_D_is_minus_tr_P_times_the_trace_gap_over_16(seed) -> None:
    """det D = ⅛λ₁λ₂(λ₁ + λ₂) with P's eigenvalues 0, λ₁, λ₂: why (8.12)'s two conditions."""
    p, v, axis = _case(seed)
    s = frame_sweep(p, v, axis, GRID[::40])
    Q = rotation_matrix(axis, GRID[::40])
    P = np.swapaxes(Q, -1, -2) @ P_matrix(p)
    assert np.allclose(np.linalg.det(D_matrix(P)), -s.trace_P * s.trace_gap / 16,
                       atol=1e-13 * float(np.sum(P_matrix(p) ** 2)) ** 1.5)


@settings(max_examples=60, deadline=None)
@given(seed=seeds)
def test_the_closed_form_series_equal_the_sampled_functions(seed) -> None:
    p, v, axis = _case(seed)
    s = frame_sweep(p, v, axis, GRID)
    scale = float(np.sum(P_matrix(p) ** 2))
    assert np.abs(s.trace_series(GRID) - s.trace_P).max() <= 1e-13 * math.sqrt(scale)
    assert np.abs(s.gap_series(GRID) - s.trace_gap).max() <= 1e-13 * scale


def test_exercise_8_2_is_singular_in_the_books_frame_and_not_in_most_others() -> None:
    s = frame_sweep(EX82_P, EX82_V, [0, 0, 1], GRID)
    assert s.singular_angles[0].angle == 0.0
    assert s.singular_angles[0].kind is SingularKind.TRACE_SQUARES
    assert rcond_frobenius(D_matrix(P_matrix(EX82_P))) < 1e-12
    assert np.count_nonzero(s.trace_singular) <= 2 * len(s.singular_angles)
    # the robust form answers at every angle: ω = (1, 1, 1)·… turned with the frame
    Q = rotation_matrix([0, 0, 1], GRID)
    assert np.allclose(np.einsum("tij,tj->ti", Q, s.omega_robust), s.omega_robust[0],
                       atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(c=st.lists(st.floats(-3, 3), min_size=5, max_size=5))
def test_degree_2_roots_are_roots_and_none_is_missed(c) -> None:
    f = TrigSeries(c[0], (c[1], c[2]), (c[3], c[4]))
    roots = roots_degree2(f)
    assert all(abs(float(f(t))) <= 1e-10 * max(f.scale, 1e-300) for t in roots)
    values = f(GRID)
    for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
        assert _has_root_in(roots, GRID[k], GRID[k + 1])
    assert len(roots) <= 4


@settings(max_examples=200, deadline=None)
@given(c=st.lists(st.floats(-3, 3), min_size=3, max_size=3))
def test_degree_1_roots_are_roots_and_none_is_missed(c) -> None:
    f = TrigSeries(c[0], (c[1],), (c[2],))
    roots = roots_degree1(f)
    assert all(abs(float(f(t))) <= 1e-12 * max(f.scale, 1e-300) for t in roots)
    values = f(GRID)
    for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
        assert _has_root_in(roots, GRID[k], GRID[k + 1])


def test_tr_P_zero_about_every_angle_is_flagged_always_singular() -> None:
    """uᵀPu = 0, tr P = 0 and tr(UP) = 0 (u = z): tr P(θ) ≡ 0, D singular in every frame."""
    a, b, d = 0.7, 0.3, 0.5
    P = np.array([[a, b, -a - b], [b, -a, a - b], [d, -d, 0.0]])  # rows sum to 0: P1 = 0
    p = P.T + np.array([1.0, 2.0, 3.0])
    v = np.cross([0.2, 0.4, 1.0], p - p[0])
    s = frame_sweep(p, v, [0, 0, 1], GRID)
    assert s.always_singular is SingularKind.TRACE_ZERO
    assert np.all(s.trace_singular) and np.all(np.isnan(s.omega_trace))
    assert np.all(np.isfinite(s.omega_robust))
    assert all(a.kind is SingularKind.TRACE_SQUARES for a in s.singular_angles)


def test_collinear_points_are_refused() -> None:
    p = np.array([[0.0, 0, 0], [1, 1, 1], [2, 2, 2]])
    with pytest.raises(CollinearPointsError):
        frame_sweep(p, np.zeros((3, 3)), [0, 0, 1], GRID)


@pytest.mark.parametrize(("args", "where"), [
    ((np.zeros((4, 3)), np.zeros((4, 3)), [0, 0, 1], [0.0]), "points"),
    ((EX82_P, np.zeros((2, 3)), [0, 0, 1], [0.0]), "velocities"),
    ((EX82_P, EX82_V, [0, 0, 0], [0.0]), "axis"),
    ((EX82_P, EX82_V, [0, 0, 1], [0.0, float("nan")]), "angles[1]"),
    ((EX82_P, EX82_V, [0, 0, 1], [[0.0]]), "angles"),
])
def test_bad_input_raises_an_input_error_naming_the_value(args, where) -> None:
    with pytest.raises(InputError) as err:
        frame_sweep(*args)
    assert err.value.where == where
