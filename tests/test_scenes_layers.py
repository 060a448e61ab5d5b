"""The app's modules depend one way: session → view, panel, state; view → state; panel → state
(through the HTML builders); nothing in ``scenes`` imports the session; the data, layout and
HTML modules know nothing of viser. Checked on the source (every import, including those only
for type checking) and, for viser, in a fresh interpreter.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"

PURE = ("state", "fields", "labels", "drawing", "results_html", "exact_jobs", "presets",
        "bodies")
"""Modules that must work without viser (plain data, layout, HTML, the data files)."""


def imports(path: Path) -> set[str]:
    """Every module ``path`` imports, anywhere in the file."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
    return found


def scenes_graph() -> dict[str, set[str]]:
    graph = {}
    for path in sorted(SCENES.glob("*.py")):
        if path.stem == "__init__":
            continue
        graph[path.stem] = {name.split(".")[1] for name in imports(path)
                            if name.startswith("scenes.") and name.count(".") >= 1
                            and (SCENES / f"{name.split('.')[1]}.py").exists()}
    return graph


def test_nothing_in_scenes_imports_the_session() -> None:
    graph = scenes_graph()
    assert "session" in graph
    users = sorted(m for m, deps in graph.items() if "session" in deps)
    assert users == [], users


def test_view_and_panel_do_not_know_each_other() -> None:
    graph = scenes_graph()
    assert graph["view"] <= {"state", "drawing", "labels"}, graph["view"]
    assert graph["panel"] <= {"state", "results_html", "presets"}, graph["panel"]
    assert graph["state"] <= {"fields", "presets"}, graph["state"]
    assert graph["results_html"] <= {"state", "presets"}, graph["results_html"]
    assert graph["labels"] == set() and graph["fields"] == set()


def test_the_scenes_modules_form_no_cycle() -> None:
    graph = scenes_graph()
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for dep in sorted(graph.get(node, ())):
            assert state.get(dep) != 1, " → ".join([*path, node, dep])
            if dep not in state:
                visit(dep, [*path, node])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])


def test_data_layout_and_html_modules_do_not_use_viser() -> None:
    for name in PURE:
        assert not any(m == "viser" or m.startswith("viser.")
                       for m in imports(SCENES / f"{name}.py")), name
    code = ("import sys; " + "; ".join(f"import scenes.{m}" for m in PURE)
            + "; print(sorted(m for m in sys.modules if m.split('.')[0] == 'viser' "
              "or m == 'scenes.session'))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", out.stdout


def test_only_the_app_imports_the_session() -> None:
    assert "scenes.session" in imports(ROOT / "app.py")
    for path in sorted((ROOT / "kinematics").glob("*.py")):
        assert not any(m.startswith(("scenes.session", "scenes.view", "scenes.panel"))
                       for m in imports(path)), path.name
