"""Stopping ``python app.py`` after a typing load: a clean exit, quiet, the exact-forms workers
gone (issue 7). Clients speak viser's protocol (tests/loadclient.py); nothing is timed."""

from __future__ import annotations

import asyncio
import signal
import time
from pathlib import Path

from tests.bench.servers import APP, start_server
from tests.loadclient import connect_ready, exact_expression


def children(pid: int) -> set[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    out = set()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        if ppid == pid:
            out.add(int(entry.name))
    return out


def command(pid: int) -> str:
    """What ``pid`` runs, or "" when it has exited (a zombie counts as exited)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        if stat.rsplit(")", 1)[1].split()[0] == "Z":
            return ""
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def left_over(pids: set[int], timeout: float = 10.0) -> dict[int, str]:
    """Those of ``pids`` still running after ``timeout`` seconds (the forkserver and the
    resource tracker leave when they read the end of their pipe from the app)."""
    deadline = time.monotonic() + timeout
    while True:
        running = {p: c for p in pids if (c := command(p))}
        if not running or time.monotonic() > deadline:
            return running
        time.sleep(0.1)


def test_stopping_the_app_under_a_typing_load_is_clean() -> None:
    """Three tabs type twelve exact velocities each, as fast as they can (exact jobs queue up
    in the pool, updates in the sessions' pool); SIGTERM while they are still queued: exit
    status 0, no traceback (no "cannot schedule new futures after shutdown"), no worker
    left."""
    server = start_server(APP, name="app")
    try:
        async def load() -> None:
            tabs = [(await connect_ready(server.url))[0] for _ in range(3)]
            for k in range(12):
                for t, tab in enumerate(tabs):
                    await tab.set_text("ṗ1", exact_expression(12 * t + k)[0])
            await asyncio.sleep(0.3)
            for tab in tabs:  # still connected when the server stops
                tab.stop_decoding()

        asyncio.run(load())
        descendants = children(server.pid)
        descendants |= {c for p in descendants for c in children(p)}
        assert descendants, "the app started no exact-forms worker"
        server.proc.send_signal(signal.SIGTERM)
        assert server.proc.wait(timeout=30) == 0
    finally:
        server.stop()
    err = server.stderr()
    assert "Traceback" not in err and "cannot schedule" not in err, err
    assert left_over(descendants) == {}, "processes of the app outlived it"
