"""Check's CPU cost in the serving process: one typed answer graded (Exercise 8.1's parts).

Prints, per answer, the median and p95 over 200 gradings of the float grammar (what Check
runs) and of the sympy parser that Check used before (same text), and the load average.
Run: ``python tests/bench/bench_check.py``.
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from kinematics.expressions import parse_vector_text  # noqa: E402
from kinematics.grammar_float import read_vector_text  # noqa: E402
from scenes.exercise import grade_part  # noqa: E402
from scenes.presets import load_presets  # noqa: E402

ANSWERS = {"a": "1, 0, 0", "c": "1, 2*sqrt(3)/3, 0", "d": "-2*sqrt(2)/3, 0, -2*sqrt(3)/3",
           "e": "0.25, 0.4330, 0"}


def timed(f: Callable[[], object], n: int = 200) -> tuple[float, float]:
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append((time.perf_counter() - t) * 1e3)
    out.sort()
    return statistics.median(out), out[int(0.95 * n)]


def main() -> None:
    preset = load_presets()["exercise-8.1"]
    print(f"load average {os.getloadavg()[0]:.2f}")
    for label, text in ANSWERS.items():
        grade_part(preset, label, text, earned="abcdef")  # warm the facts
        check = timed(lambda k=label, t=text: grade_part(preset, k, t, earned="abcdef"))
        exact = timed(lambda t=text: parse_vector_text(t, ""))
        floats = timed(lambda t=text: read_vector_text(t, ""))
        print(f"part ({label}) {text!r:32} Check {check[0]:.3f} / {check[1]:.3f} ms "
              f"(float grammar {floats[0]:.3f} ms; the sympy parser it replaced "
              f"{exact[0]:.3f} / {exact[1]:.3f} ms)")


if __name__ == "__main__":
    main()
