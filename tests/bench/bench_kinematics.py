"""Benchmark of the kinematics core (run by hand; not collected by pytest).

    python tests/bench/bench_kinematics.py [--triples 1000000] [--repeat 7]

Prints, each beside a naive baseline measured in the same run (``naive.py``):
* one full ``analyze`` of 3 points with accelerations (Example 8.3.1), median µs per call,
  against a straightforward implementation of the same result (``naive.py``: one numpy call
  per formula, ``np.linalg.solve`` per system, ``svd``/``cond`` for the degeneracy tests);
* ω for 10⁶ point triples in one batch (solves/s), against a batched ``np.linalg.solve``.
Goals (issues 2 and 6): single analyze ≥ 3.1× faster than its baseline (which builds the same
Analysis, round-off floors included); batch ≥ 2.2×10⁶ solves/s. Runs on one core: set
OMP/OPENBLAS threads to 1 before numpy loads. The load average is printed before and after:
on a shared machine the figures are only comparable at similar loads.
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
sys.path.insert(0, str(Path(__file__).resolve().parent))

from naive import naive_analyze, naive_batch_omega  # noqa: E402

from kinematics import analyze, omega_robust  # noqa: E402

S2, S3, S6 = np.sqrt(2), np.sqrt(3), np.sqrt(6)
PLATE_P = np.array([[0.5, -S3 / 6, 0], [0, S3 / 3, 0], [-0.5, -S3 / 6, 0]])
PLATE_V = np.array([[0, 0, (4 - S2) / 4], [0, 0, (4 - S3) / 4], [0, 0, (4 + S2) / 4]])
PLATE_A = np.array([[-6 + 4 * S3, 12 - 3 * S2, 0], [-(8 * S3 + 3 * S6), -3 * S3, 0],
                    [6 + 4 * S3, -12 + 3 * S2, 0]]) / 24


def per_call_us(fn, calls: int, repeat: int) -> list[float]:
    """Median-ready samples: µs per call over ``calls`` calls, ``repeat`` times."""
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls * 1e6)
    return samples


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--triples", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    print("load average (1, 5, 15 min) before: " + " ".join(f"{x:.2f}" for x in os.getloadavg()))

    ours = analyze(PLATE_P, PLATE_V, PLATE_A)
    base = naive_analyze(PLATE_P, PLATE_V, PLATE_A)
    assert np.allclose(ours.omega, base.omega) and np.allclose(ours.omega_dot, base.omega_dot)

    ours_s, base_s = [], []
    for _ in range(args.repeat):  # interleaved, so load changes hit both alike
        ours_s += per_call_us(lambda: analyze(PLATE_P, PLATE_V, PLATE_A), 500, 1)
        base_s += per_call_us(lambda: naive_analyze(PLATE_P, PLATE_V, PLATE_A), 500, 1)
    m_ours, m_base = statistics.median(ours_s), statistics.median(base_s)
    print(f"single analyze, 3 points + accelerations: {m_ours:8.1f} µs (median)   "
          f"naive baseline {m_base:8.1f} µs   speed-up {m_base / m_ours:4.2f}x   (goal ≥ 3.1x)")

    rng = np.random.default_rng(0)
    n = args.triples
    p = rng.normal(size=(n, 3, 3))
    v = rng.normal(size=(n, 3, 3))
    assert np.allclose(omega_robust(p[:1000], v[:1000]), naive_batch_omega(p[:1000], v[:1000]))
    t_ours, t_base = [], []
    for _ in range(max(3, args.repeat // 2)):
        t0 = time.perf_counter()
        omega_robust(p, v)
        t_ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        naive_batch_omega(p, v)
        t_base.append(time.perf_counter() - t0)
    r_ours, r_base = n / statistics.median(t_ours), n / statistics.median(t_base)
    print(f"batched ω, {n:,} triples:              {r_ours:12,.0f} solves/s   "
          f"np.linalg.solve baseline {r_base:12,.0f} solves/s   speed-up {r_ours / r_base:4.2f}x   "
          f"(goal ≥ 2,200,000/s)")
    print("load average (1, 5, 15 min) after:  " + " ".join(f"{x:.2f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
