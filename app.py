"""Chapter 8 in the browser: angular velocity and the screw axis from point data.

An interactive teaching tool for chapter 8 of Angeles, *Fundamentals of Robotic Mechanical
Systems*: pick an example or exercise, drag the velocity arrows of the points (or type exact
values), and see at once whether the data fit a rigid motion, ω and ω̇ by the trace form and
the robust form, the instantaneous screw axis, its pitch and the body's points of minimum
speed.

Usage::

    python app.py [--host 127.0.0.1] [--port 8080] [--preset example-8.2.1c] [--present]

then open the printed URL. Every browser tab is its own session (its own data and scene).

A large class: ``python app.py --workers N [--port 8081]`` starts N such processes on ports
8081 … 8080 + N and supervises them (:mod:`scenes.workers`); nginx in front spreads the tabs
over them (``python app.py --workers N --nginx-conf`` prints its configuration,
:mod:`scenes.nginx`; ``deploy/nginx.conf`` is the one for two workers).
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

from scenes.nginx import DEFAULT_FIRST_WORKER_PORT, DEFAULT_PROXY_PORT

ROOT = Path(__file__).resolve().parent
STYLE = ROOT / "static" / "style.css"
SINGLE_PORT = 8080


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="app.py",
        description="Serve the chapter-8 rigid-body kinematics tool in the browser.",
    )
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default: 127.0.0.1, this machine only; "
                             "0.0.0.0 for every IPv4 interface (a class), :: for every IPv6 one)")
    parser.add_argument("--port", type=int, default=None,
                        help=f"TCP port (default: {SINGLE_PORT}); with --workers the first "
                             f"worker's port (default: {DEFAULT_FIRST_WORKER_PORT})")
    parser.add_argument("--preset", default=None, metavar="ID",
                        help="preset a new browser tab opens on (default: the first one), "
                             "e.g. example-8.2.1c")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="start N app processes on consecutive ports from --port, "
                             "restart any that crashes, stop them all on Ctrl+C; put nginx "
                             "in front (see --nginx-conf)")
    parser.add_argument("--nginx-conf", action="store_true",
                        help="with --workers: print nginx's configuration for those workers "
                             "and exit")
    parser.add_argument("--proxy-port", type=int, default=None, metavar="PORT",
                        help=f"with --workers: the port nginx listens on, the one students "
                             f"open (default: {DEFAULT_PROXY_PORT})")
    parser.add_argument("--presets-dir", type=Path, default=None, metavar="DIR",
                        help="add a teacher's *.toml presets from DIR beside the built-in ones "
                             "(a malformed file is reported and skipped)")
    parser.add_argument("--present", action="store_true",
                        help="open every tab in presentation mode (large text and figure, "
                             "for a projector); the panel can switch it off")
    args = parser.parse_args(argv)
    if args.port is None:
        args.port = SINGLE_PORT if args.workers is None else DEFAULT_FIRST_WORKER_PORT
    args.proxy_port_given = args.proxy_port is not None
    if args.proxy_port is None:
        args.proxy_port = DEFAULT_PROXY_PORT
    return args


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


def _print_nginx_conf(args: argparse.Namespace) -> int:
    from scenes.nginx import site_config, worker_ports

    if args.workers is None:
        return _fail("--nginx-conf needs --workers N (the workers nginx spreads the tabs over)")
    try:
        print(site_config(worker_ports(args.port, args.workers), args.proxy_port,
                          host=args.host), end="", flush=True)
    except ValueError as exc:
        return _fail(str(exc))
    return 0


def _run_workers(args: argparse.Namespace, ports: list[int]) -> int:
    """``--workers N``: this process supervises N plain app processes (scenes.workers)."""
    from scenes.workers import launcher_banner, run_workers, worker_command

    if args.proxy_port in ports:
        return _fail(f"--proxy-port {args.proxy_port} is one of the workers' ports "
                     f"({ports[0]}–{ports[-1]}): choose other ports")
    command = worker_command(str(Path(__file__).resolve()), args.host, args.preset,
                             args.present, args.presets_dir)
    app = (sys.executable, str(Path(__file__).resolve()))
    return run_workers(command, ports, host=args.host,
                       banner=launcher_banner(ports, args.host, args.proxy_port, app=app))


def main(argv: list[str] | None = None) -> int:
    """Run the server until interrupted. Returns the process exit status."""
    args = parse_args(argv)
    if not args.host.strip():
        return _fail("--host is empty: give an address, e.g. 127.0.0.1 (this machine) or "
                     "0.0.0.0 (every IPv4 interface)")
    if not 0 < args.port < 65536:
        return _fail(f"--port must be between 1 and 65535, got {args.port}")
    if args.workers is not None and args.workers < 1:
        return _fail(f"--workers must be at least 1, got {args.workers}")
    if not 0 < args.proxy_port < 65536:
        return _fail(f"--proxy-port must be between 1 and 65535, got {args.proxy_port}")
    if args.proxy_port_given and args.workers is None:
        return _fail("--proxy-port is nginx's port in front of --workers N: without "
                     "--workers there is no nginx (this process serves on --port itself)")
    if args.nginx_conf:
        return _print_nginx_conf(args)

    try:
        from scenes.presets import load_presets

        presets = load_presets()
    except ValueError as exc:  # PresetError: names the file and the field
        return _fail(f"cannot load the presets: {exc}")
    preset_notes: list[str] = []
    if args.presets_dir is not None:
        from scenes.presets import load_teacher_presets

        try:
            teacher, problems = load_teacher_presets(args.presets_dir, presets)
        except ValueError as exc:
            return _fail(f"--presets-dir: {exc}")
        presets = {**presets, **teacher}
        preset_notes = [str(exc) for exc in problems]
        for note in preset_notes:  # the terminal, and (below) every tab's preset list
            print(f"app.py: preset file skipped: {note}", file=sys.stderr, flush=True)
        print(f"app.py: {len(teacher)} preset(s) added from {args.presets_dir}", flush=True)
    if not presets:
        return _fail("no presets found in scenes/presets/")
    if args.preset is not None and args.preset not in presets:
        return _fail(f"unknown preset {args.preset!r}; known: {', '.join(presets)}")

    ports = [args.port] if args.workers is None else list(
        range(args.port, args.port + args.workers))
    if ports[-1] > 65535:
        return _fail(f"--port {args.port} with --workers {args.workers} needs ports up to "
                     f"{ports[-1]}, past 65535")
    for port in ports:
        try:
            if not _port_free(args.host, port):
                return _fail(f"port {port} on {args.host} is already in use "
                             "(choose another with --port)")
        except OSError as exc:  # e.g. an unknown host name
            return _fail(f"cannot listen on {args.host}:{port}: {exc}")
    if args.workers is not None:
        return _run_workers(args, ports)

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())  # a clean stop, like Ctrl+C

    import viser

    from scenes import exact_jobs
    from scenes.session import Session, shutdown_workers
    from scenes.state import derivation_key, exact_key, state_from_preset, typeset_key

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
    # Exact forms run in worker processes, started in the background; every preset's are
    # computed ahead at low priority, so a tab opening on one gets them in its first render.
    # Then the exercises' answers typeset (sent to a tab only for the parts it earned) and
    # every preset's exact derivation ("Show the steps"): ~2 CPU s in all.
    # The preset a new tab opens on comes first: a class that connects as soon as the server
    # is up gets its exact forms in the first render, not a second copy of the panel after.
    opening = presets[args.preset or next(iter(presets))]
    ordered = [opening, *(p for p in presets.values() if p is not opening)]
    exact_jobs.prefetch(exact_key(state_from_preset(p)) for p in ordered)
    exact_jobs.prefetch(typeset_key(p) for p in ordered)
    exact_jobs.prefetch(derivation_key(state_from_preset(p)) for p in ordered)

    sessions: dict[int, Session] = {}
    departed: set[int] = set()
    """Tabs that left while their session was still being built."""
    sessions_lock = threading.Lock()

    @server.on_client_connect
    def _connect(client: Any) -> None:
        session = Session(client, presets, args.preset, css=css, present=args.present,
                          preset_notes=preset_notes)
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
    # cancelled, the exact-forms pool drops its queued jobs and ends its workers, then the
    # server closes the connections.
    with sessions_lock:
        closing = list(sessions.values())
        sessions.clear()
    for session in closing:
        session.close()
    shutdown_workers()
    exact_jobs.shutdown()
    server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
