"""The forward problem, added points and the noise study in a real browser (headless
chromium): setting ω makes incompatible data compatible with that ω; adding a point adds an
arrow to the scene and its data fields to the panel; the noise histogram appears when the
slider leaves 0 and changes as it moves. Screenshots: ``tests/screenshots/forward-8.2.1a.png``,
``points-8.2.1c.png``, ``noise-8.3.1.png``."""

from __future__ import annotations

import io
from typing import Any

import numpy as np
import pytest

from kinematics.forward import snap_to_rigid, velocity_field
from kinematics.grammar_float import read_vector_text
from scenes.presets import load_presets
from scenes.state import state_from_preset
from tests.conftest import VIEWPORT
from tests.inprocess import (
    Server,
    camera_settled,
    open_tab,
    page_pixel,
    reported_projection,
)
from tests.inprocess import server as server  # noqa: F401 - the module's fixture
from tests.test_app_browser import (
    field_label_locator,
    row_math,
    select_preset,
    verdict,
    wait_verdict,
)
from tests.test_lesson_browser import open_folder
from tests.test_solve_browser import changed, scene_pixels

pytestmark = pytest.mark.browser
PRESETS = load_presets()


def text_box(page: Any, label: str) -> Any:
    """The text input next to a label (viser's text inputs carry no id for their label)."""
    return field_label_locator(page, label, marked=False).locator(
        "xpath=ancestor::*[.//input][1]//input").first


def test_setting_omega_gives_compatible_data(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.2.1a")
    assert verdict(page).startswith("✖")
    open_folder(page, "Forward problem (set the motion)")
    page.get_by_text("The motion sets the velocities", exact=True).click()
    page.wait_for_function(
        "() => document.body.innerText.includes('The velocities are those of this motion')")
    box = text_box(page, "ω")
    box.fill("0, 0, 1")
    box.press("Enter")
    wait_verdict(page, "✔")
    page.wait_for_function(
        "() => document.body.innerText.includes('this motion: ω = (0, 0, 1)')")
    assert any("(0, 0, 1)" in m for m in row_math(page, "ω, robust form")), row_math(
        page, "ω, robust form")
    page.screenshot(path=str(screenshot_dir / "forward-8.2.1a.png"))


def test_adding_a_point_adds_an_arrow_and_a_field(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.2.1c")
    open_folder(page, "Points (add, remove)")
    page.wait_for_timeout(1500)  # the folder opened; the scene is still
    before = scene_pixels(page)
    box = text_box(page, "New point")
    box.fill("1, 1, 1")
    box.press("Enter")
    page.get_by_role("button", name="+ Add the point").click()
    field_label_locator(page, "ṗ5").first.wait_for()
    page.get_by_text("Added P5").wait_for()
    page.wait_for_timeout(1500)  # the new arrow drawn
    assert changed(before, scene_pixels(page)) > 300
    state = state_from_preset(PRESETS["example-8.2.1c"])
    fit = snap_to_rigid(state.points(), state.array("velocities"))
    want = velocity_field(fit.omega, fit.centroid, fit.centroid_velocity, [[1.0, 1.0, 1.0]])[0]
    shown, _ = read_vector_text(text_box(page, "ṗ5").input_value(), "ṗ5")
    assert np.allclose(shown, want, atol=1e-3)
    assert text_box(page, "p5").input_value() == "1, 1, 1"
    page.screenshot(path=str(screenshot_dir / "points-8.2.1c.png"))


def _plot_png(page: Any) -> np.ndarray:
    from PIL import Image

    png = page.locator(".uplot").first.screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def test_the_noise_plot_appears_and_changes_with_the_slider(open_page: Any,
                                                            screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.3.1")
    open_folder(page, "Noise (least squares)")
    page.get_by_text("Move the slider to add noise.").wait_for()
    assert page.locator(".uplot").count() == 0
    slider = page.get_by_role("slider").last
    slider.focus()
    for _ in range(4):  # 2 %
        page.keyboard.press("ArrowRight")
    page.wait_for_function("() => document.body.innerText.includes('(2 % of the rms speed)')")
    page.locator(".uplot").first.wait_for()
    page.locator(".uplot").first.scroll_into_view_if_needed()
    page.wait_for_timeout(500)
    first = _plot_png(page)
    slider.focus()
    for _ in range(6):  # 5 %
        page.keyboard.press("ArrowRight")
    page.wait_for_function("() => document.body.innerText.includes('(5 % of the rms speed)')")
    page.wait_for_timeout(500)
    second = _plot_png(page)
    assert first.shape == second.shape and changed(first, second) > 300
    assert "measured / rule" in page.locator("body").inner_text()
    page.screenshot(path=str(screenshot_dir / "noise-8.3.1.png"))


def test_a_click_on_the_body_adds_a_point_there(browser: Any, server: Server,
                                                screenshot_dir: Any) -> None:
    """A real mouse click on the cube's face seen most squarely by the browser's camera, with
    "Add points by clicking the body" ticked. The app runs in this process: the spot is
    projected with the camera the browser reported."""
    import re

    pid = "example-8.2.1c"  # the unit cube [0, 1]³
    with open_tab(browser, server, VIEWPORT) as (page, session):
        select_preset(page, pid)
        camera_settled(session)
        eye = reported_projection(session)[0].eye
        faces = [(c, n) for k in range(3) for s in (0.0, 1.0)
                 for c, n in [(np.where(np.arange(3) == k, s, 0.5), np.eye(3)[k] * (2 * s - 1))]]
        # the face seen most squarely; a spot off its centre (the centre may hold an arrow)
        center, normal = max(faces, key=lambda f: np.dot(f[1], eye - f[0]) / np.linalg.norm(
            eye - f[0]))
        along = np.abs(normal)
        spot = center + 0.25 * (np.roll(along, 1) + np.roll(along, 2))
        open_folder(page, "Points (add, remove)")
        page.get_by_text("Add points by clicking the body", exact=True).click()
        page.wait_for_timeout(1000)
        x, y = page_pixel(session, page, spot)
        page.mouse.click(x, y)
        page.get_by_text("Added P5").wait_for()
        text = page.get_by_text("Added P5").inner_text()
        found = re.search(r"at \(([^)]*)\)", text)
        assert found, text
        got = np.array([float(t.replace("−", "-")) for t in found.group(1).split(",")])
        assert abs(np.dot(got - center, normal)) < 1e-6  # on that face
        assert np.linalg.norm(got - spot) < 0.05, (got, spot)  # where the mouse was
        field_label_locator(page, "ṗ5").first.wait_for()
        page.screenshot(path=str(screenshot_dir / "click-8.2.1c.png"))
