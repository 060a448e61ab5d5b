"""A teacher's own presets in a real browser (headless chromium): ``--presets-dir`` with a good
file and a malformed one — the bad one is named (file and field) in the panel while the good
one is in the menu and opens; and "Open preset file" uploads a file into this tab."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from scenes.presets import PRESETS_DIR
from tests.conftest import (
    VIEWPORT,
    app_stderr,
    dismiss_webgl_notice,
    start_app,
    stop_app,
)

pytestmark = pytest.mark.browser

CUBE = (PRESETS_DIR / "example-8.2.1c.toml").read_text(encoding="utf-8")


def renamed(new_id: str, title: str) -> str:
    return CUBE.replace('id = "example-8.2.1c"', f'id = "{new_id}"').replace(
        'title = "Cube: the compatible motion"', f'title = "{title}"').replace(
        'menu = "Cube, compatible motion"\n', "")


@pytest.fixture(scope="module")
def teacher_app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Path]]:
    folder = tmp_path_factory.mktemp("teacher")
    (folder / "my-cube.toml").write_text(renamed("my-cube", "My cube"), encoding="utf-8")
    (folder / "two-points.toml").write_text(renamed("two-points", "Two points").replace(
        'points = [["0", "0", "0"], ["0", "1", "0"], ["0", "1", "1"]]',
        'points = [["0", "0", "0"], ["0", "1", "0"]]'), encoding="utf-8")
    upload = tmp_path_factory.mktemp("upload") / "uploaded-cube.toml"
    upload.write_text(renamed("uploaded-cube", "Uploaded cube"), encoding="utf-8")
    proc, url = start_app("--presets-dir", str(folder))
    try:
        yield url, upload
    finally:
        stop_app(proc)
    err = app_stderr(proc)
    assert "Traceback" not in err, err


def test_a_malformed_teacher_preset_is_named_while_the_others_load(
        browser: Any, teacher_app: tuple[str, Path], screenshot_dir: Path) -> None:
    url, upload = teacher_app
    context = browser.new_context(viewport=VIEWPORT)
    try:
        page = context.new_page()
        page.set_default_timeout(30_000)
        page.goto(url)
        page.wait_for_selector(".k8-results .verdict", state="attached")
        dismiss_webgl_notice(page)
        notes = page.locator(".k8-preset-notes")
        notes.wait_for(state="visible")
        text = notes.inner_text()
        assert "⚠" in text and "two-points.toml" in text and "data" in text, text
        assert "my-cube" not in text

        # The good file is in the menu and opens.
        page.get_by_label("Preset", exact=True).click()
        page.get_by_role("option", name="Example 8.2.1 (c) — My cube", exact=True).click()
        page.wait_for_function(
            """() => { const e = document.querySelector('.k8-about .title');
                       return e && e.innerText.includes('My cube'); }""")

        # An uploaded file opens in this tab.
        page.get_by_text("Files (export, open)", exact=True).click()
        with page.expect_file_chooser() as chooser:
            page.get_by_role("button", name="Open preset file (.toml)").click()
        chooser.value.set_files(str(upload))
        page.wait_for_function(
            """() => { const e = document.querySelector('.k8-about .title');
                       return e && e.innerText.includes('Uploaded cube'); }""")
        page.wait_for_selector(".k8-results .verdict", state="attached")
        page.screenshot(path=str(screenshot_dir / "teacher-presets.png"))
    finally:
        context.close()
