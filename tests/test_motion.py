"""The motion over time (kinematics.motion): screw motions in closed form, the Magnus integrator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import InputError, screw_axis
from kinematics.forward import acceleration_field, velocity_field
from kinematics.motion import (
    axes_at,
    exp_twist,
    loop_span,
    motion,
    poses,
    rotation_matrix,
    screw_motion,
    trails,
    velocities_at,
)
from kinematics.precision import EPS

seeds = st.integers(0, 2**32 - 1)


def _data(seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    w, a, v, wd, acc = rng.normal(size=(5, 3))
    x = rng.normal(size=(5, 3))
    return w, a, v, wd, acc, x


@settings(max_examples=60, deadline=None)
@given(seed=seeds)
def test_a_pure_rotation_returns_every_point_to_its_start_after_one_turn(seed) -> None:
    w, b, _, _, _, x = _data(seed)
    a = x[0]
    v = np.cross(w, a - b)  # pitch 0: the axis through b
    T = 2 * math.pi / np.linalg.norm(w)
    scale = 1.0 + np.abs(x).max() + np.abs(b).max()
    for P in (screw_motion(w, a, v, [T, 2 * T]), poses(motion(w, a, v), [T, 2 * T])):
        back = P.apply(x)
        assert np.abs(back - x).max() <= 64 * EPS * scale
    # and half a turn is a genuine motion (a point off the axis moves)
    half = screw_motion(w, a, v, [T / 2]).apply(x)
    assert np.linalg.norm(half - x) > 0.1


@settings(max_examples=60, deadline=None)
@given(seed=seeds, t=st.floats(-3, 3))
def test_a_screw_motion_advances_by_pitch_times_angle_along_the_axis(seed, t) -> None:
    w, a, v, _, _, x = _data(seed)
    axis = screw_axis(w, a, v)
    theta = np.linalg.norm(w) * t
    xt = screw_motion(w, a, v, [t]).apply(x)[0]
    e, b = axis.direction, axis.point
    advance = (xt - x) @ e
    assert np.abs(advance - axis.pitch * theta).max() <= 1e-12 * (1 + abs(axis.pitch * theta)
                                                                   + np.abs(x).max())
    # distance from the axis is kept: a rotation about it
    def dist(y: np.ndarray) -> np.ndarray:
        r = y - b
        return np.linalg.norm(r - np.outer(r @ e, e), axis=1)
    assert np.allclose(dist(xt), dist(x), rtol=1e-12, atol=1e-12)
    # the axis points themselves only slide
    on_axis = b + np.outer([-1.0, 0.0, 2.0], e)
    moved = screw_motion(w, a, v, [t]).apply(on_axis)[0]
    assert np.allclose(moved - on_axis, axis.pitch * theta * e, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=seeds, accelerated=st.booleans())
def test_the_velocities_and_accelerations_at_t0_equal_the_data(seed, accelerated) -> None:
    """Central differences of the trails at t = 0 against (3.49) and (3.85). Error bounds:
    h²/6 max‖x⁽³⁾‖ and h²/12 max‖x⁽⁴⁾‖ (x⁽³⁾ = 2ω̇ × ẋ + ω × ẍ, x⁽⁴⁾ = 3ω̇ × ẍ + ω × x⁽³⁾ for
    this motion, doubled for |t| ≤ h), plus the round-off of the differences."""
    w, a, v, wd, acc, x = _data(seed)
    m = motion(w, a, v, wd, acc) if accelerated else motion(w, a, v)
    wd_, acc_ = m.omega_dot, m.acceleration
    vel = velocity_field(w, a, v, x)
    accel = acceleration_field(w, wd_, a, v, acc_, x)
    nw, nwd = np.linalg.norm(w), np.linalg.norm(wd_)
    nv, na = np.linalg.norm(vel, axis=1), np.linalg.norm(accel, axis=1)
    d3 = 2 * nwd * nv + nw * na
    d4 = 3 * nwd * na + nw * d3
    size = 1 + np.abs(x).max() + np.abs(a).max()
    h = 1e-4
    xs = trails(m, x, [-h, 0.0, h])
    d1 = (xs[2] - xs[0]) / (2 * h)
    assert np.all(np.linalg.norm(d1 - vel, axis=1) <= 2 * h * h / 6 * d3 + 16 * EPS * size / h)
    h = 1e-3
    xs = trails(m, x, [-h, 0.0, h])
    d2 = (xs[2] - 2 * xs[1] + xs[0]) / (h * h)
    assert np.all(np.linalg.norm(d2 - accel, axis=1) <= 2 * h * h / 12 * d4
                  + 32 * EPS * size / (h * h))
    assert np.allclose(velocities_at(m, x[None], [0.0])[0], vel, rtol=0, atol=1e-14 * size)


@settings(max_examples=40, deadline=None)
@given(seed=seeds)
def test_the_closed_form_equals_the_integrator_for_a_constant_twist(seed) -> None:
    w, a, v, _, _, x = _data(seed)
    t = np.linspace(-4, 6, 9)
    closed = screw_motion(w, a, v, t)
    integrated = poses(motion(w, a, v), t)
    assert np.abs(closed.rotations - integrated.rotations).max() <= 1e-13
    size = 1 + np.abs(a).max() + np.abs(v).max() * 6 + np.abs(np.cross(w, v)).max()
    assert np.abs(closed.apply(x) - integrated.apply(x)).max() <= 1e-12 * size


@settings(max_examples=30, deadline=None)
@given(seed=seeds, alpha=st.one_of(st.floats(-2, -0.1), st.floats(0.1, 2)),
       pitch=st.floats(-1, 1))
def test_a_uniformly_accelerated_screw_about_a_fixed_axis_is_integrated_exactly(
        seed, alpha, pitch) -> None:
    """ω(t) = (ω₀ + αt)e about the fixed axis through b with pitch h: the body turns through
    θ(t) = ω₀t + αt²/2 and slides hθ. Its twists commute, so the Magnus steps are exact."""
    rng = np.random.default_rng(seed)
    e = rng.normal(size=3)
    e /= np.linalg.norm(e)
    b, a, x = rng.normal(size=3), rng.normal(size=3), rng.normal(size=(4, 3))
    w0 = float(rng.uniform(0.5, 2))
    v = w0 * (np.cross(e, a - b) + pitch * e)
    acc = alpha * (np.cross(e, a - b) + pitch * e) + np.cross(w0 * e, v)
    m = motion(w0 * e, a, v, alpha * e, acc)
    assert not m.constant_twist
    t = np.array([-1.5, 0.5, 2.0])
    theta = w0 * t + 0.5 * alpha * t * t
    got = poses(m, t, max_step=0.3).apply(x)
    Q = rotation_matrix(e, theta)
    want = b + np.einsum("tij,nj->tni", Q, x - b) + (pitch * theta)[:, None, None] * e
    assert np.abs(got - want).max() <= 1e-12 * (1 + np.abs(x).max() + np.abs(b).max())


def _rk4_points(m, x: np.ndarray, T: float, steps: int) -> np.ndarray:
    """Classical RK4 on ẋ = s(t) + ω(t) × x: an independent integrator."""
    def f(t: float, y: np.ndarray) -> np.ndarray:
        return velocities_at(m, y[None], [t])[0]
    y, h = x.copy(), T / steps
    for k in range(steps):
        t = k * h
        k1 = f(t, y)
        k2 = f(t + h / 2, y + h / 2 * k1)
        k3 = f(t + h / 2, y + h / 2 * k2)
        k4 = f(t + h, y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_integrator_is_fourth_order_and_agrees_with_an_independent_rk4(seed) -> None:
    w, a, v, wd, acc, x = _data(seed)
    m = motion(w, a, v, wd, acc)
    T = 1.5
    ref = _rk4_points(m, x, T, 2000)
    errors = [np.abs(trails(m, x, [T], max_step=h)[0] - ref).max() for h in (0.1, 0.05)]
    assert 13.0 < errors[0] / errors[1] < 19.0  # order 4: halving the step divides by 16
    fine = trails(m, x, [T])[0]  # default step
    assert np.abs(fine - ref).max() <= 1e-7 * (1 + np.abs(ref).max())


def test_rotations_stay_orthogonal_over_many_steps() -> None:
    w, a, v, wd, acc, _ = _data(7)
    P = poses(motion(w, a, v, wd, acc), np.linspace(0, 5, 50), max_step=0.005)
    QtQ = np.einsum("tki,tkj->tij", P.rotations, P.rotations)
    assert np.abs(QtQ - np.eye(3)).max() <= 1e-13
    assert np.allclose(np.linalg.det(P.rotations), 1.0, atol=1e-13)


def test_times_in_any_order_give_the_same_poses() -> None:
    w, a, v, wd, acc, x = _data(3)
    m = motion(w, a, v, wd, acc)
    t = np.array([1.0, -0.5, 0.25, -1.0, 0.0])
    got = trails(m, x, t, max_step=0.01)
    for k, tk in enumerate(t):
        assert np.allclose(got[k], trails(m, x, [tk], max_step=0.01)[0], atol=1e-12)
    assert np.allclose(got[4], x, atol=0)


def test_the_twist_exponential_is_the_screw_displacement_also_for_tiny_angles() -> None:
    rng = np.random.default_rng(5)
    for size in (1e-9, 1e-4, 9e-3, 1.1e-2, 0.5, 3.0):
        w, a, v = rng.normal(size=(3, 3))
        w *= size / np.linalg.norm(w)
        Q, d = exp_twist(w, v - np.cross(w, a))
        P = screw_motion(w, a, v, [1.0])
        assert np.abs(Q - P.rotations[0]).max() <= 4 * EPS
        assert np.abs(d - P.translations[0]).max() <= 1e-15 * (1 + 1 / size) * 16


def test_a_translation_moves_every_point_by_the_velocity_times_t() -> None:
    x = np.array([[0.0, 1, 2], [3, 4, 5]])
    v = np.array([1.0, -2, 0.5])
    P = screw_motion([0, 0, 0], [1, 1, 1], v, [2.0])
    assert np.array_equal(P.apply(x)[0], x + 2 * v)


@pytest.mark.parametrize(("call", "where"), [
    (lambda: motion([1, 2], [0, 0, 0], [0, 0, 0]), "omega"),
    (lambda: motion([1, 2, 3], [0, 0, float("nan")], [0, 0, 0]), "point[2]"),
    (lambda: screw_motion([1, 2, 3], [0, 0, 0], [0, 0, 0], [0, float("inf")]), "times[1]"),
    (lambda: screw_motion([1, 2, 3], [0, 0, 0], [0, 0, 0], [[0.0]]), "times"),
    (lambda: poses(motion([1, 2, 3], [0, 0, 0], [0, 0, 0], [1, 0, 0]), [1.0], max_step=0.0),
     "max_step"),
    (lambda: poses(motion([1, 2, 3], [0, 0, 0], [0, 0, 0], [1, 0, 0]), [1e9]), "times"),
    (lambda: rotation_matrix([0, 0, 0], [1.0]), "axis"),
    (lambda: loop_span(motion([1, 2, 3], [0, 0, 0], [0, 0, 0]), 0.0), "size"),
    (lambda: axes_at(motion([1, 2, 3], [0, 0, 0], [0, 0, 0]), [float("nan")]), "times[0]"),
])
def test_bad_input_raises_an_input_error_naming_the_value(call, where) -> None:
    with pytest.raises(InputError) as err:
        call()
    assert err.value.where == where


@settings(max_examples=40, deadline=None)
@given(seed=seeds)
def test_the_axis_at_t0_is_the_screw_axis_of_the_data(seed) -> None:
    w, a, v, wd, acc, _ = _data(seed)
    axis = screw_axis(w, a, v)
    for m in (motion(w, a, v), motion(w, a, v, wd, acc)):
        points, directions, turning = axes_at(m, [0.0])
        assert turning[0]
        assert np.allclose(directions[0], axis.direction, atol=1e-12)
        assert np.allclose(points[0], axis.point, atol=1e-10 * (1 + np.abs(a).max()))


@settings(max_examples=40, deadline=None)
@given(seed=seeds, t=st.floats(-2, 2))
def test_points_on_the_axis_at_t_move_along_it(seed, t) -> None:
    """On the instantaneous axis at t the velocity s(t) + ω(t) × x is parallel to ω(t)."""
    w, a, v, wd, acc, _ = _data(seed)
    m = motion(w, a, v, wd, acc)
    points, directions, turning = axes_at(m, [t])
    if not turning[0]:
        return
    wt, st_ = w + t * wd, m.spatial_velocity + t * m.spatial_acceleration
    for k in (-1.0, 0.0, 2.0):
        x = points[0] + k * directions[0]
        vel = st_ + np.cross(wt, x)
        assert np.linalg.norm(np.cross(vel, directions[0])) <= 1e-9 * (
            1 + np.linalg.norm(vel) + np.linalg.norm(wt) * np.linalg.norm(x))


def test_a_constant_twist_keeps_its_axis_and_a_varying_one_moves_it() -> None:
    still = motion([0, 0, 1], [1, 0, 0], [0, 1, 0.5])
    points, directions, _ = axes_at(still, [0.0, 1.0, 2.0])
    assert np.allclose(points, points[0]) and np.allclose(directions, [0, 0, 1])
    moving = motion([0, 0, 1], [1, 0, 0], [0, 1, 0.5], omega_dot=[1, 0, 0])
    _, directions, _ = axes_at(moving, [0.0, 1.0])
    assert np.allclose(directions[1], np.array([1, 0, 1]) / math.sqrt(2))


def test_where_omega_vanishes_the_axis_is_marked_absent() -> None:
    m = motion([0, 0, 1], [0, 0, 0], [1, 0, 0], omega_dot=[0, 0, -1])
    _, _, turning = axes_at(m, [0.0, 1.0, 2.0])
    assert turning.tolist() == [True, False, True]


def test_the_loop_is_one_turn_or_two_body_sizes_of_travel() -> None:
    assert loop_span(motion([0, 0, 2], [0, 0, 0], [1, 0, 0]), 1.0) == pytest.approx(math.pi)
    assert loop_span(motion([0, 0, 0], [0, 0, 0], [0, 4, 0]), 2.0) == pytest.approx(1.0)
    assert loop_span(motion([0, 0, 0], [0, 0, 0], [0, 0, 0]), 1.0) is None
    spun_up = motion([0, 0, 2], [0, 0, 0], [1, 0, 0], omega_dot=[0, 4, 0])
    assert loop_span(spun_up, 1.0) == pytest.approx(0.5)  # ω changes by its size: 2/4
    slowly = motion([0, 0, 2], [0, 0, 0], [1, 0, 0], omega_dot=[0, 0.1, 0])
    assert loop_span(slowly, 1.0) == pytest.approx(math.pi)  # one turn comes first
    from_rest = motion([0, 0, 0], [0, 0, 0], [0, 0, 0], acceleration=[0, 0, 8])
    span = loop_span(from_rest, 1.0)
    assert span is not None and 0.5 * 8 * span**2 == pytest.approx(2.0)
