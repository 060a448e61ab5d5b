"""Playing the motion in a session (a real viser server, no browser): the moving copy, its
frames, handles off while it plays, and what stops it."""

from __future__ import annotations

import time
from collections.abc import Iterator

import numpy as np
import pytest
import viser

from scenes.motion_panel import PAUSE, PLAY
from scenes.player import Refusal
from scenes.session import _TICKER, Session
from tests.test_session import edit, make_session, run_callback
from tests.test_session import server as server  # noqa: F401 - the module's viser server


def click(handle, session: Session) -> None:
    from types import SimpleNamespace

    for cb in handle._impl.update_cb:
        run_callback(cb, SimpleNamespace(client=object(), client_id=1, target=handle))
    assert session.wait_idle()


@pytest.fixture
def session(server: viser.ViserServer) -> Iterator[Session]:
    with make_session(server, "example-8.3.1") as s:
        yield s


def _pose(s: Session) -> tuple[tuple[float, ...], tuple[float, ...]]:
    frame = s.motion_view._frame
    return tuple(frame.wxyz), tuple(frame.position)


def test_play_shows_a_moving_copy_hides_the_handles_and_ticks(session: Session) -> None:
    s = session
    assert s.motion_panel.folder.visible and s.motion_panel.play.label == PLAY
    click(s.motion_panel.play, s)
    assert s.player is not None and s.player.playing
    assert s.motion_panel.play.label == PAUSE
    assert s.motion_view.shown and s in _TICKER
    assert all(not g.visible for g in s.view.gizmos)
    first = _pose(s)
    time.sleep(0.5)
    assert s.wait_idle()
    assert _pose(s) != first  # the copy moved
    assert s.motion_view.frames_sent >= 3
    assert "t = " in s.motion_panel.clock.content
    # pause: the copy stays where it is, the handles come back, no more frames
    click(s.motion_panel.play, s)
    assert s.player is not None and not s.player.playing and s not in _TICKER
    assert all(g.visible for g in s.view.gizmos)
    held, sent = _pose(s), s.motion_view.frames_sent
    time.sleep(0.3)
    assert s.wait_idle()
    assert _pose(s) == held and s.motion_view.frames_sent == sent


@pytest.mark.parametrize("accelerations", [False, True])
def test_a_frame_is_one_pose_of_the_copy_and_the_clock(session: Session, accelerations: bool,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """Each frame: the copy's pose (orientation, position), the clock's text, and — only when
    ω̇ moves the axis — the axis line."""
    s = session
    s.set_show_accelerations(accelerations)
    assert s.wait_idle()
    click(s.motion_panel.play, s)
    assert s.player is not None and s.player.track.varying == accelerations
    _TICKER.remove(s)  # drive the frames by hand
    s.player._since -= 0.5  # type: ignore[union-attr]
    s._tick()  # the first frame makes the clock's element (fastprops.LazyHtml); the next ones:
    assert s.wait_idle() and s.motion_panel.clock.handle is not None
    sent: list[object] = []
    ws = s.client.server._websock_server  # type: ignore[attr-defined]
    queue = ws.queue_message
    monkeypatch.setattr(ws, "queue_message", lambda m: (sent.append(m), queue(m)))
    s.player._since -= 1.0  # type: ignore[union-attr]  # a second later
    s._tick()
    assert s.wait_idle()
    kinds = sorted(type(m).__name__ for m in sent)
    axis = ["SceneNodeUpdateMessage"] if accelerations else []
    assert kinds == sorted(["GuiUpdateMessage", "SetOrientationMessage", "SetPositionMessage",
                            *axis]), kinds


def test_the_copy_follows_the_track(session: Session) -> None:
    s = session
    click(s.motion_panel.play, s)
    _TICKER.remove(s)
    player = s.player
    assert player is not None
    player.pause(time.monotonic())
    quarter = len(player.track.times) // 4
    s.motion_view.move(quarter)
    wxyz, d = _pose(s)
    Q = viser.transforms.SO3(np.array(wxyz)).as_matrix()
    pts = s.state.points()
    moved = pts @ Q.T + np.array(d)
    assert np.allclose(moved, player.track.paths[quarter], atol=1e-6)


def test_typing_a_value_stops_the_motion(session: Session) -> None:
    s = session
    click(s.motion_panel.play, s)
    assert edit(s, "velocities", 0, "0, 1, 0")
    assert s.player is None and not s.motion_view.shown and s not in _TICKER
    assert s.motion_panel.play.label == PLAY
    assert all(g.visible for g in s.view.gizmos)


def test_a_drag_while_paused_stops_it_and_is_applied(session: Session) -> None:
    from tests.test_session import fire_gizmo

    s = session
    click(s.motion_panel.play, s)
    click(s.motion_panel.play, s)  # pause
    tip = s.view.gizmo_position("velocities", 0, s.state)
    before = s.state.array("velocities")[0].copy()
    fire_gizmo(s, 0, tip + np.array([0.0, 0.1, 0.0]))
    assert s.player is None and not s.motion_view.shown
    assert not np.allclose(s.state.array("velocities")[0], before)


def test_poses_arriving_while_playing_are_ignored(session: Session) -> None:
    from tests.test_session import fire_gizmo

    s = session
    before = s.state.array("velocities").copy()
    tip = s.view.gizmo_position("velocities", 0, s.state)
    click(s.motion_panel.play, s)
    fire_gizmo(s, 0, tip + np.array([0.0, 0.1, 0.0]))
    assert np.array_equal(s.state.array("velocities"), before)
    assert s.player is not None and s.player.playing


def test_incompatible_data_say_why_they_cannot_play(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.2.1a") as s:
        click(s.motion_panel.play, s)
        assert s.player is None and s.play_refusal is Refusal.NOT_RIGID
        assert "Cannot play" in s.motion_panel.status.content
        assert "⚠" in s.motion_panel.status.content  # an icon and words, not colour alone


def test_an_exercise_in_solve_mode_has_no_motion_folder(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.1") as s:
        assert s.solving and not s.motion_panel.folder.visible
        s.play_motion(True)
        assert s.wait_idle()
        assert s.player is None and not s.motion_view.shown


def test_a_new_preset_stops_the_motion(session: Session) -> None:
    s = session
    click(s.motion_panel.play, s)
    s.load_preset("example-8.2.1c")
    assert s.wait_idle()
    assert s.player is None and not s.motion_view.shown and s not in _TICKER


def test_closing_the_tab_stops_its_clock(server: viser.ViserServer) -> None:
    with make_session(server, "example-8.3.1") as s:
        click(s.motion_panel.play, s)
        assert s in _TICKER
    assert s not in _TICKER
