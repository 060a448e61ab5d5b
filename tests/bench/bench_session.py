"""Benchmark of one drag step on the server (run by hand; not collected by pytest).

    python tests/bench/bench_session.py [--events 300]

For a few presets, fires gizmo "update" events at a Session bound to a real viser server
(port 0, no browser) and prints the time from the event to the flushed scene and panel
update: analyze + view + panel + flush, median and p95 in ms. The browser sends at most one
pose per 50 ms while dragging, so anything well below that keeps up.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import viser  # noqa: E402

from tests.test_session import fire_gizmo, make_session  # noqa: E402

PRESETS = ["example-8.2.1c", "example-8.3.1", "exercise-8.1", "exercise-8.13"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--events", type=int, default=300)
    args = parser.parse_args()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        for pid in PRESETS:
            with make_session(server, pid) as s:
                tip = s.view.gizmo_position("velocities", 0, s.state)
                fire_gizmo(s, 0, tip, "start")
                for k in range(args.events):
                    fire_gizmo(s, 0, tip + 0.001 * (k + 1) * np.array([0.0, 0.3, 1.0]))
                fire_gizmo(s, 0, tip, "end")
                samples = np.array(s.timing.samples) * 1e3
            mesh = s._body_mesh
            faces = len(mesh.faces) if mesh is not None else 0
            print(f"{pid:16s} ({faces} faces): drag update → flushed scene  median "
                  f"{statistics.median(samples):5.2f} ms   p95 {np.percentile(samples, 95):5.2f} ms"
                  f"   ({len(samples)} events)")
    finally:
        server.stop()


if __name__ == "__main__":
    main()
