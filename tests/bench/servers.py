"""Start the app (or the minimal reference app) as a subprocess on loopback, and read its CPU
time and memory from ``/proc`` (Linux). Used by ``bench_app.py`` and ``tests/test_loadclient.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from tests.conftest import ROOT, free_port, stop_app, wait_for_http

APP = ROOT / "app.py"
MINIMAL_APP = ROOT / "tests" / "bench" / "minimal_app.py"
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


@dataclass
class Server:
    """A running server process."""

    name: str
    proc: subprocess.Popen
    url: str
    log_dir: Path

    @property
    def pid(self) -> int:
        return int(self.proc.pid)

    def stderr(self) -> str:
        return (self.log_dir / "stderr.txt").read_text(encoding="utf-8", errors="replace")

    def cpu_seconds(self) -> float:
        return process_cpu_seconds(self.pid)

    def rss_mb(self) -> float:
        return process_rss_mb(self.pid)

    def stop(self) -> None:
        stop_app(self.proc)


def start_server(script: Path, *extra: str, name: str | None = None,
                 env: dict[str, str] | None = None) -> Server:
    """``python <script> --port <free> [extra]`` on 127.0.0.1; returns once it answers HTTP.

    Output goes to files in a temporary directory (pipes could fill up and block it).
    """
    port = free_port()
    log_dir = Path(tempfile.mkdtemp(prefix="k8-bench-"))
    with open(log_dir / "stdout.txt", "w") as out, open(log_dir / "stderr.txt", "w") as err:
        proc = subprocess.Popen(
            [sys.executable, str(script), "--port", str(port), *extra],
            cwd=ROOT, stdout=out, stderr=err, text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})},
        )
    server = Server(name or script.stem, proc, f"http://127.0.0.1:{port}/", log_dir)
    try:
        wait_for_http(server.url, proc)
    except BaseException:
        server.stop()
        raise
    return server


def process_cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` (all its threads), in seconds."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    # After the ")" of the command name: field 3 is index 0; utime and stime are 14 and 15.
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def machine_busy_seconds() -> float:
    """CPU time all processes of the machine have used (every core, not idle nor iowait)."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)
    return (sum(fields[:8]) - idle) / CLOCK_TICKS


def process_rss_mb(pid: int) -> float:
    """Resident memory of process ``pid`` in MB (VmRSS)."""
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for process {pid}")
