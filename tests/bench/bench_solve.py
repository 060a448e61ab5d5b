"""Per-drag cost of Solve mode's additions, in Explore (the exercise section updated on every
render; the derivation section hidden, then shown), and what typesetting every answer and
worked solution of Exercise 8.1 costs (done once per build). Prints the load average.

Run: ``python tests/bench/bench_solve.py``; the baseline is the same drags on main's checkout.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import numpy as np  # noqa: E402
import viser  # noqa: E402

from scenes.session import Session  # noqa: E402
from scenes.solve_html import answer_html, solution_html  # noqa: E402
from tests.test_session import PRESETS, FakeClient, fire_gizmo  # noqa: E402


def main() -> None:
    print("load average", os.getloadavg())
    preset = PRESETS["exercise-8.1"]
    t = time.perf_counter()
    for _ in range(50):
        for part in preset.parts:
            answer_html(part) + solution_html(part)
    ms = (time.perf_counter() - t) / 50 * 1e3
    print(f"typeset every 8.1 answer and solution: {ms:.2f} ms (once per build)")
    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    for pid in ("example-8.2.1c", "exercise-8.1"):
        s = Session(FakeClient(srv), PRESETS, pid)  # type: ignore[arg-type]
        s.wait_idle()
        if s.solving:
            s.to_explore()
            s.wait_idle()
        for show in (False, True):
            s.set_show_derivation(show)
            s.wait_idle()
            tip = s.view.gizmo_position("velocities", 0, s.state)
            times = []
            for k in range(60):
                t = time.perf_counter()
                fire_gizmo(s, 0, tip + 0.01 * np.array([np.cos(k), np.sin(k), 0.3]))
                times.append(time.perf_counter() - t)
            print(f"{pid} (Explore), derivation shown={show}: drag -> idle median "
                  f"{np.median(times) * 1e3:.2f} ms")
        s.close()
    srv.stop()


if __name__ == "__main__":
    main()
