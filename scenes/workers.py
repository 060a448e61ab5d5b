"""``python app.py --workers N``: N app processes on consecutive ports, supervised.

Each worker is a plain ``python app.py --host H --port P`` child (P = ``--port`` …
``--port + N - 1``); nginx in front spreads the students over them (:mod:`scenes.nginx`).
The launcher

- starts them all, waits until each answers HTTP, then prints where they are and how to put
  nginx in front (the workers' own banners would name their private ports: their standard
  output is discarded; their standard error — warnings, tracebacks — is passed through);
- restarts a worker that stops while the launcher runs (a crash, a kill, the OOM killer)
  after :data:`RESTART_DELAY` seconds, and says so. Its students' browsers reconnect by
  themselves; nginx sends them to a live worker, with a fresh session (a session's data live
  in its process). A worker that exits with status 2 is not restarted: that is app.py
  refusing its arguments (a busy port, an unknown preset), it would fail again, and the
  launcher stops everything and exits with 2. A worker restarted more than
  :data:`MAX_RESTARTS` times within :data:`RESTART_WINDOW` seconds is given up (the others
  keep serving); when none is left the launcher exits with 1;
- on Ctrl+C or SIGTERM stops them all (SIGTERM, which app.py takes as a clean stop; SIGKILL
  after :data:`STOP_TIMEOUT` seconds) and exits with 0. The workers run in their own process
  group, so a terminal's Ctrl+C reaches the launcher alone; on Linux a worker also gets
  SIGTERM if the launcher itself is killed (``PR_SET_PDEATHSIG``), so none is left behind.
"""

from __future__ import annotations

import os
import shlex
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from scenes.netaddr import Address, reach

RESTART_DELAY = 1.0
MAX_RESTARTS = 5
RESTART_WINDOW = 60.0
STOP_TIMEOUT = 10.0
READY_TIMEOUT = 60.0
USAGE_ERROR = 2
"""app.py's exit status for arguments it refuses (argparse's too)."""

Command = Callable[[int], list[str]]
"""The command line of the worker on a given port."""


def _die_with_parent() -> None:  # pragma: no cover - runs in the child between fork and exec
    """Linux: SIGTERM this process when the launcher dies (``prctl(PR_SET_PDEATHSIG)``)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


@dataclass
class Worker:
    """One app process of the pool."""

    index: int
    port: int
    proc: subprocess.Popen[bytes] | None = None
    restarts: deque[float] = field(default_factory=deque)
    """When it was restarted (the last :data:`RESTART_WINDOW` seconds)."""
    given_up: bool = False
    down_since: float | None = None

    @property
    def pid(self) -> int | None:
        return None if self.proc is None else int(self.proc.pid)


class Supervisor:
    """Starts, watches, restarts and stops the workers (:meth:`run` does all of it)."""

    def __init__(self, command: Command, ports: Sequence[int], *, host: str = "127.0.0.1",
                 out: TextIO | None = None, err: TextIO | None = None,
                 restart_delay: float = RESTART_DELAY) -> None:
        self.command = command
        self.host = host
        self.workers = [Worker(i + 1, port) for i, port in enumerate(ports)]
        self.out = out or sys.stdout
        self.err = err or sys.stderr
        self.restart_delay = restart_delay
        self.stopping = False

    # ---- processes -----------------------------------------------------------------------

    def _spawn(self, worker: Worker) -> None:
        env = None
        if "K8_EXACT_WORKERS" not in os.environ:
            env = {**os.environ, "K8_EXACT_WORKERS": str(exact_workers_each(len(self.workers)))}
        worker.proc = subprocess.Popen(
            self.command(worker.port), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=None, start_new_session=True, env=env,
            preexec_fn=_die_with_parent if sys.platform == "linux" else None)
        worker.down_since = None

    def say(self, text: str) -> None:
        print(f"app.py --workers: {text}", file=self.err, flush=True)

    def start(self) -> None:
        for worker in self.workers:
            self._spawn(worker)

    def answers(self, worker: Worker) -> bool:
        host = f"[{self.host}]" if ":" in self.host else self.host
        if host in ("0.0.0.0", "[::]"):
            host = "127.0.0.1" if host == "0.0.0.0" else "[::1]"
        try:
            with urllib.request.urlopen(f"http://{host}:{worker.port}/", timeout=2) as resp:
                return bool(resp.status == 200)
        except OSError:
            return False

    def wait_ready(self, stop: threading.Event, timeout: float = READY_TIMEOUT) -> int | None:
        """Wait until every worker answers; an exit status if the launcher must stop."""
        deadline = time.monotonic() + timeout
        waiting = list(self.workers)
        while waiting:
            if stop.is_set():
                return 0
            for worker in list(waiting):
                assert worker.proc is not None
                code = worker.proc.poll()
                if code is not None:
                    self.say(f"worker {worker.index} (port {worker.port}) exited with status "
                             f"{code} while starting; stopping the others")
                    return USAGE_ERROR if code == USAGE_ERROR else 1
                if self.answers(worker):
                    waiting.remove(worker)
            if time.monotonic() > deadline:
                ports = ", ".join(str(w.port) for w in waiting)
                self.say(f"no answer on port(s) {ports} within {timeout:.0f} s; stopping")
                return 1
            if waiting:
                stop.wait(0.2)
        return None

    def poll(self, now: float | None = None) -> int | None:
        """Restart the workers that stopped; an exit status if the launcher must stop."""
        now = time.monotonic() if now is None else now
        for worker in self.workers:
            if worker.given_up or worker.proc is None:
                continue
            code = worker.proc.poll()
            if code is None:
                continue
            if worker.down_since is None:
                worker.down_since = now
                if code == USAGE_ERROR:
                    self.say(f"worker {worker.index} (port {worker.port}) refused to start "
                             f"(status {code}); stopping the others")
                    return USAGE_ERROR
                how = f"signal {-code}" if code < 0 else f"status {code}"
                self.say(f"worker {worker.index} (port {worker.port}, pid {worker.pid}) "
                         f"stopped ({how}); restarting it in {self.restart_delay:g} s")
            if now - worker.down_since < self.restart_delay:
                continue
            while worker.restarts and now - worker.restarts[0] > RESTART_WINDOW:
                worker.restarts.popleft()
            if len(worker.restarts) >= MAX_RESTARTS:
                worker.given_up = True
                self.say(f"worker {worker.index} (port {worker.port}) stopped "
                         f"{MAX_RESTARTS + 1} times within {RESTART_WINDOW:.0f} s: given up; "
                         "the others keep serving")
                continue
            worker.restarts.append(now)
            self._spawn(worker)
            self.say(f"worker {worker.index} (port {worker.port}) restarted, pid {worker.pid}")
        if all(w.given_up for w in self.workers):
            self.say("no worker left; stopping")
            return 1
        return None

    def stop(self, timeout: float = STOP_TIMEOUT) -> None:
        """SIGTERM every worker (a clean stop for app.py), SIGKILL those still running after
        ``timeout`` seconds; waits for all."""
        self.stopping = True
        running = [w.proc for w in self.workers if w.proc is not None and w.proc.poll() is None]
        for proc in running:
            proc.terminate()
        deadline = time.monotonic() + timeout
        for proc in running:
            try:
                proc.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    # ---- the whole life ------------------------------------------------------------------

    def run(self, stop: threading.Event, on_ready: Callable[[], None] | None = None) -> int:
        """Start, wait until all answer, call ``on_ready``, supervise until ``stop`` is set
        (or a worker refuses its arguments), stop them all. Returns the exit status."""
        self.start()
        try:
            status = self.wait_ready(stop)
            if status is not None:
                return status
            if on_ready is not None:
                on_ready()
            while not stop.wait(0.2):
                status = self.poll()
                if status is not None:
                    return status
            return 0
        finally:
            self.stop()


def exact_workers_each(processes: int) -> int:
    """How many exact-form (sympy) worker processes each of ``processes`` app processes
    starts (``K8_EXACT_WORKERS``, unless the environment sets it): the cores the app
    processes leave, shared out, at least one each. A lone app process takes all cores but
    one (:func:`scenes.exact_jobs.default_workers`); N of them each taking that many would
    start N·(cores − 1) sympy processes, 60 MB or more each, competing for the cores that
    serve the students."""
    return max(1, (usable_cores() - processes) // max(processes, 1))


def usable_cores() -> int:
    """The cores this process may run on (its affinity, where the system has one)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def run_workers(command: Command, ports: Sequence[int], *, host: str,
                banner: Sequence[str]) -> int:
    """The launcher's main: supervise until Ctrl+C / SIGTERM. Returns the exit status."""
    stop = threading.Event()
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, lambda *_: stop.set())
    supervisor = Supervisor(command, ports, host=host)

    def ready() -> None:
        pids = ", ".join(f"{w.port}: {w.pid}" for w in supervisor.workers)
        print("\n".join([*banner, f"  worker processes (port: pid): {pids}"]), flush=True)

    status = supervisor.run(stop, on_ready=ready)
    if status == 0:
        print("app.py --workers: all workers stopped", flush=True)
    return status


def worker_command(script: str, host: str, preset: str | None,
                   present: bool = False, presets_dir: Path | str | None = None) -> Command:
    """``python <script> --host <host> --port <port> [--preset <preset>] [--present]
    [--presets-dir DIR]``."""
    def command(port: int) -> list[str]:
        argv = [sys.executable, script, "--host", host, "--port", str(port)]
        if preset is not None:
            argv += ["--preset", preset]
        if present:
            argv.append("--present")
        if presets_dir is not None:
            argv += ["--presets-dir", str(Path(presets_dir).resolve())]
        return argv

    return command



def launcher_banner(ports: Sequence[int], host: str, proxy_port: int,
                    addresses: Sequence[Address] | None = None, *,
                    app: Sequence[str] = ("python", "app.py")) -> list[str]:
    """What the launcher prints once every worker answers: where they are, the commands that
    put nginx in front (``app``: how this app.py was run, interpreter and script, so that the
    command works as printed without an activated environment), and the addresses students
    open (nginx's port on every interface)."""
    n, first, last = len(ports), ports[0], ports[-1]
    span = f"port {first}" if n == 1 else f"ports {first}–{last}"
    lines = [f"Chapter 8 tool: {n} worker process{'es' if n > 1 else ''} on {host} {span} "
             "(Ctrl+C stops them all).",
             "Put nginx in front of them (it spreads the students' tabs over the workers):",
             f"    {shlex.join(app)} --workers {n} --port {first} --nginx-conf "
             f"--proxy-port {proxy_port} | sudo tee /etc/nginx/conf.d/k8.conf",
             "    sudo nginx -t && sudo nginx -s reload",
             "and check that nginx answers for a worker (nginx -t does not see a port that "
             "another program holds):",
             f"    curl -s -o /dev/null -D - http://127.0.0.1:{proxy_port}/ | grep X-K8-Worker"]
    where = reach("0.0.0.0", proxy_port, addresses)
    if where.addresses:
        lines.append("then students open one of these in a browser:")
        lines += [f"  {where.url(a)}" + (f"  ({a.interface})" if a.interface else "")
                  for a in where.addresses]
    else:
        lines.append(f"then browsers open port {proxy_port} of this machine "
                     "(it has no network address besides loopback yet).")
    return lines
