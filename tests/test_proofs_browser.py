"""The proof exercises' demos in a real browser (headless chromium): each opens with its
folder expanded, showing the identities (or D's diagnosis for the wrench) for its data."""

from __future__ import annotations

from typing import Any

import pytest

from scenes.identities_panel import IDENTITIES_TITLE, WRENCH_TITLE
from tests.test_app_browser import select_preset

pytestmark = pytest.mark.browser

DEMOS = {
    "demo-8.4-orthogonality": (IDENTITIES_TITLE, "tr(PṖᵀ) = 0 holds"),
    "demo-8.5-omega-squared": (IDENTITIES_TITLE, "vect(Ω²P) = Ḋω holds"),
    "demo-8.9-inertia": (IDENTITIES_TITLE, "Σ(‖rᵢ‖²1 − rᵢrᵢᵀ) = tr(R)1 − R holds"),
    "demo-8.10-wrench": (WRENCH_TITLE, "D is singular: tr P = 0"),
}


def test_each_proof_demo_opens_with_its_panel(open_page: Any, screenshot_dir: Any) -> None:
    page = open_page()
    for preset_id, (title, words) in DEMOS.items():
        select_preset(page, preset_id)
        page.get_by_text(title, exact=True).first.wait_for(state="visible")
        shown = page.get_by_text(words, exact=False).first
        shown.wait_for(state="visible", timeout=20_000)  # open: no click needed
        assert "✔" in page.locator(".k8-identity .verdict").first.inner_text() or \
            preset_id == "demo-8.10-wrench"
        other = WRENCH_TITLE if title == IDENTITIES_TITLE else IDENTITIES_TITLE
        assert page.get_by_text(other, exact=True).count() == 0 or \
            not page.get_by_text(other, exact=True).first.is_visible()
        page.screenshot(path=str(screenshot_dir / f"{preset_id}.png"))
