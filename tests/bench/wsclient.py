"""A viser 1.1.1 client without a browser: the websocket protocol only (for benchmarks).

Browser → server: one msgpack map per frame with a ``"type"`` key (the message class name).
Server → browser: ``[8 B msgpack size][8 B zstd size][zstd msgpack {"messages": [...]}]``
followed by raw binary buffers, which this client ignores. The subprotocol must be
``viser-v<version>``. A session starts after the browser's first camera message.

:class:`PanelClient` keeps what a benchmark needs of the panel: every GUI component's props
by uuid (labels, HTML content), applying ``GuiUpdateMessage`` updates, and a record of when
each HTML block changed, so a latency is "message sent → the block shows what it should".
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable
from typing import Any

import msgspec
import viser
import websockets
import zstandard

__all__ = ["PanelClient"]

_CAMERA = {
    "type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0), "position": (3.0, 3.0, 3.0),
    "fov": 1.0, "near": 0.01, "far": 100.0, "image_height": 720, "image_width": 1280,
    "look_at": (0.0, 0.0, 0.0), "up_direction": (0.0, 0.0, 1.0),
}


class PanelClient:
    """One tab's websocket: the GUI components it was sent, kept up to date."""

    def __init__(self, url: str) -> None:
        self.url = url.replace("http://", "ws://")
        self.components: dict[str, dict[str, Any]] = {}
        """uuid → {"type": ..., "props": {...}, "value": ...} as last sent."""
        self.changed = asyncio.Event()
        self.bytes_received = 0
        self._ws: Any = None
        self._reader: asyncio.Task[None] | None = None
        self._zstd = zstandard.ZstdDecompressor()

    async def connect(self) -> None:
        self._ws = await websockets.connect(
            self.url, subprotocols=[f"viser-v{viser.__version__}"],  # type: ignore[list-item]
            max_size=None, open_timeout=60)
        await self.send(_CAMERA)
        self._reader = asyncio.create_task(self._read())

    async def close(self) -> None:
        if self._reader is not None:
            self._reader.cancel()
        if self._ws is not None:
            await self._ws.close()

    async def send(self, message: dict[str, Any]) -> None:
        await self._ws.send(msgspec.msgpack.encode(message))

    async def set_text(self, uuid: str, text: str) -> None:
        """What the browser sends when the student edits a text field."""
        await self.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": text}})

    def find(self, kind: str, predicate: Callable[[dict[str, Any]], bool]) -> str | None:
        """The uuid of a component of message type ``kind`` whose record matches."""
        for uuid, record in self.components.items():
            if record.get("type") == kind and predicate(record):
                return uuid
        return None

    async def wait_for(self, condition: Callable[[], Any], timeout: float) -> Any:
        """Wait until ``condition()`` is truthy (checked after every batch received);
        returns its value, or None on timeout."""
        deadline = time.monotonic() + timeout
        while True:
            value = condition()
            if value:
                return value
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            self.changed.clear()
            try:
                await asyncio.wait_for(self.changed.wait(), remaining)
            except TimeoutError:
                return None

    async def _read(self) -> None:
        try:
            async for frame in self._ws:
                self.bytes_received += len(frame)
                size = int.from_bytes(frame[0:8], "little")
                compressed = int.from_bytes(frame[8:16], "little")
                inner = self._zstd.decompress(frame[16:16 + compressed], max_output_size=size)
                for message in msgspec.msgpack.decode(inner)["messages"]:
                    self._apply(message)
                self.changed.set()
        except (websockets.ConnectionClosed, asyncio.CancelledError):
            return

    def _apply(self, message: dict[str, Any]) -> None:
        kind = message.get("type", "")
        uuid = message.get("uuid")
        if not isinstance(uuid, str):
            return
        if kind == "GuiUpdateMessage":
            record = self.components.get(uuid)
            if record is not None:
                for name, value in message.get("updates", {}).items():
                    if name == "value":
                        record["value"] = value
                    else:
                        record.setdefault("props", {})[name] = value
                record["changed_at"] = time.perf_counter()
        elif kind == "GuiRemoveMessage":
            self.components.pop(uuid, None)
        elif kind.startswith("Gui") and "props" in message:
            self.components[uuid] = {"type": kind, "props": dict(message["props"]),
                                     "value": message.get("value"),
                                     "changed_at": time.perf_counter()}
