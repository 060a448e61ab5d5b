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

import time
from typing import Any

import numpy as np
import pytest

from scenes.labels import Viewport
from scenes.presets import load_presets
from scenes.session import Session
from tests.inprocess import Server, camera_settled, open_tab, reported_projection
from tests.inprocess import server as server  # noqa: F401 - the module's fixture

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


def label_boxes(session: Session, page: Any) -> tuple[list[tuple[str, tuple]], Viewport]:
    """Every shown label's box in page pixels (CSS px, x right, y down), as the browser draws
    it for the camera it reported (in its canvas's pixels, which are CSS px times the pixel
    ratio: viser lowers that ratio when frames are slow), and the page's viewport."""
    with session.lock:
        view = session.view
        projection, canvas = reported_projection(session)
        shown = [(n.text, n.scale, n.anchor, n.position) for n in view.labels
                 if n.shown and n.handle is not None and n.text]
    width, height = float(page.viewport_size["width"]), float(page.viewport_size["height"])
    css = width / canvas.width
    viewport = Viewport(width, height)
    sizes = page.evaluate(MEASURE, [[[t, EM_PX * s] for t, s, _, _ in shown], FONT_STACK])
    out = []
    for (text, _, anchor, position), (w, ascent, descent) in zip(shown, sizes):
        assert anchor == "center-center", (text, anchor)  # every label is laid out
        px = projection.to_screen(position)
        assert px is not None, f"{text!r} is behind the camera"
        line = ascent + descent
        bw, bh = w + 0.2 * line, 1.2 * line
        cx, cy = width / 2 + css * px[0], height / 2 - css * px[1]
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
    with open_tab(browser, server, size) as (page, session):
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


def test_the_reported_camera_is_the_opening_camera(browser: Any, server: Server) -> None:
    """The browser reports the camera the preset opened with: the projection read from its
    report (OpenCV axes) is the one the layout was first made for."""
    server.present = False
    with open_tab(browser, server, SIZES["1280x720"][0]) as (_, session):
        load(session, "example-8.3.1")
        with session.lock:
            opening = session.view.projection
        assert opening is not None
        camera_settled(session)
        reported, _ = reported_projection(session)
        for a, b in ((reported.eye, opening.eye), (reported.forward, opening.forward),
                     (reported.right, opening.right), (reported.up, opening.up)):
            assert np.allclose(a, b, atol=1e-4 * (1 + np.abs(b).max())), (a, b)
        assert reported.tan_half_fov == pytest.approx(opening.tan_half_fov)


def test_labels_apart_on_a_retina_screen(browser: Any, server: Server,
                                         screenshot_dir: Any) -> None:
    """A retina laptop's browser (1470 × 860 CSS px at device pixel ratio 2: viser reports
    a 2940 × 1720 canvas): the labels are laid out in the CSS px the page shows, apart, on
    screen and left of the panel (laid out in device px, P1 sat on O)."""
    server.present = False
    with open_tab(browser, server, {"width": 1470, "height": 860},
                  device_scale_factor=2) as (page, session):
        for pid in ("example-8.3.1", "exercise-8.1", "example-8.2.1c"):
            load(session, pid)
            camera_settled(session, timeout=60.0)
            # Device px: 2940, or 0.875 or 0.75 of it when viser lowered the canvas's pixel
            # ratio for slow frames (headless software rendering), never the 1470 CSS px.
            assert session.client.camera.image_width >= 0.75 * 2940 - 1
            assert session.view.viewport.width == 1470.0
            page.screenshot(path=str(screenshot_dir / f"labels-retina-{pid}.png"))
            assert check_labels(session, page, f"retina {pid}") >= 5
