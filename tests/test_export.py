"""Export (scenes.export and the session's Export folder): the problem file reads back in the
command line to the very data on screen, and the worked solution is a page with the
derivation in MathML. Nothing is exported in Solve mode."""

from __future__ import annotations

import json
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import viser

from kinematics.problem import problem_from_data
from scenes.export import problem_document, solution_page
from scenes.presets import load_presets
from scenes.session import Session
from scenes.state import state_from_preset
from tests.test_session import ROOT, fire_gizmo, make_session, run_callback
from tests.test_session import server as server  # noqa: F401 - the module's viser server

PRESETS = load_presets()


def _downloads(s: Session) -> list[tuple[str, bytes]]:
    got: list[tuple[str, bytes]] = []
    s.client.send_file_download = (  # type: ignore[attr-defined]
        lambda name, content, save_immediately=False: got.append((name, content)))
    return got


def click(handle, session: Session) -> None:
    for cb in handle._impl.update_cb:
        run_callback(cb, SimpleNamespace(client=object(), client_id=1, target=handle))
    assert session.wait_idle()


def test_an_exact_preset_exports_its_texts_and_reads_back_exactly() -> None:
    preset = PRESETS["example-8.3.1"]
    state = state_from_preset(preset)
    doc = problem_document(state, preset)
    assert doc["velocities"][0] == state.vectors["velocities"][0].text  # "0, 0, (4-sqrt(2))/4"
    problem = problem_from_data(json.loads(json.dumps(doc)), "file")
    assert np.array_equal(problem.points, state.points())
    assert np.array_equal(problem.velocities, state.array("velocities"))
    assert np.array_equal(problem.accelerations, state.array("accelerations"))
    assert problem.velocities_exact is not None


def test_dragged_data_export_floats_that_read_back_to_the_same_numbers(
        server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        tip = s.view.gizmo_position("velocities", 0, s.state)
        fire_gizmo(s, 0, tip + np.array([0.0123456789, 0.0, 0.0]), "end")
        got = _downloads(s)
        click(s.export_problem, s)
        assert len(got) == 1 and got[0][0] == "example-8.2.1c.json"
        problem = problem_from_data(json.loads(got[0][1]), "file")
        assert np.array_equal(problem.velocities, s.state.array("velocities"))  # bit for bit


def test_the_command_line_analyzes_the_downloaded_file(server: viser.ViserServer,
                                                       tmp_path) -> None:
    with make_session(server, "example-8.2.1a") as s:
        got = _downloads(s)
        click(s.export_problem, s)
    path = tmp_path / got[0][0]
    path.write_bytes(got[0][1])
    out = subprocess.run([sys.executable, "-m", "kinematics", "analyze", str(path), "--json"],
                         cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["velocity"]["compatible"] is False  # 8.2.1 (a): the incompatible data


def test_the_worked_solution_is_a_page_with_the_derivation(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.3.1") as s:
        got = _downloads(s)
        click(s.export_solution, s)
    name, content = got[0]
    page = content.decode("utf-8")
    assert name == "example-8.3.1-solution.html"
    assert page.startswith("<!DOCTYPE html>") and "<math" in page and "</html>" in page
    assert PRESETS["example-8.3.1"].title in page
    assert "<script" not in page.lower()


def test_solution_page_escapes_the_data_text() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    state.labels[0] = "<b>P1</b>"
    page = solution_page(state, None).decode("utf-8")
    assert "<b>P1</b>" not in page and "&lt;b&gt;P1&lt;/b&gt;" in page


def test_solve_mode_exports_nothing(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.1") as s:
        assert s.solving and not s.export_problem.visible and not s.export_solution.visible
        got = _downloads(s)
        click(s.export_solution, s)
        click(s.export_problem, s)
        assert got == []
