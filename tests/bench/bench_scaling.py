"""How many dragging clients one app process and two behind nginx hold at p95 ≤ 50 ms
(issue 7: two workers should hold ≥ 1.7× one). Run by hand; not a test.

    python tests/bench/bench_scaling.py [--workers 1,2] [--goal-ms 50] [--seconds 8]
                                        [--max-clients 128] [--direct]

For each worker count it starts ``python app.py --workers W`` on loopback and Debian's nginx in
front of it (``tests/proxy.py``: the configuration ``--nginx-conf`` prints, our own foreground
nginx), then searches the number N of clients dragging at once (a pose every 50 ms each, as a
browser sends; websocket clients of ``tests/loadclient.py``, all through nginx): N doubles from
1 until the p95 exceeds the goal, then is bisected. At each N the clients drag for 2 s, then
for ``--seconds`` the latency pose sent → arrow at that pose *and* results changed is taken on
up to two probe clients per worker (the others only count their frames, so that the load
generator stays cheap); "held" is the largest N whose p95 was within the goal.

Printed beside every step: the core count and load average, the CPU (% of one core) of each
worker, of nginx, of this load generator and of every other process on the machine (other
people's tests: a step taken while they used much CPU is not a clean figure; re-run it).
``--direct`` adds one process without nginx, to show what the proxy costs.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tests.bench.bench_app import POSE_PERIOD, Dragger, load_note, ms3  # noqa: E402
from tests.bench.servers import (  # noqa: E402
    APP,
    machine_busy_seconds,
    process_cpu_seconds,
    start_server,
)
from tests.loadclient import DragProbe, connect_ready, percentile  # noqa: E402
from tests.proxy import Launcher, Nginx, start_launcher, start_nginx  # noqa: E402

WARM_UP = 2.0


def child_pids(parent: int) -> list[int]:
    """Processes whose parent is ``parent`` (nginx's workers), read from /proc."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == parent:
            found.append(int(entry.name))
    return found


@dataclass
class Setup:
    """What serves the clients: worker pids and nginx's, and the URL they open."""

    name: str
    url: str
    workers: list[int]
    nginx: list[int]


class Cpu:
    """CPU share (% of one core) of the workers, nginx, this process and everyone else."""

    def __init__(self, setup: Setup) -> None:
        self.setup = setup
        self.t0 = time.perf_counter()
        self.w0 = [process_cpu_seconds(p) for p in setup.workers]
        self.n0 = sum(process_cpu_seconds(p) for p in setup.nginx)
        self.m0 = process_cpu_seconds(os.getpid())
        self.b0 = machine_busy_seconds()

    def note(self) -> str:
        wall = time.perf_counter() - self.t0
        w = [process_cpu_seconds(p) - w0 for p, w0 in zip(self.setup.workers, self.w0)]
        n = sum(process_cpu_seconds(p) for p in self.setup.nginx) - self.n0
        me = process_cpu_seconds(os.getpid()) - self.m0
        others = machine_busy_seconds() - self.b0 - sum(w) - n - me

        def pct(x: float) -> str:
            return f"{max(0.0, x) / wall * 100:.0f} %"

        return (f"workers {' + '.join(pct(x) for x in w)}, nginx {pct(n)}, load generator "
                f"{pct(me)}, other processes {pct(others)}")


@dataclass
class Pool:
    """Connected clients (through the setup's URL), the first ones probing."""

    url: str
    probes: int
    draggers: list[Dragger] = field(default_factory=list)

    async def grow(self, n: int) -> None:
        while len(self.draggers) < n:
            batch = min(10, n - len(self.draggers))
            got = await asyncio.gather(*(connect_ready(self.url, 120.0) for _ in range(batch)))
            for client, _ in got:
                k = len(self.draggers)
                self.draggers.append(Dragger.of(client, k % 3))
                if k >= self.probes:
                    client.stop_decoding()

    async def close(self) -> None:
        await asyncio.gather(*(d.client.close() for d in self.draggers))


@dataclass
class Step:
    n: int
    latencies: list[float]
    unanswered: int
    cpu: str
    load: str

    @property
    def p95(self) -> float:
        return percentile(self.latencies, 95)


async def step(pool: Pool, setup: Setup, n: int, seconds: float) -> Step:
    """``n`` clients drag at once; the first ``pool.probes`` of them measure."""
    await pool.grow(n)
    active = pool.draggers[:n]
    probing = active[:pool.probes]
    stop = False
    probes = [DragProbe(d.client.model) for d in probing]
    tasks = [asyncio.create_task(d.run(lambda: stop, offset=random.uniform(0, POSE_PERIOD)))
             for d in active[len(probing):]]
    try:
        await asyncio.sleep(WARM_UP)
        for d, probe in zip(probing, probes):
            d.client.add_listener(probe.on_frame)
        cpu = Cpu(setup)
        end = time.perf_counter() + seconds
        await asyncio.gather(*(d.run(lambda: time.perf_counter() >= end, probe,
                                     offset=random.uniform(0, POSE_PERIOD))
                               for d, probe in zip(probing, probes)))
        note = cpu.note()
        load = load_note()
    finally:
        stop = True
        await asyncio.gather(*tasks, return_exceptions=True)
    deadline = time.perf_counter() + 5.0
    while any(p.pending for p in probes) and time.perf_counter() < deadline:
        await asyncio.sleep(0.05)
    for d, probe in zip(probing, probes):
        d.client.remove_listener(probe.on_frame)
    await asyncio.sleep(1.0)  # the backlog drains before the next step
    return Step(n, [x for p in probes for x in p.latencies], sum(p.unanswered for p in probes),
                note, load)


async def held(setup: Setup, probes: int, goal: float, seconds: float, limit: int
               ) -> tuple[int, list[Step]]:
    """The largest N (≤ ``limit``) with p95 ≤ ``goal`` seconds: doubling, then bisection."""
    pool = Pool(setup.url, probes)
    steps: list[Step] = []

    async def ok(n: int) -> bool:
        s = await step(pool, setup, n, seconds)
        steps.append(s)
        good = s.p95 <= goal
        print(f"  {setup.name}: {n:3d} dragging: p95 {s.p95 * 1e3:6.1f} ms "
              f"{'within' if good else 'over '} the goal; p50/p95/max {ms3(s.latencies)}, "
              f"{s.unanswered} unanswered; {s.cpu} {s.load}", flush=True)
        return good

    try:
        good, bad, n = 0, None, 1
        while bad is None and n <= limit:
            if await ok(n):
                good, n = n, 2 * n
            else:
                bad = n
        while bad is not None and bad - good > 1:
            mid = (good + bad) // 2
            if await ok(mid):
                good = mid
            else:
                bad = mid
    finally:
        await pool.close()
    return good, steps


def behind_nginx(workers: int) -> tuple[Launcher, Nginx, Setup]:
    launcher = start_launcher(workers)
    nginx = start_nginx(launcher.ports)
    pids = [launcher.worker_pids()[p] for p in launcher.ports]
    name = f"{workers} process{'es' if workers > 1 else ''} behind nginx"
    return launcher, nginx, Setup(name, nginx.url, pids, [nginx.proc.pid,
                                                         *child_pids(nginx.proc.pid)])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--workers", default="1,2", help="worker counts (default 1,2)")
    parser.add_argument("--goal-ms", type=float, default=50.0)
    parser.add_argument("--seconds", type=float, default=8.0,
                        help="measured seconds per step (after 2 s of warm-up)")
    parser.add_argument("--max-clients", type=int, default=128)
    parser.add_argument("--direct", action="store_true",
                        help="also one process without nginx (what the proxy costs)")
    args = parser.parse_args(argv)
    counts = [int(x) for x in args.workers.split(",") if x.strip()]
    goal = args.goal_ms / 1e3
    random.seed(11)
    print(f"bench_scaling: {os.cpu_count()} cpus, {load_note()}; goal p95 ≤ {args.goal_ms:g} ms,"
          f" {args.seconds:g} s per step", flush=True)
    results: list[tuple[str, int, str]] = []
    if args.direct:
        server = start_server(APP, name="app")
        try:
            setup = Setup("1 process, direct", server.url, [server.pid], [])
            n, _ = asyncio.run(held(setup, 2, goal, args.seconds, args.max_clients))
            results.append((setup.name, n, load_note()))
        finally:
            server.stop()
    for workers in counts:
        launcher, nginx, setup = behind_nginx(workers)
        try:
            n, _ = asyncio.run(held(setup, 2 * workers, goal, args.seconds, args.max_clients))
            results.append((setup.name, n, load_note()))
        finally:
            nginx.stop()
            launcher.stop()
    print()
    print(f"| setup | dragging clients held at p95 ≤ {args.goal_ms:g} ms | load after |")
    print("|---|---|---|")
    for name, n, load in results:
        print(f"| {name} | {n} | {load} |")
    by = {name: n for name, n, _ in results}
    one, two = by.get("1 process behind nginx"), by.get("2 processes behind nginx")
    if one and two:
        print(f"\ntwo processes / one: {two / one:.2f}× (goal ≥ 1.7×)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

