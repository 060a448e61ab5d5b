"""Presentation mode and the figure as rendered, in headless chromium (playwright).

One server started with ``--present``; tabs at 1920×1080 (a projector) and 1280×720 (a laptop,
presentation switched off in the panel). Screenshots go to ``tests/screenshots/`` as
``present-<preset>.png`` and ``normal-<preset>.png``: look at them after a change.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

from scenes.camera import (
    PANEL_PX,
    PANEL_PX_PRESENT,
    panel_px,
)
from scenes.presets import load_presets
from scenes.results_html import preset_option
from tests.conftest import app_stderr, dismiss_webgl_notice, start_app, stop_app
from tests.inprocess import Server, camera_settled, open_tab, page_pixel
from tests.inprocess import server as server  # noqa: F401 - the module's fixture
from tests.test_app_browser import select_preset

pytestmark = pytest.mark.browser

PRESETS = load_presets()
SHOWN = ("example-8.3.1", "exercise-8.1", "exercise-8.13")
PROJECTOR = {"width": 1920, "height": 1080}
LAPTOP = {"width": 1280, "height": 720}


@pytest.fixture(scope="module")
def app_process() -> Iterator[tuple[Any, str]]:
    proc, url = start_app("--present")
    try:
        yield proc, url
    finally:
        stop_app(proc)
    err = app_stderr(proc)
    assert "Traceback" not in err, f"the app logged an error:\n{err}"


@pytest.fixture
def open_at(browser: Any, app_process: tuple[Any, str]) -> Iterator[Callable[..., Any]]:
    pages: list[Any] = []

    def _open(viewport: dict[str, int]) -> Any:
        context = browser.new_context(viewport=viewport)
        page = context.new_page()
        page.set_default_timeout(30_000)
        page.goto(app_process[1])
        page.wait_for_selector(".k8-results .verdict", state="attached")
        dismiss_webgl_notice(page)
        pages.append(page)
        return page

    yield _open
    for page in pages:
        try:
            page.context.close()
        except Exception:  # noqa: BLE001 - already closed
            pass


def set_checkbox(page: Any, label: str, on: bool) -> None:
    """Tick or untick a toggle of the Display folder, opening the folder if it is folded.
    A folder that was just folded still shows the box while it collapses: the click then
    finds it hidden and the folder is opened again."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    box = page.get_by_label(label, exact=True)
    for _ in range(3):
        if not box.is_visible():
            page.get_by_text("Display", exact=True).click()
            box.wait_for(state="visible")
        try:
            if box.is_checked() != on:
                box.click(timeout=5_000)
            return
        except PlaywrightTimeout:
            continue
    raise AssertionError(f"could not set the {label!r} toggle")


def set_presentation(page: Any, on: bool) -> None:
    set_checkbox(page, "Presentation mode", on)
    page.wait_for_function(
        "on => !!document.querySelector('.k8-present') === on", arg=on, timeout=15_000)


SMALLEST_TEXT = """() => {
    const panel = document.querySelector('[data-testid="floating-panel"]');
    const out = [];
    const walker = document.createTreeWalker(panel, NodeFilter.SHOW_TEXT);
    for (let n = walker.nextNode(); n; n = walker.nextNode()) {
        const text = n.textContent.trim();
        const el = n.parentElement;
        if (!text || !el || el.closest('style') || el.getClientRects().length === 0) continue;
        const style = getComputedStyle(el);
        if (style.visibility === 'hidden' || style.display === 'none') continue;
        out.push([parseFloat(style.fontSize), text.slice(0, 40)]);
    }
    out.sort((a, b) => a[0] - b[0]);
    return out;
}"""


def test_presentation_panel_text_is_20_px_or_more(open_at: Any) -> None:
    page = open_at(PROJECTOR)
    for pid in SHOWN:
        select_preset(page, pid)
        page.get_by_text("Display", exact=True).click()  # the folded toggles too
        sizes = page.evaluate(SMALLEST_TEXT)
        assert len(sizes) > 30, sizes
        assert sizes[0][0] >= 20.0, (pid, sizes[:8])
        page.get_by_text("Display", exact=True).click()
    width = page.locator('[data-testid="floating-panel"]').bounding_box()["width"]
    assert width >= PANEL_PX_PRESENT - 1
    # Switched off: the laptop sizes again.
    set_presentation(page, False)
    sizes = page.evaluate(SMALLEST_TEXT)
    assert sizes[0][0] < 20.0
    page.wait_for_function(
        "w => document.querySelector('[data-testid=\"floating-panel\"]')"
        ".getBoundingClientRect().width < w", arg=PANEL_PX + 1)


def test_presentation_panel_leaves_a_narrow_screen_most_of_its_width(open_at: Any) -> None:
    """At 1280 × 720 (a common projector) the presentation panel took half the screen and
    the scene's labels piled up in the other half (found by a reviewer): it is now 38 % of
    the width there (panel_px), against the right edge, and the widest on a 1920 screen."""
    # At 1280 a canvas whose pixel ratio viser lowered (slow software frames) may report a
    # narrower screen than 1280: the panel is then between 420 px and 38 % of 1280.
    for viewport, low, high in ((LAPTOP, 419, panel_px(LAPTOP["width"], True) + 1),
                                (PROJECTOR, PANEL_PX_PRESENT - 1, PANEL_PX_PRESENT + 1)):
        page = open_at(viewport)
        page.wait_for_function(
            "([lo, hi]) => { const w = document.querySelector("
            "'[data-testid=\"floating-panel\"]').getBoundingClientRect().width;"
            " return lo <= w && w <= hi; }", arg=[low, high], timeout=15_000)
        box = page.locator('[data-testid="floating-panel"]').bounding_box()
        assert viewport["width"] - (box["x"] + box["width"]) < 40, box  # at the right edge
    assert panel_px(LAPTOP["width"], True) < 0.4 * LAPTOP["width"]
    assert panel_px(PROJECTOR["width"], True) == PANEL_PX_PRESENT
    assert panel_px(0.75 * PROJECTOR["width"], True) == PANEL_PX_PRESENT  # a lowered ratio


MENU_TEXT_FITS = """options => {
    const input = document.querySelector('input[aria-label="Preset"]')
        || [...document.querySelectorAll('label')].find(l => l.innerText.trim() === 'Preset')
            ?.closest('.mantine-InputWrapper-root, div')?.parentElement?.querySelector('input');
    const style = getComputedStyle(input);
    const room = input.clientWidth - parseFloat(style.paddingLeft)
        - parseFloat(style.paddingRight);
    const ctx = document.createElement('canvas').getContext('2d');
    ctx.font = `${style.fontWeight} ${style.fontSize} ${style.fontFamily}`;
    return [room, options.map(t => [t, ctx.measureText(t).width])];
}"""


@pytest.mark.parametrize("viewport", [PROJECTOR, LAPTOP], ids=["projector", "laptop"])
def test_every_preset_menu_text_fits_the_menu_box(open_at: Any, viewport: dict[str, int]
                                                  ) -> None:
    """The preset menu's box shows the whole option text of every preset (its short ``menu``
    title), in presentation mode on the projector and in normal mode on the laptop."""
    page = open_at(viewport)
    if viewport is LAPTOP:
        set_presentation(page, False)
    room, widths = page.evaluate(MENU_TEXT_FITS, [preset_option(p) for p in PRESETS.values()])
    assert room > 150, room
    too_wide = [(text, round(w)) for text, w in widths if w > room]
    assert not too_wide, (round(room), too_wide)


def test_screenshots_projector_and_laptop(open_at: Any, screenshot_dir: Any) -> None:
    page = open_at(PROJECTOR)
    for pid in SHOWN:
        select_preset(page, pid)
        time.sleep(2.5)
        dismiss_webgl_notice(page)  # it may come late
        page.screenshot(path=str(screenshot_dir / f"present-{pid}.png"))
    page.context.close()
    page = open_at(LAPTOP)
    set_presentation(page, False)
    page.get_by_text("Display", exact=True).click()  # fold the toggles again
    for pid in SHOWN:
        select_preset(page, pid)
        time.sleep(2.5)
        dismiss_webgl_notice(page)
        page.screenshot(path=str(screenshot_dir / f"normal-{pid}.png"))
        # The results are above the fold, without scrolling: the verdict and the ω table.
        for selector in (".k8-results .verdict", ".k8-results table.results th"):
            box = page.locator(selector).first.bounding_box()
            assert box is not None and box["y"] + box["height"] <= LAPTOP["height"], (
                pid, selector, box)


SEARCH_PX = 3
"""How far from the projected shaft's centre line a sample looks for the shaft's colour: the
projection is the browser's own camera, so this only allows for rasterisation and shading
across the shaft (it is 6 px wide or more there)."""


def shaft_pixels(image: np.ndarray, a: tuple[float, float], b: tuple[float, float],
                 lo: float, hi: float, want: tuple[int, int, int]) -> np.ndarray:
    """Along the screen segment a→b, between fractions lo and hi of its length, the pixel
    nearest in colour to ``want`` within SEARCH_PX of each of 40 samples."""
    out = []
    wanted = np.asarray(want, float)
    for t in np.linspace(lo, hi, 40):
        x = int(round(a[0] + t * (b[0] - a[0])))
        y = int(round(a[1] + t * (b[1] - a[1])))
        patch = image[max(0, y - SEARCH_PX):y + SEARCH_PX + 1,
                      max(0, x - SEARCH_PX):x + SEARCH_PX + 1].reshape(-1, 3)
        out.append(patch[int(np.argmin(np.linalg.norm(patch - wanted, axis=1)))])
    return np.array(out, float)


def legend_colours(page: Any) -> list[tuple[int, int, int]]:
    """The legend's swatches as the page renders them (computed background colours)."""
    page.locator(".k8-legend summary").click()
    colours = page.evaluate("""() => [...document.querySelectorAll('.k8-legend .swatch')]
        .map(s => getComputedStyle(s).backgroundColor.match(/\\d+/g).slice(0, 3).map(Number))""")
    page.locator(".k8-legend summary").click()
    return [tuple(c) for c in colours]


def test_velocity_and_omega_arrows_render_in_their_legend_colours(
        browser: Any, server: Server, screenshot_dir: Any) -> None:
    """Exercise 8.13 on the projector: the shafts of ṗ1 and of ω, sampled on screen where
    nothing else is drawn over them (handles hidden), are the legend's dark blue and orange.
    ṗ1 is sampled from 15 % to 75 % of its length, ω from 86 % to 97 %: its inner part is
    inside the translucent ball and is seen through it, blended with the ball's colour
    (measured (166, 124, 49) there, 65 units off).

    The app runs in this process: the arrows are where the session drew them, projected with
    the camera the browser reported (a camera computed here from the data was off by a
    shaft's width or more in about one run in four)."""
    from PIL import Image

    pid = "exercise-8.13"
    server.present = True
    with open_tab(browser, server, PROJECTOR) as (page, session):
        session.load_preset(pid)
        assert session.wait_idle(20.0)
        session.to_explore()  # an exercise opens in Solve mode, without ω
        assert session.wait_idle(20.0)
        blue, _, orange = legend_colours(page)[:3]
        session.set_show_handles(False)
        camera_settled(session)
        time.sleep(1.0)  # the last frame drawn (software WebGL)
        path = screenshot_dir / f"colours-{pid}.png"
        page.screenshot(path=str(path))
        image = np.asarray(Image.open(path).convert("RGB")).astype(int)

        with session.lock:
            view, results = session.view, session.results
            assert view.scales is not None and results is not None
            a = results.analysis
            assert a is not None and a.omega is not None
            p1 = results.state.points()[0]
            velocities = results.state.array("velocities")
            assert velocities is not None
            v1_end = p1 + view.scales.vector * velocities[0]
            w_end = a.centroid + view.scales.angular * a.omega
            drawn = [(s, e) for batch in (view.arrows, view.big_arrows)
                     for s, e in zip(batch.ends()[::2], batch.ends()[1::2])]
            segments = {"ṗ1": (p1, v1_end), "ω": (a.centroid, w_end)}
            for name, (s0, e0) in segments.items():
                assert any(np.allclose(s0, s, atol=1e-6) and np.allclose(e0, e, atol=1e-6)
                           for s, e in drawn), (name, "not drawn", drawn)
            ends = {name: (page_pixel(session, page, s0), page_pixel(session, page, e0))
                    for name, (s0, e0) in segments.items()}

    for name, want, lo, hi in (("ṗ1", blue, 0.15, 0.75), ("ω", orange, 0.86, 0.97)):
        pixels = shaft_pixels(image, *ends[name], lo, hi, want)
        dist = np.linalg.norm(pixels - np.asarray(want, float), axis=1)
        assert np.median(dist) <= 12.0, (name, want, ends[name], pixels[np.argsort(dist)][::8],
                                         dist, str(path))
