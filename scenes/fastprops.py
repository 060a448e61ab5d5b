"""Assigning a scene node's or an HTML element's property without viser's per-assignment checks.

viser 1.1.1's public setters cast every value through the property's type hints and compare it
with what the handle holds (``np.allclose`` for a pose, ``array_equal`` for an array) before they
queue the update message: tens of microseconds each, the largest single cost of an update
(measured with py-spy under ten dragging clients). A :class:`~scenes.nodes.Node` assigns a
value only when it already knows it differs from what was sent, with the right type and dtype,
so these functions do the rest of what the setters do: store the value in the handle, queue the
same message. Other properties go through the public setters.

The other shortcuts here are of the same kind, each measured under dragging clients: viser's
echo of a dragged gizmo to the other clients of a one-client scene switched off
(:func:`unsynced`), one wake-up of viser's event loop for an atomic block and its flush
(:func:`sent_together`), type hints computed once per class, short element ids, HTML elements
made only once they have content (:class:`LazyHtml`).

Pinned to viser 1.1.1 (``requirements.txt``): ``tests/test_fastprops.py`` checks that each
function queues the same message and leaves the handle as the public setter does, so a viser
that changes its internals fails there, not in a classroom.
"""

from __future__ import annotations

import contextlib
import functools
import itertools
import secrets
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
from viser import _messages

FAST = frozenset({"position", "wxyz", "points"})
"""The scene properties :func:`assign` sets itself (the rest: the public setter)."""


def assign(handle: Any, name: str, value: Any) -> None:
    """``setattr(handle, name, value)`` for a scene node handle, without the checks for
    ``position`` / ``wxyz`` (3 / 4 floats) and ``points`` (an array, stored at the dtype the
    handle holds, as the setter does)."""
    if name not in FAST:
        setattr(handle, name, value)
        return
    impl = handle._impl
    if impl.removed:
        raise RuntimeError(f"Cannot assign to {name!r} on a removed {type(handle).__name__}.")
    if name == "points":
        array = np.array(value, dtype=impl.props.points.dtype)  # the handle's own copy
        impl.props.points = array
        handle._queue_update("points", array.copy())
        return
    getattr(impl, name)[:] = value
    message: _messages.Message
    if name == "position":
        x, y, z = (float(v) for v in value)
        message = _messages.SetPositionMessage(impl.name, (x, y, z))
    else:
        w, x, y, z = (float(v) for v in value)
        message = _messages.SetOrientationMessage(impl.name, (w, x, y, z))
    impl.api._queue_scene_message(message)


def unsynced(gizmo: Any) -> None:
    """Stop viser echoing a transform control's dragged pose to the other clients of its
    scene. At every pose the browser sends, viser 1.1.1 queues an orientation and a position
    message for every client but the dragging one (each waking the event loop): in a scene
    of one client (a tab's own scene) they go to nobody. The drag callbacks still run and
    the handle still holds the pose."""
    gizmo._impl_aux.sync_cb = None


@contextlib.contextmanager
def sent_together(client: Any) -> Iterator[None]:
    """``with client.atomic(): ...`` followed by ``client.flush()``, waking viser's event loop
    once instead of twice. Each wake-up is a write to the loop's self-pipe from this thread,
    which then waits for the interpreter lock while the woken loop runs: measured with
    py-spy, the two came to an eighth of a drag step's time in the session's worker. The
    loop then does what the two would have had it do, in their order: see that the messages
    queued in the block are there (the outermost block only), and send them now."""
    buffer = client._websock_connection.get_message_buffer()
    buffer.atomic_start()
    try:
        yield
    finally:
        with buffer.buffer_lock:  # atomic_end(), without its own wake-up
            buffer.atomic_counter -= 1
            outermost = buffer.atomic_counter == 0
        try:
            buffer.event_loop.call_soon_threadsafe(_release, buffer, outermost)
        except RuntimeError:
            pass  # the event loop is closed (the server stopped): nothing to wake


def _release(buffer: Any, outermost: bool) -> None:
    if outermost:
        buffer.message_event.set()
    buffer.flush_event.set()


def set_content(handle: Any, html: str) -> None:
    """``handle.content = html`` for an HTML element known to show something else."""
    impl = handle._impl
    if impl.removed:
        raise RuntimeError(f"Cannot assign to 'content' on a removed {type(handle).__name__}.")
    impl.props.content = html
    handle._queue_update("content", html)


class LazyHtml:
    """An HTML element of the panel that is made only when it first has something to show.

    An empty ``gui.add_html("")`` kept as a placeholder (an error line, a status line, a
    part's feedback) costs each tab about 0.7 KB of server memory (viser's handle, props and
    the message kept for it) and a message when the tab connects, and most placeholders stay
    empty for a whole visit. This one takes its place among its siblings when it is made
    (viser's next order number, as ``add_html`` would) and makes the element, in the
    container ``within`` (the GUI's root when None), the first time its content is not
    empty. After that it is an ordinary element, emptied rather than removed.
    """

    __slots__ = ("_gui", "_within", "order", "_handle", "_content")

    def __init__(self, gui: Any, within: Any = None) -> None:
        from viser._gui_api import _apply_default_order

        self._gui = gui
        self._within = within
        self.order: float = _apply_default_order(None)
        """Its place among its siblings (fixed when it is made: the element made later takes
        it)."""
        self._handle: Any = None
        self._content = ""

    @property
    def handle(self) -> Any:
        """viser's handle, None while nothing was shown."""
        return self._handle

    @property
    def content(self) -> str:
        return self._content

    @content.setter
    def content(self, html: str) -> None:
        if html == self._content:
            return
        self._content = html
        if self._handle is not None:
            set_content(self._handle, html)
        elif self._within is None:
            self._handle = self._gui.add_html(html, order=self.order)
        else:
            with self._within:
                self._handle = self._gui.add_html(html, order=self.order)

    def remove(self) -> None:
        if self._handle is not None:
            self._handle.remove()
            self._handle = None
        self._content = ""


def set_text(handle: Any, text: str) -> None:
    """``handle.value = text`` for a text input known to show something else, from the
    server: the same message, the same value and timestamp on the handle, but the handle's
    ``on_update`` callbacks are not run (the setter schedules each async one on the event
    loop, waking it from this thread, only for it to return: the app's callbacks ignore the
    server's own writes)."""
    impl = handle._impl
    if impl.removed:
        raise RuntimeError(f"Cannot assign to 'value' on a removed {type(handle).__name__}.")
    if not isinstance(impl.value, str):
        raise TypeError(f"set_text is for text inputs, not {type(impl.value).__name__} ones")
    value = str(text)
    impl.gui_api._websock_interface.queue_message(
        _messages.GuiUpdateMessage(impl.uuid, {"value": value}))
    impl.value = value
    impl.update_timestamp = time.time()


def set_slider_marks(handle: Any, marks: tuple[tuple[float, str], ...] | None) -> None:
    """A slider's marks changed after it was created (viser 1.1.1 has no public setter: its
    ``marks`` argument becomes the ``_marks`` property, sent like any other)."""
    from viser._gui_api import _build_slider_marks

    built = _build_slider_marks(marks)
    handle._impl.props._marks = built
    handle._queue_update("_marks", built)


def share_prop_hints() -> None:
    """Compute each viser props class's type hints once per process, not once per handle.

    viser 1.1.1 gives every handle a ``cached_property`` ``_prop_hints`` =
    ``typing.get_type_hints(props class)``, evaluated on the handle's first property
    assignment, which every ``add_*`` makes (its pose and visibility): about a third of the
    server's time to build a new tab went there (cProfile of ``Session(...)``). The hints
    depend on the class only and viser only reads them, so one dict per class is shared by
    every handle. Idempotent."""
    from viser import _assignable_props_api as api

    if getattr(api.get_type_hints, "_k8_shared", False):
        return
    cached = functools.lru_cache(maxsize=None)(api.get_type_hints)
    cached._k8_shared = True  # type: ignore[attr-defined]
    api.get_type_hints = cached  # type: ignore[assignment]


CONNECT_WINDOW = 1024
"""Messages per websocket frame for a tab (viser 1.1.1 sends at most 128 per frame)."""


def widen_window(client: Any, size: int = CONNECT_WINDOW) -> None:
    """Let ``client``'s outgoing frames hold up to ``size`` messages.

    A new tab gets ~250 messages; viser 1.1.1 cuts its outgoing batches at 128 messages, and
    each batch is compressed on its own (zstd, no shared dictionary), so the second batch
    repeats what the first taught the compressor (the style sheet's class names, the
    elements' container ids): one frame for the whole build is ~13 % fewer bytes on the wire.
    A client without viser's connection (a test's stand-in) is left as it is."""
    connection = getattr(client, "_websock_connection", None)
    buffer = getattr(connection, "get_message_buffer", lambda: None)()
    if buffer is not None and getattr(buffer, "max_window_size", size) < size:
        buffer.max_window_size = size


_ID_PREFIX = "k" + secrets.token_hex(3)
"""This process's GUI ids begin with it (random per process: a tab still open on a restarted
server never meets an id of the old process)."""
_ID_COUNTER = itertools.count(1)


def short_gui_id() -> str:
    """A GUI element id unique in this process: the process's prefix and a counter."""
    return f"{_ID_PREFIX}-{next(_ID_COUNTER):x}"  # next() on a count is atomic under the GIL


def short_gui_ids() -> None:
    """Give viser's GUI elements short, sequential ids instead of random UUIDs.

    Every GUI element, folder and container is named by its id in the messages (its own,
    its container's, every update's), and a new tab gets ~110 of them: random UUIDs are
    incompressible, ~2.8 KB of the ~18 KB a tab received on the wire. Ids of one process
    share their prefix and differ in a few hex digits, which zstd compresses well. An id
    need only be unique among the elements one browser tab has (viser routes a tab's
    messages to the server's shared GUI and to that tab's own, each looking ids up in its
    own table): a per-process counter is. Idempotent."""
    from viser import _gui_api, _gui_handles

    _gui_handles._make_uuid = short_gui_id
    _gui_api._make_uuid = short_gui_id


RELEASE_POLL = 0.05
"""Seconds between looks at whether a tab's build has been taken for sending."""
RELEASE_GIVE_UP = 60.0


def release_last_frame(client: Any, uuid: str) -> None:
    """Once what ``client`` was sent so far has been taken for sending, send it one no-op
    message (an empty update of the GUI element ``uuid``: the browser leaves it as it is).

    viser 1.1.1's sending loop keeps the locals of the last frame it sent (the messages, their
    serialized dicts, the msgpack bytes and the compressed bytes) until it sends the next
    one: a tab that stays idle after its build held ~270 KB of its build (tracemalloc over 30
    idle tabs: 608 KB per tab, 334 KB after one more small frame); and the client buffer's
    tables are shrunk to what they hold. Called after a build;
    returns at once (the check runs on viser's event loop, every :data:`RELEASE_POLL` s). A
    client without viser's connection (a test's stand-in) is left as it is."""
    connection = getattr(client, "_websock_connection", None)
    if connection is None:
        return
    buffer = connection.get_message_buffer()
    last = buffer.message_counter - 1
    client_id = client.client_id
    loop = buffer.event_loop
    deadline = time.monotonic() + RELEASE_GIVE_UP

    def check() -> None:
        if buffer.done:
            return
        if buffer.generator_cursors.get(client_id, -1) >= last:
            # Taken: the loop is sending that frame; this message goes in the next one.
            connection.queue_message(_messages.GuiUpdateMessage(uuid, {}))
            # A dict keeps the size it once had: the buffer's tables, grown for the build's
            # ~250 messages, are copied at the size of what they hold now (~15 KB a tab).
            with buffer.buffer_lock:
                for name in ("message_from_id", "id_from_redundancy_key",
                             "ids_from_entity_state_key"):
                    table = getattr(buffer, name, None)
                    if isinstance(table, dict):
                        setattr(buffer, name, dict(table))
        elif time.monotonic() < deadline:
            loop.call_later(RELEASE_POLL, check)

    try:
        loop.call_soon_threadsafe(check)
    except RuntimeError:  # the event loop is closed (the server stopped)
        pass
