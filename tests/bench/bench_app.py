"""Load benchmark of the app beside the minimal viser app (issue 7). Run by hand; not a test.

    python tests/bench/bench_app.py [--quick] [--only app|minimal] [--clients 0,10,30,50]
                                    [--duration 15] [--sections drag,mix,...]

Starts ``app.py --port <free>`` and ``tests/bench/minimal_app.py --port <free>`` on 127.0.0.1
(one after the other, never at once) and, for each, drives websocket clients that speak
viser's protocol (``tests/loadclient.py``), all from this one asyncio process:

- connect: the bytes a new tab receives until it is built and quiet (wire / decompressed;
  after a first tab has come and gone, so that the exact forms are ready, as in a lecture),
  and the decompressed bytes by message type;
- drag: one client drags a velocity handle (a pose every 50 ms, as a browser does) while N
  others drag theirs; its latency pose sent → arrow at that pose *and* results HTML changed,
  p50 / p95 / max; bytes per update it receives; server CPU (share of one core, from
  ``/proc/<pid>/stat``) and this load generator's own CPU, to show it is not the bottleneck;
- class mix: 50 tabs, 10 of them dragging, 5 typing an exact velocity every 2 s
  (``-1, sqrt(101)/30, 1``, a new prime each time): a dragging client's p50 / p95 / max, the
  typists' time until the panel changed and until the exact form (the typed radical as
  MathML) is shown; the minimal app has no exact forms, its typists type decimals;
- 30 clients connecting at once: time until all are built;
- memory (a fresh server): RSS at start, with 100 idle tabs, after those and 300 more left
  (per idle tab; also the first tab apart, which pays one-off imports and caches);
- one real headless chromium page: type a number into the ``ṗ1`` field → the results block's
  DOM changed (an in-page MutationObserver; the time from the input event), p50 / p95; for the
  app also exact expressions → exact form shown.

Every figure is printed with ``os.cpu_count()`` and the load average at the time it was taken;
the timed figures also with the CPU that *other* processes used meanwhile (``/proc/stat`` minus
the server and this process). The machine may be shared: a figure taken at a load average
above the core count is marked "(busy)", and one taken while other processes used much CPU is
not a baseline; re-run it (``--sections``, ``--only``, ``--clients``).
"""

from __future__ import annotations

import argparse
import asyncio
import functools
import os
import random
import sys
import time
from collections.abc import Callable, Coroutine
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tests.bench.servers import (  # noqa: E402
    APP,
    MINIMAL_APP,
    Server,
    machine_busy_seconds,
    process_cpu_seconds,
    start_server,
)
from tests.loadclient import (  # noqa: E402
    DragProbe,
    TypingProbe,
    ViserClient,
    connect_ready,
    drag_path,
    exact_expression,
    percentile,
)

POSE_PERIOD = 0.05
"""The browser sends at most one pose per 50 ms while dragging."""
TYPE_PERIOD = 2.0
FIELD = "ṗ1"


@dataclass
class Settings:
    quick: bool
    clients: list[int]
    duration: float
    mix: tuple[int, int, int]
    """tabs, of them dragging, of them typing."""
    burst: int
    idle_tabs: int
    churn: int
    browser_edits: int


def settings_from(args: argparse.Namespace) -> Settings:
    if args.quick:
        s = Settings(True, [0, 5], 3.0, (10, 3, 2), 5, 10, 20, 5)
    else:
        s = Settings(False, [0, 10, 30, 50], 15.0, (50, 10, 5), 30, 100, 300, 30)
    if args.clients:
        s.clients = [int(x) for x in args.clients.split(",") if x.strip()]
    if args.duration:
        s.duration = float(args.duration)
    return s


# ----------------------------------------------------------------------------- reporting


def load_note() -> str:
    one, five, fifteen = os.getloadavg()
    cpus = os.cpu_count() or 1
    busy = " (busy)" if one > cpus else ""
    return f"[{cpus} cpus, load {one:.2f} {five:.2f} {fifteen:.2f}{busy}]"


@dataclass
class Table:
    """figure → target → cell text."""

    rows: dict[str, dict[str, str]] = field(default_factory=dict)

    def put(self, figure: str, target: str, text: str) -> None:
        cell = f"{text} {load_note()}"
        self.rows.setdefault(figure, {})[target] = cell
        print(f"  {target:8s} {figure}: {cell}", flush=True)

    def markdown(self, targets: list[str]) -> str:
        lines = ["| figure | " + " | ".join(targets) + " |",
                 "|---|" + "---|" * len(targets)]
        for figure, cells in self.rows.items():
            lines.append(f"| {figure} | " + " | ".join(cells.get(t, "—") for t in targets)
                         + " |")
        return "\n".join(lines)


def ms3(values: list[float]) -> str:
    """"p50 / p95 / max ms (n)" of latencies in seconds."""
    if not values:
        return "no samples"
    return (f"{percentile(values, 50) * 1e3:.1f} / {percentile(values, 95) * 1e3:.1f} / "
            f"{max(values) * 1e3:.0f} ms (n={len(values)})")


class CpuMeter:
    """CPU share (% of one core) of the server, of this process and of everything else on the
    machine (other people's tests: the figure is only good when that is small) over a window."""

    def __init__(self, server: Server) -> None:
        self.server = server
        self.t0 = time.perf_counter()
        self.s0 = server.cpu_seconds()
        self.m0 = process_cpu_seconds(os.getpid())
        self.b0 = machine_busy_seconds()

    def read(self) -> tuple[float, float]:
        """(server %, load generator %); :attr:`others` is set too."""
        wall = time.perf_counter() - self.t0
        server = self.server.cpu_seconds() - self.s0
        me = process_cpu_seconds(os.getpid()) - self.m0
        self.others = max(0.0, machine_busy_seconds() - self.b0 - server - me) / wall * 100
        return server / wall * 100, me / wall * 100

    def note(self) -> str:
        server, me = self.read()
        return (f"server CPU {server:.0f} %, load generator {me:.0f} %, "
                f"other processes {self.others:.0f} %")


async def settle(server: Server, below: float = 10.0, timeout: float = 60.0) -> None:
    """Wait until the server's CPU stays below ``below`` % for half a second."""
    deadline = time.perf_counter() + timeout
    while time.perf_counter() < deadline:
        meter = CpuMeter(server)
        await asyncio.sleep(0.5)
        if meter.read()[0] < below:
            return


# ----------------------------------------------------------------------------- clients


async def connect_many(url: str, n: int, concurrency: int = 10,
                       timeout: float = 120.0) -> list[ViserClient]:
    """``n`` built tabs, at most ``concurrency`` connecting at a time."""
    gate = asyncio.Semaphore(concurrency)

    async def one() -> ViserClient:
        async with gate:
            client, _ = await connect_ready(url, timeout)
            return client

    return list(await asyncio.gather(*(one() for _ in range(n))))


async def close_all(clients: list[ViserClient]) -> None:
    await asyncio.gather(*(c.close() for c in clients))


def drag_radius(client: ViserClient, gizmo: str) -> float:
    """A quarter of the length of the arrow that ends at the handle (else 0.1)."""
    pos = client.gizmo_position(gizmo)
    for segs in client.model.arrows().values():
        lengths = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1)
        near = np.max(np.abs(segs[:, 1] - pos), axis=1) < 1e-4 * max(1.0, np.abs(pos).max())
        near &= lengths > 1e-3
        if np.any(near):
            return 0.25 * float(lengths[near][0])
    return 0.1


@dataclass
class Dragger:
    """A client and the handle it drags (the model is read before decoding stops)."""

    client: ViserClient
    gizmo: str
    base: np.ndarray
    radius: float

    @classmethod
    def of(cls, client: ViserClient, index: int) -> Dragger:
        gizmo = client.model.gizmo(index)
        return cls(client, gizmo, client.gizmo_position(gizmo), drag_radius(client, gizmo))

    async def run(self, stop: Callable[[], bool], probe: DragProbe | None = None,
                  offset: float = 0.0) -> None:
        """Drag until ``stop()``: start, a pose every 50 ms, end."""
        c = self.client
        await asyncio.sleep(offset)
        await c.drag_start(self.gizmo)
        t0 = time.perf_counter()
        k = 0
        while not stop() and c.is_open:
            pos = drag_path(self.base, self.radius, k)
            if probe is not None:
                probe.sent(k, pos)
            await c.drag_to(self.gizmo, pos)
            k += 1
            await asyncio.sleep(max(0.0, t0 + k * POSE_PERIOD - time.perf_counter()))
        if c.is_open:
            await c.drag_end(self.gizmo)


def until(seconds: float) -> Callable[[], bool]:
    end = time.perf_counter() + seconds
    return lambda: time.perf_counter() >= end


async def wait_answers(probe: DragProbe, timeout: float = 5.0) -> None:
    deadline = time.perf_counter() + timeout
    while probe.pending and time.perf_counter() < deadline:
        await asyncio.sleep(0.05)


# ----------------------------------------------------------------------------- figures


@dataclass
class Target:
    """One server under test."""

    name: str
    script: Path
    exact: bool
    """Whether it shows exact forms (the app does; the minimal app does not)."""

    def typed(self, k: int) -> tuple[str, int | None]:
        """The ``k``-th value a typing client enters, and the prime to look for."""
        if self.exact:
            return exact_expression(k)
        return f"-1, {0.3 + 0.001 * (k % 500):.3f}, 1", None

    def number(self, k: int) -> str:
        """The ``k``-th number typed into ``ṗ1`` in the browser."""
        return f"1, 1, {0.05 + 0.01 * (k % 90):.2f}"


def message_bytes(message: dict[str, Any]) -> int:
    """A decoded message's msgpack size, its arrays counted as their raw bytes."""
    import msgspec

    def raw(obj: Any) -> Any:
        if isinstance(obj, np.ndarray):
            return obj.tobytes()
        raise TypeError(f"cannot encode {type(obj).__name__}")

    return len(msgspec.msgpack.encode(message, enc_hook=raw))


def by_type(messages: list[dict[str, Any]], top: int = 8) -> str:
    """"GuiHtml 20.1 KB (43), …": decompressed bytes and count of the largest message types."""
    size: dict[str, int] = {}
    count: dict[str, int] = {}
    for m in messages:
        kind = str(m.get("type", "?")).removesuffix("Message")
        size[kind] = size.get(kind, 0) + message_bytes(m)
        count[kind] = count.get(kind, 0) + 1
    ranked = sorted(size, key=lambda k: -size[k])
    rest = sum(size[k] for k in ranked[top:])
    others = sum(count[k] for k in ranked[top:])
    parts = [f"{k} {size[k] / 1024:.1f} KB ({count[k]})" for k in ranked[:top]]
    return ", ".join(parts + [f"other {rest / 1024:.1f} KB ({others})"])


async def fig_connect(url: str, table: Table, target: str) -> None:
    # A warm server, as in a lecture: the app's worker processes take about 1.5 s after its
    # start to deliver the opening preset's exact forms; a tab built before that gets them
    # as a second copy of the results (about 1.2 KB more), which is not what a tab costs.
    warm = ViserClient(url)
    await warm.connect()
    await warm.wait_ready()
    await warm.wait_quiet(1.5)
    await warm.close()
    client = ViserClient(url)
    messages: list[dict[str, Any]] = []
    client.add_listener(lambda frame: messages.extend(frame.messages))
    await client.connect()
    seconds = await client.wait_ready()
    await client.wait_quiet(1.0)
    t = client.traffic
    table.put("data sent to a tab when it connects (wire / decompressed)", target,
              f"{t.wire_bytes / 1024:.1f} KB / {t.decompressed_bytes / 1024:.1f} KB "
              f"in {t.frames} frames ({len(messages)} messages), built after "
              f"{seconds * 1e3:.0f} ms")
    table.put("connect: decompressed bytes by message type (count)", target, by_type(messages))
    await client.close()


async def fig_drag(server: Server, others: int, s: Settings, table: Table,
                   target: str) -> None:
    url = server.url
    primary, _ = await connect_ready(url)
    crowd = await connect_many(url, others)
    draggers = [Dragger.of(c, k % 3) for k, c in enumerate(crowd)]
    for c in crowd:
        c.stop_decoding()
    me = Dragger.of(primary, 0)
    stop_crowd = False
    tasks = [asyncio.create_task(d.run(lambda: stop_crowd, offset=random.uniform(0, POSE_PERIOD)))
             for d in draggers]
    try:
        await asyncio.sleep(1.0 if others else 0.0)  # the crowd is dragging
        probe = DragProbe(primary.model)
        primary.add_listener(probe.on_frame)
        meter = CpuMeter(server)
        before = primary.traffic.snapshot()
        await me.run(until(s.duration), probe)
        cpu = meter.note()
        await wait_answers(probe)
        after = primary.traffic.snapshot()
    finally:
        stop_crowd = True
        await asyncio.gather(*tasks, return_exceptions=True)
        await close_all([primary, *crowd])
    frames = max(1, after[0] - before[0])
    figure = f"a dragging client, {others} others dragging: p50 / p95 / max"
    table.put(figure, target,
              f"{ms3(probe.latencies)}; {probe.unanswered}/{probe.sent_count} unanswered; "
              f"{cpu}")
    if others == 0:
        table.put("bytes per drag update (wire / decompressed)", target,
                  f"{(after[1] - before[1]) / frames / 1024:.2f} KB / "
                  f"{(after[2] - before[2]) / frames / 1024:.2f} KB ({frames} frames)")


async def fig_mix(server: Server, target: Target, s: Settings, table: Table) -> None:
    url = server.url
    tabs, n_drag, n_type = s.mix
    clients = await connect_many(url, tabs)
    draggers = [Dragger.of(c, k % 3) for k, c in enumerate(clients[:n_drag])]
    typists = clients[n_drag:n_drag + n_type]
    for c in clients[1:n_drag] + clients[n_drag + n_type:]:
        c.stop_decoding()
    probes = [TypingProbe(c.model) for c in typists]
    for c, p in zip(typists, probes):
        c.add_listener(p.on_frame)
    stop = False

    async def type_loop(c: ViserClient, probe: TypingProbe, offset: float) -> None:
        await asyncio.sleep(offset)
        t0 = time.perf_counter()
        k = 0
        while not stop and c.is_open:
            text, prime = target.typed(k)
            probe.sent(prime)
            await c.set_text(FIELD, text)
            k += 1
            await asyncio.sleep(max(0.0, t0 + k * TYPE_PERIOD - time.perf_counter()))

    crowd = [asyncio.create_task(d.run(lambda: stop, offset=random.uniform(0, POSE_PERIOD)))
             for d in draggers[1:]]
    crowd += [asyncio.create_task(type_loop(c, p, TYPE_PERIOD * j / max(1, n_type)))
              for j, (c, p) in enumerate(zip(typists, probes))]
    try:
        await asyncio.sleep(1.0)
        probe = DragProbe(draggers[0].client.model)
        draggers[0].client.add_listener(probe.on_frame)
        meter = CpuMeter(server)
        await draggers[0].run(until(s.duration), probe)
        cpu = meter.note()
        await wait_answers(probe)
        await asyncio.sleep(1.0)  # the last edits' exact forms
    finally:
        stop = True
        await asyncio.gather(*crowd, return_exceptions=True)
        await close_all(clients)
    what = f"class mix ({tabs} tabs, {n_drag} dragging, {n_type} typing every 2 s)"
    table.put(f"{what}: a dragging client p50 / p95 / max", target.name,
              f"{ms3(probe.latencies)}; {cpu}")
    panel = [x for p in probes for x in p.panel_latencies()]
    edits = sum(len(p.edits) for p in probes)
    table.put(f"{what}: typed value → panel changed", target.name,
              f"{ms3(panel)}; {edits - len(panel)}/{edits} never")
    if target.exact:
        exact = [x for p in probes for x in p.exact_latencies()]
        table.put(f"{what}: typed exact value → exact form shown", target.name,
                  f"{ms3(exact)}; {edits - len(exact)}/{edits} not shown")


async def fig_burst(server: Server, s: Settings, table: Table, target: str) -> None:
    t0 = time.perf_counter()
    results = await asyncio.gather(*(connect_ready(server.url, 120.0) for _ in range(s.burst)))
    total = max(c.connected_at + seconds for c, seconds in results) - t0
    seconds = [r[1] for r in results]
    table.put(f"{s.burst} clients connecting at once: all built", target,
              f"{total:.2f} s (each: p50 {percentile(seconds, 50):.2f} s, "
              f"max {max(seconds):.2f} s)")
    await close_all([r[0] for r in results])


async def fig_memory(target: Target, s: Settings, table: Table) -> None:
    server = start_server(target.script, name=target.name)
    try:
        await asyncio.sleep(1.0)
        start = server.rss_mb()
        idle = await connect_many(server.url, 1)
        await asyncio.sleep(1.0)
        first_tab = server.rss_mb()
        idle += await connect_many(server.url, s.idle_tabs - 1)
        await asyncio.sleep(1.0)
        with_idle = server.rss_mb()
        await close_all(idle)
        for first in range(0, s.churn, 20):
            wave = await connect_many(server.url, min(20, s.churn - first), concurrency=20)
            await close_all(wave)
        await settle(server)
        await asyncio.sleep(2.0)
        after = server.rss_mb()
        table.put(f"server memory: start / {s.idle_tabs} idle tabs / after they and "
                  f"{s.churn} more left", target.name,
                  f"{start:.0f} / {with_idle:.0f} / {after:.0f} MB "
                  f"({(with_idle - start) / max(1, s.idle_tabs) * 1024:.0f} KB per idle tab; "
                  f"the first tab {(first_tab - start) * 1024:.0f} KB, each later one "
                  f"{(with_idle - first_tab) / max(1, s.idle_tabs - 1) * 1024:.0f} KB)")
    finally:
        server.stop()
    if "Traceback" in server.stderr():
        print(f"  {target.name}: the server logged a traceback:\n{server.stderr()[-3000:]}")


# ----------------------------------------------------------------------------- browser

_TYPE_JS = """async ({label, text, prime}) => {
    const lab = [...document.querySelectorAll('label')]
        .find(l => l.textContent.trim() === label);
    if (!lab) return {error: 'no label ' + label};
    let box = lab;
    while (box && !box.querySelector('input')) box = box.parentElement;
    const input = box.querySelector('input');
    const results = () => [...document.querySelectorAll('[class*="k8-results"]')]
        .map(e => e.outerHTML).join('');
    const before = results();
    const radical = prime === null ? null : '<msqrt><mn>' + prime + '</mn></msqrt>';
    return await new Promise(resolve => {
        const out = {panel: null, exact: null};
        let t0 = 0;
        const done = () => { obs.disconnect(); resolve(out); };
        const obs = new MutationObserver(() => {
            const now = performance.now() - t0;
            const html = results();
            if (out.panel === null && html !== before) out.panel = now;
            if (radical !== null && out.exact === null && html.includes(radical)) out.exact = now;
            if (out.panel !== null && (radical === null || out.exact !== null)) done();
        });
        obs.observe(document.body, {childList: true, subtree: true, characterData: true});
        setTimeout(done, 10000);
        const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
        t0 = performance.now();
        setter.call(input, text);
        input.dispatchEvent(new Event('input', {bubbles: true}));
    });
}"""

_QUIET_JS = """async (ms) => {
    const results = () => [...document.querySelectorAll('[class*="k8-results"]')]
        .map(e => e.outerHTML).join('');
    let last = results(), since = performance.now();
    const end = since + 10000;
    while (performance.now() - since < ms && performance.now() < end) {
        await new Promise(r => setTimeout(r, 50));
        const now = results();
        if (now !== last) { last = now; since = performance.now(); }
    }
}"""


def fig_browser(target: Target, s: Settings, table: Table) -> None:
    """One real headless chromium page on a fresh server."""
    from playwright.sync_api import ViewportSize, sync_playwright

    from tests.chromium import find_chromium
    from tests.conftest import CHROMIUM_ARGS, VIEWPORT, dismiss_webgl_notice

    server = start_server(target.script, name=target.name)
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
            try:
                viewport = ViewportSize(width=VIEWPORT["width"], height=VIEWPORT["height"])
                page = browser.new_context(viewport=viewport).new_page()
                page.set_default_timeout(60_000)
                page.goto(server.url)
                page.wait_for_selector('[class*="k8-results"]', state="attached")
                dismiss_webgl_notice(page)
                page.evaluate(_QUIET_JS, 1000)
                modes: list[tuple[str, Callable[[int], tuple[str, int | None]], bool]] = [
                    ("a number", lambda k: (target.number(k), None), False)]
                if target.exact:
                    modes.append(("an exact expression", target.typed, True))
                for what, typed, exact_mode in modes:
                    panel, exact, lost = [], [], 0
                    for k in range(s.browser_edits):
                        text, prime = typed(k)
                        out = page.evaluate(_TYPE_JS, {"label": FIELD, "text": text,
                                                       "prime": prime})
                        if "error" in out:
                            raise RuntimeError(out["error"])
                        if out["panel"] is None:
                            lost += 1
                        else:
                            panel.append(out["panel"] / 1e3)
                        if out["exact"] is not None:
                            exact.append(out["exact"] / 1e3)
                        page.evaluate(_QUIET_JS, 400)
                    table.put(f"one real browser page: type {what} → results panel changed",
                              target.name, f"{ms3(panel)}; {lost} never")
                    if exact_mode:
                        table.put("one real browser page: typed exact expression → exact form "
                                  "shown", target.name,
                                  f"{ms3(exact)}; {s.browser_edits - len(exact)} not shown")
            finally:
                browser.close()
    finally:
        server.stop()


# ----------------------------------------------------------------------------- main


SECTIONS = ("connect", "drag", "mix", "burst", "memory", "browser")


async def bench_websocket(target: Target, s: Settings, table: Table,
                          sections: set[str]) -> None:
    steps: list[tuple[str, Callable[[Server], Coroutine[Any, Any, None]]]] = []
    if "connect" in sections:
        steps.append(("connect", lambda srv: fig_connect(srv.url, table, target.name)))
    if "drag" in sections:
        steps += [(f"drag with {n} others", functools.partial(
            fig_drag, others=n, s=s, table=table, target=target.name)) for n in s.clients]
    if "mix" in sections:
        steps.append(("class mix", lambda srv: fig_mix(srv, target, s, table)))
    if "burst" in sections:
        steps.append(("burst", lambda srv: fig_burst(srv, s, table, target.name)))
    if not steps:
        return
    server = start_server(target.script, name=target.name)
    try:
        for what, step in steps:
            await settle(server)
            try:
                await step(server)
            except (TimeoutError, ConnectionError, OSError) as exc:
                table.put(f"{what} (failed)", target.name, f"{type(exc).__name__}: {exc}")
    finally:
        server.stop()
    err = server.stderr()
    if "Traceback" in err:
        print(f"  {target.name}: the server logged a traceback:\n{err[-3000:]}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="small N, a few seconds each")
    parser.add_argument("--only", choices=("app", "minimal"), default=None)
    parser.add_argument("--clients", default="", help="numbers of other dragging clients, "
                        "e.g. 0,10,30 (default 0,10,30,50; quick 0,5)")
    parser.add_argument("--duration", type=float, default=0.0,
                        help="seconds the measured client drags per figure (default 15)")
    parser.add_argument("--sections", default=",".join(SECTIONS),
                        help=f"which figures, comma-separated (default all: {','.join(SECTIONS)})")
    args = parser.parse_args(argv)
    sections = {x.strip() for x in args.sections.split(",") if x.strip()}
    unknown = sections - set(SECTIONS)
    if unknown:
        parser.error(f"unknown section(s) {', '.join(sorted(unknown))}; "
                     f"known: {', '.join(SECTIONS)}")
    s = settings_from(args)
    targets = [Target("app", APP, True), Target("minimal", MINIMAL_APP, False)]
    if args.only:
        targets = [t for t in targets if t.name == args.only]
    print(f"bench_app: {os.cpu_count()} cpus, load {load_note()}, "
          f"{'quick' if s.quick else 'full'} run, clients {s.clients}, "
          f"{s.duration:g} s per drag figure", flush=True)
    random.seed(7)
    table = Table()
    for target in targets:
        print(f"== {target.name} ({target.script.relative_to(APP.parent)})", flush=True)
        asyncio.run(bench_websocket(target, s, table, sections))
        if "memory" in sections:
            asyncio.run(fig_memory(target, s, table))
        if "browser" in sections:
            fig_browser(target, s, table)
    print()
    print(table.markdown([t.name for t in targets]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
