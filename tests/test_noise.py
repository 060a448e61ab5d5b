"""Monte-Carlo noise studies (kinematics.noise): reproducible, exact against the batched core,
and the rule of thumb — ω's error ∝ noise/√n and ∝ 1/spread — shown statistically.

Statistical tolerances come from the trial count K: the estimates are Gaussian with covariance
C = σ²J⁻¹, so the sample mean of a whitened estimate has standard deviation 1/√K, an entry of
the whitened sample covariance at most √(2/K), and log(rms error) var(log rms) =
tr(C²)/(2K tr²(C)). Every check allows 5 standard deviations (a false alarm about once in 10⁶).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import CollinearPointsError, InputError, omega_robust
from kinematics.forward import velocity_field
from kinematics.noise import (
    MAX_TRIALS,
    error_histogram,
    noise_study,
    noise_trials,
    rule_ratio,
    study_at,
)
from tests.rigid import random_rigid_motion, random_rotation

seeds = st.integers(0, 2**32 - 1)
K = 10_000
Z = 5.0


def _whitener(C: np.ndarray) -> np.ndarray:
    w, V = np.linalg.eigh(C)
    return V @ np.diag(w**-0.5) @ V.T


def planar_isotropic(seed: int, n: int, rho: float) -> np.ndarray:
    """n points in a plane, spread alike in every direction of it (Σ r_i r_iᵀ = nρ²/2 on the
    plane), rms distance ρ from their centroid: J has eigenvalues nρ²/2, nρ²/2, nρ², so
    tr J⁻¹ = 5/(nρ²) exactly. (Three points always lie in a plane: this shape exists for every
    n ≥ 3.)"""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 2))
    q -= q.mean(axis=0)
    L = np.linalg.cholesky(q.T @ q)
    q = q @ np.linalg.inv(L).T * (rho * math.sqrt(n / 2))
    basis = random_rotation(rng)[:2]
    return q @ basis + rng.normal(size=3)


def test_the_same_seed_gives_the_same_study() -> None:
    m = random_rigid_motion(4, 6, 1.0)
    a = noise_study(m.points, m.velocities, 0.02, trials=500, seed=11)
    b = noise_study(m.points, m.velocities, 0.02, trials=500, seed=11)
    c = noise_study(m.points, m.velocities, 0.02, trials=500,
                    seed=np.random.default_rng(11))
    d = noise_study(m.points, m.velocities, 0.02, trials=500, seed=12)
    assert np.array_equal(a.estimates, b.estimates) and np.array_equal(a.estimates, c.estimates)
    assert not np.array_equal(a.estimates, d.estimates)


@settings(max_examples=30, deadline=None)
@given(seed=seeds, n=st.integers(3, 12), noise=st.sampled_from([1e-6, 1e-3, 0.1, 1.0]))
def test_the_estimates_are_the_batched_cores_on_the_same_noisy_velocities(seed, n, noise) -> None:
    m = random_rigid_motion(seed, n, 1.0)
    s = noise_study(m.points, m.velocities, noise, trials=300, seed=seed)
    eta = np.random.default_rng(seed).standard_normal((300, n, 3))
    core = omega_robust(np.broadcast_to(m.points, eta.shape), m.velocities + s.sigma * eta)
    scale = np.linalg.norm(m.omega) + s.predicted_rms_error
    assert np.abs(core - s.estimates).max() <= 1e-12 * scale


@pytest.mark.parametrize("n", [3, 4, 7, 12])
def test_the_estimates_are_unbiased_with_covariance_sigma_squared_J_inverse(n) -> None:
    m = random_rigid_motion(100 + n, n, 1.0)
    s = noise_study(m.points, m.velocities, 0.05, trials=K, seed=n)
    W = _whitener(s.predicted_covariance)
    assert np.all(np.abs(W @ (s.mean - s.omega)) <= Z / math.sqrt(K))
    assert np.all(np.abs(W @ s.covariance @ W - np.eye(3)) <= Z * math.sqrt(2 / K))
    C = s.predicted_covariance
    sd_log = math.sqrt(np.trace(C @ C) / (2 * K)) / np.trace(C)
    assert abs(math.log(s.rms_error / s.predicted_rms_error)) <= Z * sd_log


def test_the_error_falls_as_one_over_root_n_and_one_over_the_spread() -> None:
    """log rms = c − ½ log n − log ρ for sets of one shape (planar, isotropic in the plane),
    n = 3 … 12, ρ = ½, 1, 2, fixed σ: least-squares slopes within 5 standard errors."""
    sigma = 0.01
    rows, y = [], []
    for n in range(3, 13):
        for j, rho in enumerate((0.5, 1.0, 2.0)):
            p = planar_isotropic(1000 * n + j, n, rho)
            v = velocity_field([0.3, -0.2, 1.0], p[0], [0.5, 0.1, 0.0], p)
            s = noise_study(p, v, sigma, trials=K, seed=n * 10 + j, speed_scale=1.0)
            assert s.predicted_rms_error == pytest.approx(sigma * math.sqrt(5 / n) / rho,
                                                          rel=1e-12)
            rows.append([1.0, math.log(n), math.log(rho)])
            y.append(math.log(s.rms_error))
    X, Y = np.array(rows), np.array(y)
    coef, *_ = np.linalg.lstsq(X, Y, rcond=None)
    var_y = (2.25 / 6.25) / (2 * K)  # tr(C²)/(2K tr²C) for C ∝ diag(1, 1, ½)
    se = np.sqrt(var_y * np.diag(np.linalg.inv(X.T @ X)))
    assert abs(coef[1] - (-0.5)) <= Z * se[1], (coef, se)
    assert abs(coef[2] - (-1.0)) <= Z * se[2], (coef, se)
    assert abs(coef[0] - math.log(sigma * math.sqrt(5))) <= Z * se[0]


@settings(max_examples=60, deadline=None)
@given(seed=seeds, n=st.integers(3, 12))
def test_the_rule_of_thumb_is_a_lower_bound_met_by_isotropic_sets(seed, n) -> None:
    m = random_rigid_motion(seed, n, 1.0)
    s = noise_study(m.points, m.velocities, 0.01, trials=2, seed=seed)
    assert s.predicted_rms_error >= s.rule_of_thumb * (1 - 1e-12)
    if n >= 4:  # a set with Σ r rᵀ ∝ 1 (three points cannot have one)
        rng = np.random.default_rng(seed)
        r = rng.normal(size=(n, 3))
        r -= r.mean(axis=0)
        r = r @ np.linalg.inv(np.linalg.cholesky(r.T @ r)).T
        iso = noise_study(r, m.velocities, 0.01, trials=2, seed=seed)
        assert iso.predicted_rms_error == pytest.approx(iso.rule_of_thumb, rel=1e-12)


def test_no_noise_gives_the_exact_omega_in_every_trial() -> None:
    m = random_rigid_motion(3, 5, 1.0)
    s = noise_study(m.points, m.velocities, 0.0, trials=10)
    assert np.array_equal(s.estimates, np.broadcast_to(s.omega, (10, 3)))
    assert s.rms_error == 0.0 and s.predicted_rms_error == 0.0


def test_the_default_noise_is_relative_to_the_rms_speed() -> None:
    p = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    v = np.array([[3.0, 0, 4], [0, 0, 5], [0, 5, 0]])  # each of speed 5
    s = noise_study(p, v, 0.1, trials=2)
    assert s.speed_scale == pytest.approx(5.0) and s.sigma == pytest.approx(0.5)


def test_collinear_points_are_refused() -> None:
    p = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    with pytest.raises(CollinearPointsError):
        noise_study(p, np.ones((3, 3)), 0.1, trials=10)


@pytest.mark.parametrize(("kwargs", "where"), [
    ({"relative_noise": -0.1}, "relative_noise"),
    ({"relative_noise": float("nan")}, "relative_noise"),
    ({"relative_noise": 0.1, "trials": 1}, "trials"),
    ({"relative_noise": 0.1, "trials": True}, "trials"),
    ({"relative_noise": 0.1, "trials": 2.5}, "trials"),
    ({"relative_noise": 0.1, "trials": MAX_TRIALS + 1}, "trials"),
    ({"relative_noise": 0.1, "seed": -1}, "seed"),
    ({"relative_noise": 0.1, "speed_scale": 0.0}, "speed_scale"),
])
def test_bad_input_raises_an_input_error_naming_the_value(kwargs, where) -> None:
    m = random_rigid_motion(1, 4, 1.0)
    with pytest.raises(InputError) as err:
        noise_study(m.points, m.velocities, **kwargs)
    assert err.value.where == where


def test_zero_velocities_need_a_speed_scale() -> None:
    m = random_rigid_motion(1, 4, 1.0)
    with pytest.raises(InputError) as err:
        noise_study(m.points, np.zeros((4, 3)), 0.1)
    assert err.value.where == "velocities"
    s = noise_study(m.points, np.zeros((4, 3)), 0.1, trials=5, speed_scale=2.0)
    assert s.sigma == pytest.approx(0.2)


@settings(max_examples=20, deadline=None)
@given(seed=seeds, n=st.integers(3, 12), noise=st.sampled_from([1e-3, 0.05, 0.5]),
       bins=st.integers(1, 60))
def test_the_error_histogram_counts_every_trial_in_its_bin(seed, n, noise, bins) -> None:
    m = random_rigid_motion(seed, n, 1.0)
    s = noise_study(m.points, m.velocities, noise, trials=2000, seed=seed)
    edges, counts = error_histogram(s, bins)
    assert edges.shape == (bins + 1,) and counts.shape == (bins,)
    assert edges[0] == 0.0 and math.isclose(edges[-1], 3 * s.predicted_rms_error)
    assert int(counts.sum()) == s.trials
    norms = np.linalg.norm(s.estimates - s.omega, axis=1)
    inner = norms < edges[-1]
    want, _ = np.histogram(norms[inner], bins=edges)
    want[-1] += int(np.sum(~inner))
    # a norm on a bin edge may fall either side by round-off of the bin index
    assert np.abs(counts - want).sum() <= 2 * np.sum(np.isclose(norms[:, None], edges[1:-1],
                                                                rtol=1e-12, atol=0))


@settings(max_examples=15, deadline=None)
@given(seed=seeds, n=st.integers(3, 12), rho=st.sampled_from([0.01, 1.0, 100.0]),
       noise=st.sampled_from([1e-4, 0.01, 0.3]))
def test_the_rule_ratio_depends_on_the_shape_only(seed, n, rho, noise) -> None:
    """Planar isotropic points: tr J⁻¹ = 5/(nρ²), so the predicted ratio is
    √5 / (3/√2) = √10/3 whatever n, ρ and the noise; the measured one is within its
    statistical tolerance of it."""
    p = planar_isotropic(seed, n, rho)
    v = velocity_field([0.3, -1.0, 0.5], p[0], [1.0, 0.0, 2.0], p)
    s = noise_study(p, v, noise, trials=K, seed=seed)
    C = s.predicted_covariance
    sd_log = math.sqrt(np.trace(C @ C) / (2 * K)) / np.trace(C)
    assert abs(math.log(rule_ratio(s) / (math.sqrt(10) / 3))) < Z * sd_log


def test_the_rule_ratio_and_histogram_without_noise() -> None:
    m = random_rigid_motion(3, 4, 1.0)
    s = noise_study(m.points, m.velocities, 0.0, trials=10, seed=0)
    assert math.isnan(rule_ratio(s))
    edges, counts = error_histogram(s, 5)
    assert edges[-1] == 1.0 and counts[0] == 10
    with pytest.raises(InputError):
        error_histogram(s, 0)
    with pytest.raises(InputError):
        error_histogram(s, 5, upper=-1.0)


@settings(max_examples=15, deadline=None)
@given(seed=seeds, n=st.integers(3, 12), levels=st.lists(
    st.sampled_from([0.0, 1e-4, 0.01, 0.2, 3.0]), min_size=1, max_size=4))
def test_one_draw_rescaled_is_the_study_at_each_level(seed, n, levels) -> None:
    """What the app's slider does: the seeded draws kept, each level's study is exactly the
    one a fresh noise_study gives."""
    m = random_rigid_motion(seed, n, 1.0)
    trials = noise_trials(m.points, m.velocities, trials=300, seed=seed)
    for level in levels:
        a = study_at(trials, level)
        b = noise_study(m.points, m.velocities, level, trials=300, seed=seed)
        assert np.array_equal(a.estimates, b.estimates) and a.rms_error == b.rms_error
        assert np.array_equal(a.covariance, b.covariance) and a.sigma == b.sigma
    with pytest.raises(InputError):
        study_at(trials, -1.0)
