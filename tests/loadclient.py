"""A viser 1.1.1 websocket client for load tests and benchmarks (no browser, no rendering).

It speaks the protocol the browser speaks (see ``viser/infra/_infra.py`` and
``viser/client/src/WebsocketClientWorker.ts``):

- the websocket subprotocol is ``viser-v<version>`` (the server closes the connection with
  code 1002 on a mismatch);
- browser → server: one msgpack map per binary frame, with a ``"type"`` key naming the
  message class (``ViewerCameraMessage``, ``TransformControlsUpdateMessage``,
  ``GuiUpdateMessage``, …);
- server → browser: one batch per frame, ``[u64 le: msgpack size][u64 le: zstd size]
  [zstd(msgpack {"messages": [...], "timestampSec": t, "binaryBufferLengths": [...]})]``
  followed by the raw numpy buffers, each 8-byte aligned; in the messages a numpy array is a
  placeholder ``{"__binary_index": i, "dtype": "<f4"}`` (flat: the shape is not sent).

Decoding uses the libraries viser itself uses: ``msgspec`` (msgpack) and ``zstandard``.

viser runs a tab's ``on_client_connect`` callback only after the tab's first camera message,
so :meth:`ViserClient.connect` sends one, as the browser does when its canvas comes up.

The client keeps a small model of what it was told (:class:`SceneModel`: scene nodes by name,
with the owner to echo back; GUI elements by uuid, findable by label; the results HTML) and
measures, for a drag or a typed value, the time from sending until the reply that reflects it
arrives (:class:`DragProbe`, :class:`TypingProbe`).

How "update applied" is detected (reusable by the optimisation work and the soak test):

- a drag pose is applied when an arrow node arrives (created or ``points`` updated) whose tip
  is the pose sent, within float32 round-off — the velocity arrow ends at its drag handle in
  both the app and ``tests/bench/minimal_app.py`` — *and* the results HTML has changed since
  the pose was sent. A reply to a later pose also settles the earlier ones (the server may
  skip stale poses: latest wins);
- a typed value is applied (decimals shown) at the first change of the results HTML after
  the send; its exact form is shown when the results HTML contains the radical that was typed
  (``<msqrt><mn>p</mn></msqrt>``), with a different prime for every edit so that a late
  exact form of the previous edit cannot pass for the new one.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from importlib.metadata import version
from typing import Any

import msgspec
import numpy as np
import websockets
import zstandard
from websockets.asyncio.client import ClientConnection
from websockets.typing import Subprotocol

VISER_VERSION = version("viser")
SUBPROTOCOL = Subprotocol(f"viser-v{VISER_VERSION}")
RESULTS_MARKER = "k8-results"
"""The results of the app (and of the minimal app) are the HTML elements whose content has
this (a class such as ``k8-results``, or ``k8-results-row`` if the block is split into rows);
:attr:`SceneModel.results_html` is their contents joined in panel order."""

_DTYPES = {"<f2": np.float16, "<f4": np.float32, "<f8": np.float64, "|u1": np.uint8,
           "<u2": np.uint16, "<u4": np.uint32, "|i1": np.int8, "<i2": np.int16,
           "<i4": np.int32}
_HEADER = 16


class ProtocolError(RuntimeError):
    """The server sent something this client cannot decode."""


# ----------------------------------------------------------------------------- wire format


@dataclass
class Frame:
    """One server → browser batch."""

    received: float
    """``time.perf_counter()`` when it arrived."""
    wire_bytes: int
    decompressed_bytes: int
    """msgpack payload after zstd, plus the raw binary buffers."""
    messages: list[dict[str, Any]]


def _replace_placeholders(obj: Any, buffers: list[np.ndarray]) -> Any:
    if isinstance(obj, dict):
        if "__binary_index" in obj and "dtype" in obj:
            return buffers[int(obj["__binary_index"])]
        return {k: _replace_placeholders(v, buffers) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_replace_placeholders(v, buffers) for v in obj]
    return obj


def decode_frame(data: bytes, decompressor: zstandard.ZstdDecompressor | None = None
                 ) -> tuple[list[dict[str, Any]], int]:
    """Messages of one server batch and its decompressed size (msgpack + binary buffers)."""
    if len(data) < _HEADER:
        raise ProtocolError(f"frame of {len(data)} bytes is shorter than the 16-byte header")
    inner_size = int.from_bytes(data[0:8], "little")
    packed_size = int.from_bytes(data[8:16], "little")
    if _HEADER + packed_size > len(data):
        raise ProtocolError(f"frame says {packed_size} compressed bytes, has "
                            f"{len(data) - _HEADER}")
    zstd = decompressor or zstandard.ZstdDecompressor()
    inner = zstd.decompress(data[_HEADER:_HEADER + packed_size], max_output_size=inner_size)
    payload = msgspec.msgpack.decode(inner)
    lengths = [int(n) for n in payload.get("binaryBufferLengths") or ()]
    buffers: list[np.ndarray] = []
    offset = _HEADER + packed_size
    dtypes = _placeholder_dtypes(payload["messages"], len(lengths))
    for idx, length in enumerate(lengths):
        offset += (8 - offset % 8) % 8
        dtype = _DTYPES.get(dtypes.get(idx, "|u1"), np.uint8)
        buffers.append(np.frombuffer(data, dtype=dtype, count=length // np.dtype(dtype).itemsize,
                                     offset=offset).copy())
        offset += length
    messages = payload["messages"]
    if buffers:
        messages = _replace_placeholders(messages, buffers)
    return list(messages), len(inner) + sum(lengths)


def _placeholder_dtypes(obj: Any, count: int) -> dict[int, str]:
    """Binary index → dtype string, from the placeholders in ``obj``."""
    out: dict[int, str] = {}
    if count == 0:
        return out
    stack = [obj]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            if "__binary_index" in item and "dtype" in item:
                out[int(item["__binary_index"])] = str(item["dtype"])
            else:
                stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return out


def encode(message: dict[str, Any]) -> bytes:
    """A browser → server message (a msgpack map with a ``"type"`` key)."""
    if "type" not in message:
        raise ValueError(f"a viser message needs a 'type' key, got keys {sorted(message)}")
    return msgspec.msgpack.encode(message)


# ----------------------------------------------------------------------------- scene model


@dataclass
class Node:
    """A scene node as the client knows it."""

    type: str
    owner: str
    props: dict[str, Any]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    visible: bool = True


@dataclass
class Gui:
    """A GUI element as the client knows it."""

    type: str
    props: dict[str, Any]
    value: Any = None

    @property
    def label(self) -> str:
        return str(self.props.get("label", ""))

    @property
    def content(self) -> str:
        return str(self.props.get("content", ""))


class SceneModel:
    """What the server told this tab: scene nodes by name, GUI elements by uuid."""

    def __init__(self) -> None:
        self.nodes: dict[str, Node] = {}
        self.gui: dict[str, Gui] = {}
        self.results_uuids: set[str] = set()

    def apply(self, message: dict[str, Any]) -> None:
        kind = str(message.get("type", ""))
        name = message.get("name")
        if kind == "RemoveSceneNodeMessage":
            self.nodes.pop(str(name), None)
        elif kind == "SetPositionMessage":
            node = self.nodes.get(str(name))
            if node is not None:
                node.position = _vec3(message["position"])
        elif kind == "SetSceneNodeVisibilityMessage":
            node = self.nodes.get(str(name))
            if node is not None:
                node.visible = bool(message["visible"])
        elif kind == "SceneNodeUpdateMessage":
            node = self.nodes.get(str(name))
            if node is not None:
                node.props.update(message.get("updates") or {})
        elif kind == "GuiUpdateMessage":
            gui = self.gui.get(str(message.get("uuid")))
            if gui is not None:
                for key, value in (message.get("updates") or {}).items():
                    if key == "value":
                        gui.value = value
                    else:
                        gui.props[key] = value
                self._classify(str(message["uuid"]), gui)
        elif kind == "GuiRemoveMessage":
            uuid = str(message.get("uuid"))
            self.gui.pop(uuid, None)
            self.results_uuids.discard(uuid)
        elif kind == "ResetGuiMessage":
            self.gui.clear()
            self.results_uuids.clear()
        elif name is not None and isinstance(message.get("props"), dict):
            self.nodes[str(name)] = Node(kind, str(message.get("owner", "")),
                                         dict(message["props"]))
        elif kind.startswith("Gui") and "uuid" in message and isinstance(
                message.get("props"), dict):
            gui = Gui(kind, dict(message["props"]), message.get("value"))
            self.gui[str(message["uuid"])] = gui
            self._classify(str(message["uuid"]), gui)

    def _classify(self, uuid: str, gui: Gui) -> None:
        if gui.type == "GuiHtmlMessage" and RESULTS_MARKER in gui.content:
            self.results_uuids.add(uuid)
        else:
            self.results_uuids.discard(uuid)

    # ---- queries -----------------------------------------------------------------------

    @property
    def results_html(self) -> str:
        """The results: every HTML element that carries :data:`RESULTS_MARKER`, in order."""
        parts = sorted((float(self.gui[u].props.get("order", 0.0)), self.gui[u].content)
                       for u in self.results_uuids if u in self.gui)
        return "".join(content for _, content in parts)

    def gizmos(self) -> list[str]:
        """Names of the transform controls, in a stable order (by name)."""
        return sorted(n for n, node in self.nodes.items()
                      if node.type == "TransformControlsMessage")

    def gizmo(self, index: int) -> str:
        """The drag handle of point ``index``: the transform control named ``…/gizmo/<index>``."""
        suffix = f"/gizmo/{index}"
        found = [n for n in self.gizmos() if n.endswith(suffix)]
        if not found:
            raise KeyError(f"no transform control named …{suffix}; have {self.gizmos()}")
        return found[-1]

    def arrows(self) -> dict[str, np.ndarray]:
        """Arrow nodes' segments as (N, 2, 3) arrays."""
        return {n: np.asarray(node.props["points"], float).reshape(-1, 2, 3)
                for n, node in self.nodes.items()
                if node.type == "ArrowMessage" and "points" in node.props}

    def velocity_arrows(self) -> np.ndarray:
        """The point-vector arrows (N, 2, 3): the first segments of the app's ``…_arrows`` node
        (one node per arrow style; the points' vectors come first, in point order)."""
        found = {n: segs for n, segs in self.arrows().items() if n.endswith("_arrows")}
        if not found:
            raise KeyError(f"no arrow node named …_arrows; have {sorted(self.arrows())}")
        return list(found.values())[-1]  # the latest preset's

    def gui_by_label(self, label: str) -> tuple[str, Gui]:
        """The GUI element labelled ``label`` (a trailing " ⚠" error mark is ignored)."""
        hits = [(u, g) for u, g in self.gui.items()
                if g.label == label or g.label.removesuffix(" ⚠") == label]
        if not hits:
            labels = sorted({g.label for g in self.gui.values() if g.label})
            raise KeyError(f"no GUI element labelled {label!r}; have {labels}")
        return hits[-1]


def _vec3(value: Sequence[Any]) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in value)
    return (x, y, z)


def arrow_tips(message: dict[str, Any], model: SceneModel) -> np.ndarray | None:
    """Tips (N, 3) of the arrows a message creates or moves, else None."""
    kind = message.get("type")
    points = None
    if kind == "ArrowMessage":
        points = (message.get("props") or {}).get("points")
    elif kind == "SceneNodeUpdateMessage":
        node = model.nodes.get(str(message.get("name")))
        if node is not None and node.type == "ArrowMessage":
            points = (message.get("updates") or {}).get("points")
    if points is None:
        return None
    arr = np.asarray(points, float)
    if arr.size == 0 or arr.size % 6 != 0:
        return None
    return arr.reshape(-1, 2, 3)[:, 1, :]


# ----------------------------------------------------------------------------- the client


DEFAULT_CAMERA: dict[str, Any] = {
    "type": "ViewerCameraMessage",
    "wxyz": (1.0, 0.0, 0.0, 0.0),
    "position": (3.0, -3.0, 2.0),
    "fov": math.radians(75.0),
    "near": 0.01,
    "far": 1000.0,
    "image_height": 860,
    "image_width": 1280,
    "look_at": (0.0, 0.0, 0.0),
    "up_direction": (0.0, 0.0, 1.0),
}


@dataclass
class Traffic:
    """What one client received."""

    frames: int = 0
    wire_bytes: int = 0
    decompressed_bytes: int = 0
    last_frame: float = 0.0

    def snapshot(self) -> tuple[int, int, int]:
        return self.frames, self.wire_bytes, self.decompressed_bytes


class ViserClient:
    """One simulated browser tab on a viser server.

    ``decode=False`` after :meth:`wait_ready` (see :meth:`stop_decoding`) turns the client into
    a cheap load source: frames are counted, not decoded, so many of them fit in one process.
    """

    def __init__(self, url: str, *, camera: dict[str, Any] | None = None) -> None:
        self.url = url.replace("http://", "ws://").replace("https://", "wss://")
        self.camera = dict(DEFAULT_CAMERA if camera is None else camera)
        self.model = SceneModel()
        self.traffic = Traffic()
        self.decode = True
        self.error: BaseException | None = None
        self.closed_by_server: str | None = None
        self.connected_at = 0.0
        self._ws: ClientConnection | None = None
        self._reader: asyncio.Task[None] | None = None
        self._zstd = zstandard.ZstdDecompressor()
        self._listeners: list[Callable[[Frame], None]] = []
        self._changed = asyncio.Event()

    # ---- connection --------------------------------------------------------------------

    async def connect(self, timeout: float = 60.0) -> None:
        """Open the websocket and send the first camera message (the tab is "connected")."""
        self.connected_at = time.perf_counter()
        self._ws = await websockets.connect(
            self.url, subprotocols=[SUBPROTOCOL], compression=None, max_size=None,
            open_timeout=timeout, ping_interval=None, close_timeout=5)
        if self._ws.subprotocol != SUBPROTOCOL:
            await self._ws.close()
            raise ProtocolError(f"server chose subprotocol {self._ws.subprotocol!r}, "
                                f"expected {SUBPROTOCOL!r}")
        self._reader = asyncio.create_task(self._read())
        await self.send(self.camera)

    async def close(self) -> None:
        """Close the websocket as a closing tab does, and stop reading."""
        if self._ws is not None:
            with contextlib.suppress(Exception):
                await self._ws.close()
        if self._reader is not None:
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await asyncio.wait_for(self._reader, 10)
            self._reader = None

    @property
    def handshake_headers(self) -> dict[str, str]:
        """The headers of the answer to the websocket handshake (a proxy's included, e.g.
        nginx's ``X-K8-Worker``); empty before :meth:`connect`."""
        if self._ws is None or self._ws.response is None:
            return {}
        return {k: v for k, v in self._ws.response.headers.raw_items()}

    @property
    def is_open(self) -> bool:
        return self._ws is not None and self._reader is not None and not self._reader.done()

    async def _read(self) -> None:
        assert self._ws is not None
        traffic = self.traffic
        try:
            async for data in self._ws:
                now = time.perf_counter()
                if not isinstance(data, bytes):
                    raise ProtocolError(f"text frame from the server: {data[:80]!r}")
                traffic.frames += 1
                traffic.wire_bytes += len(data)
                traffic.last_frame = now
                if not self.decode:
                    traffic.decompressed_bytes += int.from_bytes(data[0:8], "little") + (
                        len(data) - _HEADER - int.from_bytes(data[8:16], "little"))
                    continue
                messages, size = decode_frame(data, self._zstd)
                traffic.decompressed_bytes += size
                for message in messages:
                    self.model.apply(message)
                frame = Frame(now, len(data), size, messages)
                for listener in list(self._listeners):
                    listener(frame)
                self._changed.set()
        except websockets.ConnectionClosed as exc:
            if exc.rcvd is not None and exc.rcvd.code != 1000:
                self.closed_by_server = f"{exc.rcvd.code} {exc.rcvd.reason}"
        except Exception as exc:  # noqa: BLE001 - kept for the caller to report
            self.error = exc
        finally:
            self._changed.set()

    async def send(self, message: dict[str, Any]) -> None:
        if self._ws is None:
            raise RuntimeError("not connected: call connect() first")
        await self._ws.send(encode(message))

    def add_listener(self, listener: Callable[[Frame], None]) -> None:
        self._listeners.append(listener)

    def remove_listener(self, listener: Callable[[Frame], None]) -> None:
        with contextlib.suppress(ValueError):
            self._listeners.remove(listener)

    def stop_decoding(self) -> None:
        """Count frames only from now on (the model stops following the server)."""
        self.decode = False

    # ---- waiting -----------------------------------------------------------------------

    async def wait_for(self, predicate: Callable[[], bool], timeout: float,
                       what: str = "the condition") -> float:
        """Wait until ``predicate()`` holds after a frame; return ``time.perf_counter()``."""
        deadline = time.perf_counter() + timeout
        while True:
            if predicate():
                return time.perf_counter()
            if self.error is not None:
                raise ProtocolError(f"reader failed while waiting for {what}") from self.error
            if self._reader is None or self._reader.done():
                raise ConnectionError(f"connection closed while waiting for {what}"
                                      + (f" ({self.closed_by_server})"
                                         if self.closed_by_server else ""))
            left = deadline - time.perf_counter()
            if left <= 0:
                raise TimeoutError(f"{what} did not happen within {timeout:.1f} s")
            self._changed.clear()
            with contextlib.suppress(asyncio.TimeoutError):
                await asyncio.wait_for(self._changed.wait(), left)

    def ready(self) -> bool:
        """The tab is built: the results block has content and the drag handles exist."""
        html = self.model.results_html
        return bool(html) and RESULTS_MARKER in html and bool(self.model.gizmos())

    async def wait_ready(self, timeout: float = 60.0) -> float:
        """Wait until :meth:`ready`; returns the seconds since :meth:`connect` began."""
        t = await self.wait_for(self.ready, timeout, "the tab to be built")
        return t - self.connected_at

    async def wait_quiet(self, quiet: float = 0.5, timeout: float = 15.0) -> None:
        """Wait until no frame arrived for ``quiet`` seconds."""
        deadline = time.perf_counter() + timeout
        while time.perf_counter() < deadline:
            since = time.perf_counter() - max(self.traffic.last_frame, self.connected_at)
            if since >= quiet:
                return
            await asyncio.sleep(quiet - since + 0.01)

    # ---- what a browser sends ----------------------------------------------------------

    def gizmo_position(self, name: str) -> np.ndarray:
        return np.array(self.model.nodes[name].position, dtype=float)

    async def drag_start(self, name: str) -> None:
        await self.send({"type": "TransformControlsDragStartMessage", "name": name,
                         "owner": self.model.nodes[name].owner})

    async def drag_to(self, name: str, position: Iterable[float],
                      wxyz: Iterable[float] = (1.0, 0.0, 0.0, 0.0)) -> None:
        """One pose of a drag (the browser sends at most one per 50 ms)."""
        node = self.model.nodes[name]
        await self.send({"type": "TransformControlsUpdateMessage", "name": name,
                         "wxyz": [float(v) for v in wxyz],
                         "position": [float(v) for v in position], "owner": node.owner})

    async def drag_end(self, name: str) -> None:
        await self.send({"type": "TransformControlsDragEndMessage", "name": name,
                         "owner": self.model.nodes[name].owner})

    async def set_text(self, label: str, value: str) -> None:
        """Type ``value`` into the input labelled ``label`` (one update, as ``fill()`` does)."""
        uuid, gui = self.model.gui_by_label(label)
        gui.value = value
        await self.send({"type": "GuiUpdateMessage", "uuid": uuid,
                         "updates": {"value": value}})


# ----------------------------------------------------------------------------- probes


def drag_path(base: np.ndarray, radius: float, k: int) -> np.ndarray:
    """The ``k``-th pose of a drag around ``base``: a non-repeating Lissajous curve, so that
    no two poses of one run coincide (a reply names its pose by position)."""
    t = 0.157 * k
    return np.asarray(base, float) + radius * np.array(
        [math.sin(t), 0.8 * math.sin(0.6180339887 * t + 0.5), 0.6 * math.sin(0.377 * t + 1.0)])


@dataclass
class _Pending:
    seq: int
    sent: float
    position: np.ndarray
    arrow_at: float | None = None
    html_at: float | None = None


@dataclass
class DragProbe:
    """Latency of drag poses: sent → an arrow tip at that pose *and* the results HTML changed.

    Register with ``client.add_listener(probe.on_frame)``; call :meth:`sent` for each pose.
    """

    model: SceneModel
    tolerance: float = 1e-5
    """Relative to the pose's size (float32 round-off is ~1e-7)."""
    offset: np.ndarray | None = None
    """The handle's offset from the tip of its arrow (the app moves the handle of a vector too
    short to grab off its point's label, and keeps that offset while it is held): the arrow's
    tip is then at the pose minus this."""
    latencies: list[float] = field(default_factory=list)
    scene_latencies: list[float] = field(default_factory=list)
    pending: deque[_Pending] = field(default_factory=deque)
    sent_count: int = 0

    def sent(self, seq: int, position: np.ndarray) -> None:
        self.sent_count += 1
        self.pending.append(_Pending(seq, time.perf_counter(), np.asarray(position, float)))

    def on_frame(self, frame: Frame) -> None:
        if not self.pending:
            return
        html_changed = False
        matched = -1
        for message in frame.messages:
            if (message.get("type") == "GuiUpdateMessage"
                    and "content" in (message.get("updates") or {})
                    and message.get("uuid") in self.model.results_uuids):
                html_changed = True
            tips = arrow_tips(message, self.model)
            if tips is not None:
                matched = max(matched, self._match(tips))
        for k, item in enumerate(self.pending):
            if html_changed and item.html_at is None:
                item.html_at = frame.received
            if k <= matched and item.arrow_at is None:
                item.arrow_at = frame.received
                self.scene_latencies.append(frame.received - item.sent)
        while self.pending and self.pending[0].arrow_at is not None \
                and self.pending[0].html_at is not None:
            item = self.pending.popleft()
            assert item.arrow_at is not None and item.html_at is not None
            self.latencies.append(max(item.arrow_at, item.html_at) - item.sent)

    def _match(self, tips: np.ndarray) -> int:
        """Index in ``pending`` of the latest pose some tip sits at, else -1."""
        for k in range(len(self.pending) - 1, -1, -1):
            pos = self.pending[k].position
            if self.offset is not None:
                pos = pos - self.offset
            tol = self.tolerance * max(1.0, float(np.max(np.abs(pos))))
            if np.any(np.max(np.abs(tips - pos), axis=1) <= tol):
                return k
        return -1

    @property
    def unanswered(self) -> int:
        return len(self.pending)


RADICAL_PRIMES = (101, 103, 107, 109, 113, 127)
"""Radicands of the typed exact values: primes large enough not to turn up by chance in the
other exact results (norms such as √1159), all different so that the exact form of one edit
cannot pass for the next one's."""


def exact_expression(k: int) -> tuple[str, int]:
    """The ``k``-th exact velocity a typing client enters (``-1, sqrt(101)/30, 1``, …) and the
    prime under its root."""
    p = RADICAL_PRIMES[k % len(RADICAL_PRIMES)]
    return f"-1, sqrt({p})/30, 1", p


def shows_radical(html: str, p: int) -> bool:
    """Whether the results HTML shows √p as MathML (the exact form of an edit with √p)."""
    return f"<msqrt><mn>{p}</mn></msqrt>" in html


@dataclass
class _Edit:
    sent: float
    before: str
    prime: int | None
    panel_at: float | None = None
    exact_at: float | None = None


@dataclass
class TypingProbe:
    """Latency of typed values: sent → results HTML changed (decimals) → exact form shown."""

    model: SceneModel
    edits: list[_Edit] = field(default_factory=list)

    def sent(self, prime: int | None) -> None:
        self.edits.append(_Edit(time.perf_counter(), self.model.results_html, prime))

    def on_frame(self, frame: Frame) -> None:
        if not self.edits:
            return
        html = self.model.results_html
        last = self.edits[-1]
        if last.panel_at is None and html != last.before:
            last.panel_at = frame.received
        if last.prime is not None and last.exact_at is None and shows_radical(html, last.prime):
            last.exact_at = frame.received

    def panel_latencies(self) -> list[float]:
        return [e.panel_at - e.sent for e in self.edits if e.panel_at is not None]

    def exact_latencies(self) -> list[float]:
        return [e.exact_at - e.sent for e in self.edits if e.exact_at is not None]


async def connect_ready(url: str, timeout: float = 60.0, settle: float = 0.25
                        ) -> tuple[ViserClient, float]:
    """A connected, built tab and the seconds until it was built (:meth:`ViserClient.ready`).

    Then waits until the tab has been quiet for ``settle`` seconds (not counted): the last
    moves of a build (handle positions) may come a frame after the results.
    """
    client = ViserClient(url)
    await client.connect(timeout)
    seconds = await client.wait_ready(timeout)
    if settle > 0:
        await client.wait_quiet(settle, timeout)
    return client, seconds


def percentile(values: Sequence[float], q: float) -> float:
    if not values:
        return float("nan")
    return float(np.percentile(np.asarray(values, float), q))
