"""The load-test client (tests/loadclient.py) speaks viser's protocol: against the real app and
against the minimal reference app it sees the handles, drags one, types a value, sees the
replies that reflect them, and disconnects cleanly. Behaviour only, nothing timed; the
benchmarks (tests/bench/bench_app.py) and the soak test reuse the client.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Iterator

import msgspec
import numpy as np
import pytest
import zstandard

from kinematics import analyze
from scenes.presets import load_presets
from tests.bench.minimal_app import SCALE, VELOCITIES, fmt
from tests.bench.servers import APP, MINIMAL_APP, Server, start_server
from tests.loadclient import (
    DragProbe,
    Frame,
    ProtocolError,
    SceneModel,
    TypingProbe,
    ViserClient,
    connect_ready,
    decode_frame,
    encode,
)

PRESETS = load_presets()
_DEFAULT = PRESETS[next(iter(PRESETS))]
"""The preset a new tab opens on when app.py gets no --preset."""
if _DEFAULT.velocities is None or _DEFAULT.velocities_text is None:
    raise RuntimeError(f"the default preset {_DEFAULT.id} has no velocities to drag")
POINTS = np.array(_DEFAULT.points, dtype=float)
VELOCITIES_0 = np.array(_DEFAULT.velocities, dtype=float)
V1_TEXT = ", ".join(_DEFAULT.velocities_text[0])


@pytest.fixture(scope="module")
def app_server() -> Iterator[Server]:
    server = start_server(APP, name="app", env={"K8_TIMING": "1"})
    try:
        yield server
    finally:
        server.stop()
    assert "Traceback" not in server.stderr(), server.stderr()


@pytest.fixture(scope="module")
def minimal_server() -> Iterator[Server]:
    server = start_server(MINIMAL_APP, name="minimal")
    try:
        yield server
    finally:
        server.stop()
    assert "Traceback" not in server.stderr(), server.stderr()


def verdict_words(points: np.ndarray, velocities: np.ndarray) -> str:
    """What the panel must say about these data, from the math core itself."""
    ok = analyze(points, velocities).velocity.compatible
    return "Velocities compatible" if ok else "Velocities incompatible"


def wait_text_in_stderr(server: Server, text: str, timeout: float = 10.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        err = server.stderr()
        if text in err:
            return err
        time.sleep(0.1)
    raise AssertionError(f"{text!r} not in the server's stderr:\n{server.stderr()}")


async def drag(client: ViserClient, gizmo: str, poses: list[np.ndarray]) -> DragProbe:
    """Drag ``gizmo`` through ``poses`` (50 ms apart) and wait for every reply, including the
    one to the release (which rewrites the fields: typing before it arrives would race it)."""
    probe = DragProbe(client.model)
    client.add_listener(probe.on_frame)
    await client.drag_start(gizmo)
    for k, pose in enumerate(poses):
        probe.sent(k, pose)
        await client.drag_to(gizmo, pose)
        await asyncio.sleep(0.05)
    await client.drag_end(gizmo)
    await client.wait_for(lambda: not probe.pending, 15.0, "replies to every pose")
    await client.wait_quiet(0.3)
    client.remove_listener(probe.on_frame)
    return probe


async def type_into(client: ViserClient, label: str, text: str) -> TypingProbe:
    probe = TypingProbe(client.model)
    client.add_listener(probe.on_frame)
    probe.sent(None)
    await client.set_text(label, text)
    await client.wait_for(lambda: probe.edits[-1].panel_at is not None, 15.0,
                          f"the results to change after typing {text!r}")
    client.remove_listener(probe.on_frame)
    return probe


# ----------------------------------------------------------------------------- the app


def test_client_sees_the_default_presets_handles_fields_and_verdict(app_server: Server) -> None:
    async def run() -> None:
        client, _ = await connect_ready(app_server.url)
        try:
            n = len(POINTS)
            assert [g.rsplit("/", 1)[1] for g in client.model.gizmos()] == [
                str(i) for i in range(n)]
            # Every handle sits at the tip of its velocity arrow (drag mode "velocities").
            tips = client.model.velocity_arrows()[:n, 1]
            for i in range(n):
                pos = client.gizmo_position(client.model.gizmo(i))
                assert np.allclose(pos, tips[i], atol=1e-6), (i, pos, tips[i])
            _, field = client.model.gui_by_label("ṗ1")
            assert field.value == V1_TEXT
            assert verdict_words(POINTS, VELOCITIES_0) in \
                client.model.results_html
        finally:
            await client.close()

    asyncio.run(run())


def test_a_new_tab_is_built_in_one_frame_with_short_gui_ids(app_server: Server) -> None:
    """What a tab gets when it connects: after viser's replay of the shared state (up to its
    ReplayDone marker) the session's whole build comes in one frame (one compressed batch),
    and no GUI element is named by a random UUID (short per-process ids compress); then a
    no-op frame."""
    import re

    async def run() -> None:
        client = ViserClient(app_server.url)
        frames: list[Frame] = []
        client.add_listener(frames.append)
        await client.connect()
        try:
            await client.wait_ready()
            await client.wait_quiet(0.5)
        finally:
            await client.close()
        kinds = [[m["type"] for m in f.messages] for f in frames]
        replay = next(k for k, types in enumerate(kinds) if "ReplayDoneMessage" in types)
        built = [k for k, f in enumerate(frames)
                 if any(m["type"] == "GuiFolderMessage" for m in f.messages)]
        assert len(built) == 1 and built[0] > replay, kinds
        folders = sum(t == "GuiFolderMessage" for t in kinds[built[0]])
        assert folders >= 10  # the whole panel, not a part of it
        uuid = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")
        ids = [m.get("uuid", "") for f in frames for m in f.messages]
        assert [i for i in ids if uuid.fullmatch(i)] == []
        assert len([i for i in ids if i]) >= 50
        # Then one no-op (an empty update of an element the tab has) in a frame of its own:
        # viser's sending loop lets go of the build's frame only when it sends another.
        later = [m for f in frames[built[0] + 1:] for m in f.messages]
        noop = [m for m in later if m["type"] == "GuiUpdateMessage" and m["updates"] == {}]
        assert len(noop) == 1 and noop[0]["uuid"] in client.model.gui, later

    asyncio.run(run())


def test_client_drag_changes_arrow_field_and_results_then_disconnects(
        app_server: Server) -> None:
    p1, v1 = POINTS[0], VELOCITIES_0[0]

    async def run() -> None:
        client, _ = await connect_ready(app_server.url)
        try:
            gizmo = client.model.gizmo(0)
            tip = client.gizmo_position(gizmo)
            scale = float(np.linalg.norm(tip - p1) / np.linalg.norm(v1))  # drawn per unit
            before = client.model.results_html
            lift = 0.3 * float(np.linalg.norm(tip - p1))
            poses = [tip + np.array([0.0, 0.0, lift * k / 3]) for k in (1, 2, 3)]
            probe = await drag(client, gizmo, poses)
            assert len(probe.latencies) == len(poses) and probe.unanswered == 0
            arrow = client.model.velocity_arrows()[0]
            assert np.allclose(arrow[1], poses[-1], atol=1e-5)
            after = client.model.results_html
            assert after != before
            # The server rewrote the field from the handle: ṗ1 = (tip - p1) / scale.
            expected = (poses[-1] - p1) / scale
            _, field = client.model.gui_by_label("ṗ1")
            shown = [float(x.replace("−", "-")) for x in str(field.value).split(",")]
            assert np.allclose(shown, expected, rtol=1e-3), (field.value, expected)
            velocities = VELOCITIES_0.copy()
            velocities[0] = expected
            assert verdict_words(POINTS, velocities) in after
        finally:
            await client.close()
        assert not client.is_open and client.error is None

    asyncio.run(run())
    # The server saw the tab go (the app prints its drag timing when a session closes).
    err = wait_text_in_stderr(app_server, "drag updates")
    assert "Traceback" not in err


def test_client_typed_value_reaches_the_results(app_server: Server) -> None:
    velocities = VELOCITIES_0.copy()
    velocities[0] = (1.0, 0.0, 1.0)
    # The data become rigid with this ṗ1 (the math core says so; the panel must too).
    assert verdict_words(POINTS, velocities) == "Velocities compatible"

    async def run() -> None:
        client, _ = await connect_ready(app_server.url)
        try:
            assert "Velocities incompatible" in client.model.results_html
            probe = await type_into(client, "ṗ1", "1, 0, 1")
            assert probe.panel_latencies()
            await client.wait_for(
                lambda: "Velocities compatible" in client.model.results_html, 15.0,
                "the verdict to follow the typed value")
        finally:
            await client.close()

    asyncio.run(run())


# ----------------------------------------------------------------------------- minimal app


def test_client_drives_the_minimal_app(minimal_server: Server) -> None:
    async def run() -> None:
        client, _ = await connect_ready(minimal_server.url)
        try:
            assert len(client.model.gizmos()) == 3
            gizmo = client.model.gizmo(1)
            tip = client.gizmo_position(gizmo)
            point = tip - SCALE * VELOCITIES[1]
            poses = [tip + np.array([0.1 * k, -0.05 * k, 0.02 * k]) for k in (1, 2)]
            probe = await drag(client, gizmo, poses)
            assert len(probe.latencies) == len(poses)
            shown = fmt((poses[-1] - point) / SCALE)
            assert f"<th>ṗ2</th><td>({shown})</td>" in client.model.results_html
            assert client.model.gui_by_label("ṗ2")[1].value == shown

            await type_into(client, "ṗ3", "0.25, -1, 2")
            assert "<th>ṗ3</th><td>(0.25, -1, 2)</td>" in client.model.results_html
            arrow = client.model.arrows()["/min/vec/2"]
            assert np.allclose(arrow[0, 1] - arrow[0, 0], SCALE * np.array([0.25, -1, 2]))
            await type_into(client, "ṗ3", "1, <b>x</b>, 2")
            assert "could not convert string to float" in client.model.results_html
            assert "<b>x</b>" not in client.model.results_html  # escaped
        finally:
            await client.close()
        assert not client.is_open and client.error is None

    asyncio.run(run())


# ----------------------------------------------------------------------------- wire format


def _frame(messages: list[dict], buffers: list[np.ndarray]) -> bytes:
    """A server batch laid out as viser's _message_producer lays it out."""
    inner = msgspec.msgpack.encode({"messages": messages, "timestampSec": 0.0,
                                    "binaryBufferLengths": [b.nbytes for b in buffers]})
    packed = zstandard.ZstdCompressor(level=1).compress(inner)
    out = bytearray(len(inner).to_bytes(8, "little") + len(packed).to_bytes(8, "little")
                    + packed)
    for b in buffers:
        out += b"\0" * ((8 - len(out) % 8) % 8) + b.tobytes()
    return bytes(out)


def test_decode_frame_restores_numpy_buffers_from_placeholders() -> None:
    points = np.array([[[0, 0, 0], [1, 2, 3]]], dtype=np.float32)
    colors = np.array([1, 2, 3], dtype=np.uint8)
    message = {"type": "ArrowMessage", "name": "/a", "owner": "0",
               "props": {"points": {"__binary_index": 1, "dtype": "<f4"},
                         "colors": {"__binary_index": 0, "dtype": "|u1"}}}
    data = _frame([message], [colors, points])
    messages, size = decode_frame(data)
    assert np.array_equal(messages[0]["props"]["points"], points.ravel())
    assert np.array_equal(messages[0]["props"]["colors"], colors)
    assert size > points.nbytes + colors.nbytes


def test_decode_frame_names_what_is_wrong_with_a_truncated_frame() -> None:
    data = _frame([{"type": "ResetGuiMessage"}], [])
    with pytest.raises(ProtocolError, match="16-byte header"):
        decode_frame(data[:10])
    with pytest.raises(ProtocolError, match="compressed bytes"):
        decode_frame(data[:20])


def test_encode_refuses_a_message_without_type() -> None:
    with pytest.raises(ValueError, match="'type' key"):
        encode({"name": "/x"})


def test_drag_probe_settles_earlier_poses_by_a_later_reply_only_with_the_results() -> None:
    model = SceneModel()
    model.apply({"type": "ArrowMessage", "name": "/v/0", "owner": "0",
                 "props": {"points": np.zeros(6, np.float32)}})
    model.apply({"type": "GuiHtmlMessage", "uuid": "r", "container_uuid": "root",
                 "props": {"content": '<div class="k8-results">0</div>', "order": 0,
                           "visible": True}})
    probe = DragProbe(model)
    poses = [np.array([1.0, 0.0, 0.1 * k]) for k in range(4)]
    for k, pose in enumerate(poses):
        probe.sent(k, pose)

    def frame(*messages: dict) -> Frame:
        for m in messages:
            model.apply(m)
        return Frame(time.perf_counter(), 0, 0, list(messages))

    arrow_at_2 = {"type": "SceneNodeUpdateMessage", "name": "/v/0", "owner": "0",
                  "updates": {"points": np.array([0, 0, 0, *poses[2]], np.float32)}}
    probe.on_frame(frame(arrow_at_2))
    assert probe.latencies == [] and probe.unanswered == 4  # the panel has not changed yet
    html = {"type": "GuiUpdateMessage", "uuid": "r",
            "updates": {"content": '<div class="k8-results">2</div>'}}
    probe.on_frame(frame(html))
    assert len(probe.latencies) == 3 and probe.unanswered == 1  # poses 0, 1, 2 settled
    other = {"type": "SceneNodeUpdateMessage", "name": "/v/0", "owner": "0",
             "updates": {"points": np.array([0, 0, 0, 5, 5, 5], np.float32)}}
    probe.on_frame(frame(other, html))
    assert probe.unanswered == 1  # no arrow at pose 3 yet


def test_results_are_every_marked_html_element_in_panel_order() -> None:
    model = SceneModel()
    for uuid, order, content in (("b", 2.0, '<div class="k8-results-row">ω</div>'),
                                 ("x", 1.5, "<p>legend</p>"),
                                 ("a", 1.0, '<div class="k8-results">verdict</div>')):
        model.apply({"type": "GuiHtmlMessage", "uuid": uuid, "container_uuid": "root",
                     "props": {"content": content, "order": order, "visible": True}})
    assert model.results_html == ('<div class="k8-results">verdict</div>'
                                  '<div class="k8-results-row">ω</div>')
    model.apply({"type": "GuiUpdateMessage", "uuid": "b", "updates": {"content": "gone"}})
    assert model.results_html == '<div class="k8-results">verdict</div>'
    model.apply({"type": "GuiRemoveMessage", "uuid": "a"})
    assert model.results_html == ""
