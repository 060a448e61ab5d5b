"""The README's two set-up commands, `.ci/run` and the requirements files agree: CI runs the
README's very test command, both commands install into a virtual environment (the system pip
refuses to install outside one), and every requirement is pinned."""

from __future__ import annotations

import ast
import importlib.metadata
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
CI_RUN = ROOT / ".ci" / "run"
PINNED = re.compile(r"^[A-Za-z0-9_.\-]+==[0-9][0-9A-Za-z.+\-]*$")


def setup_commands() -> list[str]:
    """The indented command lines of the README's section "The two commands"."""
    text = README.read_text(encoding="utf-8")
    section = text.split("\n## The two commands\n", 1)[1].split("\n## ", 1)[0]
    return [line.strip() for line in section.splitlines() if line.startswith("    ")]


def command(word: str) -> str:
    found = [c for c in setup_commands() if word in c]
    assert len(found) == 1, f"expected one README set-up command with {word!r}, got {found}"
    return found[0]


def ci_lines() -> list[str]:
    """.ci/run's lines that run something (comments and blank lines left out)."""
    lines = [line.strip() for line in CI_RUN.read_text(encoding="utf-8").splitlines()]
    return [line for line in lines if line and not line.startswith("#")]


def test_readme_gives_exactly_two_set_up_commands():
    commands = setup_commands()
    assert len(commands) == 2, commands
    assert command("app.py").endswith(".venv/bin/python app.py")
    assert command("pytest").endswith(".venv/bin/python -m pytest")


def test_ci_runs_the_readmes_test_command_word_for_word_and_last():
    test_command = command("pytest")
    lines = ci_lines()
    assert lines.count(test_command) == 1, f".ci/run does not run {test_command!r}"
    at = lines.index(test_command)
    # Nothing after it runs another command: only its status is collected and reported.
    after = "\n".join(lines[at + 1:])
    assert "pytest" not in after and "pip" not in after and "venv" not in after, after


def test_ci_rebuilds_the_environment_before_it_installs_and_lints():
    lines = ci_lines()
    rebuild = lines.index("rm -rf .venv")
    install = lines.index(".venv/bin/pip install --quiet -r requirements-dev.txt")
    assert rebuild < lines.index("python3 -m venv .venv") < install
    assert install < lines.index('.venv/bin/ruff check . || failed+=("ruff check .")')
    assert any(line.startswith(".venv/bin/mypy kinematics scenes app.py ||") for line in lines)
    assert not any("system-site-packages" in line for line in lines)


def test_both_commands_install_only_into_the_virtual_environment():
    for cmd in setup_commands():
        steps = [step.strip() for step in cmd.split("&&")]
        assert steps[0] == "python3 -m venv .venv", cmd
        for step in steps[1:]:
            words = step.split()
            assert words[0].startswith(".venv/bin/"), f"{step!r} runs outside .venv"
            assert "apt-get" not in words and "sudo" not in words, step


def test_ci_script_is_valid_bash():
    result = subprocess.run(["bash", "-n", str(CI_RUN)], capture_output=True, text=True,
                            timeout=30)
    assert result.returncode == 0, result.stderr


def requirement_lines(name: str) -> list[str]:
    lines = (ROOT / name).read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith("#")]


def test_every_requirement_is_pinned():
    runtime = requirement_lines("requirements.txt")
    dev = requirement_lines("requirements-dev.txt")
    assert dev[0] == "-r requirements.txt"
    for line in runtime + dev[1:]:
        assert PINNED.match(line), f"not pinned with ==: {line!r}"
    names = {line.split("==")[0].lower() for line in runtime + dev[1:]}
    # What the code imports and what trimesh needs on the code's paths (networkx: rewinding a
    # mesh file; scipy: the tests' convex hulls), and the tools .ci/run calls.
    assert {"viser", "numpy", "trimesh", "sympy", "networkx"} <= {
        line.split("==")[0].lower() for line in runtime}
    assert {"scipy", "pytest", "hypothesis", "playwright", "ruff", "mypy"} <= names


def imported_top_level_modules() -> set[str]:
    """Top-level modules imported anywhere in the project's Python files (ast, not grep)."""
    found: set[str] = set()
    for path in ROOT.glob("**/*.py"):
        if ".venv" in path.parts or "screenshots" in path.parts:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return found


def test_every_third_party_import_is_a_named_requirement():
    local = {"app", "kinematics", "scenes", "tests", "naive"}  # naive: tests/bench/naive.py
    third_party = imported_top_level_modules() - set(sys.stdlib_module_names) - local
    distributions = importlib.metadata.packages_distributions()
    named = {line.split("==")[0].lower() for line in
             requirement_lines("requirements.txt") + requirement_lines("requirements-dev.txt")[1:]}
    for module in sorted(third_party):
        assert module in distributions, f"{module} is imported but not installed"
        owners = {d.lower() for d in distributions[module]}
        assert owners & named, f"{module} (from {owners}) is imported but not in the requirements"
