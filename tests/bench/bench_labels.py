"""Benchmark of the label layout alone (run by hand; not collected by pytest).

    python tests/bench/bench_labels.py [--repeat 300] [--baseline PATH]

For a few presets (Explore: every label shown), takes the labels the view lays out at the
opening camera, with the arrows and the drag handles' arrows that they keep clear of (lines;
a baseline without line obstacles lays the labels out without them), and times
``scenes.labels.layout_labels`` on them: at the opening camera and
for an orbit (a camera turned 0.5° per layout about the vertical through the body's centre).
``--baseline PATH``: the same inputs (anchor, size, preferred side) laid out, in the same
run, by the ``scenes/labels.py`` of another checkout (e.g. ``git archive main``). Load average
beside every figure.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import io
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
PRESETS = ["example-8.2.1a", "example-8.3.1", "exercise-8.1", "exercise-8.13"]


def load_note() -> str:
    one, five, fifteen = os.getloadavg()
    return f"[{os.cpu_count()} cpus, load {one:.2f} {five:.2f} {fifteen:.2f}]"


def module_at(path: Path) -> Any:
    spec = importlib.util.spec_from_file_location(f"labels_{abs(hash(path))}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def orbit(mod: Any, p: Any, target: np.ndarray, k: int) -> Any:
    a = np.radians(0.5 * k)
    turn = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0],
                     [0.0, 0.0, 1.0]])
    return mod.Projection(target + turn @ (p.eye - target), turn @ p.forward, turn @ p.right,
                          turn @ p.up, p.half_height_px, p.tan_half_fov, p.near)


def time_layout(mod: Any, inputs: list[tuple], p: Any, viewport: Any, headline: Any,
                lines: list[tuple], target: np.ndarray, repeat: int) -> tuple[float, float]:
    labels = [mod.Label(*args) for args in inputs]
    kw = {"lines": [mod.FixedSegment(*args) for args in lines]} if lines else {}
    view = mod.Viewport(viewport.width, viewport.height, viewport.right_limit)
    head = None if headline is None else mod.Headline(*headline)
    proj = mod.Projection(p.eye, p.forward, p.right, p.up, p.half_height_px, p.tan_half_fov,
                          p.near)
    t = time.process_time()
    for _ in range(repeat):
        mod.layout_labels(labels, proj, view, headline=head, **kw)
    still = (time.process_time() - t) / repeat * 1e3
    cams = [orbit(mod, proj, target, k) for k in range(1, repeat + 1)]
    t = time.process_time()
    for cam in cams:
        mod.layout_labels(labels, cam, view, headline=head, **kw)
    moving = (time.process_time() - t) / repeat * 1e3
    return still, moving


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=300)
    parser.add_argument("--baseline", type=Path, default=None)
    args = parser.parse_args()
    import viser

    from tests.test_session import make_session

    mods = [("this", module_at(ROOT / "scenes" / "labels.py"))]
    if args.baseline is not None:
        mods.insert(0, ("baseline", module_at(args.baseline / "scenes" / "labels.py")))
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        for pid in PRESETS:
            with make_session(server, pid) as s:
                if s.solving:
                    s.to_explore()
                    s.wait_idle()
                v = s.view
                _, labels, headline, handles, arrows = v._layout_input
                inputs = [(lab.anchor, lab.size, lab.first) for lab in labels]
                # The arrows and the drag handles' arrows, which the labels keep clear of.
                lines = [(f.start, f.end, f.radius, f.half_px)
                         for f in v._handle_obstacles(handles) + arrows]
                head = None if headline is None else (headline.size, headline.content,
                                                      headline.centre_of, headline.depth_at)
                target = np.asarray(v.scales.center, float)
                for what, mod in mods:
                    kept = lines if hasattr(mod, "FixedSegment") else []
                    still, moving = time_layout(mod, inputs, v.projection, v.viewport, head,
                                                kept, target, args.repeat)
                    print(f"  {pid:15s} {what:8s} {len(inputs):2d} labels, {len(kept):2d} "
                          f"lines kept clear of: layout "
                          f"{still:5.3f} ms at the opening camera, {moving:5.3f} ms per "
                          f"orbit step (CPU)  {load_note()}", flush=True)
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


if __name__ == "__main__":
    main()
