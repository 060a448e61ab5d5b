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
from tests.test_session import FakeClient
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
        cb(SimpleNamespace(client=object(), client_id=1, target=handle))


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
