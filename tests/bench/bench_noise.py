"""Benchmark of the Monte-Carlo noise study (run by hand; not collected by pytest).

    python tests/bench/bench_noise.py [--trials 10000] [--repeat 9]

For n = 3, 6, 12 points, the median time of one update — :func:`kinematics.noise.noise_study`
with 10⁴ trials (noise drawn, every trial's ω, covariance and errors) — beside, measured in the
same run:
* the same trials through the batched core, ``omega_robust`` on the (trials, n, 3) noisy
  velocities (J formed per trial), noise drawn alike;
* a naive baseline: a per-trial ``np.linalg.lstsq`` of the 3n × 6 system
  [1  −[r_i]ₓ][v; ω] = ṗ_i on 1000 trials, scaled to the trial count.
Goal (issue 10): one update < 20 ms on one core. OMP/OPENBLAS threads are set to 1 before
numpy loads; the load average (before and after) and the core count are printed: on a shared
machine the figures are only comparable at similar loads.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from kinematics.matrices import cross_product_matrix  # noqa: E402
from kinematics.noise import noise_study  # noqa: E402
from kinematics.velocity import omega_robust  # noqa: E402

BASELINE_TRIALS = 1000


def _points(n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(n)
    p = rng.normal(size=(n, 3))
    w, v0 = np.array([0.3, -0.2, 1.0]), np.array([0.5, 0.1, 0.0])
    return p, v0 + np.cross(w, p - p[0])


def _core_path(p: np.ndarray, v: np.ndarray, sigma: float, trials: int) -> np.ndarray:
    eta = np.random.default_rng(0).standard_normal((trials, p.shape[0], 3))
    return omega_robust(np.broadcast_to(p, eta.shape), v + sigma * eta)


def _naive(p: np.ndarray, v: np.ndarray, sigma: float, trials: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    r = p - p.mean(axis=0)
    A = np.concatenate([np.hstack([np.eye(3), -cross_product_matrix(ri)]) for ri in r])
    out = np.empty((trials, 3))
    for k in range(trials):
        noisy = v + sigma * rng.standard_normal(v.shape)
        out[k] = np.linalg.lstsq(A, noisy.reshape(-1), rcond=None)[0][3:]
    return out


def _median_ms(fn, repeat: int) -> float:
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trials", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"cores available: {cores} (numpy on 1 thread); load average (1, 5, 15 min) before: "
          + " ".join(f"{x:.2f}" for x in os.getloadavg()))
    K = args.trials
    for n in (3, 6, 12):
        p, v = _points(n)
        s = noise_study(p, v, 0.01, trials=K)
        core = _core_path(p, v, s.sigma, K)
        assert abs(np.sqrt(np.mean(np.sum((core - s.omega) ** 2, 1))) / s.predicted_rms_error
                   - 1) < 0.1
        base = _naive(p, v, s.sigma, 50)
        assert np.all(np.isfinite(base))
        t_ours = _median_ms(lambda p=p, v=v: noise_study(p, v, 0.01, trials=K), args.repeat)
        t_core = _median_ms(lambda p=p, v=v, s=s: _core_path(p, v, s.sigma, K),
                            max(3, args.repeat // 2))
        t_base = _median_ms(lambda p=p, v=v, s=s: _naive(p, v, s.sigma, BASELINE_TRIALS),
                            3) * K / BASELINE_TRIALS
        print(f"n = {n:2d}: one {K:,}-trial update {t_ours:7.2f} ms (median; goal < 20 ms)   "
              f"via omega_robust {t_core:7.2f} ms   per-trial lstsq baseline {t_base:8.1f} ms "
              f"(scaled from {BASELINE_TRIALS})   speed-up {t_base / t_ours:5.0f}x")
    print("load average (1, 5, 15 min) after:  " + " ".join(f"{x:.2f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
