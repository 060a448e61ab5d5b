"""Fixtures for the app's tests: the server as a subprocess, one headless chromium per module.

Browser tests are marked ``browser`` and run by default. chromium is found as
:func:`tests.chromium.find_chromium` says (``$K8_CHROMIUM``, else Debian's ``/usr/bin/chromium``,
else ``chromium``/``chromium-browser`` on the PATH). A missing chromium or playwright is a failure
that says what to install (never a skip: a skipped suite hides a broken install).
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import settings

from tests.chromium import ENV_VAR, ChromiumNotFound, find_chromium

ROOT = Path(__file__).resolve().parent.parent
SCREENSHOTS = ROOT / "tests" / "screenshots"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]
VIEWPORT = {"width": 1280, "height": 860}
INSTALL_HINT = ("install the browser test tools: `pip install -r requirements-dev.txt` and "
                f"Debian's chromium (`apt-get install -y chromium`), or set {ENV_VAR}")

if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

# Property tests draw the same examples on every run ("default": a red CI run is reproducible
# and a green one is not luck); "fuzz" draws fresh random examples on each run, to search
# (`HYPOTHESIS_PROFILE=fuzz python -m pytest tests/test_numerics.py` in a loop; README).
settings.register_profile("default", derandomize=True, print_blob=True)
settings.register_profile("fuzz", derandomize=False, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "browser: drives the app in headless chromium (playwright); run by default")


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def wait_for_http(url: str, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            err = app_stderr(proc) if hasattr(proc, "log_paths") else ""
            raise RuntimeError(f"app.py exited with {proc.returncode} before serving:\n{err}")
        try:
            with urllib.request.urlopen(url, timeout=2) as resp:
                if resp.status == 200:
                    return
        except OSError:
            time.sleep(0.2)
    raise RuntimeError(f"app.py did not answer on {url} within {timeout} s")


def start_app(*extra: str, log_dir: Path | None = None, loopback: str = "127.0.0.1"
              ) -> tuple[subprocess.Popen, str]:
    """``python app.py --port <free>`` as a subprocess; returns it and its URL on ``loopback``
    (``127.0.0.1`` or ``[::1]``) once it answers there.

    Its output goes to files (``proc.log_paths``), not pipes that could fill up and block it.
    """
    import tempfile

    port = free_port()
    log_dir = Path(tempfile.mkdtemp(prefix="k8-app-")) if log_dir is None else log_dir
    out_path, err_path = log_dir / "stdout.txt", log_dir / "stderr.txt"
    with open(out_path, "w") as out, open(err_path, "w") as err:
        proc = subprocess.Popen(
            [sys.executable, str(ROOT / "app.py"), "--port", str(port), *extra],
            cwd=ROOT, stdout=out, stderr=err, text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1", "K8_TIMING": "1"},
        )
    proc.log_paths = (out_path, err_path)  # type: ignore[attr-defined]
    url = f"http://{loopback}:{port}/"
    try:
        wait_for_http(url, proc)
    except BaseException:
        stop_app(proc)
        raise
    return proc, url


def app_stderr(proc: subprocess.Popen) -> str:
    return proc.log_paths[1].read_text()  # type: ignore[attr-defined]


def stop_app(proc: subprocess.Popen) -> None:
    """Stop the app started by :func:`start_app` (by its PID only)."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


@pytest.fixture(scope="module")
def app_process() -> Iterator[tuple[subprocess.Popen, str]]:
    proc, url = start_app()
    try:
        yield proc, url
    finally:
        stop_app(proc)
    # A traceback on the server side is a failure even if the pages looked fine.
    err = app_stderr(proc)
    assert "Traceback" not in err, f"the app logged an error:\n{err}"


@pytest.fixture(scope="module")
def app_url(app_process: tuple[subprocess.Popen, str]) -> str:
    return app_process[1]


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as exc:
        pytest.fail(f"playwright is not installed ({exc}); {INSTALL_HINT}", pytrace=False)
    try:
        chromium = find_chromium()
    except ChromiumNotFound as exc:
        pytest.fail(str(exc), pytrace=False)
    with sync_playwright() as pw:
        try:
            browser = pw.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        except Exception as exc:  # noqa: BLE001 - report what to install
            pytest.fail(f"cannot launch chromium at {chromium}: {exc}; {INSTALL_HINT}",
                        pytrace=False)
        try:
            yield browser
        finally:
            browser.close()


@pytest.fixture(scope="session")
def screenshot_dir() -> Path:
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    ignore = SCREENSHOTS / ".gitignore"
    if not ignore.exists():
        ignore.write_text("# Written by the browser tests: look at them, do not commit them.\n*\n")
    return SCREENSHOTS


@pytest.fixture
def open_page(browser: Any, app_url: str) -> Iterator[Callable[..., Any]]:
    """Open the app in a fresh tab (closed at the end of the test). Tabs are CPU-heavy with
    software WebGL: open them one at a time."""
    pages: list[Any] = []

    def _open(query: str = "") -> Any:
        context = browser.new_context(viewport=VIEWPORT)
        page = context.new_page()
        page.set_default_timeout(30_000)
        page.goto(app_url + query)
        page.wait_for_selector("canvas", state="attached")
        page.wait_for_selector(".k8-results .verdict", state="attached")
        dismiss_webgl_notice(page)
        pages.append(page)
        return page

    yield _open
    for page in pages:
        try:
            page.context.close()
        except Exception:  # noqa: BLE001 - already closed by the test
            pass


def dismiss_webgl_notice(page: Any) -> None:
    """Close viser's "Software WebGL rendering detected" notice (headless chromium)."""
    notice = page.locator("#webgl-software-rendering")
    try:
        notice.wait_for(timeout=4_000)
        notice.locator("button.mantine-Notification-closeButton").evaluate("b => b.click()")
        notice.wait_for(state="detached", timeout=3_000)
    except Exception:  # noqa: BLE001 - the notice is cosmetic; absent on real GPUs
        pass
