"""Solve mode in a real browser (headless chromium, playwright): Exercise 8.1 answered part by
part. A wrong answer gets feedback without the value, a right one is accepted, a bad one gets a
specific error and the last verdict stays, Reveal brings the worked solution and the scene
element it explains (ω: its orange arrow, counted in the canvas's pixels), Explore everything.
Screenshots of Solve mode at 1920×1080 and 1280×720 go to ``tests/screenshots/``.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from scenes.presets import load_presets
from tests.conftest import dismiss_webgl_notice
from tests.test_app_browser import select_preset

pytestmark = pytest.mark.browser

PRESETS = load_presets()
EX = "exercise-8.1"


@pytest.fixture
def page_at(browser: Any, app_url: str) -> Iterator[Any]:
    """``page_at(width, height)``: a fresh tab of that size, on the app's first preset."""
    contexts: list[Any] = []

    def _open(width: int = 1280, height: int = 720) -> Any:
        context = browser.new_context(viewport={"width": width, "height": height})
        contexts.append(context)
        page = context.new_page()
        page.set_default_timeout(30_000)
        page.goto(app_url)
        # A 1920×1080 tab renders in software (SwiftShader) on a shared 2-core machine: its
        # first frame may take long.
        page.wait_for_selector(".k8-results .verdict", state="attached", timeout=120_000)
        dismiss_webgl_notice(page)
        return page

    yield _open
    for context in contexts:
        try:
            context.close()
        except Exception:  # noqa: BLE001 - already closed
            pass


def answer_box(page: Any, label: str) -> Any:
    """The answer input of part ``label`` (found next to its <label>)."""
    return page.locator("label").filter(
        has_text=re.compile("^" + re.escape(f"({label}) answer") + "$")).locator(
        "xpath=ancestor::*[.//input or .//textarea][1]").locator("input, textarea").first


def feedback(page: Any, label: str) -> Any:
    """The verdict element of part ``label``: the first verdict after its question."""
    return page.locator(
        f'xpath=//div[contains(@class,"k8-question") and @data-part="{label}"]'
        f'/following::div[contains(@class,"verdict")][1]')


def check(page: Any, label: str, text: str) -> None:
    box = answer_box(page, label)
    box.fill(text)
    time.sleep(0.2)  # the field's value reaches the server before the click
    page.get_by_role("button", name=f"Check ({label})").click()


def scene_pixels(page: Any) -> np.ndarray:
    """The canvas left of the panel, as RGB (the scene is still between events)."""
    import io

    from PIL import Image

    png = page.locator("canvas").first.screenshot()
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    return img[:, :img.shape[1] - 420]  # the panel ("large") is about 400 px wide


def changed(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.sum(np.abs(a - b).sum(axis=2) > 60))


def test_solve_mode_grades_reveals_and_explores(page_at: Any, screenshot_dir: Any) -> None:
    page = page_at(1280, 720)
    select_preset(page, EX, explore=False)
    # Solve mode: no results, only ṗ1 given, no worked solutions anywhere.
    assert page.locator(".k8-results").count() == 0 or not "".join(
        page.locator(".k8-results").all_inner_texts()).strip()
    given = page.locator(".k8-given").inner_text()
    assert "ṗ1" in given and given.count("asked for") == 2, given
    assert page.locator(".k8-solution").count() == 0
    assert page.locator("details.solution").count() == 0

    # A wrong answer: feedback that names what is off, never the value.
    check(page, "a", "1, 0, 1")
    page.wait_for_selector(".verdict.bad")
    text = feedback(page, "a").inner_text()
    assert text.startswith("✖") and "Not right yet" in text, text
    assert "1, 0, 0" not in page.locator(".k8-question ~ *").all_inner_texts().__str__()
    assert "(1, 0, 0)" not in text and "z component" in text, text
    assert page.get_by_text("1 attempt", exact=True).is_visible()

    # Bad input: a specific error; the last verdict stays; no attempt counted.
    check(page, "a", "1, 0,")
    page.wait_for_selector(".verdict.warn[role=alert]")
    alert = page.locator(".verdict.warn[role=alert]").inner_text()
    assert "Cannot read this answer" in alert and "Component 3 is empty" in alert, alert
    assert page.locator(".verdict.bad").count() == 1
    assert page.get_by_text("1 attempt", exact=True).is_visible()

    # The right answer: accepted; ṗ2 is given now, its answer and solution are shown.
    check(page, "a", "1, 0, 0")
    page.wait_for_selector(".verdict.ok")
    assert feedback(page, "a").inner_text().startswith("✔ Correct")
    assert page.get_by_text("2 attempts", exact=True).is_visible()
    page.wait_for_function(
        "() => document.querySelector('.k8-given').innerText.split('asked for').length === 2")
    assert page.locator(".k8-solution").count() == 1

    # Reveal (d): its worked solution, and the ω arrow in the scene (orange pixels).
    dismiss_webgl_notice(page)
    time.sleep(1.5)
    before = scene_pixels(page)
    assert changed(before, scene_pixels(page)) < 50  # a still scene
    page.get_by_role("button", name="Reveal (d)").click()
    page.wait_for_function("() => document.querySelectorAll('.k8-solution').length === 2")
    solution = page.locator(".k8-solution").nth(1).inner_text()
    assert "2J⁻¹" in solution and "Answer" in page.locator(".k8-answer").nth(1).inner_text()
    # The ω arrow (with its label and C) appears in the scene.
    deadline = time.monotonic() + 10
    diff = 0
    while time.monotonic() < deadline and diff < 300:
        time.sleep(0.5)
        diff = changed(before, scene_pixels(page))
    page.screenshot(path=str(screenshot_dir / "solve-8.1-revealed-d.png"))
    assert diff >= 300, diff
    assert page.locator(".k8-results").count() == 0 or not "".join(
        page.locator(".k8-results").all_inner_texts()).strip()

    # Explore: everything (results, data fields, every part's solution).
    page.get_by_role("button", name="Explore: show everything").click()
    page.wait_for_selector('.k8-mode[data-mode="explore"]', state="attached")
    page.wait_for_selector(".k8-results .verdict", state="attached")
    assert "Velocities compatible" in "".join(page.locator(".k8-results").all_inner_texts())
    with_solution = [p for p in PRESETS[EX].parts if p.explanation.strip()]
    page.wait_for_function(f"() => document.querySelectorAll('.k8-solution').length === "
                           f"{len(with_solution)}")
    assert page.get_by_role("button", name="Back to Solve (start again)").is_visible()
    shot = screenshot_dir / "solve-8.1-explore.png"
    page.screenshot(path=str(shot))

    # Back to Solve: a new attempt.
    page.get_by_role("button", name="Back to Solve (start again)").click()
    page.wait_for_selector('.k8-mode[data-mode="solve"]', state="attached")
    page.wait_for_function("() => document.querySelectorAll('.k8-solution').length === 0")
    assert page.locator(".k8-given").inner_text().count("asked for") == 2


IN_VIEW_JS = """e => {
    let p = e.parentElement;
    while (p && !(p.scrollHeight > p.clientHeight
                  && /auto|scroll/.test(getComputedStyle(p).overflowY))) p = p.parentElement;
    const r = e.getBoundingClientRect();
    const c = p ? p.getBoundingClientRect() : {top: 0, bottom: innerHeight};
    return {top: r.top, bottom: r.bottom, left: r.left, right: r.right,
            clipTop: Math.max(0, c.top), clipBottom: Math.min(innerHeight, c.bottom),
            scrolled: p ? p.scrollTop : 0, width: innerWidth, height: innerHeight};
}"""


def in_view_unscrolled(locator: Any) -> dict[str, float]:
    """Where an element is: its box, the visible part of the panel that scrolls it (clipped
    to the window), and how far that panel is scrolled."""
    return dict(locator.evaluate(IN_VIEW_JS))


@pytest.mark.parametrize("size", [(1920, 1080), (1280, 720)])
def test_solve_mode_screenshots(page_at: Any, screenshot_dir: Any,
                                size: tuple[int, int]) -> None:
    page = page_at(*size)
    dismiss_webgl_notice(page)
    select_preset(page, EX, explore=False)
    # The first part's question, its answer field and its Check button are in view without
    # scrolling: inside the window and inside the panel's visible part, the panel unscrolled.
    question = page.locator('.k8-question[data-part="a"]')
    question.wait_for()
    time.sleep(0.5)  # the panel's layout settles (MathML of the given data)
    for name, element in (("question", question), ("answer field", answer_box(page, "a")),
                          ("Check button", page.get_by_role("button", name="Check (a)"))):
        box = in_view_unscrolled(element)
        assert box["scrolled"] == 0, (name, box)
        assert box["clipTop"] <= box["top"] < box["bottom"] <= box["clipBottom"], (name, box)
        assert 0 <= box["left"] < box["right"] <= box["width"], (name, box)
    page.screenshot(path=str(screenshot_dir / f"solve-8.1-{size[0]}x{size[1]}-start.png"))
    check(page, "a", "1, 0, 1")
    page.wait_for_selector(".verdict.bad")
    dismiss_webgl_notice(page)
    time.sleep(1.5)
    page.screenshot(path=str(screenshot_dir / f"solve-8.1-{size[0]}x{size[1]}.png"))


def test_download_my_answers_saves_the_answer_sheet(page_at: Any) -> None:
    import json

    page = page_at(1280, 720)
    select_preset(page, EX, explore=False)
    check(page, "a", "1, 0, 0")
    page.wait_for_selector(".verdict.ok")
    with page.expect_download() as info:
        page.get_by_role("button", name="Download my answers").click()
    path = info.value.path()
    doc = json.loads(open(path, encoding="utf-8").read())
    assert doc == {"preset": EX, "answers": {"a": "1, 0, 0"}}
    assert info.value.suggested_filename == f"answers-{EX}.json"
