"""The forward problem and snap-to-rigid (kinematics.forward)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import InputError, analyze
from kinematics.forward import acceleration_field, snap_to_rigid, twist_from_screw, velocity_field
from kinematics.matrices import cross_product_matrix
from tests.rigid import exact_rigid_motion, random_rotation, well_spread_points

seeds = st.integers(0, 2**32 - 1)
sizes = st.integers(3, 10)


def _messy(seed: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points with velocities and accelerations that are not rigid at all."""
    rng = np.random.default_rng(seed)
    return well_spread_points(rng, n, 1.0), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))


@settings(max_examples=80, deadline=None)
@given(seed=seeds, n=sizes)
def test_snapped_data_are_compatible_per_analyze(seed, n) -> None:
    p, v, a = _messy(seed, n)
    s = snap_to_rigid(p, v, a)
    res = analyze(p, s.velocities, s.accelerations)
    assert res.velocity.compatible and res.acceleration.compatible
    assert np.allclose(res.omega, s.omega, rtol=1e-9, atol=1e-12)
    assert np.allclose(res.omega_dot, s.omega_dot, rtol=1e-9, atol=1e-12)
    assert np.allclose(s.velocities - v, s.velocity_displacements, atol=0)
    assert s.velocity_rms == pytest.approx(
        np.sqrt(np.mean(np.sum(s.velocity_displacements**2, axis=1))))


@settings(max_examples=80, deadline=None)
@given(seed=seeds, n=sizes, translation=st.sampled_from([0.0, 1.0, 1e3]),
       distance=st.sampled_from([1.0, 1e3, 1e6]), exponent=st.integers(-6, 6))
def test_snapping_rigid_data_changes_nothing_within_the_round_off_floor(
        seed, n, translation, distance, exponent) -> None:
    m = exact_rigid_motion(seed, n, translation=translation, distance=distance,
                           scale_exponent=exponent)
    s = snap_to_rigid(m.points, m.velocities, m.accelerations)
    assert np.linalg.norm(s.velocity_displacements) <= s.velocity_floor
    assert np.linalg.norm(s.acceleration_displacements) <= s.acceleration_floor
    # the floor is round-off, not a tolerance: a tiny fraction of the data's sizes
    assert s.velocity_floor <= 1e-12 * (np.linalg.norm(m.velocities)
                                        + np.linalg.norm(m.omega) * np.linalg.norm(m.points))


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes)
def test_the_snap_is_the_least_squares_rigid_field(seed, n) -> None:
    """Against the 3n × 6 system [1  −[r_i]ₓ][v; ω] = ṗ_i solved by np.linalg.lstsq."""
    p, v, _ = _messy(seed, n)
    s = snap_to_rigid(p, v)
    r = p - p.mean(axis=0)
    A = np.concatenate([np.hstack([np.eye(3), -cross_product_matrix(ri)]) for ri in r])
    x, *_ = np.linalg.lstsq(A, v.reshape(-1), rcond=None)
    assert np.allclose(s.centroid_velocity, x[:3], atol=1e-12)
    assert np.allclose(s.omega, x[3:], rtol=1e-10, atol=1e-12)
    assert np.allclose(s.velocities.reshape(-1), A @ x, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes, pitch=st.floats(-3, 3), speed=st.floats(0.1, 5))
def test_forward_then_analyze_recovers_omega_and_the_screw_axis(seed, n, pitch, speed) -> None:
    rng = np.random.default_rng(seed)
    direction, b = rng.normal(size=3), rng.normal(size=3)
    tw = twist_from_screw(direction, b, pitch, speed)
    p = well_spread_points(rng, n, 1.0)
    res = analyze(p, velocity_field(tw.omega, tw.point, tw.velocity, p))
    assert res.velocity.compatible
    assert np.allclose(res.omega, speed * direction / np.linalg.norm(direction), rtol=1e-10)
    axis = res.screw_axis
    e = direction / np.linalg.norm(direction)
    assert np.allclose(axis.direction, e, atol=1e-10)
    assert axis.pitch == pytest.approx(pitch, abs=1e-9)
    assert np.allclose(axis.point, b - (b @ e) * e, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=sizes)
def test_snapping_is_frame_invariant(seed, n) -> None:
    p, v, a = _messy(seed, n)
    Q = random_rotation(np.random.default_rng(seed + 1))
    shift = np.random.default_rng(seed + 2).normal(size=3) * 10
    s = snap_to_rigid(p, v, a)
    t = snap_to_rigid(p @ Q.T + shift, v @ Q.T, a @ Q.T)
    assert np.allclose(t.omega, Q @ s.omega, rtol=1e-9, atol=1e-12)
    assert np.allclose(t.omega_dot, Q @ s.omega_dot, rtol=1e-9, atol=1e-12)
    assert np.allclose(t.velocity_displacements, s.velocity_displacements @ Q.T, atol=1e-11)
    assert np.allclose(t.acceleration_displacements, s.acceleration_displacements @ Q.T,
                       atol=1e-11)
    assert t.velocity_rms == pytest.approx(s.velocity_rms, rel=1e-10)


@settings(max_examples=40, deadline=None)
@given(seed=seeds, n=sizes)
def test_the_acceleration_field_is_compatible_and_gives_back_omega_dot(seed, n) -> None:
    rng = np.random.default_rng(seed)
    w, wd, a, v, acc = rng.normal(size=(5, 3))
    p = well_spread_points(rng, n, 1.0)
    pv = velocity_field(w, a, v, p)
    pa = acceleration_field(w, wd, a, v, acc, p)
    res = analyze(p, pv, pa)
    assert res.velocity.compatible and res.acceleration.compatible
    assert np.allclose(res.omega, w, rtol=1e-10) and np.allclose(res.omega_dot, wd, rtol=1e-9)


def test_collinear_points_snap_with_the_minimum_norm_omega() -> None:
    p = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    v = np.array([[0.0, 1, 0], [0, 2, 1], [1, 3, 2], [0, 4, 3]])
    s = snap_to_rigid(p, v, v)
    assert s.collinear
    assert s.omega[0] == pytest.approx(0.0, abs=1e-12)  # nothing along the line
    res = analyze(p, s.velocities)
    assert res.collinear and res.velocity.compatible
    # the rigid field of collinear points: equal components along the line
    assert np.allclose(s.velocities[:, 0], s.velocities[0, 0])


def test_snapping_coincident_points_gives_their_mean_velocity() -> None:
    p = np.ones((3, 3))
    v = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    s = snap_to_rigid(p, v)
    assert np.array_equal(s.omega, np.zeros(3))
    assert np.allclose(s.velocities, 1 / 3)


def test_twist_from_screw_moves_the_axis_along_itself() -> None:
    tw = twist_from_screw([0, 0, 2], [1, 0, 0], 0.5, 3.0)
    assert np.array_equal(tw.omega, [0, 0, 3.0]) and np.array_equal(tw.velocity, [0, 0, 1.5])
    vel = velocity_field(tw.omega, tw.point, tw.velocity, [[1, 0, 5], [2, 0, 0]])
    assert np.allclose(vel, [[0, 0, 1.5], [0, 3, 1.5]])


@pytest.mark.parametrize(("call", "where"), [
    (lambda: twist_from_screw([0, 0, 0], [0, 0, 0], 1.0, 1.0), "direction"),
    (lambda: twist_from_screw([0, 0, 1], [0, 0, 0], float("nan"), 1.0), "pitch"),
    (lambda: twist_from_screw([0, 0, 1], [0, 0], 1.0, 1.0), "point"),
    (lambda: velocity_field([0, 0, 1], [0, 0, 0], [0, 0, 0], [[0, 0]]), "points"),
    (lambda: snap_to_rigid(np.zeros((3, 3)), np.zeros((2, 3))), "velocities"),
    (lambda: snap_to_rigid(np.zeros((3, 3)), np.zeros((3, 3)), [[0, 0, float("inf")]] * 3),
     "accelerations[0][2]"),
])
def test_bad_input_raises_an_input_error_naming_the_value(call, where) -> None:
    with pytest.raises(InputError) as err:
        call()
    assert err.value.where == where
