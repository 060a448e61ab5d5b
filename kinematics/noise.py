"""Monte-Carlo study of measurement noise: how well ω is determined by noisy velocities.

Gaussian noise of standard deviation σ = ``relative_noise`` × a speed scale (by default the
rms speed of the points, √(Σ‖ṗ_i‖²/n): a sensor whose error is a fraction of what it reads)
is added to every velocity coordinate, independently, in ``trials`` trials: the noise of
trial k is σ·η[k], η = ``Generator.standard_normal((trials, n, 3))`` of the seeded
``numpy.random.Generator`` (the same seed gives the same study). ω of each trial is the
least-squares estimate (8.20) of the noisy data. The points are the same in every trial, so
J is factored once and each trial costs one small matrix product: ω_k = ω + J⁻¹ Σ r_i × σ
η_ik, exactly the estimate the batched :func:`~kinematics.velocity.omega_robust` gives for
ṗ_i + σ η_ik (the tests hold the two to each other; the benchmark times both).

The prediction. The estimate is linear in the velocities: ω_k − ω = J⁻¹ Σ r_i × η_ik (the
noise's mean drops out, Σ r_i = 0), so it is unbiased with covariance

    Cov(ω_k) = σ² J⁻¹ (Σ_i [r_i]ₓ[r_i]ₓᵀ) J⁻¹ = σ² J⁻¹,   since Σ_i [r_i]ₓ[r_i]ₓᵀ = J (8.19b),

and its rms error is σ √tr(J⁻¹). With ρ the points' rms distance from their centroid
(tr J = 2nρ²), tr(J⁻¹) ≥ 9 / tr J, equality for an isotropic set (J ∝ 1): the rule of thumb

    rms error ≥ (3/√2) σ / (ρ √n),

error ∝ noise / √(number of points) and ∝ 1 / spread, attained when the points are spread
alike in every direction (and worse, by √(tr J · tr J⁻¹)/3, the more they bunch towards a
line or a plane).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kinematics.errors import InputError
from kinematics.matrices import J_matrix, R_matrix, as_point_array, cross_product_matrix
from kinematics.velocity import omega_robust

MAX_TRIALS = 200_000
"""More trials than this in one study is refused: the noise takes 24 bytes per trial and point
(58 MB for 12 points at the limit)."""


@dataclass(frozen=True, slots=True)
class NoiseStudy:
    """The outcome of :func:`noise_study` (module docs for the formulas)."""

    trials: int
    relative_noise: float
    speed_scale: float
    sigma: float
    """σ = relative_noise × speed_scale, per velocity coordinate."""
    omega: np.ndarray
    """ω of the noise-free data (8.20)."""
    estimates: np.ndarray
    """(trials, 3) ω of each noisy trial."""
    mean: np.ndarray
    covariance: np.ndarray
    """The estimates' sample covariance (3, 3)."""
    predicted_covariance: np.ndarray
    """σ² J⁻¹."""
    rms_error: float
    """√(mean_k ‖ω_k − ω‖²)."""
    predicted_rms_error: float
    """σ √tr(J⁻¹)."""
    spread: float
    """ρ = ‖P‖_F / √n, the points' rms distance from their centroid."""
    rule_of_thumb: float
    """(3/√2) σ / (ρ √n): the rms error of an isotropic set with the same n and ρ, a lower
    bound of ``predicted_rms_error``."""


def _rng(seed: int | np.random.Generator) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0:
        return np.random.default_rng(int(seed))
    raise InputError(f"expected a non-negative integer seed or a numpy Generator, got {seed!r}",
                     "seed")


@dataclass(frozen=True, slots=True)
class NoiseTrials:
    """The noisy trials of one data set and seed per unit of noise (:func:`noise_trials`):
    the estimates at a noise level are ω + σ·(these errors), so a change of the level alone
    costs a scaling (:func:`study_at`), not a new draw."""

    trials: int
    speed_scale: float
    omega: np.ndarray
    unit_errors: np.ndarray
    """(trials, 3): J⁻¹ Σ r_i × η_ik on the offsets scaled by 2^-``exponent``."""
    exponent: int
    J_inv_scaled: np.ndarray
    """J⁻¹ of the scaled offsets (J⁻¹ itself is this times 2^(-2·exponent))."""
    spread: float
    n: int


def noise_trials(points: object, velocities: object, *, trials: int = 10_000,
                 seed: int | np.random.Generator = 0,
                 speed_scale: float | None = None) -> NoiseTrials:
    """The seeded trials of :func:`noise_study` before a noise level is chosen (same
    validation and errors, except the noise level's)."""
    p = as_point_array(points, "points")
    v = as_point_array(velocities, "velocities", 1)
    if p.ndim != 2:
        raise InputError(f"expected shape (n, 3), got {p.shape}", "points")
    if v.shape != p.shape:
        raise InputError(f"expected {p.shape[0]} velocities (one per point), got shape "
                         f"{v.shape}", "velocities")
    if (not isinstance(trials, (int, np.integer)) or isinstance(trials, bool)
            or not 2 <= trials <= MAX_TRIALS):
        raise InputError(f"expected a whole number of trials from 2 to {MAX_TRIALS:,}, got "
                         f"{trials!r}", "trials")
    n = p.shape[0]
    if speed_scale is None:
        speed_scale = float(np.sqrt(np.sum(v * v) / n))
        if speed_scale == 0.0:
            raise InputError("every velocity is zero, so there is no speed to take the noise "
                             "relative to: give speed_scale", "velocities")
    elif (not isinstance(speed_scale, (int, float)) or not math.isfinite(speed_scale)
          or speed_scale <= 0):
        raise InputError(f"expected a positive finite speed, got {speed_scale!r}", "speed_scale")
    omega = omega_robust(p, v)  # raises CollinearPointsError
    # J and the map η ↦ J⁻¹ Σ r_i × η_i on offsets scaled exactly to size ~1 (no overflow)
    r = p - p.mean(axis=0)
    e = int(np.frexp(np.abs(r).max())[1])
    r_s = np.ldexp(r, -e)
    J_s = J_matrix(R_matrix(r_s.T))
    J_inv_s = np.linalg.inv(J_s)
    # δω = Σ_i J⁻¹[r_i]ₓ η_i: the rows of Mt (3n, 3) are the columns of the J⁻¹[r_i]ₓ
    Mt = np.ascontiguousarray(np.swapaxes(J_inv_s @ cross_product_matrix(r_s), -1, -2)
                              .reshape(3 * n, 3))
    rng = _rng(seed)
    eta = rng.standard_normal((int(trials), n, 3))
    unit = eta.reshape(int(trials), 3 * n) @ Mt
    return NoiseTrials(trials=int(trials), speed_scale=float(speed_scale), omega=omega,
                       unit_errors=unit, exponent=e, J_inv_scaled=J_inv_s,
                       spread=math.sqrt(float(np.sum(r * r)) / n), n=n)


def study_at(trials: NoiseTrials, relative_noise: float) -> NoiseStudy:
    """The study of ``trials`` at a noise level (``relative_noise`` × the speed scale)."""
    if (not isinstance(relative_noise, (int, float)) or isinstance(relative_noise, bool)
            or not math.isfinite(relative_noise) or relative_noise < 0):
        raise InputError(f"expected a finite noise level ≥ 0, got {relative_noise!r}",
                         "relative_noise")
    sigma = float(relative_noise) * trials.speed_scale
    e = trials.exponent
    with np.errstate(over="ignore"):
        k = np.ldexp(sigma, -e)  # σ / 2^e: ω's error per unit of noise
        if not math.isfinite(k):
            raise InputError("the noise's effect on ω is beyond the float64 range: the "
                             "velocities are too large for the points' spread", "relative_noise")
    err = trials.unit_errors * k
    estimates = trials.omega + err
    mean = estimates.mean(axis=0)
    dev = estimates - mean
    cov = dev.T @ dev / (trials.trials - 1)
    J_inv_diag = np.ldexp(trials.J_inv_scaled, -2 * e)
    rho, n = trials.spread, trials.n
    return NoiseStudy(
        trials=trials.trials, relative_noise=float(relative_noise),
        speed_scale=trials.speed_scale, sigma=sigma, omega=trials.omega, estimates=estimates,
        mean=mean, covariance=cov, predicted_covariance=sigma * sigma * J_inv_diag,
        rms_error=float(np.sqrt(np.mean(np.sum(err * err, axis=1)))),
        predicted_rms_error=sigma * math.sqrt(float(np.trace(J_inv_diag))),
        spread=rho, rule_of_thumb=3.0 / math.sqrt(2.0) * sigma / (rho * math.sqrt(n)),
    )


def noise_study(points: object, velocities: object, relative_noise: float, *,
                trials: int = 10_000, seed: int | np.random.Generator = 0,
                speed_scale: float | None = None) -> NoiseStudy:
    """Estimate ω from ``trials`` noisy copies of the velocities (module docs):
    :func:`study_at` of :func:`noise_trials`.

    Raises :class:`InputError` for malformed input (a negative or non-finite noise, a trial
    count outside 2 … MAX_TRIALS, no speed scale when every velocity is zero) and
    :class:`~kinematics.errors.CollinearPointsError` for collinear points (ω undetermined)."""
    if (not isinstance(relative_noise, (int, float)) or isinstance(relative_noise, bool)
            or not math.isfinite(relative_noise) or relative_noise < 0):
        raise InputError(f"expected a finite noise level ≥ 0, got {relative_noise!r}",
                         "relative_noise")
    return study_at(noise_trials(points, velocities, trials=trials, seed=seed,
                                 speed_scale=speed_scale), relative_noise)


def error_histogram(study: NoiseStudy, bins: int = 40, upper: float | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The trials' errors ‖ω_k − ω‖ counted in ``bins`` equal bins on [0, ``upper``]: returns
    (edges (bins + 1,), counts (bins,)), the counts summing to ``study.trials`` (an error
    beyond ``upper`` is counted in the last bin). ``upper`` defaults to 3 × the predicted
    rms error (σ √tr J⁻¹), or 1 when there is no noise."""
    if not isinstance(bins, int) or isinstance(bins, bool) or not 1 <= bins <= 10_000:
        raise InputError(f"expected a whole number of bins from 1 to 10000, got {bins!r}",
                         "bins")
    if upper is None:
        upper = 3.0 * study.predicted_rms_error or 1.0
    elif not isinstance(upper, (int, float)) or not math.isfinite(upper) or upper <= 0:
        raise InputError(f"expected a positive finite upper bound, got {upper!r}", "upper")
    dev = study.estimates - study.omega
    norms = np.sqrt(np.einsum("ij,ij->i", dev, dev))
    edges = np.linspace(0.0, float(upper), bins + 1)
    k = np.minimum((norms * (bins / float(upper))).astype(np.int64), bins - 1)
    return edges, np.bincount(k, minlength=bins)


def rule_ratio(study: NoiseStudy) -> float:
    """The measured rms error over the rule of thumb (3/√2) σ / (ρ √n): near 1 for points
    spread alike in every direction, larger the flatter (or thinner) they lie; the same at any
    noise level, number of points or size for one shape of the point set (the rule's
    content). NaN without noise."""
    if study.rule_of_thumb == 0.0:
        return math.nan
    return study.rms_error / study.rule_of_thumb


__all__ = ["MAX_TRIALS", "NoiseStudy", "NoiseTrials", "error_histogram", "noise_study",
           "noise_trials", "rule_ratio", "study_at"]
