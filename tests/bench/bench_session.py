"""Benchmark of one drag step on the server (run by hand; not collected by pytest).

    python tests/bench/bench_session.py [--events 300] [--baseline PATH] [--presets A,B]

For a few presets, fires gizmo "update" events at a Session bound to a real viser server
(port 0, no browser), one after the other (each applied before the next), and prints per drag
update: the time from the event to the flushed scene and panel update (median and p95), the
server CPU it cost (process CPU time / updates: analyze + view + panel + viser's queueing and
sending; the bench's own sizing of the messages is done afterwards, not counted), the
messages it queued and their size on the wire as viser would send them (zstd level 1 msgpack
plus the raw arrays, after viser's merging of messages to the same node; decompressed in
brackets). The browser sends at most one pose per 50 ms while dragging.

Then, for the same presets, the cost of following the client's camera: one label layout per
camera report of an orbit (``View.follow_camera``, each report turned 0.5° about the vertical;
the session lays out at most 10 of them per second per tab): CPU per layout and the messages
it queued ("n/a" for a checkout whose labels do not follow the camera).

``--presets`` names the presets to drive (default: four of the chapter's); the proof demos,
``demo-8.4-orthogonality,example-8.2.1c,demo-8.9-inertia,example-8.3.1``, compare each demo
with the example of the same data (whose identities are not computed: their folder is closed).

``--baseline PATH`` runs the same measurements, in the same run, on another checkout of the
project (e.g. a ``git worktree`` of ``main``) first: the figures to compare with. The core
count and the load average are printed beside every figure.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
PRESETS = ["example-8.2.1c", "example-8.3.1", "exercise-8.1", "exercise-8.13"]


def load_note() -> str:
    one, five, fifteen = os.getloadavg()
    return f"[{os.cpu_count()} cpus, load {one:.2f} {five:.2f} {fifteen:.2f}]"


class Recorder:
    """Every message the server queues, in order."""

    def __init__(self, server: Any) -> None:
        self.messages: list[Any] = []
        ws = server._websock_server
        inner = ws.queue_message

        def queue_message(message: Any) -> None:
            self.messages.append(message)
            inner(message)

        ws.queue_message = queue_message


def wire_size(messages: list[Any]) -> tuple[int, int]:
    """(wire, decompressed) bytes of one update's messages, encoded as viser's producer does
    (a later message to the same node and property replaces an earlier one)."""
    import msgspec
    import zstandard

    latest: dict[Any, Any] = {}
    for m in messages:
        latest.pop(m.redundancy_key(), None)
        latest[m.redundancy_key()] = m
    buffers: list[memoryview] = []
    inner = msgspec.msgpack.encode({
        "messages": tuple(m.as_serializable_dict(buffers) for m in latest.values()),
        "timestampSec": 0.0,
        "binaryBufferLengths": tuple(b.nbytes for b in buffers),
    })
    raw = sum(b.nbytes for b in buffers)
    return 16 + len(zstandard.ZstdCompressor(level=1).compress(inner)) + raw, len(inner) + raw


def measure_camera(s: Any, rec: Recorder, steps: int) -> str:
    view = s.view
    if not hasattr(view, "follow_camera"):
        return "n/a"
    from tests.test_labels import camera_wxyz
    p = view.projection
    target = np.asarray(view.scales.center, float)
    fov = 2 * float(np.arctan(p.tan_half_fov))
    width, height = view.viewport.width, view.viewport.height
    counts = []
    cpu0 = time.process_time()
    for k in range(1, steps + 1):
        a = np.radians(0.5 * k)
        turn = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0],
                         [0.0, 0.0, 1.0]])
        eye = target + turn @ (p.eye - target)
        forward, right, up = turn @ p.forward, turn @ p.right, turn @ p.up
        cam = type(p)(eye, forward, right, up, p.half_height_px, p.tan_half_fov, p.near)
        before = len(rec.messages)
        with s.lock:
            view.follow_camera(eye, camera_wxyz(cam), fov, width, height)
        counts.append(len(rec.messages) - before)
    cpu = (time.process_time() - cpu0) / steps * 1e3
    return f"CPU {cpu:4.2f} ms/layout, {np.mean(counts):4.1f} messages"


def measure(events: int, presets: list[str]) -> None:
    import viser

    from tests.test_session import fire_gizmo, make_session

    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    rec = Recorder(server)
    try:
        for pid in presets:
            with make_session(server, pid) as s:
                if getattr(s, "solving", False):  # an exercise opens in Solve mode: no handles
                    s.to_explore()
                    s.wait_idle()
                kind = "moments" if s.state.wrench else "velocities"
                tip = s.view.gizmo_position(kind, 0, s.state)
                fire_gizmo(s, 0, tip, "start")
                updates = []
                cpu0 = time.process_time()
                for k in range(events):
                    before = len(rec.messages)
                    fire_gizmo(s, 0, tip + 0.001 * (k + 1) * np.array([0.0, 0.3, 1.0]))
                    if hasattr(s, "wait_idle"):
                        s.wait_idle()
                    updates.append(rec.messages[before:])
                cpu = (time.process_time() - cpu0) / events * 1e3
                # Sized after the CPU was taken (the sizing compresses every update).
                counts = [len(update) for update in updates]
                sizes = [wire_size(update) for update in updates]
                fire_gizmo(s, 0, tip, "end")
                samples = np.array(s.timing.samples) * 1e3
                body = getattr(s, "_body", None)  # the baseline has _body_mesh
                mesh = body.mesh if body is not None else getattr(s, "_body_mesh", None)
                faces = 0 if mesh is None else len(mesh.faces)
                camera = measure_camera(s, rec, 100)
            wire = np.array(sizes)
            print(f"  {pid:15s} ({faces:4d} faces): event → flushed  median "
                  f"{statistics.median(samples):5.2f} ms  p95 {np.percentile(samples, 95):5.2f} "
                  f"ms;  CPU {cpu:4.2f} ms/update;  {np.mean(counts):4.1f} messages, "
                  f"{np.mean(wire[:, 0]) / 1024:4.2f} KB wire ({np.mean(wire[:, 1]) / 1024:4.2f} "
                  f"KB) per update  {load_note()}", flush=True)
            print(f"  {'':15s}  camera orbit: {camera}  {load_note()}", flush=True)
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--events", type=int, default=300)
    parser.add_argument("--baseline", type=Path, default=None,
                        help="another checkout of the project to measure first, same run")
    parser.add_argument("--presets", default=",".join(PRESETS),
                        help="comma-separated preset ids to drive")
    parser.add_argument("--here", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.here:
        measure(args.events, [p for p in args.presets.split(",") if p])
        return
    runs = ([("baseline", args.baseline.resolve())] if args.baseline else []) + [("this", ROOT)]
    for what, root in runs:
        print(f"{what}: {root}", flush=True)
        # Each in its own interpreter, importing that tree's modules.
        subprocess.run([sys.executable, str(Path(__file__).resolve()), "--here", "--events",
                        str(args.events), "--presets", args.presets], cwd=root, check=True,
                       stderr=subprocess.DEVNULL, env={**os.environ, "PYTHONPATH": str(root)})


if __name__ == "__main__":
    main()
