"""nginx for the tests and benchmarks: found, started on loopback from a scratch directory in
the foreground (never the system service), stopped by its PID; and, from ``/proc``, how many
connections a process holds (which worker serves how many tabs).

nginx is found by :func:`tests.nginx.find_nginx`; a missing one is an error that says what to
install: the tests fail with it, they never skip.
"""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from scenes.nginx import site_config, standalone_config
from tests.conftest import ROOT, free_port
from tests.nginx import find_nginx


def _port_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        try:
            sock.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def free_ports(n: int, tries: int = 200) -> int:
    """The first of ``n`` consecutive free ports on 127.0.0.1 (``--workers n --port first``)."""
    for _ in range(tries):
        first = free_port()
        if first + n - 1 <= 65535 and all(_port_free(first + k) for k in range(n)):
            return first
    raise RuntimeError(f"found no {n} consecutive free ports on 127.0.0.1")


def terminate(proc: subprocess.Popen[bytes], timeout: float) -> int:
    """SIGTERM ``proc`` (by its PID), SIGKILL if it is still there after ``timeout`` s;
    returns its exit status."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
    return int(proc.returncode)


@dataclass
class Nginx:
    """A running nginx (master process in the foreground) and its scratch directory."""

    proc: subprocess.Popen[bytes]
    port: int
    prefix: Path

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/"

    def error_log(self) -> str:
        path = self.prefix / "error.log"
        return path.read_text(errors="replace") if path.exists() else ""

    def stop(self) -> None:
        """SIGTERM (nginx's fast shutdown) to the master by its PID, SIGKILL if it hangs."""
        terminate(self.proc, 10.0)


def start_nginx(worker_ports: list[int], *, port: int | None = None,
                timeout: float = 20.0) -> Nginx:
    """nginx on 127.0.0.1:``port`` (a free one if None) in front of the workers, with the
    configuration ``python app.py --nginx-conf`` prints, wrapped to run from a scratch dir."""
    binary = find_nginx()
    port = free_port() if port is None else port
    prefix = Path(tempfile.mkdtemp(prefix="k8-nginx-"))
    os.chmod(prefix, 0o755)  # nginx's workers may run as another user when we are root
    site = site_config(worker_ports, port, listen_host="127.0.0.1")
    conf = prefix / "nginx.conf"
    conf.write_text(standalone_config(site, str(prefix)))
    check = subprocess.run([binary, "-t", "-q", "-c", str(conf), "-p", str(prefix)],
                           capture_output=True, text=True, timeout=30)
    if check.returncode != 0:
        raise RuntimeError(f"nginx refuses the configuration {conf}:\n{check.stderr}")
    with open(prefix / "stderr.txt", "wb") as err:
        proc = subprocess.Popen([binary, "-c", str(conf), "-p", str(prefix),
                                 "-g", "daemon off;"], stdin=subprocess.DEVNULL,
                                stdout=err, stderr=err)
    nginx = Nginx(proc, port, prefix)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"nginx exited with {proc.returncode}:\n"
                               f"{(prefix / 'stderr.txt').read_text()}\n{nginx.error_log()}")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                return nginx
        except OSError:
            time.sleep(0.1)
    nginx.stop()
    raise RuntimeError(f"nginx did not listen on 127.0.0.1:{port} within {timeout} s")


# ----------------------------------------------------------------------------- /proc


def _socket_inodes(pid: int) -> set[int]:
    inodes = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    for fd in fd_dir.iterdir():
        try:
            target = os.readlink(fd)
        except OSError:  # closed meanwhile
            continue
        if target.startswith("socket:["):
            inodes.add(int(target[8:-1]))
    return inodes


TCP_ESTABLISHED = "01"


def established_connections(pid: int, port: int) -> int:
    """How many established TCP connections process ``pid`` holds on its local ``port``
    (IPv4 and IPv6; from ``/proc/<pid>/fd`` and ``/proc/net/tcp*``)."""
    inodes = _socket_inodes(pid)
    count = 0
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            local, state, inode = fields[1], fields[3], int(fields[9])
            if state == TCP_ESTABLISHED and inode in inodes \
                    and int(local.rsplit(":", 1)[1], 16) == port:
                count += 1
    return count


def alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


# ----------------------------------------------------------------------------- the launcher

_PIDS = re.compile(r"worker processes \(port: pid\): (.*)")
_RESTARTED = re.compile(r"worker \d+ \(port (\d+)\) restarted, pid (\d+)")


@dataclass
class Launcher:
    """``python app.py --workers N --port first`` running as a subprocess."""

    proc: subprocess.Popen[bytes]
    ports: list[int]
    log_dir: Path

    def stdout(self) -> str:
        return (self.log_dir / "stdout.txt").read_text(errors="replace")

    def stderr(self) -> str:
        return (self.log_dir / "stderr.txt").read_text(errors="replace")

    def worker_pids(self) -> dict[int, int]:
        """port → pid of its current worker (the banner's, then each restart's)."""
        found = _PIDS.search(self.stdout())
        if found is None:
            raise RuntimeError(f"the launcher printed no worker pids:\n{self.stdout()}")
        pids = {int(port): int(pid) for port, pid in
                (item.split(":") for item in found.group(1).split(", "))}
        for port, pid in _RESTARTED.findall(self.stderr()):
            pids[int(port)] = int(pid)
        return pids

    def stop(self, timeout: float = 30.0) -> int:
        """SIGTERM the launcher (by its PID) and wait; returns its exit status."""
        return terminate(self.proc, timeout)


def start_launcher(workers: int, *extra: str, timeout: float = 120.0,
                   env: dict[str, str] | None = None) -> Launcher:
    """The launcher on ``workers`` consecutive free ports; returns once it printed that every
    worker answers (its banner)."""
    first = free_ports(workers)
    ports = list(range(first, first + workers))
    log_dir = Path(tempfile.mkdtemp(prefix="k8-launcher-"))
    with open(log_dir / "stdout.txt", "wb") as out, open(log_dir / "stderr.txt", "wb") as err:
        proc = subprocess.Popen(
            [sys.executable, str(ROOT / "app.py"), "--workers", str(workers), "--port",
             str(first), "--proxy-port", str(free_port()), *extra],
            cwd=ROOT, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
            env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})})
    launcher = Launcher(proc, ports, log_dir)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"the launcher exited with {proc.returncode}:\n"
                               f"{launcher.stdout()}\n{launcher.stderr()}")
        if _PIDS.search(launcher.stdout()):
            return launcher
        time.sleep(0.2)
    launcher.stop()
    raise RuntimeError(f"the launcher's workers did not all answer within {timeout} s:\n"
                       f"{launcher.stdout()}\n{launcher.stderr()}")
