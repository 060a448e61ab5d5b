"""The lesson tools in a real browser (headless chromium): snap incompatible data to the
nearest rigid motion and undo it (the verdict flips and flips back), turn the frame to a
singular angle of D (the trace form's verdict flips while the robust one answers), and
download the problem (a file the command line's reader takes, the data on screen)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

from kinematics.problem import problem_from_data
from scenes.presets import load_presets
from scenes.state import state_from_preset
from tests.test_app_browser import select_preset, verdict, wait_verdict

pytestmark = pytest.mark.browser
PRESETS = load_presets()


def open_folder(page: Any, title: str) -> None:
    page.get_by_text(title, exact=True).first.click()


def test_snap_and_undo_flip_the_verdict(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.2.1a")
    assert verdict(page).startswith("✖")
    open_folder(page, "Nearest rigid motion (snap)")
    page.get_by_role("button", name="⇲ Snap to the nearest rigid motion").click()
    wait_verdict(page, "✔")
    page.get_by_text("ṗ1 moved by").wait_for()
    page.screenshot(path=str(screenshot_dir / "snap-8.2.1a.png"))
    page.get_by_role("button", name="↶ Undo the snap").click()
    wait_verdict(page, "✖")


def test_a_singular_frame_angle_fails_the_trace_form_only(open_page: Any,
                                                          screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "demo-8.12-rotated-frame")
    open_folder(page, "Frame rotation (Exercise 8.12)")
    slider = page.get_by_role("slider").last
    slider.focus()
    page.keyboard.press("ArrowRight")  # 1°: away from the singular angle 0°
    status = page.locator("text=ω, trace form (8.9)").first
    status.wait_for()
    page.wait_for_function("() => !document.body.innerText.includes('✖ fails')")
    for _ in range(44):  # to 45°, a singular angle of this demo (tr P² = tr² P)
        page.keyboard.press("ArrowRight")
    page.wait_for_function("() => document.body.innerText.includes('✖ fails')",
                           timeout=30_000)
    text = page.locator("body").inner_text()
    assert "At θ = 45" in text and "robust form (8.20): (" in text
    page.screenshot(path=str(screenshot_dir / "sweep-8.12-singular.png"))


def test_download_problem_gives_the_data_on_screen(open_page: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.3.1")
    open_folder(page, "Files (export, open)")
    with page.expect_download() as info:
        page.get_by_role("button", name="Download problem (JSON)").click()
    assert info.value.suggested_filename == "example-8.3.1.json"
    doc = json.loads(open(info.value.path(), encoding="utf-8").read())
    problem = problem_from_data(doc, "download")
    state = state_from_preset(PRESETS["example-8.3.1"])
    assert np.array_equal(problem.velocities, state.array("velocities"))
    assert np.array_equal(problem.accelerations, state.array("accelerations"))
