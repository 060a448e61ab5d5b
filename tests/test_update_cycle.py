"""The update cycle under load: latest value wins, nothing the browser has is sent again.

A session's worker is held (its lock taken by the test) while inputs pile up, as they do when
poses arrive faster than they are rendered; then it is let go. What the session ends showing
is the last input; poses in between are coalesced; typed values are applied in order. The
messages an update queues are recorded from the server's queue (what the browser would get).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import pytest
import viser

from scenes.session import Session
from tests.test_session import drag_event, fire_gizmo, make_session, run_callback
from tests.test_session import server as server  # noqa: F401 - the module's viser server


class Recorder:
    """The messages the server queues while it records."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.messages: list[Any] = []
        self.on = False
        ws = server._websock_server
        inner = ws.queue_message

        def queue_message(message: Any) -> None:
            if self.on:
                self.messages.append(message)
            inner(message)

        ws.queue_message = queue_message  # type: ignore[method-assign]

    @contextmanager
    def recording(self) -> Iterator[list[Any]]:
        self.messages = []
        self.on = True
        try:
            yield self.messages
        finally:
            self.on = False


@pytest.fixture(scope="module")
def recorder(server: viser.ViserServer) -> Recorder:  # noqa: F811
    return Recorder(server)


@contextmanager
def held(session: Session) -> Iterator[None]:
    """The session's worker cannot apply anything until the block ends."""
    with session.lock:
        yield
    assert session.wait_idle()


def tip_of(s: Session, index: int) -> np.ndarray:
    return s.view.gizmo_position("velocities", index, s.state)


def names(messages: list[Any]) -> list[str]:
    return [getattr(m, "name", None) or getattr(m, "uuid", "") for m in messages]


# ----------------------------------------------------------------------------- latest value wins


def test_poses_that_pile_up_are_coalesced_and_the_last_one_is_shown(
        server: viser.ViserServer) -> None:  # noqa: F811
    with make_session(server, "example-8.2.1c") as s:
        tip = tip_of(s, 0)
        fire_gizmo(s, 0, tip, "start")
        renders = s.renders
        path = [tip + 0.002 * k * np.array([0.0, 0.4, 1.0]) for k in range(1, 41)]
        with held(s):
            for pose in path:
                fire_gizmo(s, 0, pose, wait=False)
        # 40 poses, at most two renders: the one the worker had taken before it was held,
        # and the latest of the rest.
        assert 1 <= s.renders - renders <= 2
        expected = s.view.value_from_gizmo("velocities", 0, path[-1], s.state)
        assert np.allclose(s.state.vectors["velocities"][0].values, expected)
        assert np.allclose(s.results.analysis.velocities[0], expected)
        assert s.panel.fields[("velocities", 0)].value == s.state.vectors["velocities"][0].text
        # The scene shows the same last pose: the velocity arrow ends at the handle.
        tips = s.view.arrows.node.get("points")[:, 1]
        assert np.min(np.max(np.abs(tips - path[-1]), axis=1)) < 1e-5


def test_typed_values_are_applied_in_order_and_the_last_one_stays(
        server: viser.ViserServer) -> None:  # noqa: F811
    with make_session(server, "example-8.2.1c") as s:
        with held(s):
            for k in range(1, 30):
                s.edit_field("velocities", 1, f"0, {k}, 1")
            s.edit_field("velocities", 2, "-1, 0, 2")
            s.edit_field("velocities", 1, "0, 1, 1")  # the last text of this field
        assert s.state.vectors["velocities"][1].text == "0, 1, 1"
        assert s.state.vectors["velocities"][2].text == "-1, 0, 2"
        assert np.allclose(s.results.analysis.velocities[1], [0, 1, 1])
        assert np.allclose(s.results.analysis.velocities[2], [-1, 0, 2])
        assert not s.errors


def test_the_last_input_wins_between_a_drag_and_a_typed_value_of_one_vector(
        server: viser.ViserServer) -> None:  # noqa: F811
    with make_session(server, "example-8.2.1c") as s:
        tip = tip_of(s, 0)
        fire_gizmo(s, 0, tip, "start")
        with held(s):
            fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.2]), wait=False)
            s.edit_field("velocities", 0, "2, 0, 0")  # typed after the pose: it wins
        assert s.state.vectors["velocities"][0].text == "2, 0, 0"
        assert np.allclose(s.results.analysis.velocities[0], [2, 0, 0])
        with held(s):
            s.edit_field("velocities", 0, "3, 0, 0")
            fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.3]), "end", wait=False)  # pose last
        expected = s.view.value_from_gizmo("velocities", 0, tip + np.array([0.0, 0.0, 0.3]),
                                           s.state)
        assert np.allclose(s.state.vectors["velocities"][0].values, expected)
        assert s.state.vectors["velocities"][0].exact is None


def test_a_bad_entry_typed_last_is_kept_as_the_error_and_the_good_data_stay(
        server: viser.ViserServer) -> None:  # noqa: F811
    with make_session(server, "example-8.2.1c") as s:
        with held(s):
            s.edit_field("velocities", 0, "0, 0, 5")
            s.edit_field("velocities", 0, "1, 2sqrt(2), 0")
        assert ("velocities", 0) in s.errors
        assert s.state.vectors["velocities"][0].text == "1, 1, 0"  # the preset's, unchanged
        assert "implicit multiplication" in s.panel.errors.content


def test_a_preset_picked_drops_what_was_pending_for_the_old_one(
        server: viser.ViserServer) -> None:  # noqa: F811
    with make_session(server, "example-8.2.1c") as s:
        old_gizmo = s.view.gizmos[0]
        with held(s):
            s.edit_field("velocities", 0, "5, 5, 5")
            s.load_preset("example-8.3.1")
        assert s.state.preset_id == "example-8.3.1"
        assert s.state.vectors["velocities"][0].text != "5, 5, 5"
        # A late event of the old preset's handle changes nothing.
        state = s.state
        for cb in old_gizmo._impl_aux.update_cb:
            run_callback(cb, drag_event(old_gizmo, np.array([9.0, 9.0, 9.0])))
        assert s.wait_idle() and s.state is state


# ----------------------------------------------------------------------------- nothing re-sent


def test_rendering_the_same_frame_again_sends_nothing(
        server: viser.ViserServer, recorder: Recorder) -> None:  # noqa: F811
    with make_session(server, "example-8.3.1") as s:
        with s.lock, recorder.recording() as sent:
            s._render()
        assert sent == []


def test_a_drag_sends_only_what_it_moved(
        server: viser.ViserServer, recorder: Recorder) -> None:  # noqa: F811
    with make_session(server, "example-8.3.1") as s:
        tip = tip_of(s, 0)
        fire_gizmo(s, 0, tip, "start")
        fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.01]))
        with recorder.recording() as sent:
            fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.02]))
        moved = names(sent)
        # Nothing about the points, their labels, the other handles, the body or the
        # visibility of anything (all as they were):
        for node in [*s.view.point_nodes, *s.view.point_labels]:
            assert node.handle.name not in moved
        assert not any(g.name in moved for g in s.view.gizmos)
        assert not [m for m in sent if type(m).__name__ == "SetSceneNodeVisibilityMessage"]
        # ... but the vector arrows, as one message for all of them, and ω.
        arrows = [m for m in sent if getattr(m, "name", "") == s.view.arrows.node.handle.name]
        assert len(arrows) == 1 and "points" in arrows[0].updates
        assert s.view.big_arrows.node.handle.name in moved
        # Each property of each node or panel element is sent at most once per update.
        keys = [m.redundancy_key() for m in sent]
        assert len(keys) == len(set(keys))


def test_results_blocks_are_sent_only_when_their_text_changed(
        server: viser.ViserServer, recorder: Recorder) -> None:  # noqa: F811
    with make_session(server, "example-8.2.1c") as s:
        assert s.wait_exact()
        blocks = s.panel._blocks
        with recorder.recording() as sent:
            s.set_show_accelerations(True)  # no accelerations in this preset: nothing shows
            assert s.wait_idle()
        assert [m for m in sent if getattr(m, "uuid", None) in
                {h._impl.uuid for h in blocks.values()}] == []
        # A drag changes the numbers, the exact forms go: the blocks that say them are sent.
        tip = tip_of(s, 1)
        fire_gizmo(s, 1, tip, "start")
        with recorder.recording() as sent:
            fire_gizmo(s, 1, tip + np.array([0.0, 0.1, 0.0]))
        changed = {m.uuid for m in sent if type(m).__name__ == "GuiUpdateMessage"
                   and "content" in m.updates}
        assert blocks["omega"]._impl.uuid in changed and blocks["velocity"]._impl.uuid in changed
        # ... and releasing the handle where it is changes no result: no block is sent.
        with recorder.recording() as sent:
            fire_gizmo(s, 1, tip + np.array([0.0, 0.1, 0.0]), "end")
        assert not {m.uuid for m in sent if type(m).__name__ == "GuiUpdateMessage"} & \
            {h._impl.uuid for h in blocks.values()}


def test_the_results_read_as_one_text_in_block_order(
        server: viser.ViserServer) -> None:  # noqa: F811
    from scenes.results_html import BLOCK_KEYS, results_blocks

    with make_session(server, "example-8.3.1") as s:
        assert s.wait_exact()
        html = s.panel.results_html()
        shown = [key for key, _ in results_blocks(s.results, s.panel.units, s.exact)]
        assert shown == sorted(shown, key=BLOCK_KEYS.index)
        positions = [html.index(text) for _, text in
                     results_blocks(s.results, s.panel.units, s.exact)]
        assert positions == sorted(positions)
        assert html.count('<div class="k8-results">') == len(shown)


# ----------------------------------------------------------------------------- closing


def test_a_closed_session_drops_its_work_and_its_data(
        server: viser.ViserServer, recorder: Recorder) -> None:  # noqa: F811
    with make_session(server, "example-8.2.1c") as s:
        tip = tip_of(s, 0)
        with s.lock:
            fire_gizmo(s, 0, tip + np.array([0.0, 0.0, 0.2]), wait=False)
            s.edit_field("velocities", 1, "0, 0, 1")
            with recorder.recording() as sent:
                s.close()  # waits for the lock: released at the end of this block
        assert s.wait_idle()
        assert sent == [] and s.state is None and s.results is None and s.exact is None
        renders = s.renders
        s.edit_field("velocities", 1, "0, 1, 1")
        fire_gizmo(s, 0, tip)
        assert s.renders == renders and s.state is None
