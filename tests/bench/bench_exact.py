"""Benchmark: a typed exact expression → its exact form on screen (run by hand; not collected).

    python tests/bench/bench_exact.py [--baseline DIR] [--edits 20] [--others 5] [--same]
                                      [--skip-cache]

Starts ``app.py`` on loopback (this tree, and first the tree ``--baseline`` if given: e.g.
``git archive 2d98045 | tar -x -C /tmp/k8-before``), connects websocket clients that speak
viser's protocol (tests/loadclient.py) and, for one measured client, types an exact
velocity such as ``-1, sqrt(5)/3, 2`` into ṗ2 every 2 s, timing from the message sent to

* **decimals** — the first update of the results panel;
* **exact ω** — the ω row's aria-label is the exact ω of the new data (computed beforehand in
  this process with the worker's own function);
* **complete** — exact ω shown and no "computing the exact forms…" note;

alone, alone again with the same expressions (the cache's case: every exact form was computed
before), then while ``--others`` other clients each type one exact expression every 2 s. Each
client types its own expressions (``--same``: all type the same ones). Before that, in this
process, the pool's cache: every preset's exact forms requested from a fresh pool (computed)
and again (cached).
Prints p50 / p95 / max, the serving process's CPU per exact edit (user + system, from
/proc), the workers' CPU per edit, the app's start (launch → HTTP 200 → first tab showing
its exact forms), the core count and the load average beside every figure.
"""

from __future__ import annotations

import argparse
import asyncio
import html
import os
import random
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(HERE))

from tests.loadclient import ViserClient, connect_ready  # noqa: E402

FIELD = "ṗ2"
PRESET = "example-8.2.1a"
CADENCE = 2.0
TICK = os.sysconf("SC_CLK_TCK")


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load {one:.2f} {five:.2f} {fifteen:.2f}, {os.cpu_count()} cores"


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def descendants(pid: int) -> list[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry.name))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def tree_cpu(pid: int) -> float:
    """CPU seconds of ``pid``'s descendants, living and reaped (a replaced worker's time is
    in its parent's, the forkserver's, cutime/cstime)."""
    total = 0.0
    for p in descendants(pid):
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += sum(int(f) for f in fields[11:15]) / TICK
    return total


def rss_mb(pid: int) -> float:
    return int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * os.sysconf(
        "SC_PAGE_SIZE") / 1e6


def expressions(seed: int, count: int) -> list[str]:
    rng = random.Random(seed)
    return [f"{rng.randint(-3, 3)}, sqrt({rng.choice([2, 3, 5, 6, 7])})/{rng.randint(2, 9)}, "
            f"{rng.randint(-3, 3)}" for _ in range(count)]


def expected_omega(texts: list[str]) -> dict[str, str]:
    """The exact ω text each typed velocity gives (the worker's function, in this process)."""
    from scenes.exact_worker import STEP_BUDGET, compute_forms
    from scenes.presets import load_presets
    from scenes.state import exact_key, read_entry, state_from_preset

    base = state_from_preset(load_presets()[PRESET])
    out = {}
    for text in texts:
        key = exact_key(base.with_entry(("velocities", 1), read_entry(text, "v")))
        assert key is not None
        forms = compute_forms(key, STEP_BUDGET)
        out[text] = forms.omega.text if forms.omega is not None else ""
    return out


def omega_label(content: str) -> str | None:
    at = content.find("ω, robust form")
    if at < 0:
        return None
    start = content.find('aria-label="', at)
    if start < 0:
        return None
    start += len('aria-label="')
    return html.unescape(content[start:content.index('"', start)])


class App:
    def __init__(self, root: Path, env: dict[str, str]) -> None:
        self.root = root
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.log = tempfile.NamedTemporaryFile("w+", prefix="k8-bench-", suffix=".log")
        t0 = time.perf_counter()
        self.proc = subprocess.Popen([sys.executable, str(root / "app.py"), "--port",
                                      str(self.port)], cwd=root, stdout=subprocess.DEVNULL,
                                     stderr=self.log, env={**os.environ, **env})
        while True:
            try:
                with urllib.request.urlopen(self.url, timeout=1) as resp:
                    if resp.status == 200:
                        break
            except OSError:
                if self.proc.poll() is not None:
                    raise RuntimeError(
                        f"app exited: {Path(self.log.name).read_text()}") from None
                time.sleep(0.02)
        self.http_ready = time.perf_counter() - t0
        self.t0 = t0

    def stop(self) -> str:
        self.proc.terminate()
        self.proc.wait(timeout=30)
        self.log.flush()
        return Path(self.log.name).read_text()


class Watch:
    """The measured tab's results (every k8-results block, joined) and when they last
    changed (a frame listener of :class:`tests.loadclient.ViserClient`)."""

    def __init__(self, client: ViserClient) -> None:
        self.client = client
        self.html = client.model.results_html
        self.changed_at = time.perf_counter()
        client.add_listener(self._on_frame)

    def _on_frame(self, frame: Any) -> None:
        html = self.client.model.results_html
        if html != self.html:
            self.html, self.changed_at = html, frame.received


def stages(watch: Watch, start: float, want: str) -> list[tuple[str, Callable[[], bool]]]:
    """When the results show the decimals (first change), the exact ω ``want``, all."""

    def first() -> bool:
        return watch.changed_at > start

    def omega() -> bool:
        return first() and omega_label(watch.html) == want

    def complete() -> bool:
        return omega() and 'class="pending"' not in watch.html

    return [("decimals", first), ("exact ω", omega), ("complete", complete)]


async def connected(app: App) -> tuple[ViserClient, Watch]:
    client, _ = await connect_ready(app.url)
    return client, Watch(client)


async def measure(client: ViserClient, watch: Watch, texts: list[str],
                  expected: dict[str, str]) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {"decimals": [], "exact ω": [], "complete": []}
    missing = 0
    for text in texts:
        start = time.perf_counter()
        await client.set_text(FIELD, text)
        for name, condition in stages(watch, start, expected[text]):
            try:
                await client.wait_for(condition, 20, name)
            except TimeoutError:
                missing += 1
                break
            out[name].append(watch.changed_at - start)
        await asyncio.sleep(max(0.0, start + CADENCE - time.perf_counter()))
    if missing:
        print(f"    ({missing} edits never showed their exact ω within 20 s)")
    return out


async def typist(client: ViserClient, texts: list[str], phase: float,
                 stop: asyncio.Event) -> int:
    await asyncio.sleep(phase)
    sent = 0
    while not stop.is_set():
        await client.set_text(FIELD, texts[sent % len(texts)])
        sent += 1
        try:
            await asyncio.wait_for(stop.wait(), CADENCE)
        except TimeoutError:
            pass
    return sent


async def scenario(app: App, others: int, texts: list[str], expected: dict[str, str],
                   same: bool) -> tuple[dict[str, list[float]], int, float, float]:
    """Figures of the measured client, the edits typed, and the serving process's and the
    workers' CPU seconds over the typing (connections excluded)."""
    clients = [await connected(app) for _ in range(others + 1)]
    await asyncio.sleep(1.0)
    cpu0, tree0 = cpu_seconds(app.proc.pid), tree_cpu(app.proc.pid)
    stop = asyncio.Event()
    typists = [asyncio.create_task(typist(
        client, texts if same else expressions(1000 + k, 40),
        CADENCE * (k + 1) / (others + 1), stop))
        for k, (client, _) in enumerate(clients[1:])]
    figures = await measure(*clients[0], texts, expected)
    stop.set()
    sent = sum(await asyncio.gather(*typists))
    await asyncio.sleep(1.0)  # the last exact jobs
    cpu = cpu_seconds(app.proc.pid) - cpu0
    workers = tree_cpu(app.proc.pid) - tree0
    for client, _ in clients:
        await client.close()
    return figures, sent + len(texts), cpu, workers


def show(name: str, samples: list[float]) -> str:
    if not samples:
        return f"{name} —"
    ms = sorted(1e3 * s for s in samples)
    p95 = ms[min(len(ms) - 1, round(0.95 * (len(ms) - 1)))]
    return (f"{name} p50 {statistics.median(ms):6.0f} / p95 {p95:6.0f} / max {ms[-1]:6.0f} ms")


async def first_tab(app: App) -> float:
    """Seconds from the app's launch until a first tab shows its preset's exact forms."""
    client = ViserClient(app.url)
    await client.connect()

    def ready() -> bool:
        html = client.model.results_html
        return bool(html) and 'class="pending"' not in html and "<math" in html

    await client.wait_for(ready, 60, "the first tab's exact forms")
    elapsed = time.perf_counter() - app.t0
    await client.close()
    return elapsed


def cache_figures() -> None:
    """Every preset's exact forms from a fresh pool of one worker (computed), then again
    (from the cache): what thirty students opening one preset cost after the first."""
    from scenes.exact_jobs import ExactPool
    from scenes.presets import load_presets
    from scenes.state import exact_key, state_from_preset

    keys = [k for k in (exact_key(state_from_preset(p)) for p in load_presets().values())
            if k is not None]
    pool = ExactPool(workers=1).start()
    try:
        assert pool.wait_ready(60), "the pool's worker did not start"
        cold, warm = [], []
        for key in keys:
            done = threading.Event()

            def deliver(forms: Any, done: threading.Event = done) -> None:
                if forms.complete:
                    done.set()

            t0 = time.perf_counter()
            if pool.request(key, deliver, owner="bench") is None:
                done.wait(30)
            cold.append(time.perf_counter() - t0)
        for key in keys:
            t0 = time.perf_counter()
            forms = pool.request(key, lambda f: None, owner="bench")
            warm.append(time.perf_counter() - t0)
            assert forms is not None and forms.complete, "not cached"
        print(f"cache ({len(keys)} presets, one worker, in this process)   [{load()}]")
        print(f"    {show('first request (computed)', cold)}")
        print(f"    second request (cached) p50 {1e6 * statistics.median(warm):.0f} µs / "
              f"max {1e6 * max(warm):.0f} µs; stats {pool.stats}")
    finally:
        pool.shutdown()


def idle_cpu(app: App, seconds: float = 3.0) -> float:
    """The serving process's CPU per second with no client (subtracted from the figures)."""
    cpu0 = cpu_seconds(app.proc.pid)
    time.sleep(seconds)
    return (cpu_seconds(app.proc.pid) - cpu0) / seconds


def run(root: Path, args: argparse.Namespace, sets: list[list[str]], expected: dict[str, str]
        ) -> None:
    print(f"\n== {root} ==")
    app = App(root, {})
    try:
        tab = asyncio.run(first_tab(app))
        print(f"  start: HTTP after {app.http_ready:.2f} s, first tab with exact forms after "
              f"{tab:.2f} s   [{load()}]")
        time.sleep(3)  # presets computed ahead (new code) before measuring
        idle = idle_cpu(app)
        runs = [(0, sets[0], "alone"), (0, sets[0], "alone again, same edits (cached)"),
                (args.others, sets[1], f"with {args.others} others typing")]
        for others, texts, title in runs:
            t0 = time.perf_counter()
            figures, edits, server, workers = asyncio.run(
                scenario(app, others, texts, expected, args.same))
            server -= idle * (time.perf_counter() - t0)
            print(f"  {title}: {edits} exact edits   [{load()}]")
            for name, samples in figures.items():
                print(f"    {show(name, samples)}")
            print(f"    CPU per exact edit: serving process {server / edits * 1e3:.1f} ms "
                  f"(idle {idle * 1e3:.0f} ms/s subtracted), workers "
                  f"{workers / edits * 1e3:.0f} ms; server RSS {rss_mb(app.proc.pid):.0f} MB")
    finally:
        err = app.stop()
    lines = [line for line in err.splitlines() if "Traceback" in line or "Error" in line]
    print(f"  stderr at stop: {len(err.splitlines())} lines, {len(lines)} with "
          f"Traceback/Error" + (f" (first: {lines[0][:100]})" if lines else ""))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", type=Path, default=None)
    parser.add_argument("--edits", type=int, default=20)
    parser.add_argument("--others", type=int, default=5)
    parser.add_argument("--same", action="store_true")
    parser.add_argument("--skip-cache", action="store_true",
                        help="skip the in-process cache figure")
    args = parser.parse_args()
    sets = [expressions(7, args.edits), expressions(8, args.edits)]  # new to the cache
    print(f"bench_exact: {args.edits} typed exact velocities into {FIELD} of {PRESET}, one per "
          f"{CADENCE:.0f} s; {load()}")
    t0 = time.perf_counter()
    expected = expected_omega(sets[0] + sets[1])
    print(f"(expected exact ω of each computed here in {time.perf_counter() - t0:.1f} s)")
    if not args.skip_cache:
        cache_figures()
    for root in ([args.baseline] if args.baseline else []) + [HERE]:
        run(root.resolve(), args, sets, expected)


if __name__ == "__main__":
    main()
