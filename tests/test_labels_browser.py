"""The scene's labels as a browser shows them: apart and on screen for every preset, at the
opening camera and after the student orbits (headless chromium, playwright).

Scene labels are drawn in the WebGL canvas, so their boxes are not in the page: the server
runs in this process and the test reads, from the session, where every shown label is and
with what font scale, projects it with the camera the browser reported (position,
orientation, field of view, viewport size: :meth:`scenes.labels.Projection.from_camera`),
and takes its size from the text as the browser measures it in viser's label font (a 12 px
em per unit of scale, a padding of a fifth of a line, as viser's label renderer draws it).
Two viewports: 1920×1080 in presentation mode (a projector) and 1280×720 (a laptop).
Screenshots: ``tests/screenshots/labels-<size>-<preset>-{open,orbit}.png``.
"""

from __future__ import annotations

import contextlib
import io
import threading
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
import viser

from app import STYLE
from scenes.labels import Projection, Viewport
from scenes.presets import load_presets
from scenes.session import Session
from tests.conftest import dismiss_webgl_notice

pytestmark = pytest.mark.browser

PRESETS = load_presets()
SIZES = {"1920x1080": ({"width": 1920, "height": 1080}, True),
         "1280x720": ({"width": 1280, "height": 720}, False)}
FONT_STACK = ('-apple-system, BlinkMacSystemFont, "Segoe UI", "Roboto", "Helvetica Neue", '
              "Arial, sans-serif")
"""viser 1.1.1's label font (client/src/label/GlyphAtlas.ts)."""
EM_PX = 12.0
"""A screen-sized label's em at font_screen_scale 1 (LabelRenderer.tsx)."""

MEASURE = """([texts, font]) => {
    const ctx = document.createElement('canvas').getContext('2d');
    return texts.map(([text, px]) => {
        ctx.font = `${px}px ${font}`;
        const m = ctx.measureText(text);
        const probe = ctx.measureText('M');
        return [m.width, probe.fontBoundingBoxAscent, probe.fontBoundingBoxDescent];
    });
}"""


class Server:
    """A viser server in this process with the app's sessions (one per tab)."""

    def __init__(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.url = f"http://127.0.0.1:{self.server.get_port()}/"
        self.present = False
        self.sessions: dict[int, Session] = {}
        self.lock = threading.Lock()
        css = STYLE.read_text(encoding="utf-8")

        @self.server.on_client_connect
        def _connect(client: Any) -> None:
            session = Session(client, PRESETS, css=css, present=self.present)
            with self.lock:
                self.sessions[client.client_id] = session

        @self.server.on_client_disconnect
        def _disconnect(client: Any) -> None:
            with self.lock:
                session = self.sessions.pop(client.client_id, None)
            if session is not None:
                session.close()

    def newest(self, timeout: float = 30.0) -> Session:
        deadline = time.monotonic() + timeout
        seen = set(self.sessions)
        while time.monotonic() < deadline:
            with self.lock:
                if self.sessions:
                    return self.sessions[max(self.sessions)]
            time.sleep(0.05)
        raise AssertionError(f"no session connected (had {seen})")


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    s = Server()
    try:
        yield s
    finally:
        for session in list(s.sessions.values()):
            session.close()
        s.server.stop()


def camera_settled(session: Session, quiet: float = 0.6, timeout: float = 20.0) -> None:
    """Wait until the browser's camera has not moved for ``quiet`` s and the session has laid
    the labels out for it: its layout camera is at the reported camera's position (a camera
    report handed over late, on a loaded machine, is not yet laid out when the session is
    idle)."""
    deadline = time.monotonic() + timeout
    cam = session.client.camera
    last = None
    since = time.monotonic()
    while time.monotonic() < deadline:
        state = cam._state
        key = (tuple(state.position), tuple(state.wxyz), state.image_width)
        if key != last:
            last, since = key, time.monotonic()
        elif time.monotonic() - since >= quiet and session.wait_idle(5.0):
            with session.lock:
                p, sc = session.view.projection, session.view.scales
            if p is not None and sc is not None and np.allclose(
                    p.eye, state.position, rtol=0.0, atol=1e-9 * sc.size):
                return
        time.sleep(0.05)
    raise AssertionError("the camera did not settle (or was not laid out for)")


def label_boxes(session: Session, page: Any) -> tuple[list[tuple[str, tuple]], Viewport]:
    """Every shown label's box in page pixels (x right, y down), as the browser draws it for
    the camera it reported."""
    cam = session.client.camera
    width, height = float(cam.image_width), float(cam.image_height)
    viewport = Viewport(width, height)
    with session.lock:
        view = session.view
        projection = Projection.from_camera(cam.position, cam.wxyz, cam.fov, viewport,
                                            near=1e-9)
        shown = [(n.text, n.scale, n.anchor, n.position) for n in view.labels
                 if n.shown and n.handle is not None and n.text]
    sizes = page.evaluate(MEASURE, [[[t, EM_PX * s] for t, s, _, _ in shown], FONT_STACK])
    out = []
    for (text, _, anchor, position), (w, ascent, descent) in zip(shown, sizes):
        assert anchor == "center-center", (text, anchor)  # every label is laid out
        px = projection.to_screen(position)
        assert px is not None, f"{text!r} is behind the camera"
        line = ascent + descent
        bw, bh = w + 0.2 * line, 1.2 * line
        cx, cy = width / 2 + px[0], height / 2 - px[1]
        out.append((text, (cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2)))
    return out, viewport


def overlap(a: tuple, b: tuple) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return max(w, 0.0) * max(h, 0.0)


def check_labels(session: Session, page: Any, where: str) -> int:
    boxes, viewport = label_boxes(session, page)
    panel = page.locator('[data-testid="floating-panel"]').bounding_box()
    assert panel is not None
    for i, (text, box) in enumerate(boxes):
        assert box[0] >= 0 and box[1] >= 0 and box[2] <= viewport.width and (
            box[3] <= viewport.height), (where, text, box, "off screen")
        assert box[2] <= panel["x"] or box[3] <= panel["y"] or (
            box[1] >= panel["y"] + panel["height"]), (where, text, box, "under the panel", panel)
        for other, obox in boxes[:i]:
            assert overlap(box, obox) < 1.0, (where, text, other, box, obox)
    return len(boxes)


def orbit(session: Session, page: Any, size: dict[str, int]) -> None:
    """Drag on the canvas, as a student orbits the camera (left of the panel; the drag
    handles hidden meanwhile, so that the drag cannot catch one)."""
    session.set_show_handles(False)
    assert session.wait_idle(10.0)
    time.sleep(0.5)
    x, y = 0.3 * size["width"], 0.55 * size["height"]
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 120, y + 40, steps=4)  # software WebGL: each event waits for a frame
    page.mouse.up()
    session.set_show_handles(True)


def load(session: Session, pid: str) -> None:
    session.load_preset(pid)
    assert session.wait_idle(20.0)
    if session.solving:
        session.to_explore()  # everything shown: the most labels
        assert session.wait_idle(20.0)


@pytest.mark.parametrize("size_name", list(SIZES))
def test_labels_apart_and_on_screen_for_every_preset(
        browser: Any, server: Server, screenshot_dir: Any, size_name: str) -> None:
    size, present = SIZES[size_name]
    server.present = present
    context = browser.new_context(viewport=size)
    try:
        page = context.new_page()
        page.set_default_timeout(30_000)
        page.goto(server.url)
        # The first render of a 1920×1080 tab in software WebGL on a shared machine.
        page.wait_for_selector(".k8-results .verdict", state="attached", timeout=120_000)
        dismiss_webgl_notice(page)
        session = server.newest()
        counts = {}
        for pid in PRESETS:
            load(session, pid)
            camera_settled(session)
            page.screenshot(path=str(screenshot_dir / f"labels-{size_name}-{pid}-open.png"))
            n_open = check_labels(session, page, f"{size_name} {pid} opening camera")
            before = session.camera_layouts
            orbit(session, page, size)
            camera_settled(session)
            assert session.camera_layouts > before, "the orbit was not laid out"
            page.screenshot(path=str(screenshot_dir / f"labels-{size_name}-{pid}-orbit.png"))
            n_orbit = check_labels(session, page, f"{size_name} {pid} after an orbit")
            counts[pid] = (n_open, n_orbit)
        # Every preset shows its points' names and more (ω, C, the arrows' names, ...).
        assert all(n >= 5 for n, _ in counts.values()), counts
    finally:
        context.close()


def test_the_reported_camera_is_the_opening_camera(browser: Any, server: Server) -> None:
    """The browser reports the camera the preset opened with: the projection read from its
    report (OpenCV axes) is the one the layout was first made for."""
    server.present = False
    context = browser.new_context(viewport=SIZES["1280x720"][0])
    try:
        page = context.new_page()
        page.goto(server.url)
        page.wait_for_selector(".k8-results .verdict", state="attached", timeout=120_000)
        session = server.newest()
        load(session, "example-8.3.1")
        camera_settled(session)
        cam = session.client.camera
        view = session.view
        reported = Projection.from_camera(cam.position, cam.wxyz, cam.fov, view.viewport, 1e-9)
        with session.lock:
            assert view.projection is not None
            for a, b in ((reported.eye, view.projection.eye),
                         (reported.forward, view.projection.forward),
                         (reported.right, view.projection.right),
                         (reported.up, view.projection.up)):
                assert np.allclose(a, b, atol=1e-4 * (1 + np.abs(b).max())), (a, b)
            assert reported.tan_half_fov == pytest.approx(view.projection.tan_half_fov)
    finally:
        context.close()
