"""scenes.fastprops queues the very messages viser's public setters queue, and leaves the handle
as they do (pinned viser 1.1.1 internals: a viser that changes them fails here)."""

from __future__ import annotations

import contextlib
import io
import threading
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
import viser

from scenes import fastprops


@pytest.fixture(scope="module")
def server() -> Iterator[viser.ViserServer]:
    with contextlib.redirect_stdout(io.StringIO()):
        srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield srv
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            srv.stop()


def recorded(server: viser.ViserServer, action: Any) -> list[Any]:
    sent: list[Any] = []
    ws = server._websock_server
    inner = ws.queue_message
    ws.queue_message = lambda m: (sent.append(m), inner(m))  # type: ignore[method-assign]
    try:
        action()
    finally:
        ws.queue_message = inner  # type: ignore[method-assign]
    return sent


def as_data(messages: list[Any]) -> list[Any]:
    out = []
    for m in messages:
        d = m.as_serializable_dict([])
        out.append((type(m).__name__, repr(sorted(d.items()))))
    return out


@pytest.mark.parametrize("name, value", [
    ("position", (0.25, -1.5, 3.0)),
    ("wxyz", (0.0, 1.0, 0.0, 0.0)),
])
def test_pose_assignment_queues_the_setters_message(server: viser.ViserServer, name: str,
                                                     value: tuple[float, ...]) -> None:
    a = server.scene.add_icosphere("/fp/a", radius=0.1)
    b = server.scene.add_icosphere("/fp/b", radius=0.1)
    try:
        via_setter = recorded(server, lambda: setattr(a, name, value))
        via_fast = recorded(server, lambda: fastprops.assign(b, name, value))
        assert len(via_setter) == len(via_fast) == 1
        got = as_data(via_fast)[0][1].replace("/fp/b", "/fp/a")
        assert got == as_data(via_setter)[0][1]
        assert np.array_equal(getattr(a, name), getattr(b, name))
        assert getattr(b, name).dtype == getattr(a, name).dtype
    finally:
        a.remove()
        b.remove()


def test_points_assignment_queues_the_setters_message_and_keeps_a_private_copy(
        server: viser.ViserServer) -> None:
    start = np.zeros((2, 2, 3), np.float32)
    a = server.scene.add_arrows("/fp/arrows_a", start, (10, 20, 30))
    b = server.scene.add_arrows("/fp/arrows_b", start, (10, 20, 30))
    try:
        value = np.arange(12, dtype=np.float32).reshape(2, 2, 3)
        via_setter = recorded(server, lambda: setattr(a, "points", value))
        via_fast = recorded(server, lambda: fastprops.assign(b, "points", value))
        assert len(via_setter) == len(via_fast) == 1
        ma, mb = via_setter[0], via_fast[0]
        assert type(ma) is type(mb) and ma.updates.keys() == mb.updates.keys()
        assert np.array_equal(ma.updates["points"], mb.updates["points"])
        assert mb.updates["points"].dtype == ma.updates["points"].dtype
        assert np.array_equal(a.points, b.points) and b.points.dtype == a.points.dtype
        value[:] = -1  # the caller's buffer reused: neither the handle nor the message change
        assert b.points[0, 0, 0] == 0.0 and mb.updates["points"][0, 0, 0] == 0.0
    finally:
        a.remove()
        b.remove()


def test_other_properties_go_through_the_public_setter(server: viser.ViserServer) -> None:
    a = server.scene.add_icosphere("/fp/c", radius=0.1)
    try:
        fastprops.assign(a, "visible", False)
        assert a.visible is False
    finally:
        a.remove()


def test_html_content_queues_the_setters_message(server: viser.ViserServer) -> None:
    a = server.gui.add_html("<p>a</p>")
    b = server.gui.add_html("<p>a</p>")
    try:
        via_setter = recorded(server, lambda: setattr(a, "content", "<p>new</p>"))
        via_fast = recorded(server, lambda: fastprops.set_content(b, "<p>new</p>"))
        assert len(via_setter) == len(via_fast) == 1
        assert via_setter[0].updates == via_fast[0].updates
        assert b.content == a.content == "<p>new</p>"
    finally:
        a.remove()
        b.remove()


def test_a_lazy_html_sends_nothing_until_it_has_content_and_then_takes_its_reserved_place(
        server: viser.ViserServer) -> None:
    gui = server.gui
    folder = gui.add_folder("lazy")
    with folder:
        before = gui.add_html("<p>before</p>")
        lazy = fastprops.LazyHtml(gui, folder)
        after = gui.add_html("<p>after</p>")
    try:
        assert before.order < lazy.order < after.order
        assert recorded(server, lambda: setattr(lazy, "content", "")) == []
        assert lazy.handle is None and lazy.content == ""
        made = recorded(server, lambda: setattr(lazy, "content", "<p>now</p>"))
        assert [type(m).__name__ for m in made] == ["GuiHtmlMessage"]
        handle = lazy.handle
        assert handle is not None and handle.content == "<p>now</p>"
        assert handle.order == lazy.order
        assert handle._impl.parent_container_id == folder._impl.uuid
        updated = recorded(server, lambda: setattr(lazy, "content", ""))
        assert [type(m).__name__ for m in updated] == ["GuiUpdateMessage"]
        assert lazy.handle is handle and handle.content == "" and lazy.content == ""
        assert recorded(server, lambda: setattr(lazy, "content", "")) == []  # unchanged
        lazy.remove()
        assert lazy.handle is None and handle._impl.removed
    finally:
        folder.remove()


def test_text_value_queues_the_setters_message_without_running_callbacks(
        server: viser.ViserServer) -> None:
    a = server.gui.add_text("a", initial_value="1, 2, 3")
    b = server.gui.add_text("b", initial_value="1, 2, 3")
    calls: list[Any] = []
    b.on_update(lambda event: calls.append(event))
    try:
        via_setter = recorded(server, lambda: setattr(a, "value", "0.5, 2, 3"))
        via_fast = recorded(server, lambda: fastprops.set_text(b, "0.5, 2, 3"))
        assert len(via_setter) == len(via_fast) == 1
        assert type(via_setter[0]) is type(via_fast[0])
        assert via_setter[0].updates == via_fast[0].updates == {"value": "0.5, 2, 3"}
        assert b.value == a.value == "0.5, 2, 3"
        assert b.update_timestamp >= a.update_timestamp
        assert calls == []  # the server's own write: no callback
        with pytest.raises(TypeError, match="text inputs"):
            fastprops.set_text(server.gui.add_checkbox("c", False), "x")
    finally:
        a.remove()
        b.remove()


def test_a_removed_node_refuses_like_the_setter(server: viser.ViserServer) -> None:
    a = server.scene.add_icosphere("/fp/d", radius=0.1)
    a.remove()
    with pytest.raises(RuntimeError, match="removed"):
        fastprops.assign(a, "position", (1.0, 2.0, 3.0))


def test_slider_marks_set_later_equal_those_given_at_creation(server: viser.ViserServer) -> None:
    """The marks a slider is created with and those :func:`fastprops.set_slider_marks` sends
    afterwards are the same property values (what the browser draws from)."""
    marks = ((45.0, ""), (163.7, "tr P = 0"))
    made = server.gui.add_slider("made", min=0.0, max=360.0, step=1.0, initial_value=0.0,
                                 marks=marks)
    later = server.gui.add_slider("later", min=0.0, max=360.0, step=1.0, initial_value=0.0)
    try:
        sent = recorded(server, lambda: fastprops.set_slider_marks(later, marks))
        assert len(sent) == 1 and list(sent[0].updates) == ["_marks"]
        assert later._impl.props._marks == made._impl.props._marks
        assert sent[0].updates["_marks"] == made._impl.props._marks
        cleared = recorded(server, lambda: fastprops.set_slider_marks(later, None))
        assert cleared[0].updates == {"_marks": None} and later._impl.props._marks is None
    finally:
        made.remove()
        later.remove()


def test_shared_prop_hints_are_the_classes_hints_computed_once(server: viser.ViserServer) -> None:
    """After :func:`fastprops.share_prop_hints` two handles of one class read the same hints
    (computed once), equal to typing's, and an assignment is still cast by them."""
    import typing

    fastprops.share_prop_hints()
    fastprops.share_prop_hints()  # idempotent
    a = server.scene.add_icosphere("/fp/hints_a", radius=0.1)
    b = server.scene.add_icosphere("/fp/hints_b", radius=0.2)
    try:
        assert a._prop_hints is b._prop_hints
        assert a._prop_hints == typing.get_type_hints(type(a._impl.props))
        assert a.radius == 0.1 and b.radius == 0.2
        lines = server.scene.add_line_segments("/fp/hints_lines", np.zeros((1, 2, 3)),
                                               (1, 2, 3))
        lines.points = np.ones((2, 2, 3), dtype=np.float64)  # cast by the hints, as before
        assert lines.points.dtype == np.float32 and lines.points.shape == (2, 2, 3)
        lines.remove()
    finally:
        a.remove()
        b.remove()


def test_short_gui_ids_are_unique_and_route_a_browser_update(server: viser.ViserServer) -> None:
    """:func:`fastprops.short_gui_ids`: new GUI elements (inputs, folders) get short ids, never
    twice the same, and a browser's update of an element still reaches that element."""
    from viser import _messages

    fastprops.short_gui_ids()
    folder = server.gui.add_folder("ids")
    with folder:
        texts = [server.gui.add_text(f"t{k}", initial_value="") for k in range(300)]
    try:
        ids = [folder._impl.uuid]
        ids += [t._impl.uuid for t in texts]
        assert len(set(ids)) == len(ids)
        assert all(i.startswith(fastprops._ID_PREFIX + "-") and len(i) <= 14 for i in ids)
        asyncio_run(server.gui._handle_gui_updates(
            0, _messages.GuiUpdateMessage(texts[7]._impl.uuid, {"value": "typed"})))
        assert texts[7].value == "typed"  # found by its id (no client 0: no callback)
        assert texts[6].value == ""
    finally:
        folder.remove()


def asyncio_run(coro: Any) -> None:
    import asyncio

    asyncio.run(coro)


def test_an_unsynced_gizmo_drag_queues_no_echo_and_still_runs_its_callbacks(
        server: viser.ViserServer) -> None:
    import asyncio

    from viser import _messages

    synced = server.scene.add_transform_controls("/fp/g1")
    alone = server.scene.add_transform_controls("/fp/g2")
    fastprops.unsynced(alone)
    calls: list[Any] = []
    alone.on_update(calls.append)
    loop = asyncio.new_event_loop()
    try:
        def drag(name: str) -> list[Any]:
            pose = _messages.TransformControlsUpdateMessage(name, (1.0, 0.0, 0.0, 0.0),
                                                            (1.0, 2.0, 3.0))
            return recorded(server, lambda: loop.run_until_complete(
                server.scene._handle_transform_controls_updates(7, pose)))

        # viser's echo of a drag to the scene's other clients, as the setters would queue it
        echo = drag("/fp/g1")
        assert sorted(type(m).__name__ for m in echo) == ["SetOrientationMessage",
                                                           "SetPositionMessage"]
        assert all(m.excluded_self_client == 7 for m in echo)
        assert drag("/fp/g2") == []
        assert len(calls) == 1 and calls[0].target is alone
        assert alone.position.tolist() == [1.0, 2.0, 3.0]
    finally:
        loop.close()
        synced.remove()
        alone.remove()


def test_sent_together_wakes_the_event_loop_once_and_leaves_the_buffer_as_atomic_and_flush(
        server: viser.ViserServer) -> None:
    from types import SimpleNamespace

    ws = server._websock_server
    buffer = ws.get_message_buffer()
    loop = buffer.event_loop
    wakes: list[Any] = []
    inner = loop.call_soon_threadsafe

    def counting(callback: Any, *args: Any) -> Any:
        # This buffer's wake-ups only (another of the loop's users may schedule its own).
        ours = (buffer.message_event.set, buffer.flush_event.set, fastprops._release)
        if callback in ours and (callback is not fastprops._release or args[0] is buffer):
            wakes.append((callback, args))
        return inner(callback, *args)

    node = server.scene.add_icosphere("/fp/together", radius=0.1)
    loop.call_soon_threadsafe = counting  # type: ignore[method-assign]
    try:
        with server.atomic():
            node.position = (1.0, 0.0, 0.0)
        server.flush()
        # viser's own: atomic_end's, then flush's
        assert wakes == [(buffer.message_event.set, ()), (buffer.flush_event.set, ())]
        wakes.clear()
        with fastprops.sent_together(SimpleNamespace(_websock_connection=ws)):
            with fastprops.sent_together(SimpleNamespace(_websock_connection=ws)):
                node.position = (2.0, 0.0, 0.0)
                assert buffer.atomic_counter == 2
            assert buffer.atomic_counter == 1
            node.position = (3.0, 0.0, 0.0)
        assert buffer.atomic_counter == 0
        # One wake-up per block: the inner one only flushes, the outer one also releases
        # the block's messages (what atomic_end's own wake-up did).
        assert [(callback.__name__, args) for callback, args in wakes] == [
            ("_release", (buffer, False)), ("_release", (buffer, True))]
        # Let the loop run every wake-up queued so far (its callbacks run in order), then see
        # what one release does: an inner block's only flushes, the outermost's also releases.
        done = threading.Event()
        inner(done.set)
        assert done.wait(10.0)
        buffer.message_event.clear()
        buffer.flush_event.clear()
        fastprops._release(buffer, False)
        assert not buffer.message_event.is_set() and buffer.flush_event.is_set()
        buffer.flush_event.clear()
        fastprops._release(buffer, True)
        assert buffer.message_event.is_set() and buffer.flush_event.is_set()
    finally:
        loop.call_soon_threadsafe = inner  # type: ignore[method-assign]
        node.remove()
