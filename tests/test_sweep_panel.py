"""The frame-rotation sweep (Exercise 8.12) in a session (a real viser server, no browser):
nothing computed until the controls are used; then the plot, the singular angles marked on
the slider and said in words, the trace form failing at a singular angle while the robust
form stays, J's eigenvalues the same at every angle, and the turned frame in the scene."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest
import viser

from kinematics.sweep import frame_sweep
from scenes.session import Session
from tests.test_session import make_session
from tests.test_session import server as server  # noqa: F401 - the module's viser server


def _set(s: Session, *, axis: str | None = None, degrees: float | None = None) -> None:
    if axis is not None:
        s.sweep_panel.callbacks.axis(axis)
    if degrees is not None:
        s.sweep_panel.callbacks.angle(degrees)
    assert s.wait_idle()


def test_nothing_is_computed_before_the_controls_are_used(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.3.1") as s:
        assert s.sweep_panel.folder.visible
        assert s._sweep is None and s.sweep_panel.plot is None
        assert s.turned_frame._handle is None


def test_the_singular_angles_are_marked_and_the_trace_form_fails_there(
        server: viser.ViserServer) -> None:
    with make_session(server, "example-8.3.1") as s:
        _set(s, axis="x", degrees=10.0)
        want = frame_sweep(s.state.points(), s.state.array("velocities"), [1, 0, 0],
                           np.radians(np.arange(361.0)))
        assert want.singular_angles, "8.3.1 about x was expected to have singular angles"
        assert s.sweep_panel.plot is not None and s.sweep_panel.plot.visible
        marks = s.sweep_panel.angle._impl.props._marks
        assert [m.value for m in marks] == [round(math.degrees(a.angle), 1)
                                            for a in want.singular_angles]
        status = s.sweep_panel.status.content
        first = math.degrees(want.singular_angles[0].angle)
        assert f"{first:.1f}°" in status
        # at the nearest whole degree the angle is taken exactly: the trace form fails there
        _set(s, degrees=float(round(first)))
        assert "✖ fails" in s.sweep_panel.status.content
        assert "robust form (8.20): (" in s.sweep_panel.status.content
        # J's eigenvalues: the same at every angle (the plot's three lines are flat)
        data = s.sweep_panel.plot.data
        for series in data[2:5]:
            assert np.ptp(series) <= 1e-12
        # the marker sits on the current angle only
        marker = data[5]
        assert np.count_nonzero(~np.isnan(marker)) == 1
        assert not np.isnan(marker[int(round(first)) % 360])
        # the turned frame in the scene is Q(θ) about x
        w, x, y, z = s.turned_frame._handle.wxyz
        assert abs(y) < 1e-12 and abs(z) < 1e-12
        assert math.isclose(2 * math.atan2(x, w) % (2 * math.pi),
                            want.singular_angles[0].angle, abs_tol=1e-9)


def test_away_from_the_singular_angles_both_forms_agree(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.3.1") as s:
        _set(s, axis="z", degrees=30.0)
        now = frame_sweep(s.state.points(), s.state.array("velocities"), [0, 0, 1],
                          [math.radians(30.0)])
        assert not now.trace_singular[0]
        assert np.allclose(now.omega_trace[0], now.omega_robust[0], atol=1e-9)
        assert "✖ fails" not in s.sweep_panel.status.content


def test_collinear_points_say_why_there_is_no_sweep(server: viser.ViserServer) -> None:
    with make_session(server, "demo-8.3-collinear") as s:
        for degrees in (5.0, 6.0):  # the reason stays with the cached (absent) sweep
            _set(s, degrees=degrees)
            status = s.sweep_panel.status.content
            assert "No sweep" in status and "collinear" in status
        assert s.turned_frame._handle is None


def test_solve_mode_has_no_sweep(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.1") as s:
        assert s.solving and not s.sweep_panel.folder.visible
        _set(s, degrees=40.0)
        assert s.sweep_panel.status.content == "" and s.turned_frame._handle is None


def test_a_typed_edit_with_the_sweep_on_sweeps_the_new_data(
        server: viser.ViserServer, caplog: pytest.LogCaptureFixture) -> None:
    """The sweep is keyed by the state: a typed edit compared two states, whose generated
    ``==`` reached their arrays and raised (as the noise study's did); states now compare by
    identity (scenes.state.State)."""
    with make_session(server, "example-8.3.1") as s:
        _set(s, axis="z", degrees=20.0)
        before = s._sweep
        assert before is not None
        with caplog.at_level(logging.ERROR):
            s.edit_field("velocities", 0, "0, 0, 1")
            assert s.wait_idle()
        assert not [r for r in caplog.records if r.levelno >= logging.ERROR], caplog.text
        assert s._sweep is not None and s._sweep is not before
        want = frame_sweep(s.state.points(), s.state.array("velocities"), [0, 0, 1],
                           np.radians(np.arange(361.0)))
        assert np.allclose(s._sweep.rcond_D, want.rcond_D)
