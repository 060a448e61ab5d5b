"""A large class: ``python app.py --workers N`` behind Debian's nginx, for real, on loopback.

nginx runs as our own foreground process (``nginx -c <scratch conf> -p <scratch dir>``, the
configuration that ``python app.py --nginx-conf`` prints), never the system service, and is
stopped by its PID. A missing nginx fails these tests with what to install
(``apt-get install -y nginx``); they never skip.

- the shipped ``deploy/nginx.conf`` is what the generator prints; nginx accepts it;
- 20 students through nginx in front of two workers: both workers serve tabs (counted from
  nginx's ``X-K8-Worker`` answer *and* from each process's own established connections),
  every tab answers a drag; one worker killed: the other's students go on working, the killed
  ones reconnect through nginx to a live worker and work again; the launcher restarts the
  killed worker, which then gets new tabs; SIGTERM stops it all;
- the launcher's supervision (fake workers: ``python -m http.server``): restart after a
  crash, given up after too many, status 2 stops everything, SIGKILL for a worker that
  ignores SIGTERM; Ctrl+C stops all; a killed launcher leaves no worker behind;
- ``app.py``'s refusals: ``--workers 0``, ``--nginx-conf`` without ``--workers``, nginx's port
  among the workers', a busy worker port.
"""

from __future__ import annotations

import asyncio
import io
import ipaddress
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest

from scenes import workers
from scenes.netaddr import Address
from scenes.nginx import (
    DEFAULT_FIRST_WORKER_PORT,
    DEFAULT_PROXY_PORT,
    WORKER_HEADER,
    site_config,
    standalone_config,
    worker_ports,
)
from scenes.workers import Supervisor, launcher_banner
from tests.conftest import ROOT
from tests.nginx import INSTALL_HINT, NginxNotFound, find_nginx
from tests.proxy import (
    Launcher,
    alive,
    established_connections,
    free_ports,
    start_launcher,
    start_nginx,
)
from tests.soakclient import Findings, Student

STUDENTS = 20
SHIPPED = ROOT / "deploy" / "nginx.conf"


@pytest.fixture(scope="module")
def nginx_binary() -> str:
    try:
        return find_nginx()
    except NginxNotFound as exc:
        pytest.fail(str(exc), pytrace=False)


def served_by(student: Student) -> int:
    """The worker port nginx sent this tab to (its ``X-K8-Worker`` answer)."""
    assert student.client is not None
    headers = {k.lower(): v for k, v in student.client.handshake_headers.items()}
    where = headers.get(WORKER_HEADER.lower())
    assert where, f"no {WORKER_HEADER} header in the handshake answer: {headers}"
    return int(where.rsplit(":", 1)[1])


def run_app(*args: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(ROOT / "app.py"), *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def wait_until(predicate: Callable[[], bool], timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"{what} did not happen within {timeout} s")
        time.sleep(0.1)


# ----------------------------------------------------------------------------- configuration


def test_missing_nginx_fails_naming_the_package(tmp_path: Path) -> None:
    with pytest.raises(NginxNotFound) as info:
        find_nginx(env={"PATH": str(tmp_path)}, fallback=tmp_path / "nginx")
    assert "apt-get install -y nginx" in str(info.value)
    assert "apt-get install -y nginx" in INSTALL_HINT
    with pytest.raises(NginxNotFound, match="K8_NGINX=/nowhere/nginx is not an executable"):
        find_nginx(env={"K8_NGINX": "/nowhere/nginx"})


def test_shipped_config_is_what_the_generator_prints() -> None:
    printed = run_app("--workers", "2", "--nginx-conf")
    assert printed.returncode == 0, printed.stderr
    assert SHIPPED.read_text() == printed.stdout
    assert printed.stdout == site_config(
        [DEFAULT_FIRST_WORKER_PORT, DEFAULT_FIRST_WORKER_PORT + 1], DEFAULT_PROXY_PORT)


def _directives(conf: str) -> list[str]:
    """The configuration's directives, comments dropped, one per item."""
    text = "\n".join(line.split("#", 1)[0] for line in conf.splitlines())
    return [" ".join(d.split()) for d in text.replace("{", ";").replace("}", ";").split(";")
            if d.strip()]


def test_config_spreads_connections_and_proxies_websockets() -> None:
    conf = site_config([9001, 9002, 9003], 9000)
    directives = _directives(conf)
    assert "least_conn" in directives
    assert not any(d.startswith(("ip_hash", "hash", "sticky")) for d in directives)
    assert [d for d in directives if d.startswith("server ")] == [
        f"server 127.0.0.1:{p} max_fails=1 fail_timeout=5s" for p in (9001, 9002, 9003)]
    for wanted in ("listen 9000", "proxy_pass http://k8_workers", "proxy_http_version 1.1",
                   "proxy_set_header Upgrade $http_upgrade",
                   "proxy_set_header Connection $k8_connection_upgrade",
                   "proxy_read_timeout 1h", "proxy_send_timeout 1h", "proxy_buffering off",
                   "add_header X-K8-Worker $upstream_addr always"):
        assert wanted in directives, wanted
    assert "listen 127.0.0.1:9000" in _directives(site_config([9001], 9000,
                                                              listen_host="127.0.0.1"))
    assert "server [::1]:9001 max_fails=1 fail_timeout=5s" in _directives(
        site_config([9001], 9000, host="::"))


def test_config_refuses_overlapping_or_impossible_ports() -> None:
    with pytest.raises(ValueError, match="nginx's port 8082 is also a worker's port"):
        site_config([8081, 8082], 8082)
    with pytest.raises(ValueError, match="ports 65535–65536 are not all between 1 and 65535"):
        worker_ports(65535, 2)
    with pytest.raises(ValueError, match="at least 1, got 0"):
        worker_ports(8081, 0)
    assert worker_ports(8081, 3) == [8081, 8082, 8083]


def test_nginx_accepts_the_shipped_config(nginx_binary: str, tmp_path: Path) -> None:
    conf = tmp_path / "nginx.conf"
    conf.write_text(standalone_config(SHIPPED.read_text(), str(tmp_path)))
    check = subprocess.run([nginx_binary, "-t", "-c", str(conf), "-p", str(tmp_path)],
                           capture_output=True, text=True, timeout=30)
    assert check.returncode == 0, check.stderr
    assert "syntax is ok" in check.stderr


# ----------------------------------------------------------------------------- app.py flags


def test_app_refuses_bad_worker_arguments() -> None:
    cases = {
        ("--workers", "0"): "--workers must be at least 1, got 0",
        ("--nginx-conf",): "--nginx-conf needs --workers N",
        ("--workers", "2", "--port", "9001", "--proxy-port", "9002"):
            "--proxy-port 9002 is one of the workers' ports (9001–9002)",
        ("--workers", "2", "--port", "65535"): "needs ports up to 65536, past 65535",
        ("--workers", "2", "--port", "9001", "--nginx-conf", "--proxy-port", "9002"):
            "nginx's port 9002 is also a worker's port",
        # nginx -t catches a port past 65535 in the printed configuration; the launcher's
        # banner would tell the students to open it.
        ("--workers", "2", "--nginx-conf", "--proxy-port", "70000"):
            "--proxy-port must be between 1 and 65535, got 70000",
        ("--workers", "1", "--proxy-port", "0"):
            "--proxy-port must be between 1 and 65535, got 0",
        ("--port", "9001", "--proxy-port", "9000"):
            "--proxy-port is nginx's port in front of --workers N: without --workers",
    }
    for args, message in cases.items():
        done = run_app(*args)
        assert done.returncode == 2, (args, done.stdout, done.stderr)
        assert message in done.stderr, (args, done.stderr)
        assert "Traceback" not in done.stderr


def test_app_refuses_a_busy_worker_port_before_starting_any() -> None:
    first = free_ports(2)
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as busy:
        busy.bind(("127.0.0.1", first + 1))
        busy.listen()
        done = run_app("--workers", "2", "--port", str(first), "--proxy-port",
                       str(first + 5))
    assert done.returncode == 2, done.stderr
    assert f"port {first + 1} on 127.0.0.1 is already in use" in done.stderr
    assert "Chapter 8 tool" not in done.stdout


def test_launcher_banner_says_how_to_put_nginx_in_front() -> None:
    lines = launcher_banner([8081, 8082, 8083], "127.0.0.1", 8080,
                            [Address(ipaddress.ip_address("192.168.1.20"), "wlan0")])
    text = "\n".join(lines)
    assert "3 worker processes on 127.0.0.1 ports 8081–8083" in lines[0]
    assert ("python app.py --workers 3 --port 8081 --nginx-conf --proxy-port 8080 | "
            "sudo tee /etc/nginx/conf.d/k8.conf") in text
    assert "sudo nginx -t && sudo nginx -s reload" in text
    assert "curl -s -o /dev/null -D - http://127.0.0.1:8080/ | grep X-K8-Worker" in text
    # As app.py was run: the interpreter of its environment, the script's path.
    venv = launcher_banner([8081, 8082], "127.0.0.1", 8090, [],
                           app=("/home/t/k8 lab/.venv/bin/python", "/home/t/k8 lab/app.py"))
    assert ("    '/home/t/k8 lab/.venv/bin/python' '/home/t/k8 lab/app.py' --workers 2 "
            "--port 8081 --nginx-conf --proxy-port 8090 | sudo tee") in "\n".join(venv)
    assert "http://192.168.1.20:8080  (wlan0)" in text
    assert "port 8080 of this machine" in "\n".join(
        launcher_banner([8081], "127.0.0.1", 8080, []))


# ----------------------------------------------------------------------------- for real


async def _connect_all(url: str, n: int) -> list[Student]:
    findings = Findings()
    students = [Student(cid, url, findings, seed=5) for cid in range(n)]
    for s in students:  # one at a time: least_conn then sees every earlier tab
        await s.connect()
    return students


async def _answers(students: list[Student]) -> None:
    """Every tab answers a drag (the arrow at the pose and the results changed)."""
    await asyncio.gather(*(s.drag(0, 3, answer_within=30.0) for s in students))


def _method_refused(url: str, method: str) -> int:
    try:
        with urllib.request.urlopen(urllib.request.Request(url, method=method), timeout=10):
            return 200
    except urllib.error.HTTPError as exc:
        return int(exc.code)


def test_two_workers_behind_nginx_share_the_class_and_survive_a_killed_worker(
        nginx_binary: str) -> None:
    launcher = start_launcher(2)
    nginx = None
    try:
        nginx = start_nginx(launcher.ports)
        pids = launcher.worker_pids()
        assert sorted(pids) == launcher.ports and all(alive(p) for p in pids.values())
        # Only GET passes: viser would drop a HEAD, and nginx would then skip that worker.
        assert _method_refused(nginx.url, "HEAD") == 405
        assert _method_refused(nginx.url, "POST") == 405
        asyncio.run(_scenario(launcher, nginx.url, pids))
    finally:
        if nginx is not None:
            nginx.stop()
        status = launcher.stop()
    assert status == 0, launcher.stderr()
    assert "all workers stopped" in launcher.stdout()
    for pid in [*pids.values(), *launcher.worker_pids().values()]:
        assert not alive(pid), f"worker {pid} still running after the launcher stopped"
    err = launcher.stderr()
    assert "Traceback" not in err and "ERROR" not in err, err


async def _scenario(launcher: Launcher, url: str, pids: dict[int, int]) -> None:
    students = await _connect_all(url, STUDENTS)
    try:
        where = {id(s): served_by(s) for s in students}
        per_worker = Counter(where.values())
        assert set(per_worker) == set(launcher.ports), per_worker
        # least_conn with tabs opened one after the other: an even split.
        assert max(per_worker.values()) - min(per_worker.values()) <= 2, per_worker
        # Each process holds as many websockets as nginx says it sent it.
        for port, pid in pids.items():
            wait_until(lambda p=port, q=pid: established_connections(q, p) == per_worker[p],
                       10.0, f"worker {port} to hold {per_worker[port]} connections")
        await _answers(students)

        victim = launcher.ports[0]
        os.kill(pids[victim], signal.SIGKILL)
        killed = [s for s in students if where[id(s)] == victim]
        others = [s for s in students if where[id(s)] != victim]
        for s in killed:
            assert s.client is not None
            await s.client.wait_for(lambda c=s.client: not c.is_open, 15.0,
                                    "the killed worker's tab to lose its connection")
        assert all(s.client is not None and s.client.is_open for s in others)
        await _answers(others)  # the other worker's students go on working

        back: Counter[int] = Counter()
        for s in killed:  # the browser reconnects: a new websocket through nginx
            await s.connect()
            port = served_by(s)
            back[port] += 1
            current = launcher.worker_pids()
            assert port in current and alive(current[port]), (port, current)
            assert current[port] != pids[victim], "served by the killed process"
        await _answers(killed)
        print(f"\n{STUDENTS} tabs through nginx: per worker port {dict(per_worker)}; worker "
              f"{victim} killed: {len(killed)} tabs reconnected to {dict(back)}")

        # The launcher restarted the killed worker; nginx sends it new tabs again (least_conn:
        # it has the fewest) once its fail_timeout has passed.
        wait_until(lambda: launcher.worker_pids()[victim] != pids[victim], 20.0,
                   "the launcher to restart the killed worker")
        restarted = launcher.worker_pids()[victim]
        assert alive(restarted)
        assert f"worker 1 (port {victim}, pid {pids[victim]}) stopped (signal 9)" in \
            launcher.stderr()
        late: list[Student] = []
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            s = Student(100 + len(late), url, students[0].findings, seed=6)
            await s.connect()
            late.append(s)
            if served_by(s) == victim:
                break
            await asyncio.sleep(1.0)
        assert served_by(late[-1]) == victim, [served_by(s) for s in late]
        await _answers(late[-1:])
        students += late
    finally:
        await asyncio.gather(*(s.close() for s in students))
    f = students[0].findings
    assert f.leaks == [] and f.unescaped == [] and f.broken == [], f.summary()


def test_ctrl_c_stops_the_launcher_and_its_workers() -> None:
    launcher = start_launcher(1)
    pid = launcher.worker_pids()[launcher.ports[0]]
    launcher.proc.send_signal(signal.SIGINT)
    assert launcher.proc.wait(timeout=30) == 0, launcher.stderr()
    assert not alive(pid)
    assert "all workers stopped" in launcher.stdout()


def test_a_killed_launcher_leaves_no_worker_behind() -> None:
    launcher = start_launcher(1)
    pid = launcher.worker_pids()[launcher.ports[0]]
    launcher.proc.kill()
    launcher.proc.wait(timeout=10)
    wait_until(lambda: not alive(pid), 20.0, f"worker {pid} to stop after its launcher died")


# ----------------------------------------------------------------------------- supervision


def _http_worker(directory: Path) -> workers.Command:
    return lambda port: [sys.executable, "-m", "http.server", str(port), "--bind",
                         "127.0.0.1", "--directory", str(directory)]


def _exits_with(status: int) -> workers.Command:
    return lambda port: [sys.executable, "-c", f"raise SystemExit({status})"]


def test_the_workers_share_the_exact_form_processes_out(monkeypatch: pytest.MonkeyPatch,
                                                        tmp_path: Path) -> None:
    """N app processes on a machine do not each start cores − 1 sympy processes: each gets
    the cores the app processes leave, shared out, at least one; a K8_EXACT_WORKERS the
    teacher set is passed on as it is."""
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(8)), raising=False)
    assert [workers.exact_workers_each(n) for n in (1, 2, 3, 4, 7, 8, 12)] == [
        7, 3, 1, 1, 1, 1, 1]
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    assert [workers.exact_workers_each(n) for n in (1, 2)] == [1, 1]

    def seen(port: int) -> list[str]:  # writes what it was given, then serves
        return [sys.executable, "-c",
                "import os, sys, http.server, functools; "
                "open(sys.argv[1], 'w').write(os.environ.get('K8_EXACT_WORKERS', '-')); "
                "http.server.ThreadingHTTPServer(('127.0.0.1', int(sys.argv[2])), "
                "functools.partial(http.server.SimpleHTTPRequestHandler, "
                "directory=sys.argv[3])).serve_forever()",
                str(tmp_path / f"env{port}"), str(port), str(tmp_path)]

    for preset_env, expected in ((None, "1"), ("5", "5")):
        if preset_env is None:
            monkeypatch.delenv("K8_EXACT_WORKERS", raising=False)
        else:
            monkeypatch.setenv("K8_EXACT_WORKERS", preset_env)
        first = free_ports(2)
        sup = Supervisor(seen, [first, first + 1], err=io.StringIO())
        stop = threading.Event()
        sup.start()
        try:
            assert sup.wait_ready(stop) is None
            for port in (first, first + 1):
                assert (tmp_path / f"env{port}").read_text() == expected, preset_env
        finally:
            sup.stop()


def test_supervisor_restarts_a_killed_worker(tmp_path: Path) -> None:
    err = io.StringIO()
    first = free_ports(2)
    sup = Supervisor(_http_worker(tmp_path), [first, first + 1], err=err, restart_delay=0.2)
    stop = threading.Event()
    sup.start()
    try:
        assert sup.wait_ready(stop) is None
        old = sup.workers[1].pid
        assert old is not None
        os.kill(old, signal.SIGKILL)
        wait_until(lambda: sup.poll() is None and sup.workers[1].pid != old, 10.0,
                   "the restart")
        assert sup.wait_ready(stop) is None  # the new one answers
        assert not sup.workers[0].restarts
        assert len(sup.workers[1].restarts) == 1
    finally:
        sup.stop()
    assert not alive(old) and all(w.proc is not None and w.proc.poll() is not None
                                  for w in sup.workers)
    text = err.getvalue()
    assert f"worker 2 (port {first + 1}, pid {old}) stopped (signal 9)" in text
    assert f"worker 2 (port {first + 1}) restarted, pid {sup.workers[1].pid}" in text


def test_supervisor_gives_up_on_a_worker_that_keeps_dying() -> None:
    err = io.StringIO()
    sup = Supervisor(_exits_with(1), [free_ports(1)], err=err, restart_delay=0.5)
    sup.start()
    now, status = 1000.0, None
    for _ in range(3 * workers.MAX_RESTARTS):
        proc = sup.workers[0].proc
        assert proc is not None
        proc.wait(timeout=30)
        status = sup.poll(now)
        if status is not None:
            break
        now += 1.0
    assert status == 1
    assert sup.workers[0].given_up and len(sup.workers[0].restarts) == workers.MAX_RESTARTS
    text = err.getvalue()
    assert f"stopped {workers.MAX_RESTARTS + 1} times within 60 s: given up" in text
    assert "no worker left; stopping" in text


def test_supervisor_stops_everything_when_a_worker_refuses_its_arguments(
        tmp_path: Path) -> None:
    err = io.StringIO()
    first = free_ports(2)
    healthy = _http_worker(tmp_path)
    sup = Supervisor(lambda port: healthy(port) if port == first else _exits_with(2)(port),
                     [first, first + 1], err=err)
    status = sup.run(threading.Event())
    assert status == workers.USAGE_ERROR
    assert f"worker 2 (port {first + 1}) exited with status 2 while starting" in err.getvalue()
    assert all(w.proc is not None and w.proc.poll() is not None for w in sup.workers)
    # After the start, too: a worker restarted into a refusal stops the launcher with 2.
    sup = Supervisor(healthy, [first], err=io.StringIO(), restart_delay=0.1)
    sup.start()
    try:
        assert sup.wait_ready(threading.Event()) is None
        sup.command = _exits_with(2)
        proc = sup.workers[0].proc
        assert proc is not None
        proc.kill()
        proc.wait(timeout=10)
        status = None
        deadline = time.monotonic() + 10.0
        while status is None and time.monotonic() < deadline:
            status = sup.poll()
            time.sleep(0.05)
        assert status == workers.USAGE_ERROR
    finally:
        sup.stop()


def test_supervisor_kills_a_worker_that_ignores_sigterm(tmp_path: Path) -> None:
    ready = tmp_path / "ignoring"
    stubborn = [sys.executable, "-c", "import pathlib, signal, sys, time; "
                "signal.signal(signal.SIGTERM, signal.SIG_IGN); "
                f"pathlib.Path({str(ready)!r}).touch(); time.sleep(120)"]
    sup = Supervisor(lambda port: stubborn, [free_ports(1)], err=io.StringIO())
    sup.start()
    wait_until(ready.exists, 30.0, "the stubborn worker to ignore SIGTERM")
    t0 = time.monotonic()
    sup.stop(timeout=1.0)
    proc = sup.workers[0].proc
    assert proc is not None and proc.returncode == -signal.SIGKILL
    assert time.monotonic() - t0 < 10


def test_each_worker_gets_the_launchers_preset_and_presentation_flag() -> None:
    from scenes.workers import worker_command

    command = worker_command("app.py", "127.0.0.1", "exercise-8.1", present=True)
    assert command(8082)[1:] == ["app.py", "--host", "127.0.0.1", "--port", "8082",
                                 "--preset", "exercise-8.1", "--present"]
    assert "--present" not in worker_command("app.py", "127.0.0.1", None)(8081)
    teacher = worker_command("app.py", "127.0.0.1", None, presets_dir="lesson")(8083)
    assert teacher[-2:] == ["--presets-dir", str(Path("lesson").resolve())]
