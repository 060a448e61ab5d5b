"""How the browser tests find chromium (tests/chromium.py), with the environment and the file
system stood in for: the variable wins, Debian's path is the default, then the PATH, and
nothing found is an error naming both the variable and the package."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.chromium import DEFAULT, ENV_VAR, ChromiumNotFound, find_chromium, is_executable_file

ROOT = Path(__file__).resolve().parent.parent


def no_path(name: str) -> str | None:
    return None


def only(*paths: str):
    return lambda path: path in paths


def test_the_variable_wins_over_debians_path():
    found = find_chromium({ENV_VAR: "/opt/chromium/chrome"}, no_path,
                          only("/opt/chromium/chrome", DEFAULT))
    assert found == "/opt/chromium/chrome"


def test_debians_path_is_the_default():
    assert DEFAULT == "/usr/bin/chromium"
    assert find_chromium({}, lambda name: f"/snap/bin/{name}", only(DEFAULT)) == DEFAULT


def test_an_empty_variable_counts_as_unset():
    assert find_chromium({ENV_VAR: "  "}, no_path, only(DEFAULT)) == DEFAULT


def test_without_debians_binary_the_path_is_searched_chromium_first():
    assert find_chromium({}, lambda name: f"/snap/bin/{name}", only()) == "/snap/bin/chromium"
    browser_only = {"chromium-browser": "/usr/bin/chromium-browser"}.get
    assert find_chromium({}, browser_only, only()) == "/usr/bin/chromium-browser"


def test_a_variable_naming_no_executable_fails_and_is_not_passed_over():
    with pytest.raises(ChromiumNotFound) as info:
        find_chromium({ENV_VAR: "/nowhere/chromium"}, no_path, only(DEFAULT))
    message = str(info.value)
    assert f"{ENV_VAR}=/nowhere/chromium is not an executable file" in message
    assert DEFAULT in message


def test_nothing_found_names_the_variable_and_the_package():
    with pytest.raises(ChromiumNotFound) as info:
        find_chromium({}, no_path, only())
    message = str(info.value)
    assert ENV_VAR in message
    assert "apt-get install -y chromium" in message
    assert DEFAULT in message


def test_is_executable_file_needs_a_file_with_the_execute_bit(tmp_path):
    script = tmp_path / "chromium"
    script.write_text("#!/bin/sh\n")
    assert not is_executable_file(str(script))
    script.chmod(0o755)
    assert is_executable_file(str(script))
    assert not is_executable_file(str(tmp_path))  # a directory
    assert not is_executable_file(str(tmp_path / "missing"))


def test_module_command_reports_the_path_or_the_error(tmp_path):
    fake = tmp_path / "my-chromium"
    fake.write_text("#!/bin/sh\n")
    fake.chmod(0o755)
    run = [sys.executable, "-m", "tests.chromium"]
    found = subprocess.run(run, cwd=ROOT, capture_output=True, text=True, timeout=30,
                           env={**os.environ, ENV_VAR: str(fake)})
    assert (found.returncode, found.stdout.strip()) == (0, str(fake))
    missing = subprocess.run(run, cwd=ROOT, capture_output=True, text=True, timeout=30,
                             env={**os.environ, ENV_VAR: str(tmp_path / "none")})
    assert missing.returncode == 1
    assert missing.stderr.startswith(f"error: {ENV_VAR}=") and missing.stdout == ""
