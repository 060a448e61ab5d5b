"""Benchmark of Solve mode's server-side work (run by hand; not collected by pytest).

    python tests/bench/bench_grading.py [--repeat 7]

Prints, each beside a baseline measured in the same run, and the load average:
* grading one answer (``scenes.exercise.grade_part``, Exercise 8.1 (d), the key cached) against
  parsing the same text alone (``parse_vector_text``): what Check costs beyond reading the field;
* the float derivation (what Explore redoes while a point is dragged) against one
  ``kinematics.analyze`` of the same data (Example 8.3.1, with accelerations);
* the exact derivation of every preset (what a worker process computes once per exact input),
  median seconds, against the exact ω̇ of ``kinematics.symbolic`` for the same data.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import sympy  # noqa: E402

from kinematics import analyze  # noqa: E402
from kinematics.derivation import derive  # noqa: E402
from kinematics.expressions import parse_vector_text  # noqa: E402
from kinematics.symbolic import exact_omega, exact_omega_dot  # noqa: E402
from scenes.exercise import answer_key, grade_part  # noqa: E402
from scenes.presets import load_presets  # noqa: E402


def median_us(fn: Callable[[], object], calls: int, repeat: int) -> float:
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    presets = load_presets()
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    tetra = presets["exercise-8.1"]
    text = "-2*sqrt(2)/3, 0, -2*sqrt(3)/3"
    answer_key(tetra, "d")  # warm the per-preset cache (analysis, body)
    graded = median_us(lambda: grade_part(tetra, "d", text), 200, args.repeat)
    parsed = median_us(lambda: parse_vector_text(text, "ω"), 200, args.repeat)
    print(f"grade one answer      {graded:9.1f} µs   parse alone {parsed:9.1f} µs   "
          f"ratio {graded / parsed:.2f}")

    plate = presets["example-8.3.1"]
    assert plate.velocities is not None and plate.accelerations is not None
    p, v, a = plate.points.tolist(), plate.velocities.tolist(), plate.accelerations.tolist()
    floats = median_us(lambda: derive(p, v, a), 50, args.repeat)
    core = median_us(lambda: analyze(plate.points, plate.velocities, plate.accelerations), 200,
                     args.repeat)
    print(f"float derivation      {floats:9.1f} µs   analyze     {core:9.1f} µs   "
          f"ratio {floats / core:.1f}")

    print("exact derivation, per preset (s)        exact ω (and ω̇) of symbolic (s)")
    for pid, pr in presets.items():
        field = pr.velocities_text if pr.moments is None else pr.moments_text
        kind = "motion" if pr.moments is None else "wrench"
        sympy.core.cache.clear_cache()  # each figure from a cold cache: sympy memoizes
        t0 = time.perf_counter()
        d = derive(pr.points_text, field, pr.accelerations_text, kind=kind)
        exact_s = time.perf_counter() - t0
        sympy.core.cache.clear_cache()
        t0 = time.perf_counter()
        exact_field = pr.velocities_exact if pr.moments is None else pr.moments_exact
        w = exact_omega(pr.points_exact, exact_field)
        if pr.accelerations_exact is not None and w is not None:
            exact_omega_dot(pr.points_exact, exact_field, pr.accelerations_exact, w)
        base_s = time.perf_counter() - t0
        print(f"  {pid:26s} {exact_s:6.3f}{'' if d.exact else ' (fell back)':12s}"
              f"   {base_s:6.3f}")
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
