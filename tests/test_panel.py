"""The panel on its own (scenes.panel): a real viser server, no session. What the student does
comes out through PanelCallbacks; what the server assigns never does; a frame rewrites only
the fields whose data changed.
"""

from __future__ import annotations

from collections.abc import Iterator
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import viser

from kinematics.errors import ExpressionError
from scenes.panel import Panel, PanelCallbacks, set_value
from scenes.presets import load_presets
from scenes.state import Frame, VectorEntry, compute, state_from_preset
from tests.test_session import FakeClient, run_callback
from tests.test_session import server as server  # noqa: F401 - the module's viser server

PRESETS = load_presets()
PID = "example-8.3.1"


class Recorder:
    """Callbacks that write down what they were called with."""

    def __init__(self) -> None:
        self.calls: list[tuple[Any, ...]] = []

    def callbacks(self) -> PanelCallbacks:
        return PanelCallbacks(
            preset_chosen=lambda pid: self.calls.append(("preset", pid)),
            reset=lambda: self.calls.append(("reset",)),
            drag_mode_chosen=lambda mode: self.calls.append(("drag", mode)),
            show_accelerations=lambda show: self.calls.append(("show_acc", show)),
            field_edited=lambda kind, i, text: self.calls.append(("field", kind, i, text)),
        )


@pytest.fixture
def panel(server: viser.ViserServer) -> Iterator[tuple[Panel, Recorder]]:
    server.gui.reset()
    recorder = Recorder()
    p = Panel(FakeClient(server), PRESETS, recorder.callbacks())  # type: ignore[arg-type]
    state = state_from_preset(PRESETS[PID])
    p.build(PRESETS[PID], state, ["velocities", "points", "accelerations"], "velocities", True)
    yield p, recorder


def student(handle: Any, value: Any = None) -> None:
    """What viser does when the browser changes an input: new value, then the callbacks."""
    if value is not None:
        handle._impl.value = value
    for cb in handle._impl.update_cb:
        run_callback(cb, SimpleNamespace(client=object(), client_id=1, target=handle))


def test_the_student_s_actions_come_out_through_the_callbacks(
        panel: tuple[Panel, Recorder]) -> None:
    p, rec = panel
    other = "example-8.2.1c"
    student(p.preset, p.id_to_option[other])
    student(p.reset)
    student(p.drag, "points")
    student(p.show_acc, False)
    student(p.fields[("velocities", 1)], "0, 0, 1")
    assert rec.calls == [("preset", other), ("reset",), ("drag", "points"),
                         ("show_acc", False), ("field", "velocities", 1, "0, 0, 1")]


def test_server_assignments_are_not_taken_for_the_student_s(
        panel: tuple[Panel, Recorder]) -> None:
    p, rec = panel
    set_value(p.fields[("velocities", 0)], "9, 9, 9")
    set_value(p.drag, "points")
    set_value(p.show_acc, False)
    set_value(p.preset, p.id_to_option["example-8.2.1c"])
    assert rec.calls == []
    p.build(PRESETS["example-8.2.1c"], state_from_preset(PRESETS["example-8.2.1c"]),
            ["velocities", "points"], "points", False)
    assert rec.calls == []
    assert p.drag.value == "points" and p.drag.options == ("velocities", "points")
    assert not p.show_acc.visible
    # What viser runs for a server-side assignment (scheduled on its loop): client None.
    for handle in (p.preset, p.reset, p.drag, p.show_acc, *p.fields.values()):
        for cb in handle._impl.update_cb:
            run_callback(cb, SimpleNamespace(client=None, client_id=None, target=handle))
    assert rec.calls == []


def test_the_student_s_callbacks_run_on_viser_s_event_loop_in_arrival_order(
        panel: tuple[Panel, Recorder]) -> None:
    """async callbacks: viser awaits them as each message arrives (a plain one waits in its
    thread pool, in any order, and reads the handle's value after the session's worker may
    have rewritten it: a value typed right after releasing a handle was lost under load)."""
    import inspect

    p, rec = panel
    handles = (p.preset, p.reset, p.drag, p.show_acc, *p.fields.values())
    for handle in handles:
        assert handle._impl.update_cb
        assert all(inspect.iscoroutinefunction(cb) for cb in handle._impl.update_cb), handle
    # A student's edit while the server is assigning fields (another thread's update) is
    # still the student's: nothing marks the panel as "server speaking" for all threads.
    field = p.fields[("velocities", 0)]

    def typed_during_assignment(event: object) -> None:
        if getattr(event, "client", None) is None:  # inside the server's set_value
            student(p.fields[("velocities", 1)], "1, 2, 3")

    field._impl.update_cb.append(typed_during_assignment)
    set_value(field, "4, 5, 6")
    assert rec.calls == [("field", "velocities", 1, "1, 2, 3")]


def test_a_frame_rewrites_the_changed_fields_and_keeps_a_bad_entry(
        panel: tuple[Panel, Recorder]) -> None:
    p, rec = panel
    state = state_from_preset(PRESETS[PID])
    # The student has typed something in ṗ2 that the browser shows but the server refused.
    bad = "1, 2sqrt(2), 0"
    p.fields[("velocities", 1)]._impl.value = bad
    errors = {("velocities", 1): ExpressionError("component 2: implicit multiplication", bad, 4)}
    # A drag moved ṗ1 and (say) ṗ2.
    moved = state.with_entry(("velocities", 0), VectorEntry("0.5, 1, 0.25",
                                                            np.array([0.5, 1, 0.25]), None))
    moved = moved.with_entry(("velocities", 1), VectorEntry("7, 7, 7", np.full(3, 7.0), None))
    p.update(Frame(compute(moved, None), errors=errors, show_accelerations=True))
    assert p.fields[("velocities", 0)].value == "0.5, 1, 0.25"
    assert p.fields[("velocities", 1)].value == bad  # left for the student to fix
    assert p.fields[("velocities", 1)].label.endswith("⚠")
    assert "implicit multiplication" in p.errors.content
    assert p.fields[("points", 0)].value == state.vectors["points"][0].text
    assert "Velocities" in p.results_html() and p.show_acc.value
    assert rec.calls == []


def _sent_values(p: Panel, monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, Any]]:
    """(uuid, value) of every value the panel sends to a data field from now on."""
    sent: list[tuple[str, Any]] = []
    fields = {h._impl.uuid for h in p.fields.values()}
    ws = p.gui._websock_interface
    queue = ws.queue_message

    def record(message: Any) -> None:
        updates = getattr(message, "updates", None)
        if getattr(message, "uuid", None) in fields and "value" in (updates or {}):
            sent.append((message.uuid, updates["value"]))
        queue(message)

    monkeypatch.setattr(ws, "queue_message", record)
    return sent


def _with_text(state: Any, key: tuple[str, int], text: str) -> Any:
    values = np.array([float(x) for x in text.split(",")])
    return state.with_entry(key, VectorEntry(text, values, None))


def test_a_write_crossed_by_the_student_s_edit_is_followed_by_the_student_s_text(
        panel: tuple[Panel, Recorder], monkeypatch: pytest.MonkeyPatch) -> None:
    """The release writes ṗ1; the student's typing left the browser before that write came
    (the browser then shows the write): once the typed value is applied it is sent back, once."""
    p, rec = panel
    key, state = ("velocities", 0), state_from_preset(PRESETS[PID])
    handle = p.fields[key]
    sent = _sent_values(p, monkeypatch)
    released = _with_text(state, key, "0.5, 1, 0.25")
    p.update(Frame(compute(released, None)))
    assert sent == [(handle._impl.uuid, "0.5, 1, 0.25")]
    student(handle, "1, 2, 3")
    assert rec.calls == [("field", "velocities", 0, "1, 2, 3")]
    typed = _with_text(state, key, "1, 2, 3")
    p.update(Frame(compute(typed, None)))
    p.update(Frame(compute(typed, None)))
    assert sent == [(handle._impl.uuid, "0.5, 1, 0.25"), (handle._impl.uuid, "1, 2, 3")]


def test_an_edit_long_after_the_last_write_is_not_sent_back(
        panel: tuple[Panel, Recorder], monkeypatch: pytest.MonkeyPatch) -> None:
    import scenes.panel as panel_module

    p, _ = panel
    key, state = ("velocities", 0), state_from_preset(PRESETS[PID])
    sent = _sent_values(p, monkeypatch)
    p.update(Frame(compute(_with_text(state, key, "0.5, 1, 0.25"), None)))
    p._field_written[key] -= 2 * panel_module.CROSSING  # the browser showed it long ago
    student(p.fields[key], "1, 2, 3")
    p.update(Frame(compute(_with_text(state, key, "1, 2, 3"), None)))
    assert sent == [(p.fields[key]._impl.uuid, "0.5, 1, 0.25")]


def test_an_earlier_edit_applied_late_is_not_written_over_a_newer_one(
        panel: tuple[Panel, Recorder], monkeypatch: pytest.MonkeyPatch) -> None:
    """The student typed ṗ2 twice (the second refused) before the worker applied the first:
    the browser keeps the second, with its error."""
    p, rec = panel
    key, state = ("velocities", 1), state_from_preset(PRESETS[PID])
    handle = p.fields[key]
    sent = _sent_values(p, monkeypatch)
    student(handle, "1, 2, 3")
    bad = "<b>1</b>, 0, 0"
    student(handle, bad)
    assert [c[-1] for c in rec.calls] == ["1, 2, 3", bad]
    first = _with_text(state, key, "1, 2, 3")
    p.update(Frame(compute(first, None)))
    errors = {key: ExpressionError("component 1: '<' is not allowed", bad, 0)}
    p.update(Frame(compute(first, None), errors=errors))
    assert sent == [] and handle.value == bad and handle.label.endswith("⚠")


def test_an_edit_crossing_the_echo_of_an_earlier_one_is_sent_back_too(
        panel: tuple[Panel, Recorder], monkeypatch: pytest.MonkeyPatch) -> None:
    """The echo of a refused text is a write as well: a newer edit that crossed it is sent
    back once applied (else the browser ends showing the refused text)."""
    p, _ = panel
    key, state = ("velocities", 0), state_from_preset(PRESETS[PID])
    handle, uuid = p.fields[key], p.fields[key]._impl.uuid
    sent = _sent_values(p, monkeypatch)
    p.update(Frame(compute(_with_text(state, key, "0.5, 1, 0.25"), None)))
    bad = "nan, inf, 1"
    student(handle, bad)  # crosses the write above
    errors = {key: ExpressionError("component 1: not a finite number", bad, 0)}
    p.update(Frame(compute(_with_text(state, key, "0.5, 1, 0.25"), None), errors=errors))
    student(handle, "1, 2, 3")  # crosses the echo of the refused text
    p.update(Frame(compute(_with_text(state, key, "1, 2, 3"), None)))
    assert sent == [(uuid, "0.5, 1, 0.25"), (uuid, bad), (uuid, "1, 2, 3")]


def test_a_frame_older_than_the_student_s_edit_does_not_write_over_it(
        panel: tuple[Panel, Recorder], monkeypatch: pytest.MonkeyPatch) -> None:
    """The worker computed a frame (nothing changed in p1) before the student's edit of p1
    arrived and shows it after: that frame is no write of p1's data; the edit, refused,
    stays in the browser with its error (the soak's "field p1 shows '1, 1, 1'")."""
    p, _ = panel
    key, state = ("points", 0), state_from_preset(PRESETS[PID])
    handle = p.fields[key]
    sent = _sent_values(p, monkeypatch)
    bad = "not a number zq01q26"
    student(handle, bad)
    p.update(Frame(compute(state, None)))  # computed before the edit was applied
    errors = {key: ExpressionError("component 1: not a number", bad, 0)}
    p.update(Frame(compute(state, None), errors=errors))
    assert sent == [] and handle.value == bad and handle.label.endswith("⚠")


def test_a_frame_older_than_a_valid_edit_does_not_flash_the_old_value(
        panel: tuple[Panel, Recorder], monkeypatch: pytest.MonkeyPatch) -> None:
    p, _ = panel
    key, state = ("velocities", 2), state_from_preset(PRESETS[PID])
    handle = p.fields[key]
    sent = _sent_values(p, monkeypatch)
    student(handle, "1, 2, 3")
    p.update(Frame(compute(state, None)))  # computed before the edit was applied
    p.update(Frame(compute(_with_text(state, key, "1, 2, 3"), None)))
    assert sent == [] and handle.value == "1, 2, 3"
