"""Chapter 8 in the browser: angular velocity and the screw axis from point data.

An interactive teaching tool for chapter 8 of Angeles, *Fundamentals of Robotic Mechanical
Systems*: pick an example or exercise, drag the velocity arrows of the points (or type exact
values), and see at once whether the data fit a rigid motion, ω and ω̇ by the trace form and
the robust form, the instantaneous screw axis, its pitch and the body's points of minimum
speed.

Usage::

    python app.py [--host 127.0.0.1] [--port 8080] [--preset example-8.2.1c] [--present]

then open the printed URL. Every browser tab is its own session (its own data and scene).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import logging
import os
import signal
import socket
import sys
import threading
import warnings
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent
STYLE = ROOT / "static" / "style.css"


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="app.py",
        description="Serve the chapter-8 rigid-body kinematics tool in the browser.",
    )
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default: 127.0.0.1, this machine only; "
                             "0.0.0.0 for every IPv4 interface (a class), :: for every IPv6 one)")
    parser.add_argument("--port", type=int, default=8080, help="TCP port (default: 8080)")
    parser.add_argument("--preset", default=None, metavar="ID",
                        help="preset a new browser tab opens on (default: the first one), "
                             "e.g. example-8.2.1c")
    parser.add_argument("--present", action="store_true",
                        help="open every tab in presentation mode (large text and figure, "
                             "for a projector); the panel can switch it off")
    return parser.parse_args(argv)


def _fail(message: str) -> int:
    print(f"app.py: error: {message}", file=sys.stderr, flush=True)
    return 2


def _port_free(host: str, port: int) -> bool:
    """Whether ``port`` can be bound on ``host`` (viser would silently take the next one)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError:
            return False
    return True


def main(argv: list[str] | None = None) -> int:
    """Run the server until interrupted. Returns the process exit status."""
    args = parse_args(argv)
    if not args.host.strip():
        return _fail("--host is empty: give an address, e.g. 127.0.0.1 (this machine) or "
                     "0.0.0.0 (every IPv4 interface)")
    if not 0 < args.port < 65536:
        return _fail(f"--port must be between 1 and 65535, got {args.port}")

    try:
        from scenes.presets import load_presets

        presets = load_presets()
    except ValueError as exc:  # PresetError: names the file and the field
        return _fail(f"cannot load the presets: {exc}")
    if not presets:
        return _fail("no presets found in scenes/presets/")
    if args.preset is not None and args.preset not in presets:
        return _fail(f"unknown preset {args.preset!r}; known: {', '.join(presets)}")

    try:
        if not _port_free(args.host, args.port):
            return _fail(f"port {args.port} on {args.host} is already in use "
                         "(choose another with --port)")
    except OSError as exc:  # e.g. an unknown host name
        return _fail(f"cannot listen on {args.host}:{args.port}: {exc}")

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())  # a clean stop, like Ctrl+C

    import viser

    from scenes.session import Session, shutdown_workers

    css = STYLE.read_text(encoding="utf-8") if STYLE.is_file() else ""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    # A tab closed while its last update was being built: that update goes nowhere, which is
    # what should happen to it (viser warns once per connection).
    warnings.filterwarnings("ignore", message=r"Queued a \w+ on a closed connection")
    try:
        # viser prints its own URL box even with verbose=False, and for 0.0.0.0 it says
        # "localhost": the banner below says where the server can really be opened.
        with contextlib.redirect_stdout(io.StringIO()):
            server = viser.ViserServer(host=args.host, port=args.port, verbose=False)
    except OSError as exc:
        return _fail(f"cannot listen on {args.host}:{args.port}: {exc}")
    if server.get_port() != args.port:
        server.stop()
        return _fail(f"port {args.port} on {args.host} is already in use "
                     "(choose another with --port)")
    server.gui.set_panel_label("Chapter 8 — rigid-body kinematics")

    sessions: dict[int, Session] = {}
    departed: set[int] = set()
    """Tabs that left while their session was still being built."""
    sessions_lock = threading.Lock()

    @server.on_client_connect
    def _connect(client: Any) -> None:
        session = Session(client, presets, args.preset, css=css, present=args.present)
        with sessions_lock:
            left = client.client_id in departed
            departed.discard(client.client_id)
            if not left:
                sessions[client.client_id] = session
        if left:
            session.close()

    @server.on_client_disconnect
    def _disconnect(client: Any) -> None:
        with sessions_lock:
            session = sessions.pop(client.client_id, None)
            if session is None:
                departed.add(client.client_id)
        if session is not None:
            session.close()
            if os.environ.get("K8_TIMING") and session.timing.samples:
                samples = sorted(session.timing.samples)
                print(f"timing: {len(samples)} drag updates, median "
                      f"{session.timing.median_ms():.2f} ms, max {samples[-1] * 1e3:.2f} ms "
                      "(gizmo event -> scene flushed, server side)", file=sys.stderr, flush=True)

    from scenes.netaddr import banner, reach

    print("\n".join(banner(reach(args.host, args.port))), flush=True)

    try:
        while not stop.wait(1.0):
            pass
    except KeyboardInterrupt:
        pass
    # Clean stop under load: every session drops its pending inputs, queued updates are
    # cancelled, then the server closes the connections.
    with sessions_lock:
        closing = list(sessions.values())
        sessions.clear()
    for session in closing:
        session.close()
    shutdown_workers()
    server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
