"""The app's sessions on a viser server in the test's own process, for browser tests that need
to know what the browser shows: the camera it reported, what the session drew.

A test that projects a world point to the page with a camera computed from the data can miss
when the browser's camera is not exactly that one; :func:`page_pixel` projects with the
camera the browser reported instead (:meth:`scenes.labels.Projection.from_camera`).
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
from scenes.presets import Preset, load_presets
from scenes.session import Session


class Server:
    """A viser server in this process with the app's sessions (one per tab)."""

    def __init__(self, presets: dict[str, Preset] | None = None) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.url = f"http://127.0.0.1:{self.server.get_port()}/"
        self.present = False
        self.sessions: dict[int, Session] = {}
        self.lock = threading.Lock()
        presets = load_presets() if presets is None else presets
        css = STYLE.read_text(encoding="utf-8")

        @self.server.on_client_connect
        def _connect(client: Any) -> None:
            session = Session(client, presets, css=css, present=self.present)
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

    def stop(self) -> None:
        for session in list(self.sessions.values()):
            session.close()
        self.server.stop()


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    s = Server()
    try:
        yield s
    finally:
        s.stop()


def camera_settled(session: Session, quiet: float = 0.6, timeout: float = 30.0) -> None:
    """Wait until the browser's camera has not moved for ``quiet`` s and the session has laid
    the labels out for it: its layout camera is the reported camera (a camera report handed
    over late, on a loaded machine, is not yet laid out when the session is idle; and a
    report of the camera the server replaced, sent before the browser applied the new one, is
    not the browser's last word: the session keeps the new camera and waits for it)."""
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
            if p is not None and sc is not None:
                reported = Projection.from_camera(state.position, state.wxyz, state.fov,
                                                  Viewport(1.0, 1.0), near=1e-9)
                tol = 1e-5 * (sc.size + float(np.abs(p.eye).max()))
                if np.allclose(p.eye, reported.eye, rtol=0.0, atol=tol) and np.allclose(
                        p.forward, reported.forward, rtol=0.0, atol=1e-5):
                    return
        time.sleep(0.05)
    raise AssertionError("the camera did not settle (or was not laid out for)")


def reported_projection(session: Session) -> tuple[Projection, Viewport]:
    """The camera the browser last reported, and its canvas size in the canvas's pixels
    (the page's CSS pixels times the canvas's pixel ratio, which viser lowers to 0.75 or
    0.875 when frames are slow, as software WebGL's are)."""
    cam = session.client.camera
    viewport = Viewport(float(cam.image_width), float(cam.image_height))
    return Projection.from_camera(cam.position, cam.wxyz, cam.fov, viewport,
                                  near=1e-9), viewport


def page_pixel(session: Session, page: Any, point: Any) -> tuple[float, float]:
    """Where the browser draws the world ``point``: page pixels (CSS px, x right, y down),
    for the camera it reported (the canvas fills the page)."""
    projection, viewport = reported_projection(session)
    px = projection.to_screen(np.asarray(point, float))
    assert px is not None, f"{point} is behind the camera"
    css = page.viewport_size["width"] / viewport.width
    return css * (viewport.width / 2 + px[0]), css * (viewport.height / 2 - px[1])


@contextlib.contextmanager
def open_tab(browser: Any, server: Server, viewport: dict[str, int], **options: Any
             ) -> Iterator[tuple[Any, Session]]:
    """A new browser tab on ``server`` at ``viewport`` (CSS px; ``options``: more of
    playwright's context options, e.g. ``device_scale_factor``), its results shown, and the
    session that serves it; the tab is closed on exit."""
    from tests.conftest import dismiss_webgl_notice

    context = browser.new_context(viewport=viewport, **options)
    try:
        page = context.new_page()
        page.set_default_timeout(30_000)
        page.goto(server.url)
        # The first render of a 1920×1080 tab in software WebGL on a shared machine.
        page.wait_for_selector(".k8-results .verdict", state="attached", timeout=120_000)
        dismiss_webgl_notice(page)
        yield page, server.newest()
    finally:
        context.close()
