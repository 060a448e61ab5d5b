"""A session without a browser: a real viser server (port 0), a stand-in for the client
handle, and the session's own handlers called directly. Plus the command line of app.py.
"""

from __future__ import annotations

import inspect
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import viser

from kinematics.errors import ExpressionError
from kinematics.expressions import parse_vector_text
from scenes.presets import load_presets
from scenes.results_html import field_label
from scenes.session import Session

PRESETS = load_presets()
ROOT = Path(__file__).resolve().parent.parent


def free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


class FakeClient:
    """What a Session uses of a viser ClientHandle, backed by a real (shared) server."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self.scene = server.scene
        self.gui = server.gui
        self.camera = SimpleNamespace(position=None, look_at=None, up_direction=None)
        self.client_id = 0
        self.flushes = 0
        self._websock_connection = server._websock_server  # its (broadcast) message buffer

    def atomic(self) -> Any:
        return self.server.atomic()

    def flush(self) -> None:
        self.flushes += 1
        self.server.flush()


@pytest.fixture(scope="module")
def server() -> Iterator[viser.ViserServer]:
    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield srv
    finally:
        srv.stop()


@contextmanager
def make_session(server: viser.ViserServer, preset_id: str) -> Iterator[Session]:
    server.scene.reset()
    server.gui.reset()
    session = Session(FakeClient(server), PRESETS, preset_id)  # type: ignore[arg-type]
    try:
        yield session
    finally:
        session.close()


def run_callback(cb: Any, event: Any) -> None:
    """Run a viser callback as viser does: a plain one at once, an ``async`` one to its end
    (the session's never wait on anything)."""
    out = cb(event)
    if inspect.iscoroutine(out):
        try:
            out.send(None)
        except StopIteration:
            return
        raise AssertionError("an event callback awaited something")


def drag_event(handle: Any, position: np.ndarray, phase: str = "update") -> Any:
    """What viser passes to a gizmo callback when the browser moves it."""
    handle._impl.position = np.asarray(position, float)
    return SimpleNamespace(client=object(), client_id=1, target=handle, phase=phase)


def fire_gizmo(session: Session, index: int, position: np.ndarray, phase: str = "update",
               *, wait: bool = True) -> None:
    """Run the gizmo's registered on_update callbacks, as viser does; then (``wait``) let
    the session's worker apply the pose."""
    gizmo = session.view.gizmos[index]
    for cb in gizmo._impl_aux.update_cb:
        run_callback(cb, drag_event(gizmo, position, phase))
    if wait:
        assert session.wait_idle()


def edit(session: Session, kind: str, index: int, text: str) -> bool:
    """Type ``text`` into a field and wait until it was applied: True if it was accepted."""
    session.edit_field(kind, index, text)
    assert session.wait_idle()
    return (kind, index) not in session.errors and \
        session.state.vectors[kind][index].text == text


# ----------------------------------------------------------------------------- parsing


def test_parse_vector_exact_and_decimal() -> None:
    values, exact = parse_vector_text("sqrt(2)/2, 0, -1/2", "v")
    assert np.allclose(values, [np.sqrt(2) / 2, 0, -0.5])
    assert exact is not None and str(exact[0]) == "sqrt(2)/2"
    values, exact = parse_vector_text("[1, −1, 1]", "v")  # brackets and the real minus sign
    assert np.allclose(values, [1, -1, 1]) and exact is not None
    values, _ = parse_vector_text("(0.5, 2.5e-1, 3)", "v")
    assert np.allclose(values, [0.5, 0.25, 3])


def test_parse_vector_errors_point_at_the_character() -> None:
    text = "1, 2sqrt(3), 0"
    with pytest.raises(ExpressionError) as info:
        parse_vector_text(text, "v")
    assert info.value.position is not None and text[info.value.position] == "s"
    assert "implicit multiplication" in info.value.reason
    text = "__import__('os'), 0, 0"
    with pytest.raises(ExpressionError) as info:
        parse_vector_text(text, "v")
    assert info.value.position == 0
    with pytest.raises(ExpressionError, match="3 components"):
        parse_vector_text("1, 2", "v")
    with pytest.raises(ExpressionError, match="empty"):
        parse_vector_text("1, , 2", "v")
    with pytest.raises(ExpressionError, match="division by zero"):
        parse_vector_text("1/0, 0, 0", "v")


# ----------------------------------------------------------------------------- session


def test_preset_loads_with_results(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        a = s.results.analysis
        assert a.velocity.compatible
        assert np.allclose(a.omega, [1, -1, 1])
        assert s.wait_exact()
        assert s.exact is not None and s.exact.omega is not None
        assert s.exact.omega.text == "(1, −1, 1)" and s.exact.omega.decimals == (1, -1, 1)
        html = s.panel.results_html()
        assert 'aria-label="(1, −1, 1)"' in html
        assert "Velocities compatible" in html
        # The fields show the preset's exact text.
        assert s.panel.fields[("velocities", 2)].value == "-1, 0, 1"


def test_drag_update_recomputes_omega(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        before = s.results.analysis.omega.copy()
        tip = s.view.gizmo_position("velocities", 0, s.state)
        fire_gizmo(s, 0, tip, "start")
        fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.3]), "update")
        a = s.results.analysis
        assert not np.allclose(a.omega, before)
        assert not a.velocity.compatible and a.omega_is_fit
        v = s.state.vectors["velocities"][0]
        assert v.exact is None and v.values[2] > 0
        # The field follows the handle; the scene marks the disagreeing pair.
        assert s.panel.fields[("velocities", 0)].value == v.text
        bad = {(pc.i, pc.j) for pc in a.velocity.mismatched_pairs}
        assert bad
        assert s.view.pair_lines.visible
        assert len(s.view.pair_lines.get("points")) == 9 * len(bad)  # 9 dashes per pair
        for pair, label in s.view.pair_labels.items():
            assert label.visible == (pair in bad)
            if pair in bad:
                assert label.text.startswith("✖")
        assert "best rigid fit (least squares)" in s.view.axis_label.text
        assert s.view.axis_dashed.visible and not s.view.axis_solid.visible
        assert "fit" in s.view.omega_label.text
        assert 'class="verdict bad"' in s.panel.results_html()
        assert "Velocities incompatible" in s.panel.results_html()
        fire_gizmo(s, 0, tip, "end")  # back where it started: compatible again
        assert s.results.analysis.velocity.compatible
        assert not s.view.pair_lines.visible
        assert not any(label.visible for label in s.view.pair_labels.values())


def test_concurrent_drag_events_end_in_the_last_pose(server: viser.ViserServer) -> None:
    """Events may arrive from several threads at once; the release event leaves the data at
    the final pose."""
    from concurrent.futures import ThreadPoolExecutor

    with make_session(server, "example-8.2.1c") as s:
        gizmo = s.view.gizmos[1]
        tip = s.view.gizmo_position("velocities", 1, s.state)
        final = tip + np.array([0.1, 0.2, -0.1])

        def fire(k: int) -> None:
            event = SimpleNamespace(client=object(), client_id=1, target=SimpleNamespace(
                position=tip + 0.001 * k), phase="update")
            for cb in gizmo._impl_aux.update_cb:
                run_callback(cb, event)

        with ThreadPoolExecutor(max_workers=8) as pool:
            list(pool.map(fire, range(64)))
        fire_gizmo(s, 1, final, "end")
        expected = s.view.value_from_gizmo("velocities", 1, final, s.state)
        assert np.allclose(s.state.vectors["velocities"][1].values, expected)
        assert np.allclose(s.results.analysis.velocities[1], expected)
        assert s.panel.fields[("velocities", 1)].value == s.state.vectors["velocities"][1].text


def test_drag_points_mode_moves_the_point(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        s.set_drag_mode("points")
        assert s.wait_idle()
        p = s.state.vectors["points"][2].values.copy()
        assert np.allclose(s.view.gizmos[2].position, p)
        fire_gizmo(s, 2, p + np.array([0.2, 0.0, 0.0]))
        assert np.allclose(s.state.vectors["points"][2].values, p + [0.2, 0, 0])
        assert np.allclose(s.results.analysis.points[2], p + [0.2, 0, 0])


def test_bad_expression_leaves_state_unchanged(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        state, results = s.state, s.results
        assert not edit(s, "velocities", 0, "2sqrt(3), 1, 0")
        assert s.state is state and s.results is results
        label = field_label("velocities", "P1")
        assert s.panel.fields[("velocities", 0)].label == f"{label} ⚠"
        assert "implicit multiplication" in s.panel.errors.content
        assert not edit(s, "velocities", 0, "__import__('os'), 0, 0")
        assert s.state is state
        assert edit(s, "velocities", 0, "1, 1, 0")
        assert s.panel.fields[("velocities", 0)].label == label
        assert s.panel.errors.content == ""


def test_typed_edit_changes_the_verdict(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        assert edit(s, "velocities", 1, "0, 0, 1")
        comp = s.results.analysis.velocity
        assert not comp.compatible
        assert any("ṗ1 and ṗ2" in m for m in comp.messages)
        assert s.state.vectors["velocities"][1].exact is not None
        assert edit(s, "velocities", 1, "0, 1, 1")
        assert s.results.analysis.velocity.compatible


def test_server_side_field_update_does_not_loop(server: viser.ViserServer) -> None:
    """Assigning a field's value from the server runs its callbacks with client None:
    they must not be taken for a student's edit."""
    with make_session(server, "example-8.2.1c") as s:
        state = s.state
        s.panel.fields[("velocities", 0)].value = "9, 9, 9"
        assert s.state is state


def test_reset_restores_the_preset(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        assert edit(s, "velocities", 1, "0, 0, 1")
        s.reset()
        assert s.wait_idle()
        assert s.results.analysis.velocity.compatible
        assert s.panel.fields[("velocities", 1)].value == "0, 1, 1"


def test_every_preset_loads_and_renders(server: viser.ViserServer) -> None:
    with make_session(server, next(iter(PRESETS))) as s:
        for preset_id, preset in PRESETS.items():
            s.load_preset(preset_id)
            assert s.wait_idle()
            assert s.results.error is None, (preset_id, s.results.error)
            # Exercises open in Solve mode: no results, no data fields; Explore shows all.
            assert s.solving == (preset.kind == "exercise"), preset_id
            if s.solving:
                assert s.panel.results_html() == "" and not s.panel.fields, preset_id
                s.to_explore()
                assert s.wait_idle() and not s.solving
            html = s.panel.results_html()
            assert "Cannot analyse" not in html
            assert preset.title.split()[0] in s.panel.about.content
            if preset.moments is not None:
                assert s.results.wrench is not None and "force f" in html
            assert len(s.panel.fields) == sum(
                3 if getattr(preset, k) is not None else 0
                for k in ("points", "velocities", "accelerations", "moments"))


def test_trace_singularity_and_collinear_flags(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.2") as s:
        s.to_explore()
        assert s.wait_idle()
        assert s.results.analysis.trace_form.singular
        assert "singular: D is singular here although the points are not collinear" in \
            s.panel.results_html()
    with make_session(server, "demo-8.3-collinear") as s:
        assert s.results.analysis.collinear
        assert "ω not determined" in s.panel.results_html()
        assert "collinear" in s.panel.results_html()
        assert "⚠ points collinear" in s.view.verdict.text


def test_drag_events_are_timed_for_the_benchmark(server: viser.ViserServer) -> None:
    """Every drag update records its event → flushed-update time (tests/bench/bench_session.py
    prints the figures; no speed is asserted here)."""
    with make_session(server, "example-8.2.1c") as s:
        tip = s.view.gizmo_position("velocities", 0, s.state)
        fire_gizmo(s, 0, tip, "start")
        for k in range(20):
            fire_gizmo(s, 0, tip + 0.002 * (k + 1) * np.array([0.0, 0.3, 1.0]))
        fire_gizmo(s, 0, tip, "end")
        samples = list(s.timing.samples)
    assert len(samples) >= 20 and all(t > 0 for t in samples)


# ----------------------------------------------------------------------------- app.py


def run_app(*args: str, timeout: float = 30) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "app.py"), *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def test_app_unknown_preset_is_a_one_line_error() -> None:
    result = run_app("--port", str(free_port()), "--preset", "no-such-preset")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "unknown preset 'no-such-preset'" in lines[0]
    assert "Traceback" not in result.stderr


def test_app_port_in_use_is_a_one_line_error() -> None:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        result = run_app("--port", str(port))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and f"port {port}" in lines[0] and "in use" in lines[0]
    assert "Traceback" not in result.stderr


def test_app_help() -> None:
    result = run_app("--help")
    assert result.returncode == 0
    for flag in ("--host", "--port", "--preset"):
        assert flag in result.stdout


def test_app_serves_and_stops(tmp_path: Any) -> None:
    import urllib.request

    port = free_port()
    out_path = tmp_path / "out.txt"
    with open(out_path, "w") as out:
        proc = subprocess.Popen([sys.executable, str(ROOT / "app.py"), "--port", str(port)],
                                cwd=ROOT, stdout=out, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while f"http://localhost:{port}" not in out_path.read_text():
            assert proc.poll() is None, proc.communicate()[1]
            assert time.monotonic() < deadline, "the app did not print its URL"
            time.sleep(0.2)
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5) as resp:
            assert resp.status == 200
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert "Traceback" not in err


# ----------------------------------------------------------------------------- Solve mode


def test_solve_mode_fixes_the_data_and_explore_shows_them(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.1") as s:
        assert s.solving and not s.view.gizmos and not s.panel.fields
        assert not s.panel.show_handles.visible  # no handles to show or hide
        assert s.panel.results_html() == ""
        assert "asked for" in s.panel.given.content
        before = s.state
        s.edit_field("velocities", 1, "0, 0, 0")  # a forged edit: ignored in Solve mode
        assert s.wait_idle() and s.state is before
        s.check_part("a", "1, 0, 0")
        assert s.wait_idle() and s.attempt is not None and s.attempt.progress["a"].correct
        assert s.panel.given.content.count("asked for") == 1
        s.to_explore()
        assert s.wait_idle() and not s.solving and s.view.gizmos and s.panel.fields
        assert s.panel.show_handles.visible
        assert "Velocities compatible" in s.panel.results_html()
        assert s.panel.given.content == ""
        s.to_solve()
        assert s.wait_idle() and s.solving
        assert s.attempt is not None and s.attempt.earned() == set()


def test_the_check_button_says_the_verdict_of_the_answer_it_checked(
        server: viser.ViserServer) -> None:
    """At 1280 × 720 the feedback under a part's buttons can be out of sight: the button the
    student clicked carries the verdict too, in words with its icon."""
    with make_session(server, "exercise-8.1") as s:
        button = s.panel.exercise._parts["a"].check
        assert button.label == "Check (a)"
        s.check_part("a", "1, 1, 0")
        assert s.wait_idle()
        assert button.label == "✖ Not right yet (see below) · Check (a) again"
        s.check_part("a", "1, 0")
        assert s.wait_idle()
        assert button.label == "⚠ Cannot read it (see below) · Check (a) again"
        s.check_part("a", "1, 0, 0")
        assert s.wait_idle()
        assert button.label == "✔ Correct (a)"
        assert s.panel.exercise._parts["c"].check.label == "Check (c)"
        assert s.panel.exercise._parts["b"].check.label.startswith("Done (b)")


def test_tabs_showing_the_same_preset_share_one_copy_of_its_html(
        server: viser.ViserServer) -> None:
    """A class of idle tabs on one preset holds its results, its Problem text and its
    parts' questions once, not once per tab (the memory per idle tab, issue 7)."""
    with make_session(server, "exercise-8.2") as first:
        first.to_explore()
        assert first.wait_idle()
        second = Session(FakeClient(server), PRESETS, "exercise-8.2")  # type: ignore[arg-type]
        try:
            second.to_explore()
            assert first.wait_exact() and second.wait_exact()  # both with the exact forms
            assert first.wait_idle() and second.wait_idle()
            shown = {key: html for key, html in first.panel._block_html.items() if html}
            other = {key: html for key, html in second.panel._block_html.items() if html}
            assert shown.keys() == other.keys() and shown
            for key, html in shown.items():
                assert html == other[key]
                assert html is other[key], key
            assert first.panel.about.content is second.panel.about.content
            assert first.panel.id_to_option["exercise-8.2"] is \
                second.panel.id_to_option["exercise-8.2"]
            for label, part in first.panel.exercise._parts.items():
                other = second.panel.exercise._parts[label]
                assert part.question.content is other.question.content
        finally:
            second.close()


def test_an_exercise_s_answers_say_so_when_the_data_on_screen_are_not_its_own(
        server: viser.ViserServer) -> None:
    """Explore shows every part's answer; once the data are edited the answers no longer
    describe the scene (Exercise 8.2: 'yes' under '✖ Velocities incompatible', found by a
    reviewer), and a note says whose data they are for until the data are the exercise's
    again."""
    from scenes.exercise_panel import DATA_CHANGED_HTML

    with make_session(server, "exercise-8.2") as s:
        s.to_explore()
        assert s.wait_idle()
        note = s.panel.exercise._changed
        assert note is not None and note.content == ""
        original = s.state.vectors["velocities"][1].text
        s.edit_field("velocities", 1, "0, 0, 0")
        assert s.wait_idle() and note.content == DATA_CHANGED_HTML
        assert "Not the exercise's data" in note.content
        s.edit_field("velocities", 1, original)  # typed back: its own data again
        assert s.wait_idle() and note.content == ""
        tip = s.view.gizmo_position("velocities", 0, s.state)
        fire_gizmo(s, 0, tip, "start")
        fire_gizmo(s, 0, tip + 0.1, "update")
        fire_gizmo(s, 0, tip + 0.1, "end")
        assert s.wait_idle() and note.content == DATA_CHANGED_HTML
        s.reset()  # the exercise's data again, still in Explore
        assert s.wait_idle() and not s.solving and s.panel.exercise._changed is not None
        assert s.panel.exercise._changed.content == ""
        s.to_solve()
        assert s.wait_idle() and s.panel.exercise._changed is None  # Solve: fixed data


def test_derivation_is_computed_only_while_shown(server: viser.ViserServer,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    import scenes.session as session_module

    calls: list[Any] = []
    real = session_module.derivation_of
    monkeypatch.setattr(session_module, "derivation_of",
                        lambda state: calls.append(state) or real(state))
    with make_session(server, "example-8.2.1c") as s:
        tip = s.view.gizmo_position("velocities", 0, s.state)
        for k in range(5):
            fire_gizmo(s, 0, tip + 0.01 * (k + 1), "update")
            assert s.wait_idle()
        assert calls == [] and s.panel.derivation.content == ""
        s.set_show_derivation(True)
        assert s.wait_idle() and len(calls) == 1
        assert 'class="k8-derivation"' in s.panel.derivation.content
        s.set_show_accelerations(True)  # the data did not change: not derived again
        assert s.wait_idle() and len(calls) == 1
        fire_gizmo(s, 0, tip + 0.2, "update")
        assert s.wait_idle() and len(calls) == 2
    with make_session(server, "exercise-8.1") as s:
        s.set_show_derivation(True)
        assert s.wait_idle()
        assert "Answer or reveal" in s.panel.derivation.content or "answer or reveal" in \
            s.panel.derivation.content
        for label in ("a", "c", "d"):
            s.reveal_part(label)
        assert s.wait_idle()
        html = s.panel.derivation.content
        assert 'data-step="robust"' in html and 'data-step="screw_axis"' not in html


def test_a_disagreeing_pair_s_dashes_run_beside_a_velocity_along_the_pair(
        server: viser.ViserServer) -> None:
    """Example 8.2.1 (b): ṗ1 runs along P1P2. The pair's dashes ran on that line, as thick as
    the arrow's shaft and in its colour, and hid it (found by a reviewer). They run beside
    it now, parallel to P1P2 and toward the centroid, the same way along it."""
    with make_session(server, "example-8.2.1b") as s:
        a = s.results.analysis
        bad = sorted((pc.i, pc.j) for pc in a.velocity.mismatched_pairs)
        assert (0, 1) in bad
        pts = s.state.points()
        v1 = s.state.array("velocities")[0]
        e = (pts[1] - pts[0]) / np.linalg.norm(pts[1] - pts[0])
        assert np.linalg.norm(np.cross(v1, e)) < 1e-12  # ṗ1 along P1P2
        k = bad.index((0, 1))
        ends = np.asarray(s.view.pair_lines.get("points"), float)[9 * k:9 * k + 9]
        rel = ends.reshape(-1, 3) - pts[0]
        along = rel @ e
        across = rel - np.outer(along, e)
        gaps = np.linalg.norm(across, axis=1)
        L = s.view.scales.size
        assert np.ptp(gaps) < 1e-6 * L and gaps[0] > 0.01 * L  # parallel, and off the line
        centre = pts.mean(axis=0) - pts[0]
        to_centre = centre - (centre @ e) * e
        assert across[0] @ to_centre > 0  # toward the inside of the body
        assert along.min() >= -1e-6 * L and along.max() <= np.linalg.norm(pts[1] - pts[0]) * (
            1 + 1e-6)


@pytest.mark.parametrize("preset_id, fit", [("example-8.2.1b", True), ("example-8.2.1c", False)])
def test_the_slowest_points_of_non_rigid_data_are_badged_as_the_fit_they_are(
        server: viser.ViserServer, preset_id: str, fit: bool) -> None:
    """They are computed from the best rigid fit's ISA, as ω and the ISA are, whose headings
    say so (a reviewer missed it on the slowest points' line)."""
    with make_session(server, preset_id) as s:
        html = s.panel.results_html()
        assert "Points of minimum speed:" in html
        badged = 'Points of minimum speed:</b> <span class="fit-badge">best rigid fit</span>'
        assert (badged in html) is fit
        assert s.results.analysis.omega_is_fit is fit


def test_a_point_dragged_and_put_back_by_typing_is_rigid_again(
        server: viser.ViserServer) -> None:
    """Exercise 8.1: P3 dragged up, then its z typed back to 0. The drag wrote every
    component to four digits, so √3/2 came back as 0.866 and the data stayed incompatible
    (found by a reviewer); the components the drag left alone keep their text now."""
    with make_session(server, "exercise-8.1") as s:
        s.to_explore()  # Solve mode has no handles
        assert s.wait_idle() and s.results.analysis.velocity.compatible
        s.set_drag_mode("points")
        assert s.wait_idle()
        p = s.state.vectors["points"][2].values.copy()
        fire_gizmo(s, 2, p + np.array([0.0, 0.0, 0.1]))
        assert not s.results.analysis.velocity.compatible
        text = s.state.vectors["points"][2].text
        x, y, z = (t.strip() for t in text.split(","))
        assert "sqrt(3)" in y, text
        assert edit(s, "points", 2, f"{x}, {y}, 0")
        assert np.array_equal(s.state.vectors["points"][2].values, p)
        assert s.results.analysis.velocity.compatible
