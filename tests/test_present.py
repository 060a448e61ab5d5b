"""Presentation mode, the drag handles and the colours as rendered, without a browser (a real
viser server on port 0 and the session's stand-in client of tests/test_session.py)."""

from __future__ import annotations

import re

import numpy as np
import pytest
import viser

from scenes import drawing
from scenes.drawing import (
    BLUE,
    GIZMO_FRACTION,
    LABEL_EM_PX,
    MESH_BASE,
    ORANGE,
    PURPLE,
    SKY,
    VERMILLION,
    rendered,
)
from scenes.results_html import LEGEND_HTML
from scenes.session import Session
from tests.test_session import PRESETS, FakeClient, fire_gizmo
from tests.test_session import server as server  # noqa: F401 - the module's viser server


def session_for(server: viser.ViserServer, preset_id: str, present: bool = False) -> Session:
    """A session on ``preset_id`` in Explore mode (an exercise opens in Solve mode, which shows
    only what the question gives: these tests look at the whole figure)."""
    server.scene.reset()
    server.gui.reset()
    session = Session(FakeClient(server), PRESETS, preset_id,  # type: ignore[arg-type]
                      present=present)
    if session.solving:
        session.to_explore()
        assert session.wait_idle() and not session.solving
    return session


# ----------------------------------------------------------------------------- colours


def test_mesh_colours_render_as_the_palette() -> None:
    """Every palette colour's mesh colour renders within 3 RGB units of it (model)."""
    for shown, base in MESH_BASE.items():
        assert np.linalg.norm(np.subtract(rendered(base), shown)) <= 3.0, (shown, base)


def test_render_model_matches_screenshots() -> None:
    """Measured in chromium (viser 1.1.1): arrows of these colours under one ambient light
    of intensity 1 (exposure 0.3126) and π (0.9865) rendered as below (shaft centres)."""
    measured = {
        (0, 114, 178): ((0, 107, 138), (68, 190, 211)),
        (230, 159, 0): ((159, 134, 0), (226, 208, 72)),
        (213, 94, 0): ((152, 97, 0), (225, 180, 43)),
        (0, 158, 115): ((0, 131, 110), (97, 208, 191)),
        (86, 180, 233): ((97, 142, 159), (184, 213, 222)),
    }
    for base, (at_one, at_pi) in measured.items():
        assert np.abs(np.subtract(rendered(base, 0.3126), at_one)).max() <= 2, base
        assert np.abs(np.subtract(rendered(base, 0.3135 * np.pi), at_pi)).max() <= 2, base


def test_palette_stays_colour_blind_safe_and_distinct() -> None:
    """The shown orange and vermillion are the nearest renderable to Okabe–Ito's, and every
    pair of the scene's colours stays nearly as far apart as the same pair of Okabe–Ito's
    (orange and vermillion, the nearest pair: 67 RGB units there, 58 here)."""
    assert np.linalg.norm(np.subtract(ORANGE, (230, 159, 0))) < 30
    assert np.linalg.norm(np.subtract(VERMILLION, (213, 94, 0))) < 10
    okabe_ito = {BLUE: (0, 114, 178), ORANGE: (230, 159, 0), VERMILLION: (213, 94, 0),
                 drawing.GREEN: (0, 158, 115), SKY: (86, 180, 233), PURPLE: (204, 121, 167)}
    colours = list(okabe_ito)
    pairs = [(a, b) for i, a in enumerate(colours) for b in colours[i + 1:]]
    ours = min(np.linalg.norm(np.subtract(a, b)) for a, b in pairs)
    theirs = min(np.linalg.norm(np.subtract(okabe_ito[a], okabe_ito[b])) for a, b in pairs)
    assert theirs == pytest.approx(67.2, abs=0.1)
    assert ours >= 0.85 * theirs, (ours, theirs)


def test_legend_swatches_are_the_scene_colours() -> None:
    swatches = {tuple(int(h[k:k + 2], 16) for k in (0, 2, 4))
                for h in re.findall(r"background:\s*#([0-9A-Fa-f]{6})", LEGEND_HTML)}
    assert {BLUE, SKY, ORANGE, drawing.GREEN, VERMILLION, PURPLE} <= swatches, swatches


# ----------------------------------------------------------------------------- presentation


def label_px(session: Session) -> dict[str, float]:
    """Font height in CSS px of every label the browser has (font_screen_scale × 12 px)."""
    out = {}
    for node in session.view.labels:
        if node.handle is not None:
            out[node.text or "?"] = float(node.handle.font_screen_scale) * LABEL_EM_PX
    return out


@pytest.mark.parametrize("preset_id", ["example-8.3.1", "exercise-8.1", "exercise-8.13"])
def test_presentation_labels_are_at_least_18_px(server: viser.ViserServer,
                                                preset_id: str) -> None:
    session = session_for(server, preset_id, present=True)
    try:
        sizes = label_px(session)
        assert len(sizes) >= 5, sizes
        assert min(sizes.values()) >= 18.0, sizes
        assert session.panel.present.value is True
        assert "k8-present" in session.panel.present_marker.content
    finally:
        session.close()


def test_presentation_toggle_redraws_larger_and_back(server: viser.ViserServer) -> None:
    session = session_for(server, "example-8.3.1")
    try:
        normal = label_px(session)
        assert min(normal.values()) < 18.0  # normal mode: a laptop's sizes
        shaft = session.view.arrows.node.handle.shaft_radius
        line = session.view.gizmos[0].line_width
        session.set_presentation(True)
        assert session.wait_idle()
        big = label_px(session)
        assert min(big.values()) >= 18.0, big
        assert session.view.arrows.node.handle.shaft_radius == pytest.approx(
            drawing.PRESENT_THICKNESS * shaft)
        assert session.view.gizmos[0].line_width > line
        assert "k8-present" in session.panel.present_marker.content
        session.set_presentation(False)
        assert session.wait_idle()
        assert label_px(session) == pytest.approx(normal)
        assert session.panel.present_marker.content == ""
    finally:
        session.close()


# ----------------------------------------------------------------------------- drag handles


def test_handles_translate_only_without_plane_squares_sized_to_the_body(
        server: viser.ViserServer) -> None:
    session = session_for(server, "example-8.2.1c")
    try:
        size = session.view.scales.size
        for gizmo in session.view.gizmos:
            assert gizmo.disable_sliders and gizmo.disable_rotations
            assert gizmo.scale == pytest.approx(GIZMO_FRACTION * size)
            assert gizmo.visible
    finally:
        session.close()


def test_show_drag_handles_hides_and_shows_every_handle(server: viser.ViserServer) -> None:
    session = session_for(server, "example-8.2.1c")
    try:
        session.set_show_handles(False)
        assert session.wait_idle()
        assert not any(g.visible for g in session.view.gizmos)
        session.set_show_handles(True)
        assert session.wait_idle()
        assert all(g.visible for g in session.view.gizmos)
    finally:
        session.close()


def test_a_zero_vectors_handle_is_off_its_point_and_label(server: viser.ViserServer) -> None:
    """Exercise 8.7: every velocity is zero. Each handle sits beside its point, off the
    point's label, and dragging it still gives the velocity it shows."""
    session = session_for(server, "exercise-8.7")
    try:
        view, state = session.view, session.state
        assert view.projection is not None and view._layout is not None
        boxes = view._layout.boxes
        size = view.scales.size
        for i, gizmo in enumerate(view.gizmos):
            p = state.points()[i]
            at = np.asarray(gizmo.position)
            assert np.linalg.norm(at - p) > 0.08 * size
            assert np.allclose(view.value_from_gizmo("velocities", i, at, state), 0.0,
                               atol=1e-12)
            px = view.projection.to_screen(at)
            box = boxes[i]  # the point labels are laid out first
            assert px is not None and box is not None
            assert not (box[0] - 4 <= px[0] <= box[2] + 4 and box[1] - 4 <= px[1] <= box[3] + 4)
        # A drag from the offset handle: the velocity is the handle's displacement.
        start = np.asarray(view.gizmos[0].position)
        fire_gizmo(session, 0, start, "start", wait=False)
        fire_gizmo(session, 0, start + np.array([0.0, 0.0, 0.1]))
        v = session.state.vectors["velocities"][0].values
        assert np.allclose(v, [0.0, 0.0, 0.1 / view.scales.vector])
    finally:
        session.close()


def test_the_camera_frames_for_the_panel_as_wide_as_it_is() -> None:
    from scenes import camera, panel

    assert panel.PRESENT_WIDTH_PX == camera.PANEL_PX_PRESENT
    assert panel.NORMAL_WIDTH_PX == camera.PANEL_PX


def test_the_presentation_panel_follows_the_screen_not_a_lowered_pixel_ratio(
        server: viser.ViserServer) -> None:
    """The panel's width is the view's screen (one fact, kept by the view): a canvas viser
    reports at a lowered pixel ratio (slow frames: 0.875 × 1920 × 1080) is the same screen, so
    the panel keeps its width; a window made smaller (1280 × 720) narrows it (the session used
    to keep the widest screen ever reported, and kept the 1920 screen's panel)."""
    from scenes.camera import panel_px
    from scenes.session import _Camera
    from tests.test_labels import camera_wxyz

    s = session_for(server, "example-8.3.1", present=True)
    try:
        p = s.view.projection
        assert p is not None
        fov = float(2 * np.arctan(p.tan_half_fov))

        def report(width: float, height: float) -> float:
            s.client.camera.image_width, s.client.camera.image_height = width, height
            s._put(("camera",), _Camera(tuple(p.eye), camera_wxyz(p), fov, width, height))
            assert s.wait_idle()
            return s.panel._width_sent

        wide = panel_px(1920, True)
        assert report(1920, 1080) == wide
        assert report(1680, 945) == wide  # the 1920 × 1080 screen at a lowered ratio
        assert report(1280, 720) == panel_px(1280, True) < wide  # a smaller window
        assert report(1920, 1080) == wide
    finally:
        s.close()
