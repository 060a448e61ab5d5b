"""Benchmark of the lab's updates on the server (run by hand; not collected by pytest).

    python tests/bench/bench_lab.py [--updates 40]

On Example 8.3.1 with 3, 6 and 12 points (points added through the Points folder), a Session
bound to a real viser server (port 0, no browser):
* a noise-slider change (10⁴ trials): the callback → the study at the new level (the seeded
  draws of these data kept: only rescaled), histogram, cloud and panel updated, flushed
  (median wall time and CPU per update, wire bytes), beside a whole new study
  (:func:`kinematics.noise.noise_study`: draws and estimates, what a change of the data or
  the seed costs, and what the slider cost before the draws were kept), same run;
* a drag step with the study on (recomputed for the new data) and off;
* adding one point (fields, nodes, handle created; everything recomputed).
OMP/OPENBLAS threads are set to 1; the load average is printed with every line.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import contextlib  # noqa: E402
import io  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.bench.bench_session import Recorder, load_note, wire_size  # noqa: E402


def _timed(fn, repeat: int) -> tuple[float, float]:
    """(median wall ms, mean CPU ms) of ``fn`` over ``repeat`` calls."""
    walls = []
    cpu0 = time.process_time()
    for k in range(repeat):
        t0 = time.perf_counter()
        fn(k)
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls) * 1e3, (time.process_time() - cpu0) / repeat * 1e3


def _measure(s, rec, n: int, updates: int, add_ms: float) -> None:
    from kinematics.noise import noise_study
    from scenes.lab import TRIALS
    from tests.test_session import fire_gizmo

    cb = s.lab.panel.callbacks
    p, v = s.state.points(), s.state.array("velocities")
    core, core_cpu = _timed(lambda k: noise_study(p, v, 0.01 + 0.001 * k, trials=TRIALS,
                                                  seed=0), updates)
    sizes = []

    def slider(k: int) -> None:
        before = len(rec.messages)
        cb.noise(1.0 + 0.5 * (k % 30))
        s.wait_idle()
        sizes.append(wire_size(rec.messages[before:])[0])

    wall, cpu = _timed(slider, updates)
    tip = s.view.gizmo_position("points", 0, s.state)

    def drag(k: int) -> None:
        fire_gizmo(s, 0, tip + 0.001 * (k + 1) * np.array([0.0, 0.3, 1.0]))

    s.set_drag_mode("points")
    s.wait_idle()
    fire_gizmo(s, 0, tip, "start")
    drag_on, cpu_on = _timed(drag, updates)
    cb.noise(0.0)
    s.wait_idle()
    drag_off, cpu_off = _timed(drag, updates)
    fire_gizmo(s, 0, tip, "end")
    s.set_drag_mode("velocities")
    s.wait_idle()
    add = f"; adding the last point {add_ms:5.1f} ms" if n > 3 else ""
    print(f"n = {n:2d}: noise-slider update {wall:5.1f} ms (CPU {cpu:5.1f} ms, "
          f"{np.mean(sizes) / 1024:4.1f} KB wire); a new study (noise_study) {core:5.1f} ms "
          f"(CPU {core_cpu:5.1f}); drag step with the study on {drag_on:5.1f} ms (CPU "
          f"{cpu_on:5.1f}), off {drag_off:5.1f} ms (CPU {cpu_off:5.1f}){add}  {load_note()}",
          flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--updates", type=int, default=40)
    args = parser.parse_args()
    import viser

    from scenes.lab import TRIALS
    from tests.test_session import make_session

    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    rec = Recorder(server)
    extra = ["0, 0, 0.5", "0.2, 0.1, -0.3", "-0.3, 0.2, 0.4", "0.1, -0.4, 0.2", "0.4, 0.4, 0",
             "-0.2, -0.3, -0.2", "0.3, -0.1, 0.6", "-0.4, 0.1, -0.5", "0, 0.3, 0.3"]
    print(f"cores {os.cpu_count()}; {TRIALS:,} trials per noise update", flush=True)
    try:
        with make_session(server, "example-8.3.1") as s:
            add_ms = 0.0
            for n in (3, 6, 12):
                while s.state.n < n:
                    t0 = time.perf_counter()
                    s.lab.panel.callbacks.add_point(extra[s.state.n - 3])
                    s.wait_idle()
                    add_ms = (time.perf_counter() - t0) * 1e3
                _measure(s, rec, n, args.updates, add_ms)
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


if __name__ == "__main__":
    main()
