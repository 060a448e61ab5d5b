"""Playing the motion in a real browser (headless chromium): the Motion folder's Play button
animates the scene (the canvas changes between frames while the figure itself is still), the
clock advances, Pause holds the picture, and a typed value stops the motion.
Screenshot: ``tests/screenshots/play-8.3.1.png``.
"""

from __future__ import annotations

import re
import time
from typing import Any

import pytest

from tests.test_app_browser import select_preset, type_into
from tests.test_solve_browser import changed, scene_pixels

pytestmark = pytest.mark.browser


def clock(page: Any) -> float:
    text = page.locator(".k8-clock").first.inner_text()
    match = re.search(r"t = ([0-9.]+)", text)
    assert match, text
    return float(match.group(1))


def test_play_animates_pause_holds_and_an_edit_stops(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.3.1")
    page.get_by_text("Motion (play)", exact=True).first.click()
    page.get_by_role("button", name="▶ Play the motion").click()
    page.get_by_role("button", name="‖ Pause").wait_for()
    page.wait_for_selector(".k8-clock")
    t0 = clock(page)
    first = scene_pixels(page)
    time.sleep(1.5)
    assert clock(page) != t0  # it advanced (modulo the 8-s loop: a loaded machine is slow)
    assert changed(first, scene_pixels(page)) > 200  # the moving copy moved
    page.screenshot(path=str(screenshot_dir / "play-8.3.1.png"))
    page.get_by_role("button", name="‖ Pause").click()
    page.get_by_role("button", name="▶ Play the motion").wait_for()
    time.sleep(0.5)  # the last frame in flight arrives
    held, t_held = scene_pixels(page), clock(page)
    time.sleep(1.0)
    assert clock(page) == t_held
    assert changed(held, scene_pixels(page)) < 50
    # Play again, then type a value: the motion stops and the copy is gone.
    page.get_by_role("button", name="▶ Play the motion").click()
    page.get_by_role("button", name="‖ Pause").wait_for()
    type_into(page, "example-8.3.1", "velocities", 0, "0, 0, 1/2")
    page.get_by_role("button", name="▶ Play the motion").wait_for()
    assert page.locator(".k8-clock").count() == 0 or page.locator(".k8-clock").inner_text() == ""
