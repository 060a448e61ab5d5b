"""Screenshots of the app, for the README and for looking at the figure (issue 9).

    python -m tests.screenshots PORT OUTDIR WIDTH HEIGHT [present]

Starts ``app.py`` on 127.0.0.1:PORT (with ``--present`` when a fifth argument is given), opens
headless chromium (:mod:`tests.chromium`) at WIDTH×HEIGHT and shoots Example 8.3.1, Exercise
8.1 (Explore), Exercise 8.13 (Explore) and the 8.12 demo, the results panel scrolled to the
slowest points and viser's software-WebGL notice closed. The README's static/screenshot.png is
``example-8.3.1-1920x1080-present.png``.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time

from playwright.sync_api import sync_playwright

from scenes.presets import load_presets
from scenes.results_html import preset_heading, preset_option
from tests.chromium import find_chromium

SHOTS = ("example-8.3.1", "exercise-8.1", "exercise-8.13", "demo-8.12-rotated-frame")
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
SCROLL = """() => { const m = document.querySelector('.minset');
                    if (m) m.scrollIntoView({block: 'end'}); }"""


def _wait_port(port: int, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), 1).close()
            return
        except OSError:
            time.sleep(0.5)
    raise SystemExit(f"the app did not listen on 127.0.0.1:{port} within {timeout:.0f} s")


def _open(page, preset) -> None:  # type: ignore[no-untyped-def]
    option = preset_option(preset)
    page.get_by_label("Preset", exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()
    page.wait_for_function("""t => { const e = document.querySelector('.k8-about .title');
                                     return e && e.innerText.trim() === t; }""",
                           arg=preset_heading(preset))
    if preset.kind == "exercise":
        page.wait_for_selector('.k8-mode[data-mode="solve"]', state="attached")
        page.get_by_role("button", name="Explore: show everything").click()
        page.wait_for_selector('.k8-mode[data-mode="explore"]', state="attached")


def main(port: int, out: str, width: int, height: int, present: bool) -> None:
    presets = load_presets()
    args = [sys.executable, "app.py", "--port", str(port), "--preset", SHOTS[0]]
    if present:
        args.append("--present")
    with open(f"{out}/server.log", "a") as log:
        server = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT)
    try:
        _wait_port(port)
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=find_chromium(), args=FLAGS)
            page = browser.new_page(viewport={"width": width, "height": height})
            page.goto(f"http://127.0.0.1:{port}/")
            page.wait_for_selector(".k8-results .verdict", state="attached", timeout=60000)
            for pid in SHOTS:
                if pid != SHOTS[0]:
                    _open(page, presets[pid])
                page.wait_for_selector(".k8-results .verdict", state="attached")
                page.wait_for_function("() => !document.querySelector('.k8-results .pending')",
                                       timeout=30000)
                page.evaluate(SCROLL)
                notice = page.get_by_text("Software WebGL rendering detected")
                if notice.is_visible():
                    page.mouse.click(288, 81)  # its close button (same CSS px at any size)
                page.mouse.move(width // 3, height - 5)
                time.sleep(4)
                name = f"{out}/{pid}-{width}x{height}{'-present' if present else ''}.png"
                page.screenshot(path=name)
                print("shot", name, flush=True)
            browser.close()
    finally:
        server.send_signal(signal.SIGINT)
        try:
            server.wait(15)
        except subprocess.TimeoutExpired:
            server.kill()


if __name__ == "__main__":
    main(int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), len(sys.argv) > 5)
