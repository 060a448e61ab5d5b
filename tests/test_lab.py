"""The forward problem, adding and removing points, and the noise study in a session (a real
viser server, no browser; the folders' callbacks called as viser calls them): a point added
gets a field, an arrow and the velocity of the motion there; a point removed takes its
field and handle with it; a motion set forward gives data whose analysis is compatible and
returns that ω; the same seed gives the same noise study; Solve mode has none of it."""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math

import numpy as np
import pytest
import viser

from kinematics.forward import snap_to_rigid, velocity_field
from kinematics.noise import noise_study
from scenes.lab import MAX_POINTS, TRIALS, LabInput
from scenes.session import DRAG_POINTS, Session
from tests.test_session import fire_gizmo, make_session
from tests.test_session import server as server  # noqa: F401 - the module's viser server


def act(s: Session, name: str, *args: object) -> None:
    """Call a folder's callback as the student's action does, and wait until applied."""
    getattr(s.lab.panel.callbacks, name)(*args)
    assert s.wait_idle()


def arrows(s: Session) -> int:
    """Point-vector arrows drawn (the ISA's own arrows join the same node: count tips at
    the points)."""
    pts = s.state.points()
    ends = s.view.arrows.node.get("points")
    return sum(1 for start, _ in ends if np.any(np.all(np.isclose(start, pts, atol=1e-6), 1)))


def test_adding_a_point_adds_a_field_an_arrow_and_the_motions_velocity(
        server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        before = s.state
        assert s.lab.panel.points_folder.visible and arrows(s) == 3
        act(s, "add_point", "1/2, 1/2, 1")
        # P5, not P4: P4 is the corner (1, 1, 0) the question names (a mark of the scene)
        assert s.state.n == 4 and s.state.labels[-1] == "P5"
        assert s.state.vectors["points"][3].exact == ("1/2", "1/2", "1")  # typed: exact kept
        fit = snap_to_rigid(before.points(), before.array("velocities"))
        want = velocity_field(fit.omega, fit.centroid, fit.centroid_velocity,
                              [[0.5, 0.5, 1.0]])[0]
        assert np.allclose(s.state.array("velocities")[3], want, rtol=0, atol=1e-15)
        a = s.results.analysis
        assert a.velocity.compatible and np.allclose(a.omega, fit.omega, atol=1e-12)
        # the panel: a field per kind for the new point, with its text; the scene: its
        # sphere, label, handle and arrow
        assert s.panel.fields[("velocities", 3)].label == "ṗ5"
        assert s.panel.fields[("points", 3)].value == "1/2, 1/2, 1"
        assert s.panel.fields[("velocities", 3)].value == s.state.vectors["velocities"][3].text
        assert (s.panel.fields[("points", 2)].order < s.panel.fields[("points", 3)].order
                < s.panel.fields[("velocities", 0)].order)
        assert len(s.view.point_nodes) == 4 and len(s.view.gizmos) == 4
        assert s.view.point_labels[3].text == "P5" and arrows(s) == 4
        assert s.view.vector_labels[3].text == "ṗ5"
        assert "4 points: P1, P2, P3, P5" in s.lab.panel.points_status.html
        # the new handle drags the new point's velocity
        tip = s.view.gizmo_position("velocities", 3, s.state)
        fire_gizmo(s, 3, tip + np.array([0.0, 0.0, 0.1]), "end")
        assert not np.allclose(s.state.array("velocities")[3], want)


def test_removing_a_point_moves_the_later_ones_up(server: viser.ViserServer,
                                                  caplog: pytest.LogCaptureFixture) -> None:
    with make_session(server, "example-8.2.1c") as s, caplog.at_level(logging.ERROR):
        act(s, "add_point", "1, 1, 1")
        act(s, "add_point", "1, 0, 0")
        assert s.state.n == 5
        handles = list(s.view.gizmos[:4])
        # (some of the labels removed with the last point have leader lines: children of
        # their nodes, removed with them, not left behind to be hidden)
        gone = (s.view.point_labels[4], s.view.vector_labels[4], s.view.acc_labels[4])
        assert any(label in s.view._leader_of for label in gone)
        act(s, "remove_point", 1)  # P2
        assert s.state.labels == ["P1", "P3", "P5", "P6"]  # P4 is the preset's marked corner
        assert np.array_equal(s.state.points()[1], [0, 1, 1])
        assert len(s.panel.fields) == 2 * 4 and ("points", 4) not in s.panel.fields
        assert s.panel.fields[("points", 1)].label == "p3"
        assert s.view.gizmos == handles  # kept, moved to the points now at their index
        assert [n.text for n in s.view.point_labels] == ["P1", "P3", "P5", "P6"]
        assert [n.text for n in s.view.vector_labels] == ["ṗ1", "ṗ3", "ṗ5", "ṗ6"]
        assert s.panel.fields[("points", 1)].value == s.state.vectors["points"][1].text
        assert "Removed P2" in s.lab.panel.points_status.html
        assert not any(label in s.view._leader_of for label in gone)
        assert not [r for r in caplog.records if r.levelno >= logging.ERROR], caplog.text


def test_three_points_at_least_twelve_at_most_and_bad_text_refused(
        server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:
        before = s.state
        act(s, "remove_point", 0)
        assert s.state is before and "at least 3 points" in s.lab.panel.points_status.html
        act(s, "add_point", "1, 2, three")
        assert s.state is before and "Cannot add the point" in s.lab.panel.points_status.html
        for k in range(MAX_POINTS - 3):
            act(s, "add_point", f"{k}, 0, 1")
        assert s.state.n == MAX_POINTS
        full = s.state
        act(s, "add_point", "5, 5, 5")
        assert s.state is full and "at most 12 points" in s.lab.panel.points_status.html


def test_a_click_on_the_body_adds_the_point_clicked(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1c") as s:  # the unit cube at the origin
        s.lab.clicked(np.array([0.25, 0.75, 5.0]), np.array([0.0, 0.0, -1.0]))
        assert s.wait_idle() and s.state.n == 3  # not armed: nothing
        act(s, "arm_click", True)
        s.lab.clicked(np.array([0.25, 0.75, 5.0]), np.array([0.0, 0.0, -1.0]))
        assert s.wait_idle() and s.state.n == 4
        assert np.allclose(s.state.points()[3], [0.25, 0.75, 1.0], atol=1e-12)
        s.lab.clicked(np.array([5.0, 5.0, 5.0]), np.array([0.0, 0.0, 1.0]))
        assert s.wait_idle() and s.state.n == 4
        assert "missed the body" in s.lab.panel.points_status.html


def test_forward_then_inverse_returns_the_omega_set(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1a") as s:  # incompatible data
        assert not s.results.analysis.velocity.compatible
        act(s, "forward", True)
        assert s.drag_mode == DRAG_POINTS and s.panel.fields[("velocities", 0)].disabled
        act(s, "motion_field", "omega", "0, 0, 2")
        act(s, "motion_field", "point", "0, 0, 0")
        act(s, "motion_field", "velocity", "1, 0, sqrt(2)")
        want = velocity_field([0, 0, 2], [0, 0, 0], [1, 0, math.sqrt(2)], s.state.points())
        assert np.allclose(s.state.array("velocities"), want, rtol=0, atol=1e-15)
        a = s.results.analysis
        assert a.velocity.compatible and np.allclose(a.omega, [0, 0, 2], rtol=0, atol=1e-14)
        assert s.panel.fields[("velocities", 1)].value == s.state.vectors["velocities"][1].text
        # a bad entry keeps the last good motion and says why
        act(s, "motion_field", "omega", "0, 0, 2*")
        assert np.allclose(s.results.analysis.omega, [0, 0, 2], atol=1e-14)
        assert "omega" in s.lab.errors and "⚠" in s.lab.panel.forward_status.html
        act(s, "motion_field", "omega", "1, 2")  # the field is named once, not "ω: ω: …"
        status = s.lab.panel.forward_status.html
        assert "ω: expected 3 components" in status and "ω: ω:" not in status, status
        # a point moved (or added) gets the field's velocity there
        fire_gizmo(s, 0, s.state.points()[0] + np.array([0.1, 0.0, 0.0]), "end")
        assert np.allclose(s.state.array("velocities"),
                           velocity_field([0, 0, 2], [0, 0, 0], [1, 0, math.sqrt(2)],
                                          s.state.points()), atol=1e-15)
        act(s, "add_point", "0.3, 0.2, 0.1")
        assert np.allclose(s.state.array("velocities")[3],
                           [1 - 0.4, 0.6, math.sqrt(2)], atol=1e-15)
        # back to the inverse problem: the velocities are the data, editable again
        data = s.state.array("velocities")
        act(s, "forward", False)
        assert np.array_equal(s.state.array("velocities"), data)
        assert not s.panel.fields[("velocities", 0)].disabled
        assert np.allclose(s.results.analysis.omega, [0, 0, 2], atol=1e-14)


def test_a_screw_axis_sets_the_motion(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.3.1") as s:
        act(s, "forward", True)
        act(s, "motion_kind", "screw")
        for name, text in (("direction", "0, 0, 3"), ("axis_point", "1, 0, 0"),
                           ("pitch", "1/2"), ("speed", "2")):
            act(s, "motion_field", name, text)
        axis = s.results.analysis.screw_axis
        assert s.results.analysis.velocity.compatible
        assert np.allclose(s.results.analysis.omega, [0, 0, 2], atol=1e-14)
        assert np.allclose(axis.direction, [0, 0, 1]) and math.isclose(axis.pitch, 0.5)
        assert np.allclose(axis.point, [1, 0, 0], atol=1e-14)
        act(s, "motion_field", "direction", "0, 0, 0")  # refused: no axis
        assert "direction" in s.lab.errors
        assert np.allclose(s.results.analysis.omega, [0, 0, 2], atol=1e-14)
        # back to ω and a point's velocity: the same motion
        act(s, "motion_kind", "twist")
        assert np.allclose(s.lab.values["omega"], [0, 0, 2])
        assert np.allclose(s.results.analysis.omega, [0, 0, 2], atol=1e-14)


def test_the_noise_study_is_seeded_and_follows_the_slider(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.3.1") as s:
        assert s.lab.study is None and s.lab.panel.plot is None and not s.lab.cloud.shown
        act(s, "seed", 7)
        act(s, "noise", 5.0)
        study = s.lab.study
        assert study is not None and study.trials == TRIALS and s.lab.cloud.shown
        want = noise_study(s.state.points(), s.state.array("velocities"), 0.05,
                           trials=TRIALS, seed=7)
        assert np.array_equal(study.estimates, want.estimates)
        plot = s.lab.panel.plot
        assert plot is not None and plot.visible
        first = [np.array(x) for x in plot.data]
        assert first[1].sum() == 2 * TRIALS  # each bar drawn at both its edges
        assert "measured / rule" in s.lab.panel.noise_words.html
        act(s, "noise", 10.0)
        now = [np.array(x) for x in plot.data]  # the errors doubled: the bars or the range
        assert not (np.array_equal(now[0], first[0]) and np.array_equal(now[1], first[1]))
        assert math.isclose(s.lab.study.rms_error, 2 * study.rms_error, rel_tol=1e-12)
        act(s, "seed", 8)
        other = s.lab.study.estimates
        act(s, "seed", 7)
        assert not np.array_equal(other, s.lab.study.estimates)
        assert np.allclose(s.lab.study.estimates - study.omega,
                           2 * (study.estimates - study.omega), rtol=1e-12,
                           atol=8 * np.spacing(np.abs(study.omega).max()))  # round-off of ω + δω
        act(s, "noise", 0.0)
        assert s.lab.study is None and not plot.visible and not s.lab.cloud.shown


def test_solve_mode_has_none_of_it(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.1") as s:
        assert s.solving
        panel = s.lab.panel
        assert not panel.forward_folder.visible and not panel.points_folder.visible
        assert not panel.noise_folder.visible
        before = s.state
        for item in (LabInput("add", text="1, 1, 1"), LabInput("forward", value=1.0),
                     LabInput("noise", value=5.0)):
            s._put(item.key, dataclasses.replace(item, epoch=s._epoch))
            assert s.wait_idle()
        assert s.state is before and s.lab.study is None and not s.lab.forward_on
        # hidden is not enough: nothing computed from the data is in their text
        for html in (panel.forward_status.html, panel.points_status.html,
                     panel.noise_status.html, panel.noise_words.html):
            assert html == "", html
        assert panel.plot is None and all(h.value == "" for h in panel.motion_fields.values())


def test_a_frame_made_before_the_student_s_last_edit_does_not_take_it_back(
        server: viser.ViserServer) -> None:
    """The student types a valid ω, then bad text, before the session has shown the first:
    the frame made from the valid ω, shown after the bad text arrived, and the frame that
    refuses the bad text leave the field as the student left it (the bad text, marked ⚠).
    A text that comes from elsewhere (a preset reset, a snap) is written."""
    from types import SimpleNamespace

    from scenes.lab_panel import LabCallbacks, LabPanel

    server.gui.reset()
    typed: list[tuple[str, str]] = []
    noop = lambda *_: None  # noqa: E731
    panel = LabPanel(server.gui, LabCallbacks(
        forward=noop, motion_kind=noop, motion_field=lambda n, t: typed.append((n, t)),
        add_point=noop, arm_click=noop, remove_point=noop, noise=noop, seed=noop))
    field = panel.motion_fields["omega"]
    panel.show_forward(True, "twist", {"omega": "0, 0, 1"}, {}, "")
    assert field.value == "0, 0, 1"

    def student(text: str) -> None:
        field._impl.value = text
        for cb in field._impl.update_cb:
            out = cb(SimpleNamespace(client=object(), client_id=1, target=field))
            if out is not None:
                with contextlib.suppress(StopIteration):
                    out.send(None)

    student("0, 0, 2")
    student("0, 0, 2*")
    assert typed == [("omega", "0, 0, 2"), ("omega", "0, 0, 2*")]
    panel.show_forward(True, "twist", {"omega": "0, 0, 2"}, {}, "")  # made before "2*"
    assert field.value == "0, 0, 2*"
    panel.show_forward(True, "twist", {"omega": "0, 0, 2"}, {"omega": "not a vector"}, "")
    assert field.value == "0, 0, 2*" and field.label.endswith("⚠")
    panel.show_forward(True, "twist", {"omega": "1, 0, 0"}, {}, "")  # e.g. a reset
    assert field.value == "1, 0, 0" and not field.label.endswith("⚠")


def test_a_typed_edit_with_the_noise_on_studies_the_new_data(
        server: viser.ViserServer, caplog: pytest.LogCaptureFixture) -> None:
    """The study was keyed by the state and compared with ``!=``: a State's generated ``==``
    reached two velocity arrays, and every typed edit with the noise on failed the session's
    update ("truth value of an array is ambiguous"), the study left for the old data (found
    by a reviewer). States are never changed in place: they compare by identity now."""
    with make_session(server, "example-8.2.1a") as s:
        act(s, "noise", 6.0)
        before = s.lab.study
        assert before is not None
        with caplog.at_level(logging.ERROR):
            s.edit_field("velocities", 0, "1, 0.5, 0")
            assert s.wait_idle()
        assert not [r for r in caplog.records if r.levelno >= logging.ERROR], caplog.text
        study = s.lab.study
        assert study is not None and study is not before
        want = noise_study(s.state.points(), s.state.array("velocities"), 0.06,
                           trials=TRIALS, seed=s.lab.seed)
        assert np.array_equal(study.estimates, want.estimates)
        assert np.allclose(s.state.array("velocities")[0], [1, 0.5, 0])


def test_the_noise_status_shows_round_off_as_zero() -> None:
    """"ω without noise: (0.75, −2, −6.344×10⁻¹⁷)" where the results show 0 (a reviewer)."""
    from scenes.lab import _vec

    assert _vec(np.array([0.75, -2.0, -6.344e-17])) == "(0.75, −2, 0)"
