"""Snap to the nearest rigid motion in a session (a real viser server, no browser): the data
become rigid, the panel says how far each vector moved, the scene shows the old arrows, undo
brings the data back, and the next change of the data ends it."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import viser

from kinematics.decimals import format_float
from kinematics.forward import snap_to_rigid
from scenes.session import Session, _Snap
from tests.test_session import fire_gizmo, make_session, run_callback
from tests.test_session import server as server  # noqa: F401 - the module's viser server


def click(handle, session: Session) -> None:
    for cb in handle._impl.update_cb:
        run_callback(cb, SimpleNamespace(client=object(), client_id=1, target=handle))
    assert session.wait_idle()


def test_snapping_incompatible_velocities_makes_them_rigid_and_undo_restores_them(
        server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1a") as s:
        before = s.state
        a = s.results.analysis
        assert a is not None and not a.velocity.compatible
        assert not s.snap_panel.snap.disabled and s.snap_panel.folder.visible
        click(s.snap_panel.snap, s)
        want = snap_to_rigid(before.points(), before.array("velocities"))
        assert np.allclose(s.state.array("velocities"), want.velocities, rtol=0, atol=1e-15)
        assert s.results.analysis.velocity.compatible
        assert s.snap_view.shown and s.snap_panel.undo.visible and s.snap_panel.snap.disabled
        status = s.snap_panel.status.content
        for i, d in enumerate(np.linalg.norm(want.velocity_displacements, axis=1)):
            assert f"ṗ{i + 1} moved by {format_float(float(d))}" in status
        # the fields show the snapped values
        assert s.panel.fields[("velocities", 0)].value == s.state.vectors["velocities"][0].text
        click(s.snap_panel.undo, s)
        assert s.state is before
        assert not s.results.analysis.velocity.compatible
        assert not s.snap_view.shown and not s.snap_panel.undo.visible
        assert not s.snap_panel.snap.disabled


def test_rigid_data_have_nothing_to_snap(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        assert s.snap_panel.snap.disabled and "nothing to snap" in s.snap_panel.status.content
        before = s.state
        s._put(("snap",), _Snap(False, s._epoch))
        assert s.wait_idle()
        assert s.state is before and not s.snap_view.shown


def test_a_drag_after_a_snap_ends_it(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1a") as s:
        click(s.snap_panel.snap, s)
        tip = s.view.gizmo_position("velocities", 1, s.state)
        fire_gizmo(s, 1, tip + np.array([0.0, 0.05, 0.0]), "end")
        assert not s.snap_view.shown and s._snap_undo is None
        assert not s.snap_panel.undo.visible


def test_accelerations_shown_are_snapped_too(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.8") as s:
        s.to_explore()
        assert s.wait_idle()
        s.set_show_accelerations(True)
        assert s.wait_idle()
        a = s.results.analysis
        assert a is not None and a.acceleration is not None
        if a.velocity.compatible and a.acceleration.compatible:
            raise AssertionError("exercise-8.8 was expected to have incompatible data")
        click(s.snap_panel.snap, s)
        a = s.results.analysis
        assert a.velocity.compatible and a.acceleration is not None
        assert a.acceleration.compatible
        assert "p̈1 moved by" in s.snap_panel.status.content


def test_solve_mode_has_no_snap(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.8") as s:
        assert s.solving and not s.snap_panel.folder.visible
        # hidden is not enough: its text is sent all the same, and must not say whether the
        # data are rigid (8.8 asks it)
        assert s.snap_panel.status.content == "" and s.snap_panel.snap.disabled
        before = s.state

        s._put(("snap",), _Snap(False, s._epoch))
        assert s.wait_idle()
        assert s.state is before
