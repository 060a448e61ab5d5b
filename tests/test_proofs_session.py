"""The proof exercises live in a session (a real viser server, no browser): a drag updates the
identities' fields — only those whose text changed —, the strain keeps tr(PṖᵀ) = 0 while the
data stop being rigid, J's ellipsoid follows, the finite-difference check runs while the
motion plays, the wrench folder flags D's singularity; none of it in Solve mode."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import viser

from scenes.identities_panel import IDENTITIES_TITLE, WRENCH_TITLE
from scenes.session import _TICKER, Session
from tests.test_session import fire_gizmo, make_session, run_callback
from tests.test_session import server as server  # noqa: F401 - the module's viser server


def click(handle, session: Session) -> None:
    for cb in handle._impl.update_cb:
        run_callback(cb, SimpleNamespace(client=object(), client_id=1, target=handle))
    assert session.wait_idle()


def blocks(s: Session) -> dict[str, str]:
    return {k: b.html for k, b in s.identities_panel.blocks.items()}


def test_a_drag_updates_only_the_identity_fields_that_change(server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.4-orthogonality") as s:
        panel = s.identities_panel
        assert panel.folder.visible and panel.expanded
        assert panel.folder._impl.props.label == IDENTITIES_TITLE
        before = blocks(s)
        assert "tr(PṖᵀ) = 0 holds" in before["orthogonality"] and "✔" in before["orthogonality"]
        assert "holds" in before["omega_squared"] and "holds" in before["inertia"]
        sent = panel.sent
        tip = s.view.gizmo_position("velocities", 0, s.state)
        fire_gizmo(s, 0, tip, "start")
        # across the points' plane (x = 0): still rigid, tr(PṖᵀ) still 0
        fire_gizmo(s, 0, tip + np.array([0.4, 0.0, 0.0]), "update")
        assert s.results.analysis.velocity.compatible
        assert "tr(PṖᵀ) = 0 holds" in blocks(s)["orthogonality"]
        before, sent = blocks(s), panel.sent
        fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.4]), "update")  # along P1P3: not rigid
        after = blocks(s)
        assert not s.results.analysis.velocity.compatible
        assert "tr(PṖᵀ) = 0 fails" in after["orthogonality"] and "✖" in after["orthogonality"]
        assert after["inertia"] == before["inertia"]  # J depends on the points only
        changed = sum(after[k] != before[k] for k in after)
        assert panel.sent - sent == changed and changed >= 2
        # a second identical pose sends nothing more
        sent = panel.sent
        fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.4]), "update")
        assert panel.sent == sent
        fire_gizmo(s, 0, tip, "end")
        assert "tr(PṖᵀ) = 0 holds" in blocks(s)["orthogonality"]


def test_strain_keeps_the_trace_zero_but_breaks_rigidity(server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.4-orthogonality") as s:
        click(s.identities_panel.strain, s)
        a = s.results.analysis
        assert not a.velocity.compatible
        html = blocks(s)["orthogonality"]
        assert "tr(PṖᵀ) = 0 holds" in html
        assert "⚠" in html and "necessary, not sufficient" in html
        assert "Velocities incompatible" in s.panel.results_html()


def test_the_ellipsoid_follows_a_dragged_point(server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.9-inertia") as s:
        ev = s.ellipsoid_view
        assert ev.shown
        centre = tuple(ev._handle.position)
        s.set_drag_mode("points")
        assert s.wait_idle()
        p = s.state.points()[1]
        fire_gizmo(s, 1, p, "start")
        fire_gizmo(s, 1, p + np.array([0.0, 0.3, 0.0]), "end")
        assert tuple(ev._handle.position) != centre
        assert np.allclose(ev._handle.position, s.state.points().mean(axis=0))
        # off: hidden, not recomputed
        s.identities_panel.callbacks.ellipsoid(False)  # what the checkbox calls
        assert s.wait_idle()
        assert not ev.shown


def test_playing_compares_j_dot_and_j_ddot_with_finite_differences(
        server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.9-inertia") as s:
        click(s.motion_panel.play, s)
        try:
            assert s._inertia_track is not None
            updates = s.ellipsoid_view.updates
            s.player._since -= 2.0  # type: ignore[union-attr]  # two seconds later
            s._tick()
            assert s.wait_idle()
            html = s.identities_panel.motion.html
            assert "Along the motion, t = " in html
            assert "formulas agree with the finite differences" in html and "✔" in html
            assert s.ellipsoid_view.updates > updates  # the ellipsoid turned with the plate
            track = s._inertia_track
            assert float(np.max(track.relative_dot)) < 1e-6
            assert float(np.max(track.relative_ddot)) < 1e-6
        finally:
            click(s.motion_panel.play, s)  # pause
            _TICKER.remove(s)
        s.reset()
        assert s.wait_idle()
        assert s.identities_panel.motion.html == ""  # stopped: no check shown


def test_the_wrench_folder_flags_the_singular_d(server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.10-wrench") as s:
        wp = s.wrench_panel
        assert wp.folder.visible and wp.expanded
        assert wp.folder._impl.props.label == WRENCH_TITLE
        assert not s.identities_panel.folder.visible
        html = wp.status.html
        assert "D is singular: tr P = 0" in html and "robust form still answers" in html
        assert "D f = −vect(M) holds" in html
        # drag P3 off the singular configuration: D invertible, both forms answer
        s.set_drag_mode("points")
        assert s.wait_idle()
        p = s.state.points()[2]
        fire_gizmo(s, 2, p, "start")
        fire_gizmo(s, 2, p + np.array([0.0, 0.0, 0.5]), "end")
        html = wp.status.html
        assert "D is invertible" in html and "✖ fails" not in html
        # collinear: J fails too, said in words
        for i, q in enumerate(([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0])):
            s.edit_field("points", i, ", ".join(str(x) for x in q))
        assert s.wait_idle()
        assert "the points are collinear" in wp.status.html


def test_nothing_of_the_identities_in_solve_mode(server: viser.ViserServer) -> None:
    for pid in ("exercise-8.2", "exercise-8.11"):
        with make_session(server, pid) as s:
            assert s.solving
            assert not s.identities_panel.folder.visible
            assert not s.wrench_panel.folder.visible
            assert all(b == "" for b in blocks(s).values())
            assert s.wrench_panel.status.html == ""
            assert not s.ellipsoid_view.shown
            s.to_explore()
            assert s.wait_idle()
            if pid == "exercise-8.11":
                assert s.wrench_panel.folder.visible
                assert "Show D’s diagnosis live" in s.wrench_panel.status.html
                s.wrench_panel.on_live(True)  # what the checkbox calls
                assert s.wait_idle()
                assert "D is invertible" in s.wrench_panel.status.html
            else:
                assert s.identities_panel.folder.visible
                # a preset that does not open the folder computes nothing until asked
                assert "Show the identities live" in blocks(s)["orthogonality"]
                s.identities_panel.callbacks.live(True)  # what the checkbox calls
                assert s.wait_idle()
                assert "holds" in blocks(s)["orthogonality"]


def test_only_the_inertia_demo_draws_the_ellipsoid_from_the_start(
        server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.4-orthogonality") as s:
        assert s.identities_panel.expanded and not s.ellipsoid_view.shown
        s.load_preset("demo-8.9-inertia")
        assert s.wait_idle()
        assert s.identities_panel.expanded and s.ellipsoid_view.shown
        assert s.identities_panel.ellipsoid.value
        s.load_preset("example-8.2.1c")  # opens nothing: folder closed, ellipsoid off
        assert s.wait_idle()
        assert not s.identities_panel.expanded and not s.ellipsoid_view.shown
        assert s.identities_panel.folder.visible  # still there, closed


def test_a_bad_opens_field_is_named(tmp_path) -> None:
    import pytest

    from scenes.presets import PRESETS_DIR, PresetError, load_preset

    src = (PRESETS_DIR / "demo-8.4-orthogonality.toml").read_text(encoding="utf-8")
    bad = tmp_path / "demo-8.4-orthogonality.toml"
    bad.write_text(src.replace('opens = "identities"', 'opens = "everything"'),
                   encoding="utf-8")
    with pytest.raises(PresetError, match=r"opens.*identities, inertia, wrench"):
        load_preset(bad)



def test_the_ellipsoid_turns_with_the_body_without_the_check(server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.9-inertia") as s:
        s.identities_panel.callbacks.along(False)  # what the checkbox calls
        assert s.wait_idle()
        click(s.motion_panel.play, s)
        try:
            assert s._inertia_track is None
            before = tuple(s.ellipsoid_view._handle.wxyz)
            s.player._since -= 2.0  # type: ignore[union-attr]
            s._tick()
            assert s.wait_idle()
            assert tuple(s.ellipsoid_view._handle.wxyz) != before
            assert s.identities_panel.motion.html == ""
        finally:
            click(s.motion_panel.play, s)
            _TICKER.remove(s)


def test_j_double_dot_is_checked_with_the_accelerations_drawn_or_not(
        server: viser.ViserServer) -> None:
    """"Draw p̈, ω̇" switches the scene's arrows only: the results give ω̇ either way, and J̈'s
    identity used to say "no accelerations shown" once they were not drawn (a reviewer)."""
    with make_session(server, "demo-8.9-inertia") as s:
        assert s.identities_live and "accelerations" in s.state.vectors
        drawn = blocks(s)["inertia_acceleration"]
        assert "holds" in drawn
        s.set_show_accelerations(False)
        assert s.wait_idle() and not s.show_accelerations
        assert blocks(s)["inertia_acceleration"] == drawn
