"""The modules depend one way: the math (``kinematics``) never loads the app (``scenes``),
viser or trimesh, and no two project modules import each other, directly or round a loop.

Two checks of the one-way rule: each ``kinematics`` module imported alone in a fresh
interpreter (what actually gets loaded), and the import graph read from the source with
``ast`` (every ``import`` statement, inside functions and under ``TYPE_CHECKING`` too, which
the first check cannot see). ``kinematics.__main__`` is the command line's composition root
and the one module of ``kinematics`` allowed to import ``scenes`` (see its docstring).
"""

from __future__ import annotations

import ast
import json
import pkgutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import networkx as nx
import pytest

import kinematics

ROOT = Path(__file__).resolve().parents[1]
APP_PACKAGES = ("scenes", "viser", "trimesh")
"""What the math package must never load (sympy and numpy are its own dependencies)."""
COMPOSITION_ROOTS = ("kinematics.__main__",)

MATH_MODULES = sorted(
    info.name for info in pkgutil.walk_packages(kinematics.__path__, prefix="kinematics.")
    if info.name not in COMPOSITION_ROOTS)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _project_files() -> dict[str, Path]:
    files = [ROOT / "app.py", *sorted((ROOT / "kinematics").rglob("*.py")),
             *sorted((ROOT / "scenes").rglob("*.py"))]
    return {_module_name(p): p for p in files}


PROJECT = _project_files()


def _imported_names(name: str, path: Path) -> Iterator[tuple[str, int]]:
    """The module each ``import`` statement of the file loads, with its line: ``X.Y`` for
    ``import X.Y``; for ``from X import a``, ``X.a`` when that is a project module, else ``X``
    (relative imports resolved against ``name``'s package)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                anchor = parts[:len(parts) - (node.level - 1)]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                yield (sub if sub in PROJECT else base), node.lineno


def _project_module(imported: str) -> str | None:
    """The project module an imported name loads (its longest prefix that is one)."""
    parts = imported.split(".")
    for k in range(len(parts), 0, -1):
        candidate = ".".join(parts[:k])
        if candidate in PROJECT:
            return candidate
    return None


def _graph() -> dict[str, set[str]]:
    """Module → the project modules it imports (anywhere in its source)."""
    graph: dict[str, set[str]] = {name: set() for name in PROJECT}
    for name, path in PROJECT.items():
        for imported, _ in _imported_names(name, path):
            target = _project_module(imported)
            if target is not None and target != name:
                graph[name].add(target)
    return graph


def _digraph(graph: dict[str, set[str]]) -> nx.DiGraph:
    return nx.DiGraph([(a, b) for a, targets in graph.items() for b in targets])


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (``[a, b, …, a]``) through each knot (strongly connected set of more than
    one module) of ``graph``."""
    g = _digraph(graph)
    loops = []
    for knot in nx.strongly_connected_components(g):
        if len(knot) > 1:
            cycle = nx.find_cycle(g.subgraph(knot), source=min(knot))
            loops.append([edge[0] for edge in cycle] + [cycle[-1][1]])
    return sorted(loops)


# ------------------------------------------------------------------------------ the tests


def test_every_math_module_is_found() -> None:
    assert {"kinematics.analysis", "kinematics.expressions", "kinematics.display",
            "kinematics.problem", "kinematics.report"} <= set(MATH_MODULES)
    assert "kinematics.__main__" not in MATH_MODULES


@pytest.mark.parametrize("module", MATH_MODULES)
def test_math_module_alone_loads_nothing_of_the_app(module: str) -> None:
    script = ("import importlib, json, sys\n"
              f"importlib.import_module({module!r})\n"
              f"print(json.dumps(sorted(m for m in sys.modules "
              f"if m.partition('.')[0] in {APP_PACKAGES!r})))\n")
    out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    loaded = json.loads(out.stdout)
    assert loaded == [], f"importing {module} loaded {loaded}"


@pytest.mark.parametrize("module", MATH_MODULES)
def test_math_module_source_imports_nothing_of_the_app(module: str) -> None:
    found = [f"line {line}: {imported}"
             for imported, line in _imported_names(module, PROJECT[module])
             if imported.partition(".")[0] in APP_PACKAGES]
    assert found == [], f"{module} imports the app: {found}"


def test_the_composition_root_is_what_starts_the_command_line() -> None:
    imported = {name for name, _ in _imported_names("kinematics.__main__",
                                                    PROJECT["kinematics.__main__"])}
    assert "scenes.cli" in imported
    assert all("kinematics.__main__" not in targets for targets in _graph().values())


def test_the_import_reader_sees_imports_in_functions_under_type_checking_and_relative(
        tmp_path: Path) -> None:
    path = tmp_path / "mod.py"
    path.write_text("from typing import TYPE_CHECKING\n"
                    "if TYPE_CHECKING:\n    import viser.infra\n"
                    "def f():\n    from scenes.presets import load_presets\n"
                    "    from . import display\n    from .errors import InputError\n",
                    encoding="utf-8")
    assert {n for n, _ in _imported_names("kinematics.mod", path)} == {
        "typing", "viser.infra", "scenes.presets", "kinematics.display", "kinematics.errors"}
    assert "kinematics.errors" in _graph()["kinematics.bodyset"]  # `from .errors import …`


def test_the_cycle_finder_finds_a_loop_and_only_a_loop() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c", "a"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_project_modules_import_each_other_one_way_only() -> None:
    loops = _cycles(_graph())
    assert loops == [], "import cycles:\n" + "\n".join(" → ".join(loop) for loop in loops)


# ------------------------------------------------------------------------------ scenes

SCENES_PURE = ("scenes.state", "scenes.labels", "scenes.drawing", "scenes.camera", "scenes.nodes",
               "scenes.results_html", "scenes.solve_html", "scenes.solve",
               "scenes.exact_jobs", "scenes.presets", "scenes.bodies", "scenes.netaddr",
               "scenes.cli")
"""The app's modules that must work without viser (plain data, layout, HTML, the data files,
the command line)."""


def test_nothing_but_the_app_imports_the_session() -> None:
    users = sorted(m for m, deps in _graph().items() if "scenes.session" in deps)
    assert users == ["app"], users


def test_view_and_panel_know_only_the_state_and_their_own_helpers() -> None:
    graph = _graph()
    scenes = {m: {d for d in deps if d.startswith("scenes.")} for m, deps in graph.items()}
    assert scenes["scenes.view"] <= {"scenes.state", "scenes.drawing", "scenes.camera",
                                     "scenes.labels", "scenes.nodes", "scenes.fastprops"}
    assert scenes["scenes.fastprops"] == set()
    assert scenes["scenes.nodes"] == set()
    assert scenes["scenes.panel"] <= {"scenes.state", "scenes.results_html", "scenes.presets",
                                      "scenes.fastprops", "scenes.exercise_panel"}
    # The exercise section of the panel: HTML helpers and viser shortcuts (a part's feedback
    # is a fastprops.LazyHtml) only: grading is the session's.
    assert scenes["scenes.exercise_panel"] <= {"scenes.results_html", "scenes.presets",
                                               "scenes.solve_html", "scenes.fastprops"}
    assert scenes["scenes.solve_html"] <= {"scenes.results_html", "scenes.presets",
                                           "scenes.math_text"}
    assert scenes["scenes.state"] <= {"scenes.presets"}, scenes["scenes.state"]
    assert scenes["scenes.results_html"] <= {"scenes.state", "scenes.presets"}
    assert scenes["scenes.labels"] == set()


def test_data_layout_and_html_modules_load_no_viser() -> None:
    for module in SCENES_PURE:
        found = [n for n, _ in _imported_names(module, PROJECT[module])
                 if n.partition(".")[0] == "viser"]
        assert found == [], (module, found)
    script = ("import json, sys\n" + "".join(f"import {m}\n" for m in SCENES_PURE)
              + "print(json.dumps(sorted(m for m in sys.modules if m.partition('.')[0] == "
                "'viser' or m == 'scenes.session')))\n")
    out = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == []
