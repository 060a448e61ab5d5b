"""The app in a real browser (headless chromium, playwright sync API).

One server (``python app.py --port <free>``) and one browser per module; tabs are opened one
at a time (software WebGL is CPU-heavy). The tests that need what the session drew or the
camera the browser reported (the real mouse drag, the conditions folder) use the app's
sessions on a server in this process instead (:mod:`tests.inprocess`). Screenshots go to
``tests/screenshots/``; look at them after a change of the scene or the panel.
"""

from __future__ import annotations

import re
import time
from typing import Any

import numpy as np
import pytest

from scenes.drawing import gizmo_scale
from scenes.presets import load_presets
from scenes.results_html import field_label, preset_heading, preset_option
from tests.conftest import VIEWPORT
from tests.inprocess import Server, camera_settled, open_tab, page_pixel
from tests.inprocess import server as server  # noqa: F401 - the module's fixture

pytestmark = pytest.mark.browser

PRESETS = load_presets()
FIRST = next(iter(PRESETS))


# ----------------------------------------------------------------------------- helpers


def results_text(page: Any) -> str:
    """The results as read: every block (an element of class k8-results each), in order."""
    return "\n".join(page.locator(".k8-results").all_inner_texts())


def verdict(page: Any) -> str:
    """The first verdict of the results (the velocity, or moment, compatibility)."""
    return page.locator(".k8-results .verdict").first.inner_text()


def row_math(page: Any, header_start: str) -> list[str]:
    """Plain text of every formula in the results row whose header starts so: a MathML
    formula's aria-label, a vector of decimals' text (``.k8-num``)."""
    return page.evaluate(
        """start => {
            for (const tr of document.querySelectorAll('.k8-results tr')) {
                const th = tr.querySelector('th');
                if (th && th.innerText.trim().startsWith(start)) {
                    return [...tr.querySelectorAll('td math, td .k8-num')]
                        .map(m => m.getAttribute('aria-label') ?? m.textContent);
                }
            }
            return null;
        }""",
        header_start,
    )


def row_text(page: Any, header_start: str) -> str | None:
    return page.evaluate(
        """start => {
            for (const tr of document.querySelectorAll('.k8-results tr')) {
                const th = tr.querySelector('th');
                if (th && th.innerText.trim().startsWith(start)) {
                    return tr.querySelector('td').innerText;
                }
            }
            return null;
        }""",
        header_start,
    )


def wait_verdict(page: Any, starts: str, timeout: float = 15_000) -> None:
    page.wait_for_function(
        """s => { const v = document.querySelector('.k8-results .verdict');
                  return v && v.innerText.trim().startsWith(s); }""",
        arg=starts, timeout=timeout)


def select_preset(page: Any, preset_id: str, *, explore: bool = True) -> None:
    """Pick a preset in the dropdown, as a student does, and wait until the panel shows it.
    An exercise opens in Solve mode (no results): with ``explore`` it is switched to Explore
    (everything shown), as the student does with the "Explore: show everything" button."""
    option = preset_option(PRESETS[preset_id])
    page.get_by_label("Preset", exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()
    page.wait_for_function(
        """t => { const e = document.querySelector('.k8-about .title');
                  return e && e.innerText.trim() === t; }""",
        arg=preset_heading(PRESETS[preset_id]))
    if PRESETS[preset_id].kind == "exercise":
        page.wait_for_selector('.k8-mode[data-mode="solve"]', state="attached")
        if not explore:
            return
        page.get_by_role("button", name="Explore: show everything").click()
        page.wait_for_selector('.k8-mode[data-mode="explore"]', state="attached")
    page.wait_for_selector(".k8-results .verdict", state="attached")


def field_label_locator(page: Any, label: str, *, marked: bool | None = None) -> Any:
    """The <label> of a data field ("ṗ1"; "ṗ1 ⚠" when marked bad; either if marked is None)."""
    suffix = {None: "( ⚠)?", True: " ⚠", False: ""}[marked]
    return page.locator("label").filter(
        has_text=re.compile("^" + re.escape(label) + suffix + "$"))


def field(page: Any, preset_id: str, kind: str, index: int) -> Any:
    """The text input of a data field. (viser's text inputs carry no id for their label, so
    the input is found next to its label.)"""
    label = field_label(kind, PRESETS[preset_id].labels[index])
    return field_label_locator(page, label).locator(
        "xpath=ancestor::*[.//input][1]//input").first


def type_into(page: Any, preset_id: str, kind: str, index: int, text: str) -> None:
    box = field(page, preset_id, kind, index)
    box.fill(text)
    box.press("Enter")


def shot(page: Any, screenshot_dir: Any, name: str) -> None:
    page.screenshot(path=str(screenshot_dir / f"{name}.png"))


# ----------------------------------------------------------------------------- tests


def test_page_loads_with_scene_and_panel(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    canvas = page.locator("canvas").first
    box = canvas.bounding_box()
    assert box is not None and box["width"] > 600 and box["height"] > 400
    assert page.get_by_label("Preset", exact=True).input_value() == preset_option(PRESETS[FIRST])
    assert page.get_by_text("Reset to preset").is_visible()
    assert page.locator(".k8-results .verdict").first.is_visible()
    heading = page.locator(".k8-about .title").inner_text().strip()
    assert heading == preset_heading(PRESETS[FIRST])
    time.sleep(1.0)
    shot(page, screenshot_dir, "01-start")


def test_every_preset_can_be_selected(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    for preset_id, preset in PRESETS.items():
        select_preset(page, preset_id)
        about = page.locator(".k8-about").inner_text()
        assert preset.title in about
        for part in preset.parts:
            assert part.question.split()[0] in about
        text = results_text(page)
        assert "Cannot analyse" not in text, (preset_id, text)
        assert re.match(r"^[✔✖]", verdict(page).strip()), (preset_id, verdict(page))
        assert page.locator(".field-error").count() == 0
        shot(page, screenshot_dir, f"preset-{preset_id}")


def test_example_8_2_1_verdicts_and_omega(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.2.1a")
    wait_verdict(page, "✖ Velocities incompatible")
    assert ("ṗ1 and ṗ2 have different components along P1P2: 1.000 vs 0.000"
            in results_text(page))
    assert "best rigid fit (least squares)" in results_text(page)
    select_preset(page, "example-8.2.1b")
    wait_verdict(page, "✖ Velocities incompatible")
    assert "ṗ1 and ṗ2 have different components along P1P2" in results_text(page)
    select_preset(page, "example-8.2.1c")
    wait_verdict(page, "✔ Velocities compatible")
    assert "best rigid fit" not in results_text(page)
    assert row_math(page, "ω, robust form")[0] == "(1, −1, 1)"
    assert row_math(page, "ω, trace form")[0] == "(1, −1, 1)"
    time.sleep(0.5)
    shot(page, screenshot_dir, "example-8.2.1c")


def test_exact_display_of_example_8_3_1(open_page: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.3.1")
    wait_verdict(page, "✔ Velocities compatible")
    page.wait_for_function(
        "() => !document.querySelector('.k8-results .pending')", timeout=20_000)
    assert row_math(page, "ω, robust form")[0] == "½(−1, √2, 0)"
    assert row_math(page, "ω̇, robust form")[0] == "(0, 0, 1)"
    assert "Accelerations compatible" in results_text(page)


def test_exercise_8_2_flags_the_trace_form_singularity(open_page: Any,
                                                       screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "exercise-8.2")
    text = results_text(page)
    assert "Trace form singular" in text
    cell = row_text(page, "ω, trace form")
    assert cell is not None and cell.startswith(
        "singular: D is singular here although the points are not collinear"), cell
    # The robust form still answers.
    assert row_math(page, "ω, robust form")
    shot(page, screenshot_dir, "exercise-8.2")


def test_typing_a_velocity_changes_the_verdict(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.2.1c")
    wait_verdict(page, "✔ Velocities compatible")
    type_into(page, "example-8.2.1c", "velocities", 1, "0, 0, 1")
    wait_verdict(page, "✖ Velocities incompatible")
    text = results_text(page)
    assert "ṗ1 and ṗ2 have different components along P1P2: 1.000 vs 0.000" in text
    assert "best rigid fit (least squares)" in text
    time.sleep(0.8)
    shot(page, screenshot_dir, "typed-incompatible")
    type_into(page, "example-8.2.1c", "velocities", 1, "0, 1, 1")
    wait_verdict(page, "✔ Velocities compatible")
    assert row_math(page, "ω, robust form")[0] == "(1, −1, 1)"


def test_bad_expression_shows_an_error_and_keeps_the_results(open_page: Any,
                                                             screenshot_dir: Any) -> None:
    page = open_page()
    select_preset(page, "example-8.2.1c")
    wait_verdict(page, "✔ Velocities compatible")
    before = row_math(page, "ω, robust form")
    label = field_label("velocities", "P1")

    type_into(page, "example-8.2.1c", "velocities", 0, "2sqrt(3), 1, 0")
    error = page.locator(".field-error")
    error.wait_for()
    assert "implicit multiplication" in error.inner_text()
    assert "character 2" in error.inner_text()
    assert field_label_locator(page, label, marked=True).count() == 1
    assert row_math(page, "ω, robust form") == before
    assert verdict(page).startswith("✔ Velocities compatible")
    shot(page, screenshot_dir, "bad-expression")

    type_into(page, "example-8.2.1c", "velocities", 0, "__import__('os'), 0, 0")
    page.wait_for_function(
        "() => document.querySelector('.field-error')?.innerText.includes('unexpected character')")
    assert row_math(page, "ω, robust form") == before

    type_into(page, "example-8.2.1c", "velocities", 0, "1, 1, 0")
    page.wait_for_function("() => !document.querySelector('.field-error')")
    assert field_label_locator(page, label, marked=False).count() == 1
    assert row_math(page, "ω, robust form") == before


def test_two_tabs_keep_independent_state(open_page: Any) -> None:
    first = open_page()
    second = open_page()
    assert verdict(first).startswith("✖") and verdict(second).startswith("✖")
    # Example 8.2.1 (a) with the ṗ2 of (c) is the compatible motion.
    type_into(first, FIRST, "velocities", 1, "0, 1, 1")
    wait_verdict(first, "✔ Velocities compatible")
    time.sleep(1.0)
    assert verdict(second).startswith("✖ Velocities incompatible")
    assert field(second, FIRST, "velocities", 1).input_value() == "1, 0, 1"
    assert field(first, FIRST, "velocities", 1).input_value() == "0, 1, 1"


def test_dragging_a_handle_changes_omega(browser: Any, server: Server, screenshot_dir: Any,
                                         capsys: Any) -> None:
    """A real mouse drag on the translation gizmo at the tip of ṗ1 (its z-axis arrow).

    The app runs in this process: the handle (the gizmo's z arrow, above ṗ1's tip where the
    session put it) is projected with the camera the browser reported.
    """
    pid = "example-8.2.1c"
    with open_tab(browser, server, VIEWPORT) as (page, session):
        select_preset(page, pid)
        wait_verdict(page, "✔ Velocities compatible")
        camera_settled(session)
        with session.lock:
            view, state = session.view, session.state
            assert view.scales is not None and state is not None
            tip = view.gizmo_position("velocities", 0, state)
            grip = tip + np.array([0.0, 0.0, 0.85 * gizmo_scale(view.scales.size, False)])
        x, y = page_pixel(session, page, grip)

        before = row_math(page, "ω, robust form")
        mouse = page.mouse
        mouse.move(x, y)
        time.sleep(0.3)
        mouse.down()
        for k in range(1, 9):
            mouse.move(x, y - 7 * k)
            time.sleep(0.12)
        # Still holding the button: the results must already have changed (live recompute).
        page.wait_for_function(
            "() => document.querySelector('.k8-results .verdict')?.innerText.startsWith('✖')",
            timeout=10_000)
        during = row_math(page, "ω, robust form")
        shot(page, screenshot_dir, "drag-during")
        mouse.up()
        time.sleep(1.0)
        assert during != before
        value = field(page, pid, "velocities", 0).input_value()
        components = [float(c.replace("−", "-")) for c in value.split(",")]
        assert components[2] > 0.05, value  # ṗ1 = (1, 1, 0) got a positive z component
        assert abs(components[0] - 1.0) < 1e-6 and abs(components[1] - 1.0) < 1e-6
        assert verdict(page).startswith("✖ Velocities incompatible")
        assert "ṗ1 and ṗ3 have different components along P1P3" in results_text(page)
        shot(page, screenshot_dir, "drag-after")
        # The server's own measure of the drag (what K8_TIMING prints when a tab closes).
        samples = np.array(session.timing.samples) * 1e3
    assert len(samples) >= 3, "the drag updates were not timed"
    with capsys.disabled():
        print(f"\n[latency, real browser drag] {len(samples)} drag updates, median "
              f"{np.median(samples):.1f} ms, p95 {np.percentile(samples, 95):.1f} ms")


def test_the_conditions_stay_open_while_the_data_change(browser: Any, server: Server) -> None:
    """The matrix of the compatibility conditions, opened by the student, stays open while
    a field is edited (it was an HTML <details>, closed again by every update)."""
    with open_tab(browser, server, VIEWPORT) as (page, session):
        session.load_preset("example-8.2.1a")
        assert session.wait_idle(20.0)
        title = "PᵀṖ + ṖᵀP, scaled (every entry must vanish)"
        matrix = page.locator(".k8-results .conditions .k8-mat").first
        page.get_by_text(title, exact=True).click()
        matrix.wait_for(state="visible")
        before = matrix.text_content()
        session.edit_field("velocities", 0, "1, 1, 0.5")
        assert session.wait_idle(20.0)
        page.wait_for_function(
            "t => document.querySelector('.k8-results .conditions .k8-mat')"
            "?.textContent !== t", arg=before)
        time.sleep(0.5)  # the update rendered
        assert matrix.is_visible(), "the conditions were folded again by the update"
