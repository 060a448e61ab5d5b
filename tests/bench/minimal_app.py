"""Minimal viser app: the reference the load goals of issue 7 are stated against.

    python tests/bench/minimal_app.py [--host 127.0.0.1] [--port 8090]

The same kinds of panel and scene elements as ``app.py``, one set per browser tab, with
trivial math: three points, a velocity arrow from each point to its drag handle, the triangle
of the points (line segments), a label per point and per arrow; a "Preset" dropdown, one text
field per velocity (``ṗ1``, ``ṗ2``, ``ṗ3``: three comma-separated numbers) and a results HTML
block (``class="k8-results"``) that shows the velocities. Dragging a handle moves its arrow,
its field and the results; typing a vector moves the arrow and the handle. Every update is
sent as one atomic group and flushed, as the app does. No sympy, no label layout.
"""

from __future__ import annotations

import argparse
import html
import signal
import sys
import threading
from typing import Any

import numpy as np
import viser

PRESETS = {
    "triangle": np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]]),
    "wide triangle": np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.5, 0.5]]),
}
VELOCITIES = np.array([[1.0, 1.0, 0.0], [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]])
SCALE = 0.5
"""Drawn arrow length per unit velocity."""
BLUE = (0, 92, 145)
ORANGE = (230, 159, 0)


def fmt(values: np.ndarray) -> str:
    return ", ".join(f"{float(x):.4g}" for x in values)


def parse(text: str) -> np.ndarray:
    """Three comma-separated numbers (plain floats: the reference does no exact math)."""
    parts = text.split(",")
    if len(parts) != 3:
        raise ValueError(f"expected 3 numbers separated by commas, got {len(parts)}")
    values = np.array([float(p) for p in parts])
    if not np.all(np.isfinite(values)):
        raise ValueError("every component must be a finite number")
    return values


class MinimalSession:
    """One tab: its data, scene nodes and panel, updated in place."""

    def __init__(self, client: viser.ClientHandle) -> None:
        self.client = client
        self.lock = threading.Lock()
        self.points = PRESETS["triangle"].copy()
        self.velocities = VELOCITIES.copy()
        self.error = ""
        scene, gui = client.scene, client.gui
        scene.set_up_direction("+z")
        scene.add_frame("/world", axes_length=0.3, axes_radius=0.008)
        scene.add_grid("/grid", width=4.0, height=4.0, cell_size=0.25, plane="xy")
        self.preset = gui.add_dropdown("Preset", options=tuple(PRESETS),
                                       initial_value="triangle")
        self.preset.on_update(self._on_preset)
        self.header = gui.add_html("<div><b>Minimal reference app</b> (issue 7)</div>")
        self.results = gui.add_html("")
        with gui.add_folder("Data (editable)"):
            self.fields: list[Any] = []
            for i in range(3):
                field = gui.add_text(f"ṗ{i + 1}", initial_value=fmt(self.velocities[i]))
                field.on_update(self._field_callback(i))
                self.fields.append(field)
        self.triangle = scene.add_line_segments(
            "/min/triangle", self._triangle(), (120, 120, 120), thickness=2.0)
        self.arrows, self.labels, self.arrow_labels, self.gizmos = [], [], [], []
        self.spheres: list[Any] = []
        for i in range(3):
            p = self.points[i]
            self.spheres.append(scene.add_icosphere(
                f"/min/point/{i}", radius=0.03, color=(64, 64, 64), position=tuple(p)))
            self.labels.append(scene.add_label(f"/min/label/{i}", f"P{i + 1}", position=p))
            self.arrows.append(scene.add_arrows(
                f"/min/vec/{i}", self._segment(i), BLUE, shaft_radius=0.01,
                head_radius=0.03, head_length=0.06))
            self.arrow_labels.append(scene.add_label(
                f"/min/vec_label/{i}", f"ṗ{i + 1}", position=self._tip(i)))
            gizmo = scene.add_transform_controls(
                f"/min/gizmo/{i}", scale=0.2, disable_rotations=True, position=self._tip(i))
            gizmo.on_update(self._gizmo_callback(i))
            self.gizmos.append(gizmo)
        self.omega = scene.add_arrows("/min/sum", self._sum_segment(), ORANGE,
                                      shaft_radius=0.015, head_radius=0.04, head_length=0.08)
        self.render(refresh_fields=False)

    # ---- geometry (trivial) --------------------------------------------------------------

    def _tip(self, i: int) -> np.ndarray:
        return self.points[i] + SCALE * self.velocities[i]

    def _segment(self, i: int) -> np.ndarray:
        return np.array([[self.points[i], self._tip(i)]], dtype=np.float32)

    def _triangle(self) -> np.ndarray:
        p = self.points
        return np.array([[p[0], p[1]], [p[1], p[2]], [p[2], p[0]]], dtype=np.float32)

    def _sum_segment(self) -> np.ndarray:
        c = self.points.mean(axis=0)
        return np.array([[c, c + SCALE * self.velocities.mean(axis=0)]], dtype=np.float32)

    # ---- callbacks (viser thread pool) ---------------------------------------------------

    def _gizmo_callback(self, i: int) -> Any:
        def callback(event: Any) -> None:
            if event.client is None or event.phase == "start":
                return
            with self.lock:
                self.velocities[i] = (np.asarray(event.target.position, float)
                                      - self.points[i]) / SCALE
                self.error = ""
                self.render(refresh_fields=True, moved=i)

        return callback

    def _field_callback(self, i: int) -> Any:
        def callback(event: Any) -> None:
            if event.client is None:
                return
            with self.lock:
                try:
                    self.velocities[i] = parse(event.target.value)
                    self.error = ""
                except ValueError as exc:
                    self.error = f"ṗ{i + 1}: {exc}"
                self.render(refresh_fields=False)

        return callback

    def _on_preset(self, event: Any) -> None:
        if event.client is None:
            return
        with self.lock:
            self.points = PRESETS[self.preset.value].copy()
            self.velocities = VELOCITIES.copy()
            self.error = ""
            with self.client.atomic():
                for i in range(3):
                    self.spheres[i].position = tuple(self.points[i])
                    self.labels[i].position = tuple(self.points[i])
            self.render(refresh_fields=True)

    # ---- update --------------------------------------------------------------------------

    def results_html(self) -> str:
        rows = "".join(
            f"<tr><th>ṗ{i + 1}</th><td>({html.escape(fmt(v))})</td></tr>"
            for i, v in enumerate(self.velocities))
        mean = html.escape(fmt(self.velocities.mean(axis=0)))
        error = f'<p class="error">⚠ {html.escape(self.error)}</p>' if self.error else ""
        return (f'<div class="k8-results"><table class="results">{rows}'
                f"<tr><th>mean</th><td>({mean})</td></tr></table>{error}</div>")

    def render(self, *, refresh_fields: bool, moved: int | None = None) -> None:
        with self.client.atomic():
            self.triangle.points = self._triangle()
            for i in range(3):
                self.arrows[i].points = self._segment(i)
                self.arrow_labels[i].position = tuple(self._tip(i))
                if i != moved:
                    self.gizmos[i].position = tuple(self._tip(i))
                if refresh_fields:
                    self.fields[i].value = fmt(self.velocities[i])
            self.omega.points = self._sum_segment()
            self.results.content = self.results_html()
        self.client.flush()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Minimal viser reference app (issue 7).")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8090)
    args = parser.parse_args(argv)
    stop = threading.Event()
    for signum in (signal.SIGTERM, signal.SIGINT):  # both stop it cleanly
        signal.signal(signum, lambda *_: stop.set())
    server = viser.ViserServer(host=args.host, port=args.port, verbose=False)
    if server.get_port() != args.port:
        server.stop()
        print(f"minimal_app.py: error: port {args.port} is in use", file=sys.stderr)
        return 2
    sessions: dict[int, MinimalSession] = {}
    lock = threading.Lock()

    @server.on_client_connect
    def _connect(client: viser.ClientHandle) -> None:
        session = MinimalSession(client)
        with lock:
            sessions[client.client_id] = session

    @server.on_client_disconnect
    def _disconnect(client: viser.ClientHandle) -> None:
        with lock:
            sessions.pop(client.client_id, None)

    print(f"minimal app: http://{args.host}:{args.port}", flush=True)
    stop.wait()
    server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
